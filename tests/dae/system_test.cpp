#include "dae/system.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "controller/baselines.hpp"
#include "support/configurations.hpp"
#include "support/eigen_compare.hpp"
#include "support/test_controllers.hpp"

namespace fivebar::dae {
namespace {

using fivebar::testing::matrices_near;

struct Case {
  Formulation formulation;
  double alpha;
  double beta;
};

class DaeSystemTest : public ::testing::TestWithParam<Case> {
 protected:
  DaeOptions options() const {
    DaeOptions o;
    o.formulation = GetParam().formulation;
    o.baumgarte_alpha = GetParam().alpha;
    o.baumgarte_beta = GetParam().beta;
    return o;
  }
  model::Parameters params;
  fivebar::testing::DynamicTestController controller;
};

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return to_string(info.param.formulation) + (info.param.alpha > 0 ? "_baumgarte" : "");
}

TEST_P(DaeSystemTest, ConsistentInitialValuesZeroTheResidual) {
  const DaeSystem system(params, options(), controller);
  const int n = system.layout().size;
  std::vector<double> y(static_cast<std::size_t>(n)), yp(y.size()), r(y.size());
  for (const auto& s : fivebar::testing::sample_states(20)) {
    system.consistent_initial_values(0.0, s.q, s.dq, y.data(), yp.data());
    system.residual(0.0, y.data(), yp.data(), r.data());
    // sigma closes to ~1e-16 m; the KKT solve leaves ~1e-14 in the dynamics rows
    // (condition ~1e3 times eps times ~10 N m).
    EXPECT_TRUE(matrices_near(Eigen::Map<Eigen::VectorXd>(r.data(), n), Eigen::VectorXd::Zero(n), 1e-11));
  }
}

TEST_P(DaeSystemTest, AnalyticJacobianMatchesFiniteDifferences) {
  // Off the manifold on purpose: random perturbations of y and yp, with
  // non-zero multipliers, so that every term of every block is exercised.
  const DaeSystem system(params, options(), controller);
  const int n = system.layout().size;
  const auto un = static_cast<std::size_t>(n);
  std::vector<double> y(un), yp(un), r_plus(un), r_minus(un);
  std::mt19937 rng(3u);
  std::uniform_real_distribution<double> noise(-0.5, 0.5);
  const double cj = 37.0;  // any positive cj: J = dF/dy + cj dF/dyp
  for (const auto& s : fivebar::testing::sample_states(10)) {
    system.consistent_initial_values(0.0, s.q, s.dq, y.data(), yp.data());
    for (std::size_t i = 0; i < un; ++i) {
      y[i] += 0.1 * noise(rng);
      yp[i] += noise(rng);
    }
    Eigen::MatrixXd analytic(n, n);
    system.jacobian(0.3, cj, y.data(), yp.data(), MatMap(analytic.data(), n, n));
    // Central differences of F along y_j + cj yp_j direction pairs:
    // column j of J is dF/dy_j + cj dF/dyp_j.
    Eigen::MatrixXd fd(n, n);
    const double h = 1e-6;
    for (std::size_t j = 0; j < un; ++j) {
      const double y0 = y[j], yp0 = yp[j];
      y[j] = y0 + h, yp[j] = yp0 + cj * h;
      system.residual(0.3, y.data(), yp.data(), r_plus.data());
      y[j] = y0 - h, yp[j] = yp0 - cj * h;
      system.residual(0.3, y.data(), yp.data(), r_minus.data());
      y[j] = y0, yp[j] = yp0;
      for (std::size_t i = 0; i < un; ++i) {
        fd(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = (r_plus[i] - r_minus[i]) / (2.0 * h);
      }
    }
    // Central differences at h = 1e-6 on residuals of size ~10: truncation
    // ~h^2 |F'''| ~ 1e-10, round-off ~eps |F| / h ~ 1e-9. The controller part
    // of the analytic Jacobian is itself a forward difference with step
    // ~1.5e-8, error ~ step * |second derivative| ~ 1e-8. Hence 1e-6.
    EXPECT_TRUE(matrices_near(analytic, fd, 1e-6));
  }
}

INSTANTIATE_TEST_SUITE_P(Formulations, DaeSystemTest,
                         ::testing::Values(Case{Formulation::ggl, 0, 0}, Case{Formulation::index1, 0, 0},
                                           Case{Formulation::index1, 5.0, 10.0}, Case{Formulation::index3, 0, 0}),
                         case_name);

TEST(DaeLayout, BlocksAreContiguousAndComplete) {
  const Layout ggl(Formulation::ggl, 4);
  EXPECT_EQ(ggl.mu, 10);
  EXPECT_EQ(ggl.xi, 12);
  EXPECT_EQ(ggl.work, 16);
  EXPECT_EQ(ggl.size, 17);
  const Layout index1(Formulation::index1, 0);
  EXPECT_EQ(index1.mu, -1);
  EXPECT_EQ(index1.work, 10);
  EXPECT_EQ(index1.size, 11);
}

TEST(DaeOptions, RejectsBadFieldsByName) {
  DaeOptions o;
  o.rtol = -1;
  EXPECT_THROW(
      {
        try {
          o.validate();
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(), "DaeOptions::rtol = -1: must be in (0, 1)");
          throw;
        }
      },
      std::invalid_argument);
  o = DaeOptions{};
  o.baumgarte_alpha = 1.0;  // only for index1
  EXPECT_THROW(o.validate(), std::invalid_argument);
  EXPECT_THROW(parse_formulation("index2"), std::invalid_argument);
  EXPECT_EQ(parse_formulation("index3"), Formulation::index3);
}

TEST(DaeSystemIndex3, StepFloorIsWhereTheIterationMatrixAmplifiesClosureRoundingToLambdasTolerance) {
  // Independent route: solve the index-3 Newton system J d = -r itself (the
  // full iteration matrix at cj = 1 / h, LU) for a closure residual r_phi
  // alone, in each of its two directions. The map r_phi -> d_lambda is
  // -S^-1 / h^2 to leading order; at h = floor a rounding of the closure,
  // eps * (a1 + .. + a4), must move lambda by its Newton tolerance
  // rtol |lambda| + algebraic_atol. The next-order terms are O(h |C'| / |D'|)
  // ~ 1e-9 relative here; 1e-6 leaves room for the LU of a matrix whose
  // entries span 1 to 1e19.
  const model::Parameters p;
  DaeOptions o;
  o.formulation = Formulation::index3;
  const controller::NoTorque none;
  const DaeSystem system(p, o, none);
  const Layout& l = system.layout();
  const auto n = static_cast<std::size_t>(l.size);
  double length = 0.0;
  for (const model::Link& link : p.links) length += link.length;
  for (const auto& s : fivebar::testing::sample_states(5)) {
    std::vector<double> y(n), yp(n);
    system.consistent_initial_values(0.0, s.q, s.dq, y.data(), yp.data());
    const double h = system.index3_step_floor(y.data());
    ASSERT_TRUE(std::isfinite(h));
    Eigen::MatrixXd jac(l.size, l.size);
    system.jacobian(0.0, 1.0 / h, y.data(), yp.data(), MatMap(jac.data(), l.size, l.size));
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(jac);
    Eigen::Matrix2d map;
    for (int k = 0; k < 2; ++k) {
      Eigen::VectorXd r = Eigen::VectorXd::Zero(l.size);
      r(l.lambda + k) = 1.0;
      map.col(k) = lu.solve(-r).segment<2>(l.lambda);
    }
    const double gain = Eigen::JacobiSVD<Eigen::Matrix2d>(map).singularValues()(0);
    double tol = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 2; ++i) tol = std::min(tol, o.rtol * std::abs(y[static_cast<std::size_t>(l.lambda + i)]) + o.algebraic_atol);
    EXPECT_NEAR(gain * std::numeric_limits<double>::epsilon() * length / tol, 1.0, 1e-6);
  }
}

}  // namespace
}  // namespace fivebar::dae
