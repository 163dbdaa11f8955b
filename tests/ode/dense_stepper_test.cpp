#include "ode/dense_stepper.hpp"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

namespace fivebar::ode {
namespace {

/// A Prothero-Robinson problem that depends on t: x' = lambda (x - g(t)) +
/// g'(t), with g(t) = sin(t) + t^3. From x(0) = g(0) the exact solution is
/// x = g, at every lambda; df/dt = -lambda g'(t) + g''(t) is what a
/// Rosenbrock step weighs by d_i.
class ProtheroRobinson final : public OdeFunctions {
 public:
  explicit ProtheroRobinson(double lambda) : lambda_(lambda) {}
  static double g(double t) { return std::sin(t) + t * t * t; }
  static double g_dot(double t) { return std::cos(t) + 3.0 * t * t; }
  static double g_ddot(double t) { return -std::sin(t) + 6.0 * t; }
  void rhs(double t, const double* x, double* dxdt) const override { dxdt[0] = lambda_ * (x[0] - g(t)) + g_dot(t); }
  void jacobian(double t, const double* /*x*/, double* jac, double* dfdt) const override {
    jac[0] = lambda_;
    dfdt[0] = -lambda_ * g_dot(t) + g_ddot(t);
  }

 private:
  double lambda_;
};

struct Outcome {
  double error = 0.0;  ///< max |x - g| at the accepted steps
  long steps = 0;
};

Outcome integrate(DenseStepperKind kind, double lambda, double tol) {
  const ProtheroRobinson f(lambda);
  const auto stepper = DenseStepper::make(kind, tol, tol, 1, &f);
  const double x0 = ProtheroRobinson::g(0.0);
  stepper->initialize(&x0, 0.0, 1e-3);
  Outcome o;
  while (stepper->current_time() < 1.0) {
    stepper->do_step();
    ++o.steps;
    o.error = std::max(o.error, std::abs(stepper->current_state()[0] - ProtheroRobinson::g(stepper->current_time())));
  }
  return o;
}

TEST(DenseStepper, Rosenbrock4MeetsItsToleranceWhenTheSystemDependsOnTime) {
  // With Boost 1.74's d4 (+0.0362 instead of the method's own gamma_4 =
  // -0.0362, ode/dense_stepper.cpp) rosenbrock4 is of first order here: it
  // took 251, 2522 and 25251 steps at tol 1e-6, 1e-8 and 1e-10 and ended
  // 4.5e-4, 4.4e-5 and 4.4e-6 off. A 4th-order method under error control
  // stays within a small multiple of tol (atol = rtol = tol, |x| <= 2): 10 x
  // tol is the bound; and its steps number a few hundred at most (25, 75
  // and 232): the bound is 1000. lambda = -5 is not stiff at these steps. At
  // lambda = -500 RODAS shows the order reduction Rosenbrock methods have on
  // stiff Prothero-Robinson problems (1767 steps at 1e-10), which
  // Steinebach's Rodas4P was designed against: the method's, not d4's.
  const double lambda = -5.0;
  for (const double tol : {1e-6, 1e-8, 1e-10}) {
    const Outcome r = integrate(DenseStepperKind::rosenbrock4, lambda, tol);
    std::printf("tol %g: %ld steps, max error %.2e\n", tol, r.steps, r.error);
    EXPECT_LT(r.error, 10.0 * tol) << "tol " << tol;
    EXPECT_LT(r.steps, 1000) << "tol " << tol;
  }
}

TEST(DenseStepper, Dopri5MeetsItsToleranceOnTheSameProblem) {
  // the explicit method needs no df/dt: a check that the problem itself is right
  const Outcome r = integrate(DenseStepperKind::dopri5, -5.0, 1e-8);
  EXPECT_LT(r.error, 1e-7);
}

}  // namespace
}  // namespace fivebar::ode
