#include "model/mechanism.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "model/lu_kernels.hpp"

namespace fivebar::model {

namespace {
/// The normalised determinant (singularity_measure) below which Phi_d
/// counts as singular for Newton, the velocity completion and the reduced
/// terms: round-off level, where a block of order-one condition has it of
/// order one. (Eigen's rcond() estimate, used before, cost a third of the
/// model cross-check in every five-bar run.)
constexpr double kSingularBlock = 1e-13;
}  // namespace

void MechanismLaw::initial_state(const VecX& /*q0*/, const VecX& /*v0*/, VecX* xi) const { xi->setZero(); }

void MechanismLaw::derivative(double /*t*/, const VecX& /*xi*/, const VecX& /*q*/, const VecX& /*v*/, VecX* /*dxi*/) {}

namespace {

class FunctionLaw final : public MechanismLaw {
 public:
  explicit FunctionLaw(MechanismInput f) : f_(std::move(f)) {}
  void input(double t, const VecX& /*xi*/, const VecX& q, const VecX& v, VecX* u) override { f_(t, q, v, u); }
  std::unique_ptr<MechanismLaw> clone() const override { return std::make_unique<FunctionLaw>(f_); }

 private:
  MechanismInput f_;
};

}  // namespace

std::unique_ptr<MechanismLaw> make_law(MechanismInput input) {
  if (!input) return nullptr;
  return std::make_unique<FunctionLaw>(std::move(input));
}

void Mechanism::size_data(MechanismData& d) const {
  const int n = nq();
  const int c = nc();
  d.mass = MatX::Zero(n, n);
  d.bias = VecX::Zero(n);
  d.actuation = MatX::Zero(n, nu());
  d.phi = VecX::Zero(c);
  d.phi_q = MatX::Zero(c, n);
  d.gamma = VecX::Zero(c);
  d.step = VecX::Zero(c);
}

bool SmallLu::compute(const MatX& a, const std::vector<int>* cols) {
  n_ = static_cast<int>(a.rows());
  const auto n = static_cast<std::size_t>(n_);
  lu_.resize(n * n);
  pivot_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    pivot_[i] = i;
    for (std::size_t j = 0; j < n; ++j) lu_[i * n + j] = a(static_cast<Eigen::Index>(i), cols ? (*cols)[j] : static_cast<Eigen::Index>(j));
  }
  singular_ = lu_factorize_in_place(lu_.data(), n, pivot_.data()) != 0;
  return !singular_;
}

double SmallLu::determinant() const {
  if (singular_) return 0.0;
  const auto n = static_cast<std::size_t>(n_);
  double det = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    det *= lu_[i * n + i];
    if (pivot_[i] != i) det = -det;
  }
  return det;
}

void SmallLu::solve_in_place(double* b) const { lu_substitute_in_place(lu_.data(), pivot_.data(), static_cast<std::size_t>(n_), b); }

AssemblyReport Mechanism::assemble(VecX* q, MechanismData& d) const {
  AssemblyReport report;
  if (nc() == 0) return report;  // a tree: nothing to close, every coordinate independent
  const std::vector<int>& dep = dependent();
  constexpr int kMaxIterations = 50;
  const double tol = assembly_tolerance();
  VecX& step = d.step;
  auto move = [&](double sign) {
    for (int k = 0; k < static_cast<int>(dep.size()); ++k) (*q)(dep[ix(k)]) -= sign * step(k);
  };
  // Newton on the dependent coordinates. A q that closes within the
  // tolerance on entry is left as it is. Once a Newton step has brought
  // |phi| within the tolerance, one more step with the same factors (a chord
  // step: Phi_d has moved by the order of the last step, so the residual
  // shrinks by that factor again) takes it to the rounding floor without a
  // factorisation; it is kept only where it did not make the residual worse.
  // A residual within kFloor of the tolerance is at that floor already (a
  // linkage's tolerance is 1e-12 of its length scale: 1e-15 of it is a few
  // units in the last place of its coordinates), and is left as it is: the
  // ODE plant's second-order predictor lands there after one step.
  constexpr double kFloor = 1e-3;
  bool factored = false;  // d.lu holds Phi_d of the previous iterate
  for (int it = 0; it <= kMaxIterations; ++it) {
    calc_constraint(*q, d);
    report.residual = d.phi.cwiseAbs().maxCoeff();
    if (!std::isfinite(report.residual)) {
      report.outcome = AssemblyOutcome::not_converged;
      return report;
    }
    if (report.residual <= tol) {
      report.outcome = AssemblyOutcome::ok;
      if (!factored || report.residual <= kFloor * tol) return report;
      step = d.phi;
      d.lu.solve_in_place(step);
      move(1.0);
      calc_constraint(*q, d);
      const double polished = d.phi.cwiseAbs().maxCoeff();
      if (polished <= report.residual) {
        report.residual = polished;
      } else {  // worse: back to the Newton iterate, and its phi and phi_q
        move(-1.0);
        calc_constraint(*q, d);
      }
      return report;
    }
    if (it == kMaxIterations) break;
    if (!(factor_dependent_block(d) > kSingularBlock)) {
      report.outcome = AssemblyOutcome::singular;
      return report;
    }
    factored = true;
    step = d.phi;
    d.lu.solve_in_place(step);
    move(1.0);
    report.iterations = it + 1;
  }
  report.outcome = AssemblyOutcome::not_converged;
  return report;
}

bool Mechanism::calc_velocity_product(const VecX&, const VecX&, MechanismData&) const { return false; }

double Mechanism::singularity_measure(const VecX& q, MechanismData& d) const {
  if (nc() == 0) return 1.0;
  calc_constraint(q, d);
  return factor_dependent_block(d);
}

bool Mechanism::complete_velocity(const VecX& q, VecX* v, MechanismData& d) const {
  if (nc() == 0) return true;
  calc_constraint(q, d);
  if (!(factor_dependent_block(d) > kSingularBlock)) return false;
  // Phi_d v_d = -Phi_i v_i, in loops (at these sizes Eigen's dynamic
  // expressions cost more than the arithmetic)
  const std::vector<int>& ind = independent();
  for (int r = 0; r < nc(); ++r) {
    double sum = 0.0;
    for (int i : ind) sum += d.phi_q(r, i) * (*v)(i);
    d.step(r) = sum;
  }
  d.lu.solve_in_place(d.step);
  const std::vector<int>& dep = dependent();
  for (int k = 0; k < static_cast<int>(dep.size()); ++k) (*v)(dep[ix(k)]) = -d.step(k);
  return true;
}

double Mechanism::factor_dependent_block(MechanismData& d) const {
  if (nc() == 0) return 1.0;
  double norms = 1.0;
  for (int j : dependent()) norms *= d.phi_q.col(j).norm();
  d.lu.compute(d.phi_q, &dependent());
  if (!(norms > 0.0)) return 0.0;
  return std::min(1.0, std::abs(d.lu.determinant()) / norms);
}

double calc_nonconservative_power(const MechanismData& d, const VecX& u, const VecX& v) {
  const double input = u.size() > 0 ? (d.actuation * u).dot(v) : 0.0;
  return input - d.dissipation;
}

void calc_acceleration_system(const MechanismData& d, const VecX& u, MatX* k, VecX* rhs) {
  const auto nq = d.mass.rows(), nc = d.phi_q.rows();
  k->resize(nq + nc, nq + nc);
  k->topLeftCorner(nq, nq) = d.mass;
  k->topRightCorner(nq, nc) = d.phi_q.transpose();
  k->bottomLeftCorner(nc, nq) = d.phi_q;
  k->bottomRightCorner(nc, nc).setZero();
  rhs->resize(nq + nc);
  rhs->head(nq) = -d.bias;
  if (u.size() > 0) rhs->head(nq).noalias() += d.actuation * u;
  rhs->tail(nc) = -d.gamma;
}

bool calc_reduced_terms(const Mechanism& m, const VecX& q, const VecX& v, MechanismData& d, ReducedMechanismTerms* out) {
  m.calc_dynamics(q, v, d);
  if (m.nc() > 0 && !(m.factor_dependent_block(d) > kSingularBlock)) return false;
  calc_reduced_terms_factored(m, d, out);
  return true;
}

void calc_reduced_terms_factored(const Mechanism& m, MechanismData& d, ReducedMechanismTerms* out) {
  calc_dependent_map(m, d, out);
  calc_reduced_terms_mapped(m, d, out);
}

// In loops over what is not zero (rho's independent rows are the identity,
// a0's independent entries zero), on raw arrays: at these sizes Eigen's
// dynamic products and solves cost more in dispatch than in arithmetic.
// s = Phi_d^-1 [Phi_i | gamma] (nc x (ni + 1), column by column) holds
// -rho_d and -a0_d.
void calc_dependent_map(const Mechanism& m, const MechanismData& d, ReducedMechanismTerms* out) {
  const std::vector<int>& ind = m.independent();
  const int ni = static_cast<int>(ind.size());
  const int nc = static_cast<int>(m.dependent().size());
  out->dependent_solve.resize(nc * (ni + 1));
  double* sol = out->dependent_solve.data();
  for (int k = 0; k < ni; ++k) {
    double* col = sol + k * nc;
    for (int j = 0; j < nc; ++j) col[j] = d.phi_q(j, ind[ix(k)]);
    if (nc > 0) d.lu.solve_in_place(col);
  }
}

void complete_velocity_mapped(const Mechanism& m, const ReducedMechanismTerms& terms, VecX* v) {
  const std::vector<int>& ind = m.independent();
  const std::vector<int>& dep = m.dependent();
  const int nc = static_cast<int>(dep.size());
  const double* sol = terms.dependent_solve.data();
  for (int j = 0; j < nc; ++j) {
    double sum = 0.0;
    for (int k = 0; k < static_cast<int>(ind.size()); ++k) sum += sol[k * nc + j] * (*v)(ind[ix(k)]);
    (*v)(dep[ix(j)]) = -sum;
  }
}

namespace {

/// rho, a0, M rho, f = h + M a0, D = rho^T M rho and b = rho^T f from the
/// solved columns s = Phi_d^-1 [Phi_i | gamma] (see calc_dependent_map). NQ
/// and NC fixed at compile time (a shipped mechanism's sizes) unroll the
/// loops; 0 takes the sizes given. The same operations in the same order
/// either way, so the results are the same to the bit.
template <int NQ, int NC>
void reduced_products(int nq_given, int nc_given, const int* ind, const int* dep, const double* mass, const double* bias,
                      const double* sol, ReducedMechanismTerms* out) {
  const int nq = NQ > 0 ? NQ : nq_given;
  const int nc = NC > 0 ? NC : nc_given;
  const int ni = nq - nc;
  out->rho.setZero(nq, ni);
  out->acc0.setZero(nq);
  double* rho = out->rho.data();  // column-major, nq x ni
  double* acc0 = out->acc0.data();
  for (int k = 0; k < ni; ++k) {
    rho[k * nq + ind[k]] = 1.0;
    for (int j = 0; j < nc; ++j) rho[k * nq + dep[j]] = -sol[k * nc + j];
  }
  for (int j = 0; j < nc; ++j) acc0[dep[j]] = -sol[ni * nc + j];
  // M rho = M(:, ind) - M(:, dep) s_rho;  f = h + M a0 = h - M(:, dep) s_a0
  out->mass_rho.resize(nq, ni);
  out->force.resize(nq);
  double* mass_rho = out->mass_rho.data();
  double* force = out->force.data();
  for (int r = 0; r < nq; ++r) force[r] = bias[r];
  for (int k = 0; k <= ni; ++k) {
    double* target = k < ni ? mass_rho + k * nq : force;
    if (k < ni) {
      const double* m_col = mass + ind[k] * nq;
      for (int r = 0; r < nq; ++r) target[r] = m_col[r];
    }
    for (int j = 0; j < nc; ++j) {
      const double* m_col = mass + dep[j] * nq;
      const double c = sol[k * nc + j];
      for (int r = 0; r < nq; ++r) target[r] -= m_col[r] * c;
    }
  }
  // D = rho^T (M rho), symmetric: its lower triangle mirrored; b = rho^T f
  out->mass.resize(ni, ni);
  out->bias.resize(ni);
  double* reduced_mass = out->mass.data();
  double* reduced_bias = out->bias.data();
  for (int k = 0; k <= ni; ++k) {
    const double* column = k < ni ? mass_rho + k * nq : force;
    for (int l = 0; l < (k < ni ? k + 1 : ni); ++l) {
      double sum = column[ind[l]];
      for (int j = 0; j < nc; ++j) sum -= sol[l * nc + j] * column[dep[j]];
      if (k < ni) {
        reduced_mass[l * ni + k] = sum;
        reduced_mass[k * ni + l] = sum;
      } else {
        reduced_bias[l] = sum;
      }
    }
  }
}

}  // namespace

void calc_reduced_terms_mapped(const Mechanism& m, MechanismData& d, ReducedMechanismTerms* out, bool unrolled) {
  const std::vector<int>& ind = m.independent();
  const std::vector<int>& dep = m.dependent();
  const int ni = static_cast<int>(ind.size());
  const int nc = static_cast<int>(dep.size());
  const int nq = m.nq();
  double* sol = out->dependent_solve.data();
  double* col = sol + ni * nc;  // -a0_d
  for (int j = 0; j < nc; ++j) col[j] = d.gamma(j);
  if (nc > 0) d.lu.solve_in_place(col);
  // the shipped mechanisms' sizes unrolled: the four-bar and the
  // slider-crank (3, 2), the five-bar (4, 2), Andrews (7, 6)
  auto products = reduced_products<0, 0>;
  if (unrolled && nq == 3 && nc == 2) products = reduced_products<3, 2>;
  if (unrolled && nq == 4 && nc == 2) products = reduced_products<4, 2>;
  if (unrolled && nq == 7 && nc == 6) products = reduced_products<7, 6>;
  products(nq, nc, ind.data(), dep.data(), d.mass.data(), d.bias.data(), sol, out);
}

namespace {

/// u with rho^T B u = D acc + b(q, 0); acc null for zero.
bool solve_rest_inputs(const Mechanism& m, const VecX& q, const VecX* acc, MechanismData& d, ReducedMechanismTerms* terms,
                       VecX* u) {
  const auto ni = static_cast<int>(m.independent().size());
  if (m.nu() != ni) {
    throw std::invalid_argument("the static load can be compensated only on a fully actuated mechanism: this one has " +
                                std::to_string(m.nu()) + " actuators for " + std::to_string(ni) + " independent coordinates");
  }
  // at rest gamma = 0 and h holds only the static forces: b = rho^T h(q, 0)
  terms->rest.setZero(m.nq());
  if (!calc_reduced_terms(m, q, terms->rest, d, terms)) return false;
  if (acc != nullptr) terms->bias.noalias() += terms->mass * *acc;
  terms->reduced_input.resize(ni, m.nu());
  terms->reduced_input.noalias() = terms->rho.transpose() * d.actuation;
  terms->input_lu.compute(terms->reduced_input);
  u->resize(m.nu());
  u->noalias() = terms->input_lu.solve(terms->bias);
  return true;
}

}  // namespace

bool calc_static_load(const Mechanism& m, const VecX& q, MechanismData& d, ReducedMechanismTerms* terms, VecX* u) {
  return solve_rest_inputs(m, q, nullptr, d, terms, u);
}

bool calc_rest_inverse_dynamics(const Mechanism& m, const VecX& q, const VecX& acc, MechanismData& d,
                                ReducedMechanismTerms* terms, VecX* u) {
  if (acc.size() != static_cast<Eigen::Index>(m.independent().size())) {
    throw std::invalid_argument("calc_rest_inverse_dynamics: acc needs one entry per independent coordinate");
  }
  return solve_rest_inputs(m, q, &acc, d, terms, u);
}

AssemblyReport assemble_along(const Mechanism& m, const VecX& from, const VecX& qi, double threshold, MechanismData& d, VecX* q) {
  const std::vector<int>& ind = m.independent();
  const int ni = static_cast<int>(ind.size());
  if (from.size() != m.nq() || qi.size() != ni) throw std::invalid_argument("assemble_along: from needs nq entries and qi ni");
  VecX start(ni);
  for (int k = 0; k < ni; ++k) start(k) = from(ind[ix(k)]);
  const double span = ni > 0 ? (qi - start).cwiseAbs().maxCoeff() : 0.0;
  const int steps = std::max(1, static_cast<int>(std::ceil(span / 0.02)));
  *q = from;
  AssemblyReport a;
  // a step can pass the singularity between two of its points without a
  // point near it: det Phi_d changes sign there (the branches meet)
  double sign = 1.0;
  if (m.nc() > 0) {
    m.calc_constraint(from, d);
    m.factor_dependent_block(d);
    sign = d.lu.determinant() < 0.0 ? -1.0 : 1.0;
  }
  for (int s = 1; s <= steps; ++s) {
    const double f = static_cast<double>(s) / steps;
    // the last step lands on qi exactly, not on start + 1 * (qi - start)
    for (int k = 0; k < ni; ++k) (*q)(ind[ix(k)]) = s == steps ? qi(k) : start(k) + f * (qi(k) - start(k));
    a = m.assemble(q, d);
    if (a.outcome != AssemblyOutcome::ok) return a;
    if (m.nc() > 0 && (!(m.factor_dependent_block(d) >= threshold) || !(sign * d.lu.determinant() > 0.0))) {
      a.outcome = AssemblyOutcome::singular;
      return a;
    }
  }
  return a;
}

}  // namespace fivebar::model
