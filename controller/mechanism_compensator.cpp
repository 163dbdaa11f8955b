#include "controller/mechanism_compensator.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/LU>

namespace fivebar::controller {

using model::ix;
using model::MatX;
using model::VecX;

namespace {

int independent_count(const model::Mechanism& m) { return static_cast<int>(m.independent().size()); }

void require_fully_actuated(const model::Mechanism& m, const char* who) {
  if (m.nu() != independent_count(m)) {
    throw std::invalid_argument(std::string(who) + ": the compensator needs a fully actuated mechanism; this one has " +
                                std::to_string(m.nu()) + " actuators for " + std::to_string(independent_count(m)) +
                                " independent coordinates");
  }
}

}  // namespace

MechanismCompensator::MechanismCompensator(const model::Mechanism& m, VecX target, const OutputFeedbackGains& gains)
    : m_(&m), target_(std::move(target)), gains_(gains), ni_(independent_count(m)) {
  require_fully_actuated(m, "MechanismCompensator");
  gains_.validate();
  if (target_.size() != ni_) {
    throw std::invalid_argument("MechanismCompensator: the target needs " + std::to_string(ni_) +
                                " values, one per independent coordinate; got " + std::to_string(target_.size()));
  }
  if (!target_.allFinite()) throw std::invalid_argument("MechanismCompensator: the target must be finite");
  data_ = m.make_data();
  assembled_ = VecX::Zero(m.nq());
  z1hat_ = z2hat_ = v_ = VecX::Zero(ni_);
}

MechanismCompensator::MechanismCompensator(const MechanismCompensator& o)
    : model::MechanismLaw(o), m_(o.m_), target_(o.target_), gains_(o.gains_), ni_(o.ni_), data_(o.m_->make_data()),
      assembled_(o.assembled_), z1hat_(o.z1hat_), z2hat_(o.z2hat_), v_(o.v_) {}

std::string MechanismCompensator::state_name(int i) const {
  const std::string& coordinate = m_->coordinate_names()[ix(m_->independent()[ix(i % ni_)])];
  return (i < ni_ ? "z1hat_" : "z2hat_") + coordinate;
}

void MechanismCompensator::initial_state(const VecX& q0, const VecX& /*v0*/, VecX* xi) const {
  const std::vector<int>& ind = m_->independent();
  for (int k = 0; k < ni_; ++k) (*xi)(k) = q0(ind[ix(k)]) - target_(k);
  xi->tail(ni_).setZero();
}

void MechanismCompensator::input(double /*t*/, const VecX& xi, const VecX& q, const VecX& /*v*/, VecX* u) {
  if (last_q_.size() == q.size() && last_xi_.size() == xi.size() && last_q_ == q && last_xi_ == xi) {
    *u = last_u_;  // the same arguments: the same value, bit for bit
    return;
  }
  // q' = sigma(y): the measured independent coordinates, the dependent ones
  // assembled from the plant's (which only pick the branch)
  assembled_ = q;
  const model::AssemblyReport a = m_->assemble(&assembled_, *data_);
  if (a.outcome != model::AssemblyOutcome::ok) {
    throw std::runtime_error("the compensator cannot assemble the mechanism at the measured coordinates");
  }
  z1hat_ = xi.head(ni_);
  z2hat_ = xi.tail(ni_);
  calc_compensator_v(gains_, z1hat_, z2hat_, &v_);
  if (!model::calc_rest_inverse_dynamics(*m_, assembled_, v_, *data_, &terms_, u)) {
    throw std::runtime_error("the compensator's model is singular at the measured coordinates");
  }
  last_xi_ = xi;
  last_q_ = q;
  last_u_ = *u;
}

void MechanismCompensator::derivative(double /*t*/, const VecX& xi, const VecX& q, const VecX& /*v*/, VecX* dxi) {
  const std::vector<int>& ind = m_->independent();
  z1hat_ = xi.head(ni_);
  z2hat_ = xi.tail(ni_);
  calc_compensator_v(gains_, z1hat_, z2hat_, &v_);
  const double l = gains_.L;
  for (int k = 0; k < ni_; ++k) {
    const double innovation = q(ind[ix(k)]) - target_(k) - z1hat_(k);
    (*dxi)(k) = z2hat_(k) + l * gains_.a * innovation;
    (*dxi)(ni_ + k) = v_(k) + l * l * gains_.b * innovation;
  }
}

void MechanismBox::validate(int ni) const {
  if (q_min.size() != ni || q_max.size() != ni) {
    throw std::invalid_argument("MechanismBox: q_min and q_max need " + std::to_string(ni) +
                                " entries, one per independent coordinate");
  }
  if (!q_min.allFinite() || !q_max.allFinite() || (q_max.array() <= q_min.array()).any()) {
    throw std::invalid_argument("MechanismBox: q_max must exceed q_min in every coordinate, finite");
  }
  if (grid < 2) throw std::invalid_argument("MechanismBox::grid = " + std::to_string(grid) + ": must be >= 2");
  if (std::pow(static_cast<double>(grid), ni) > 1e6) {
    throw std::invalid_argument("MechanismBox::grid = " + std::to_string(grid) + ": grid^" + std::to_string(ni) +
                                " points exceed 1e6");
  }
  if (directions < 4) {
    throw std::invalid_argument("MechanismBox::directions = " + std::to_string(directions) + ": must be >= 4");
  }
}

namespace {

/// Unit directions in R^ni at which the quadratic form is sampled.
std::vector<VecX> sample_directions(int ni, int count) {
  std::vector<VecX> out;
  if (ni == 1) {
    out.push_back(VecX::Ones(1));  // e^2 = 1 whatever its sign
    return out;
  }
  if (ni == 2) {
    for (int k = 0; k < count; ++k) {
      const double angle = 2.0 * M_PI * k / count;
      VecX e(2);
      e << std::cos(angle), std::sin(angle);
      out.push_back(e);
    }
    return out;
  }
  std::mt19937_64 rng(20261218);  // fixed: the estimate is reproducible
  std::normal_distribution<double> normal;
  for (int k = 0; k < count; ++k) {
    VecX e(ni);
    for (int i = 0; i < ni; ++i) e(i) = normal(rng);
    out.push_back(e.normalized());
  }
  return out;
}

}  // namespace

GainDesign design_mechanism_gains(const model::Mechanism& m, const VecX& reference, const MechanismBox& box,
                                  const OutputFeedbackGains& gains, double singularity_threshold,
                                  std::optional<double> velocity_bound) {
  require_fully_actuated(m, "design_mechanism_gains");
  const int ni = independent_count(m);
  box.validate(ni);
  if (reference.size() != m.nq()) throw std::invalid_argument("design_mechanism_gains: the reference needs nq entries");
  const std::vector<VecX> directions = sample_directions(ni, box.directions);
  auto data = m.make_data();
  model::ReducedMechanismTerms terms;
  VecX q(m.nq()), v(m.nq()), qi(ni), b0, e;
  long points = 1;
  for (int k = 0; k < ni; ++k) points *= box.grid;
  double worst = 0.0;
  int samples = 0, skipped = 0;
  // b at the rates rho e, its even part in e less b at rest: the quadratic
  // form C(q, e) e (the dampers' odd part cancels)
  auto quadratic = [&](const VecX& ei) -> VecX {
    VecX out = VecX::Zero(ni);
    for (const double sign : {1.0, -1.0}) {
      v.noalias() = sign * terms.rho * ei;
      if (!model::calc_reduced_terms(m, q, v, *data, &terms)) throw std::runtime_error("singular on the way");
      out += 0.5 * terms.bias;
    }
    return out - b0;
  };
  for (long p = 0; p < points; ++p) {
    long rest = p;
    for (int k = 0; k < ni; ++k) {
      const double f = static_cast<double>(rest % box.grid) / (box.grid - 1);
      rest /= box.grid;
      qi(k) = box.q_min(k) + f * (box.q_max(k) - box.q_min(k));
    }
    if (model::assemble_along(m, reference, qi, singularity_threshold, *data, &q).outcome != model::AssemblyOutcome::ok) {
      ++skipped;
      continue;
    }
    v.setZero();
    if (!model::calc_reduced_terms(m, q, v, *data, &terms)) {
      ++skipped;
      continue;
    }
    b0 = terms.bias;
    const Eigen::PartialPivLU<MatX> mass(terms.mass);
    // the form's coefficients from ni (ni + 1) / 2 evaluations: h_kk = H(e_k),
    // h_jk = H(e_j + e_k) - h_jj - h_kk (h_jk the e_j e_k coefficient)
    std::vector<VecX> diagonal(ix(ni));
    MatX unit = MatX::Identity(ni, ni);
    for (int k = 0; k < ni; ++k) diagonal[ix(k)] = mass.solve(quadratic(unit.col(k)));
    std::vector<std::vector<VecX>> cross(ix(ni), std::vector<VecX>(ix(ni)));
    for (int j = 0; j < ni; ++j) {
      for (int k = j + 1; k < ni; ++k) {
        cross[ix(j)][ix(k)] = mass.solve(quadratic(unit.col(j) + unit.col(k))) - diagonal[ix(j)] - diagonal[ix(k)];
      }
    }
    for (const VecX& dir : directions) {
      e = VecX::Zero(ni);
      for (int j = 0; j < ni; ++j) {
        e += dir(j) * dir(j) * diagonal[ix(j)];
        for (int k = j + 1; k < ni; ++k) e += dir(j) * dir(k) * cross[ix(j)][ix(k)];
      }
      worst = std::max(worst, e.norm());
      ++samples;
    }
  }
  if (samples == 0) {
    throw std::invalid_argument("design_mechanism_gains: no point of the box assembles on the reference's branch");
  }
  GainDesign d = design_with_k_phi(gains, worst, velocity_bound);
  d.k_phi_samples = samples;
  d.k_phi_skipped = skipped;
  return d;
}

}  // namespace fivebar::controller
