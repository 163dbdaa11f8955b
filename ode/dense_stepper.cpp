// Compiled as C++17: see dense_stepper.hpp.
#include "ode/dense_stepper.hpp"

#include <algorithm>
#include <type_traits>
#include <utility>

#include <boost/numeric/ublas/lu.hpp>
#include <boost/numeric/ublas/matrix.hpp>
#include <boost/numeric/ublas/vector.hpp>

#include "model/lu_kernels.hpp"

// rosenbrock4's LU factorisation and solves, and its I / (gamma h) added to
// -J, on fivebar's loops for exactly the types rosenbrock4 uses
// (model/lu_kernels.hpp says why and what stays the same). Declared before odeint is included, so that every use below
// instantiates these.
namespace boost::numeric::ublas {
template <>
matrix<double>::size_type lu_factorize<matrix<double>, permutation_matrix<std::size_t>>(
    matrix<double>& m, permutation_matrix<std::size_t>& pm) {
  return fivebar::model::lu_factorize_in_place(&m.data()[0], m.size1(), &pm.data()[0]);
}
template <>
void lu_substitute<matrix<double>, std::size_t, unbounded_array<std::size_t>, vector<double>>(
    const matrix<double>& m, const permutation_matrix<std::size_t>& pm, vector<double>& v) {
  fivebar::model::lu_substitute_in_place(&m.data()[0], &pm.data()[0], m.size1(), &v[0]);
}
using ScaledIdentity = matrix_binary_scalar1<const double, identity_matrix<double>, scalar_multiplies<double, double>>;
// the type of rosenbrock4's `1.0 / gamma / dt * identity_matrix<double>(n)`
static_assert(std::is_same_v<decltype(1.0 * identity_matrix<double>(1)), ScaledIdentity>);
template <>
template <>
matrix<double>& matrix<double>::operator+= <ScaledIdentity>(const matrix_expression<ScaledIdentity>& ae) {
  // the expression's entries are c * I_ij: its (0, 0) entry is c
  if (size1() == 0) return *this;
  fivebar::model::add_scaled_identity_in_place(&data()[0], size1(), ae()(0, 0));
  return *this;
}
}  // namespace boost::numeric::ublas

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/stepper/rosenbrock4.hpp>
#include <boost/numeric/odeint/stepper/rosenbrock4_controller.hpp>
#include <boost/numeric/odeint/stepper/rosenbrock4_dense_output.hpp>
#include <boost/numeric/odeint/util/ublas_wrapper.hpp>

namespace fivebar::ode {
namespace {

namespace odeint = boost::numeric::odeint;
using State = boost::numeric::ublas::vector<double>;
using Matrix = boost::numeric::ublas::matrix<double>;

/// odeint's rosenbrock4 coefficients with d4 mended. In a Rosenbrock method
/// the factor d_i of h df/dt in stage i is gamma_i, the i-th row sum of the
/// method's Gamma; with C_ij = delta_ij / gamma - (Gamma^-1)_ij those sums
/// satisfy d_i = gamma (1 + sum_{j<i} C_ij d_j) (Hairer and Wanner, Solving
/// Ordinary Differential Equations II, Sec. IV.7). The recurrence gives
/// odeint's own d1, d2 and d3 and d4 = -0.0362, the value of Hairer and
/// Wanner's RODAS code; Boost 1.74 has +0.0362, which leaves the method of
/// first order on a system that depends on t (a time-varying controller, the
/// replay's torque history): docs/ode.md, tests/ode/dense_stepper_test.cpp.
/// Everything else is odeint's; df/dt = 0 makes d4 irrelevant.
struct RodasCoefficients : odeint::default_rosenbrock_coefficients<double> {
  RodasCoefficients() : d4(gamma * (1.0 + c41 * d1 + c42 * d2 + c43 * d3)) {}
  const double d4;  ///< hides the base's, which rosenbrock4 would read otherwise
};

/// x' = f(t, x) in odeint's calling convention.
struct Rhs {
  const OdeFunctions* f;
  void operator()(const State& x, State& dxdt, double t) const { f->rhs(t, &x[0], &dxdt[0]); }
};

/// df/dx into odeint's row-major uBLAS matrix, and df/dt.
struct Jacobian {
  const OdeFunctions* f;
  void operator()(const State& x, Matrix& jac, const double& t, State& dfdt) const {
    f->jacobian(t, &x[0], &jac.data()[0], &dfdt[0]);
  }
};

template <typename Dense, typename System>
class Impl final : public DenseStepper {
 public:
  Impl(Dense dense, System system, int size)
      : dense_(std::move(dense)), system_(std::move(system)), scratch_(static_cast<std::size_t>(size)) {}
  void initialize(const double* x, double t, double dt) override {
    std::copy(x, x + scratch_.size(), scratch_.begin());
    dense_.initialize(scratch_, t, dt);
  }
  void do_step() override { dense_.do_step(system_); }
  void calc_state(double t, double* x) override {
    dense_.calc_state(t, scratch_);
    std::copy(scratch_.begin(), scratch_.end(), x);
  }
  const double* current_state() const override { return &dense_.current_state()[0]; }
  double current_time() const override { return dense_.current_time(); }
  double current_time_step() const override { return dense_.current_time_step(); }

 private:
  Dense dense_;
  System system_;
  State scratch_;
};

}  // namespace

std::unique_ptr<DenseStepper> DenseStepper::make(DenseStepperKind kind, double atol, double rtol, int size,
                                                 const OdeFunctions* functions) {
  if (kind == DenseStepperKind::rosenbrock4) {
    auto dense = odeint::make_dense_output(atol, rtol, odeint::rosenbrock4<double, RodasCoefficients>());
    auto system = std::make_pair(Rhs{functions}, Jacobian{functions});
    return std::make_unique<Impl<decltype(dense), decltype(system)>>(std::move(dense), system, size);
  }
  auto dense = odeint::make_dense_output(atol, rtol, odeint::runge_kutta_dopri5<State>());
  return std::make_unique<Impl<decltype(dense), Rhs>>(std::move(dense), Rhs{functions}, size);
}

}  // namespace fivebar::ode
