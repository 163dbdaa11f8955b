#include "ode/stepper_choice.hpp"

#include <algorithm>
#include <sstream>

#include <Eigen/Eigenvalues>

namespace fivebar::ode {

double fastest_pole(const OdeSystem& system, double t, const double* x) {
  const int n = system.layout().size;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jac(n, n);
  Eigen::VectorXd dfdt(n);
  system.analytic_jacobian(t, x, jac.data(), dfdt.data());
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(Eigen::MatrixXd(jac), false);
  return eig.eigenvalues().cwiseAbs().maxCoeff();
}

StepperChoice choose_stepper(const std::vector<double>& poles) {
  StepperChoice c;
  c.pole = poles.empty() ? 0.0 : *std::max_element(poles.begin(), poles.end());
  c.stepper = c.pole <= kExplicitPoleLimit ? Stepper::dopri5 : Stepper::rosenbrock4;
  std::ostringstream os;
  os.precision(3);
  os << "fastest linearised pole " << c.pole << " 1/s " << (c.stepper == Stepper::dopri5 ? "<=" : ">") << " "
     << kExplicitPoleLimit << " 1/s: " << to_string(c.stepper);
  c.reason = os.str();
  return c;
}

}  // namespace fivebar::ode
