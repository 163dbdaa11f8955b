#pragma once
/// Matrix comparison for tests that explains a failure: the worst entry, its
/// position, both values and the tolerance.

#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace fivebar::testing {

/// Passes when max |a_ij - b_ij| <= tolerance (absolute), same shapes.
template <typename A, typename B>
::testing::AssertionResult matrices_near(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                         double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "shape " << a.rows() << "x" << a.cols() << " vs "
                                         << b.rows() << "x" << b.cols();
  }
  double worst = -1.0;
  Eigen::Index wi = 0;
  Eigen::Index wj = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double diff = std::abs(a(i, j) - b(i, j));
      if (!(diff <= worst) || std::isnan(diff)) {  // NaN counts as the worst
        worst = std::isnan(diff) ? std::numeric_limits<double>::infinity() : diff;
        wi = i;
        wj = j;
      }
    }
  }
  if (worst <= tolerance) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(17);
  os << "worst entry (" << wi << ", " << wj << "): " << a(wi, wj) << " vs " << b(wi, wj)
     << ", |diff| = " << worst << " > tolerance " << tolerance << "\nlhs =\n"
     << a << "\nrhs =\n"
     << b;
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace fivebar::testing
