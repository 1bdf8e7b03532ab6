// all_finite against the definition: every length up to 13 (whole blocks of four and every
// remainder), an infinity of either sign or a NaN at every position, and finite values up to the
// largest double (whose differences x - x are still 0).
#include "common/all_finite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace mrac {
namespace {

TEST(AllFinite, AgreesWithIsfiniteAtEveryPositionAndLength) {
  const double bad[] = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::quiet_NaN()};
  for (std::size_t n = 0; n <= 13; ++n) {
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i)
      x[i] = (i % 3 == 0 ? std::numeric_limits<double>::max() : -0.0) + (i % 3 == 1 ? -1e-310 : 0.0);
    EXPECT_TRUE(all_finite(x.data(), n)) << "n " << n;
    for (std::size_t at = 0; at < n; ++at)
      for (double b : bad) {
        std::vector<double> y = x;
        y[at] = b;
        EXPECT_FALSE(all_finite(y.data(), n)) << "n " << n << ", " << b << " at " << at;
      }
  }
}

}  // namespace
}  // namespace mrac
