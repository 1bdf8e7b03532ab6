// Loads a runtime.txt of `mrac export`, runs 1000 samples at q = r = 0 and prints theta_hat.
#include <cstdio>

#include "runtime/runtime.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  mrac::MracRuntime runtime(mrac::read_runtime_parameters(argv[1]));
  const double q[2] = {0, 0}, r[2] = {0, 0};
  double u[2] = {0, 0};
  for (int k = 0; k < 1000; ++k) runtime.step(q, r, u);
  std::printf("u = %.6f %.6f theta_hat1 = %.6f\n", u[0], u[1], runtime.theta_hat()[0]);
  return 0;
}
