#pragma once
/// Fixed-size Eigen types used throughout fivebar. Everything an integrator
/// touches is one of these, so no model function allocates on the heap.

#include <Eigen/Core>

namespace fivebar {

using Vec2 = Eigen::Matrix<double, 2, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat2 = Eigen::Matrix<double, 2, 2>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Mat24 = Eigen::Matrix<double, 2, 4>;
using Mat42 = Eigen::Matrix<double, 4, 2>;

}  // namespace fivebar
