#include "model/five_bar_mechanism.hpp"

#include <cmath>

#include "model/constraint.hpp"
#include "model/kinematics.hpp"
#include "model/serial_dynamics.hpp"
#include "model/trig.hpp"

namespace fivebar::model {

FiveBarMechanism::FiveBarMechanism(const Parameters& p) : params_(p) { params_.validate(); }

std::unique_ptr<MechanismData> FiveBarMechanism::make_data() const {
  auto d = std::make_unique<MechanismData>();
  size_data(*d);
  d->actuation(0, 0) = 1.0;
  d->actuation(1, 1) = 1.0;
  return d;
}

void FiveBarMechanism::calc_dynamics(const VecX& q, const VecX& v, MechanismData& d) const {
  const Vec4 qf = q.head<4>();
  const Vec4 vf = v.head<4>();
  const JointTrig t = calc_joint_trig(qf);
  d.mass = calc_serial_mass_matrix(params_, t);
  d.bias = calc_serial_coriolis_torque(params_, t, vf) + calc_serial_gravity(params_, t);
  d.phi = model::calc_constraint(params_, t);
  d.phi_q = calc_constraint_jacobian(params_, t);
  d.gamma = calc_constraint_bias(params_, t, vf);
  d.dissipation = 0.0;  // no dampers
}

void FiveBarMechanism::calc_constraint(const VecX& q, MechanismData& d) const {
  const JointTrig t = calc_joint_trig(q.head<4>());
  d.phi = model::calc_constraint(params_, t);
  d.phi_q = calc_constraint_jacobian(params_, t);
}

double FiveBarMechanism::kinetic_energy(const VecX& q, const VecX& v, MechanismData&) const {
  return calc_kinetic_energy(params_, Vec4(q.head<4>()), Vec4(v.head<4>()));
}

double FiveBarMechanism::potential_energy(const VecX& q, MechanismData&) const {
  return calc_potential_energy(params_, Vec4(q.head<4>()));
}

AssemblyReport FiveBarMechanism::assemble(VecX* q, MechanismData& d) const {
  AssemblyReport report;
  const Assembly a = try_assemble(params_, Vec2(q->head<2>()));
  if (a.status != AssemblyStatus::ok) {
    report.outcome = AssemblyOutcome::no_solution;
    return report;
  }
  q->head<4>() = a.q_full;
  calc_constraint(*q, d);
  report.residual = d.phi.cwiseAbs().maxCoeff();
  return report;
}

double FiveBarMechanism::singularity_measure(const VecX& q, MechanismData&) const {
  return calc_singularity_margin(calc_joint_trig(q.head<4>()));
}

LinkageDescription make_five_bar_linkage(const Parameters& p) {
  LinkageDescription d;
  for (int i = 0; i < 4; ++i) {
    const Link& l = p.links[ix(i)];
    d.bodies.push_back({"link" + std::to_string(i + 1), l.mass, Vec2(l.com, 0.0), l.inertia});
  }
  auto revolute = [](const char* name, int parent, Vec2 at, int child) {
    LinkageJoint j;
    j.name = name;
    j.parent = parent;
    j.child = child;
    j.parent_point = at;
    return j;
  };
  d.joints.push_back(revolute("q1", kGround, Vec2(0.0, 0.0), 0));
  d.joints.push_back(revolute("q2", kGround, Vec2(p.base_distance, 0.0), 1));
  d.joints.push_back(revolute("q3", 0, Vec2(p.links[0].length, 0.0), 2));
  d.joints.push_back(revolute("q4", 1, Vec2(p.links[1].length, 0.0), 3));
  LinkageClosure effector;
  effector.name = "effector";
  effector.body_a = 2;
  effector.point_a = Vec2(p.links[2].length, 0.0);
  effector.body_b = 3;
  effector.point_b = Vec2(p.links[3].length, 0.0);
  d.closures.push_back(effector);
  d.actuated = {0, 1};
  d.gravity = p.gravity;
  return d;
}

}  // namespace fivebar::model
