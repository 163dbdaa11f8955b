#pragma once
/// The five-bar as a Mechanism, two ways (docs/mechanisms.md):
///
/// - FiveBarMechanism: the closed forms of serial_dynamics, constraint and
///   kinematics (the fast path both plants run on);
/// - make_five_bar_linkage(): the same robot described as a PlanarLinkage
///   (four bodies, four revolute tree joints q1..q4, one revolute closure at
///   the end effector, joints 1 and 2 actuated), whose terms come from a
///   derivation of their own (body point Jacobians).
///
/// The coordinates are the same in both (q' of docs/model.md), so the two
/// agree term by term: the test of each against the other.

#include "model/mechanism.hpp"
#include "model/parameters.hpp"
#include "model/planar_linkage.hpp"

namespace fivebar::model {

class FiveBarMechanism final : public Mechanism {
 public:
  explicit FiveBarMechanism(const Parameters& p);

  const Parameters& parameters() const { return params_; }

  int nq() const override { return 4; }
  int nc() const override { return 2; }
  int nu() const override { return 2; }
  const std::vector<int>& independent() const override { return independent_; }
  const std::vector<int>& dependent() const override { return dependent_; }
  const std::vector<std::string>& coordinate_names() const override { return names_; }

  std::unique_ptr<MechanismData> make_data() const override;
  void calc_dynamics(const VecX& q, const VecX& v, MechanismData& d) const override;
  void calc_constraint(const VecX& q, MechanismData& d) const override;
  double kinetic_energy(const VecX& q, const VecX& v, MechanismData& d) const override;
  double potential_energy(const VecX& q, MechanismData& d) const override;
  /// sigma(q) in closed form, on the branch of docs/model.md (P left of E1 -> E2)
  AssemblyReport assemble(VecX* q, MechanismData& d) const override;
  /// |sin(q1 + q3 - q2 - q4)|, the closed form of the base class's measure
  double singularity_measure(const VecX& q, MechanismData& d) const override;

 private:
  Parameters params_;
  std::vector<int> independent_{0, 1};
  std::vector<int> dependent_{2, 3};
  std::vector<std::string> names_{"q1", "q2", "q3", "q4"};
};

/// The five-bar of p as a PlanarLinkage description: bodies link1..link4
/// (frames at the proximal joint, x along the link), joints q1..q4.
LinkageDescription make_five_bar_linkage(const Parameters& p);

}  // namespace fivebar::model
