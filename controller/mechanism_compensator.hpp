#pragma once
/// The paper's output-feedback compensator (Section III of Le, Kang, Suh and
/// Kyung) on any fully actuated mechanism, and its gain design
/// (docs/mechanisms.md, "The compensator on a linkage").
///
/// The five-bar's law (output_feedback.hpp) written for a mechanism with ni
/// independent coordinates, all of them actuated (nu = ni): with the set
/// point qd (ni) and the measured independent coordinates y = q_i,
///
///   z1 = y - qd,   xi = (z1hat, z2hat) in R^(2 ni)
///   z1hat' = z2hat + L a (z1 - z1hat)
///   z2hat' = v     + L^2 b (z1 - z1hat)                         (27)
///   v = L^2 d1^2 z1hat - (L^2 + L d2 + c1) (z2hat + L d1 z1hat)  (31)
///   u = (rho^T B)^-1 (D(q') v + b(q', 0)),  q' = sigma(y)         (33)
///
/// D = rho^T M rho and b(q', 0) = rho^T h(q', 0) are the mechanism's reduced
/// model at rest (model::calc_rest_inverse_dynamics); for joint actuators on
/// the independent coordinates rho^T B = I and (33) is the paper's
/// u = D v + g. sigma is the mechanism's assembly from y, started from the
/// plant's dependent coordinates (which pick the branch): the law reads y
/// and nothing else of the plant's state.
///
/// The proof's constant k_phi bounds ||D^-1 C(q, dq) dq|| / ||dq||^2; for a
/// mechanism C(q, dq) dq is the part of b(q, dq) even in dq less b(q, 0)
/// (dampers' forces are odd in dq and drop out), estimated by sampling a box
/// of the independent coordinates as the five-bar's estimate_k_phi does.

#include <memory>
#include <optional>
#include <string>

#include "controller/gain_design.hpp"
#include "controller/output_feedback.hpp"
#include "model/mechanism.hpp"

namespace fivebar::controller {

class MechanismCompensator final : public model::MechanismLaw {
 public:
  /// m: the law's model (borrowed, outlives the law), fully actuated;
  /// target: qd, one entry per independent coordinate [rad or m]. Throws
  /// std::invalid_argument naming what is wrong.
  MechanismCompensator(const model::Mechanism& m, model::VecX target, const OutputFeedbackGains& gains);
  MechanismCompensator(const MechanismCompensator& other);
  MechanismCompensator& operator=(const MechanismCompensator&) = delete;

  int state_size() const override { return 2 * ni_; }
  /// "z1hat_<coordinate>", then "z2hat_<coordinate>"
  std::string state_name(int i) const override;
  /// z1hat(0) = y(0) - qd, z2hat(0) = 0 (the paper's observer starts at rest)
  void initial_state(const model::VecX& q0, const model::VecX& v0, model::VecX* xi) const override;
  void input(double t, const model::VecX& xi, const model::VecX& q, const model::VecX& v, model::VecX* u) override;
  void derivative(double t, const model::VecX& xi, const model::VecX& q, const model::VecX& v, model::VecX* dxi) override;
  /// the set point is constant: t is not read
  bool time_invariant() const override { return true; }
  std::unique_ptr<model::MechanismLaw> clone() const override { return std::make_unique<MechanismCompensator>(*this); }

  const OutputFeedbackGains& gains() const { return gains_; }
  const model::VecX& target() const { return target_; }

 private:
  const model::Mechanism* m_;
  model::VecX target_;
  OutputFeedbackGains gains_;
  int ni_;
  // workspace of input()
  std::unique_ptr<model::MechanismData> data_;
  model::ReducedMechanismTerms terms_;
  model::VecX assembled_, z1hat_, z2hat_, v_;
  /// the last input's arguments (xi, q) and value: u depends on nothing
  /// else, and a plant's difference Jacobian asks again at the same ones
  /// for every column of v, the multipliers and W
  model::VecX last_xi_, last_q_, last_u_;
};

/// Where k_phi is sampled on a mechanism: a box of its independent
/// coordinates, grid points per axis, velocity directions per point.
struct MechanismBox {
  model::VecX q_min, q_max;  ///< ni entries each [rad or m]
  int grid = 21;             ///< >= 2 per axis; grid^ni <= 1e6
  /// unit directions per point (>= 4): on the circle for ni = 2, seeded
  /// pseudo-random on the sphere for ni >= 3, the one direction for ni = 1
  int directions = 72;
  /// Throws std::invalid_argument naming the field.
  void validate(int ni) const;
};

/// The gain design of the paper (A, P, ||P||, d1, d2, L*, c1 from a velocity
/// bound) with k_phi estimated on the mechanism over the box. Every grid
/// point is assembled by continuation along the straight line from
/// `reference` (a configuration of the mechanism on the branch in use),
/// and skipped where that fails or the singularity measure falls below
/// `singularity_threshold`. The returned design's `box` (the five-bar's)
/// is not used.
GainDesign design_mechanism_gains(const model::Mechanism& m, const model::VecX& reference, const MechanismBox& box,
                                  const OutputFeedbackGains& gains, double singularity_threshold,
                                  std::optional<double> velocity_bound = std::nullopt);

}  // namespace fivebar::controller
