// Whether n doubles are all finite, for checks that run at every integration step or sample.
#pragma once

#include <cstddef>

namespace mrac {

// x - x is +0 for a finite x and NaN for an infinite or NaN one, and a sum of +0s and a NaN is
// NaN: four sums that do not wait on each other and no branch per element (Eigen's allFinite
// tests each element, which was a tenth of a continuous run's instructions).
inline bool all_finite(const double* x, std::size_t n) {
  double s[4] = {0, 0, 0, 0};
  const std::size_t blocks = n - n % 4;
  for (std::size_t i = 0; i < blocks; i += 4)
    for (std::size_t k = 0; k < 4; ++k) s[k] += x[i + k] - x[i + k];
  for (std::size_t i = blocks; i < n; ++i) s[0] += x[i] - x[i];
  return (s[0] + s[1]) + (s[2] + s[3]) == 0;
}

}  // namespace mrac
