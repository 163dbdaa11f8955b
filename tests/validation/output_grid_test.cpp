/// The output rows' times against a second route: the decimal k dt written
/// out as text and read by strtod, which returns the double nearest it.

#include "validation/output_grid.hpp"

#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

namespace fivebar::validation {
namespace {

/// k m / 10^d read from its decimal text, "0.699" for (699, 1, 3).
double decimal(long k, long m, int d) {
  long power = 1;
  for (int i = 0; i < d; ++i) power *= 10;
  const long n = k * m;
  char text[64];
  if (d == 0) {
    std::snprintf(text, sizeof text, "%ld", n);
  } else {
    std::snprintf(text, sizeof text, "%ld.%0*ld", n / power, d, n % power);
  }
  return std::strtod(text, nullptr);
}

TEST(OutputGrid, RowTimesAreTheDoublesNearestTheDecimalTimes) {
  struct Grid {
    double dt;
    long m;
    int d;
  };
  // the spacings the shipped scenarios use, and others of 1 to 6 places
  for (const Grid g : {Grid{0.001, 1, 3}, Grid{0.01, 1, 2}, Grid{0.1, 1, 1}, Grid{0.0025, 25, 4}, Grid{0.003, 3, 3},
                       Grid{2e-5, 2, 5}, Grid{0.5, 5, 1}, Grid{1.0, 1, 0}, Grid{0.000125, 125, 6}}) {
    long differs_from_k_dt = 0;
    for (long k = 0; k <= 20000; ++k) {
      const double expected = decimal(k, g.m, g.d);
      ASSERT_EQ(output_time(k, g.dt), expected) << "k = " << k << ", dt = " << g.dt;
      if (static_cast<double>(k) * g.dt != expected) ++differs_from_k_dt;
    }
    std::printf("dt = %g: k dt misses the decimal time on %ld of 20001 rows\n", g.dt, differs_from_k_dt);
  }
  EXPECT_EQ(output_time(699, 0.001), 0.699);
  EXPECT_NE(699 * 0.001, 0.699);  // what k dt gave: 0.6990000000000001
}

TEST(OutputGrid, OtherSpacingsKeepKTimesDt) {
  const double third = 1.0 / 3.0;
  for (long k = 0; k <= 1000; ++k) EXPECT_EQ(output_time(k, third), static_cast<double>(k) * third);
}

}  // namespace
}  // namespace fivebar::validation
