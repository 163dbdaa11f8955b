#pragma once
/// Central-difference Jacobians for tests: the independent route that
/// analytic derivatives are checked against.

#include <Eigen/Core>

namespace fivebar::testing {

/// d f / d x at x by central differences with step h, column by column:
/// J.col(j) = (f(x + h e_j) - f(x - h e_j)) / (2 h). Error ~ h^2 |f'''| / 6
/// plus round-off ~ eps |f| / h.
template <int Rows, int Cols, typename F>
Eigen::Matrix<double, Rows, Cols> central_jacobian(const F& f, const Eigen::Matrix<double, Cols, 1>& x, double h) {
  Eigen::Matrix<double, Rows, Cols> j;
  for (int i = 0; i < Cols; ++i) {
    Eigen::Matrix<double, Cols, 1> xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    j.col(i) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return j;
}

}  // namespace fivebar::testing
