// Loads a design, simulates it with the installed toolkit, and prints each joint's max |e| as
// `mrac simulate` does, so that check.sh can compare the two.
#include <iostream>

#include "config/design.h"
#include "sim/simulator.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const mrac::SimulationResult r = mrac::simulate(mrac::load_design(argv[1]));
  for (std::size_t i = 0; i < r.joints.size(); ++i)
    std::cout << "joint " << i + 1 << ": max |e| = " << r.joints[i].max_abs_error << " rad\n";
  return r.diverged ? 3 : 0;
}
