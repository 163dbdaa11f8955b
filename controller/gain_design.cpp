#include "controller/gain_design.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <deque>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "model/errors.hpp"
#include "model/kinematics.hpp"
#include "model/reduced_dynamics.hpp"

namespace fivebar::controller {

void WorkspaceBox::validate() const {
  if (!q_min.allFinite() || !q_max.allFinite() || (q_max.array() <= q_min.array()).any()) {
    throw std::invalid_argument("WorkspaceBox: q_max must exceed q_min in both joints, finite");
  }
  if (grid < 2) throw std::invalid_argument("WorkspaceBox::grid = " + std::to_string(grid) + ": must be >= 2");
  if (directions < 4) {
    throw std::invalid_argument("WorkspaceBox::directions = " + std::to_string(directions) + ": must be >= 4");
  }
}

Mat4 calc_observer_error_matrix(double a, double b) {
  Mat4 m = Mat4::Zero();
  for (int i = 0; i < 2; ++i) {
    m(i, i) = -a;
    m(i, 2 + i) = 1.0;
    m(2 + i, i) = -b;
  }
  return m;
}

Mat4 solve_lyapunov(const Mat4& a) {
  if ((a.eigenvalues().real().array() >= 0.0).any()) {
    throw std::invalid_argument("solve_lyapunov: A is not Hurwitz, A^T P + P A = -I has no positive definite P");
  }
  // vec(A^T P + P A) = (I kron A^T + A^T kron I) vec(P), column-major vec.
  Eigen::Matrix<double, 16, 16> k = Eigen::Matrix<double, 16, 16>::Zero();
  const Mat4 at = a.transpose();
  const Mat4 id = Mat4::Identity();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      k.block<4, 4>(4 * i, 4 * j) = id(i, j) * at + at(i, j) * id;
    }
  }
  Eigen::Matrix<double, 16, 1> rhs;
  Eigen::Map<Mat4>(rhs.data()) = -id;
  const Eigen::Matrix<double, 16, 1> x = k.fullPivLu().solve(rhs);
  const Mat4 p = Eigen::Map<const Mat4>(x.data());
  return 0.5 * (p + p.transpose());  // symmetric by construction; remove round-off asymmetry
}

namespace {

struct KPhi {
  double worst = 0.0;
  int samples = 0, skipped = 0;
};

KPhi compute_k_phi(const model::Parameters& p, const WorkspaceBox& box) {
  double worst = 0.0;
  int n_samples = 0;
  int n_skipped = 0;
  for (int i = 0; i < box.grid; ++i) {
    for (int j = 0; j < box.grid; ++j) {
      const double s = static_cast<double>(i) / (box.grid - 1);
      const double r = static_cast<double>(j) / (box.grid - 1);
      const Vec2 q(box.q_min(0) + s * (box.q_max(0) - box.q_min(0)), box.q_min(1) + r * (box.q_max(1) - box.q_min(1)));
      const model::Assembly a = model::try_assemble(p, q);
      if (a.status != model::AssemblyStatus::ok ||
          model::calc_singularity_margin(p, a.q_full) < p.singularity_threshold) {
        ++n_skipped;
        continue;
      }
      // C(q, e) e is a quadratic form in e (C' dq' and rho-dot dq are both
      // quadratic in dq): h(e) = h11 e1^2 + h12 e1 e2 + h22 e2^2 follows
      // exactly from three evaluations, and D^{-1} h(e) for every direction
      // from D^{-1} applied to the three coefficients.
      model::ReducedTerms t1, t2, t3;
      model::calc_reduced_terms(p, q, Vec2(1.0, 0.0), &t1, model::PassiveAngles::skipped);
      model::calc_reduced_terms(p, q, Vec2(0.0, 1.0), &t2, model::PassiveAngles::skipped);
      model::calc_reduced_terms(p, q, Vec2(1.0, 1.0), &t3, model::PassiveAngles::skipped);
      const Eigen::LLT<Mat2> mass(t1.mass);
      const Vec2 h11 = mass.solve(t1.coriolis_torque);
      const Vec2 h22 = mass.solve(t2.coriolis_torque);
      const Vec2 h12 = mass.solve(t3.coriolis_torque) - h11 - h22;
      for (int k = 0; k < box.directions; ++k) {
        const double angle = 2.0 * M_PI * k / box.directions;
        const double c = std::cos(angle), sn = std::sin(angle);
        worst = std::max(worst, (c * c * h11 + c * sn * h12 + sn * sn * h22).norm());
        ++n_samples;
      }
    }
  }
  return {worst, n_samples, n_skipped};
}

/// Everything compute_k_phi reads, compared exactly.
using KPhiKey = std::array<double, 4 * 4 + 3 + 6>;

KPhiKey k_phi_key(const model::Parameters& p, const WorkspaceBox& box) {
  KPhiKey k{};
  std::size_t n = 0;
  for (const model::Link& l : p.links) {
    for (const double v : {l.mass, l.length, l.com, l.inertia}) k[n++] = v;
  }
  for (const double v : {p.base_distance, p.gravity, p.singularity_threshold, box.q_min(0), box.q_min(1), box.q_max(0), box.q_max(1),
                         static_cast<double>(box.grid), static_cast<double>(box.directions)}) {
    k[n++] = v;
  }
  return k;
}

}  // namespace

double estimate_k_phi(const model::Parameters& p, const WorkspaceBox& box, int* samples, int* skipped) {
  box.validate();
  // A sweep designs the same robot's gains for every sample (the
  // compensator's type metrics): the estimate, a few million flops, is kept
  // for the last 64 (robot, box) pairs. The value is the one computed.
  static std::mutex mutex;
  static std::deque<std::pair<KPhiKey, KPhi>> memo;
  const KPhiKey key = k_phi_key(p, box);
  KPhi k;
  bool found = false;
  {
    const std::lock_guard<std::mutex> g(mutex);
    const auto it = std::find_if(memo.begin(), memo.end(), [&](const auto& e) { return e.first == key; });
    if (it != memo.end()) k = it->second, found = true;
  }
  if (!found) {
    k = compute_k_phi(p, box);
    const std::lock_guard<std::mutex> g(mutex);
    memo.emplace_back(key, k);
    if (memo.size() > 64) memo.pop_front();
  }
  if (samples) *samples = k.samples;
  if (skipped) *skipped = k.skipped;
  return k.worst;
}

GainDesign design_with_k_phi(const OutputFeedbackGains& gains, double k_phi, std::optional<double> velocity_bound) {
  GainDesign d;
  d.gains = gains;
  d.a_matrix = calc_observer_error_matrix(gains.a, gains.b);
  d.eigenvalues = d.a_matrix.eigenvalues();
  d.hurwitz = (d.eigenvalues.real().array() < 0.0).all();
  d.p_matrix = solve_lyapunov(d.a_matrix);
  d.lyapunov_residual =
      (d.a_matrix.transpose() * d.p_matrix + d.p_matrix * d.a_matrix + Mat4::Identity()).cwiseAbs().maxCoeff();
  const Eigen::SelfAdjointEigenSolver<Mat4> eig(d.p_matrix);
  d.p_positive_definite = eig.eigenvalues().minCoeff() > 0.0;
  d.p_norm = eig.eigenvalues().cwiseAbs().maxCoeff();
  d.k_phi = k_phi;
  if (velocity_bound) {
    if (!std::isfinite(*velocity_bound) || *velocity_bound <= 0.0) {
      throw std::invalid_argument("velocity_bound = " + std::to_string(*velocity_bound) + ": must be finite and > 0");
    }
    d.velocity_bound = velocity_bound;
    d.gains.c1 = 6.0 * d.p_norm * *velocity_bound * d.k_phi;  // Remark 1
  }
  d.gains.validate();
  d.d1 = d.gains.d1();
  d.d2 = d.gains.d2();
  d.l_star = d.gains.l_star();
  d.l_exceeds_l_star = d.gains.L > d.l_star;
  return d;
}

GainDesign design_gains(const model::Parameters& p, const OutputFeedbackGains& gains, const WorkspaceBox& box,
                        std::optional<double> velocity_bound) {
  int samples = 0, skipped = 0;
  const double k_phi = estimate_k_phi(p, box, &samples, &skipped);
  GainDesign d = design_with_k_phi(gains, k_phi, velocity_bound);
  d.box = box;
  d.k_phi_samples = samples;
  d.k_phi_skipped = skipped;
  return d;
}

double calc_lyapunov_v2(const OutputFeedbackGains& gains, const Mat4& p_matrix, const Vec2& z1, const Vec2& z2,
                        const Vec2& z1hat, const Vec2& z2hat) {
  Vec4 e;
  e << z1 - z1hat, (z2 - z2hat) / gains.L;
  const Vec2 xi2 = z2hat + gains.L * gains.d1() * z1hat;
  return 3.0 * e.dot(p_matrix * e) + 0.5 * z1hat.squaredNorm() + xi2.squaredNorm() / (2.0 * gains.L * gains.L);
}

}  // namespace fivebar::controller
