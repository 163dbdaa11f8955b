#include "model/planar_linkage.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>

namespace fivebar::model {
namespace {

/// v turned a quarter counter-clockwise: d(R v)/d theta = perp(R v).
Vec2 perp(const Vec2& v) { return {-v.y(), v.x()}; }

Vec2 rotate(double c, double s, const Vec2& v) { return {c * v.x() - s * v.y(), s * v.x() + c * v.y()}; }

std::string indexed(const char* list, std::size_t i) { return std::string(list) + "[" + std::to_string(i) + "]"; }

/// A tree joint on the path from the ground to a body.
struct ChainLink {
  int joint = 0;          ///< its coordinate
  int body = 0;           ///< its child body (whose pivot or axis it moves about)
  bool revolute = true;
};

/// The poses and velocities of every body at one (q, v), and the tree's
/// constant structure the point Jacobians are built from.
struct LinkageData final : MechanismData {
  // per body, in fixed-size 2-vectors (Eigen's dynamic 2 x nb blocks cost
  // more to address than these small sums to compute)
  std::vector<double> angle, cos_angle, sin_angle, rate;  ///< theta, its cos/sin, omega
  std::vector<Vec2> origin;       ///< body origins in the world [m]
  std::vector<Vec2> pivot;        ///< each body's joint point in the world [m]
  std::vector<Vec2> origin_acc0;  ///< origin accelerations at a = 0 [m/s^2]
  std::vector<Vec2> arm_parent;   ///< R_p rho of each body's joint (its parent point, moved along a prismatic axis)
  std::vector<Vec2> arm_child;    ///< R_c r_c of each body's joint
  std::vector<Vec2> axis_world;   ///< a prismatic joint's axis in the world (R_p axis)
  /// the q the poses above are of (empty: none yet): a body is posed again
  /// only where its joint's coordinate or its parent's pose changed
  /// (Newton moves the dependent coordinates only; calc_dynamics after
  /// assemble() poses nothing)
  VecX posed_q;
  std::vector<char> moved;  ///< per body, calc_positions' scratch
  /// per body, the last angle whose cos and sin the library gave, and those (turn())
  std::vector<double> base_angle, base_cos, base_sin;
  bool closures_current = false;  ///< phi and phi_q are those of posed_q
  /// constant: per body, the joints from the ground down to it, and
  /// d theta_b / dq (nb x nq, ones at its revolute joints)
  std::vector<std::vector<ChainLink>> chain;
  MatX angle_jac;
  Eigen::Matrix<double, 2, Eigen::Dynamic> point_jac, point_jac_b;  ///< 2 x nq scratch
};

LinkageData& cast(MechanismData& d) { return static_cast<LinkageData&>(d); }

/// A point of a body, evaluated from the data's poses.
struct PointEval {
  Vec2 position = Vec2::Zero();
  Vec2 acc0 = Vec2::Zero();  ///< acceleration at a = 0
};

/// A prismatic element's axis, made a unit vector (a zero or non-finite one is refused).
void normalise_axis(LinkageJointType type, Vec2* axis, const std::string& path) {
  if (type != LinkageJointType::prismatic) return;
  const double norm = axis->norm();
  if (!(std::isfinite(norm) && norm > 0.0)) throw LinkageError(path + ".axis", "must be a non-zero direction");
  *axis /= norm;
}

/// Points and an angle offset of a joint or closure, which must be finite.
void require_finite(const Vec2& a, const Vec2& b, double offset, const std::string& path) {
  if (!a.allFinite() || !b.allFinite() || !std::isfinite(offset)) throw LinkageError(path, "points and angle offset must be finite");
}

void require_body(int body, int bodies, bool ground_allowed, const std::string& path) {
  if (body == kGround && ground_allowed) return;
  if (body < 0 || body >= bodies) throw LinkageError(path, "names no body");
}

}  // namespace

PlanarLinkage::PlanarLinkage(LinkageDescription description) : desc_(std::move(description)) {
  const int nb = static_cast<int>(desc_.bodies.size());
  const int nj = static_cast<int>(desc_.joints.size());
  if (nb == 0) throw LinkageError("bodies", "a mechanism needs at least one body");
  if (!(std::isfinite(desc_.gravity) && desc_.gravity >= 0.0)) throw LinkageError("gravity", "must be finite and >= 0");
  double scale = 0.0;
  auto extend = [&scale](const Vec2& v) { scale = std::max(scale, v.norm()); };
  std::set<std::string> body_names;
  for (std::size_t b = 0; b < desc_.bodies.size(); ++b) {
    const LinkageBody& body = desc_.bodies[b];
    const std::string path = indexed("bodies", b);
    if (body.name.empty()) throw LinkageError(path + ".name", "a body needs a name");
    if (body.name == "ground") throw LinkageError(path + ".name", "'ground' is the fixed frame's name");
    if (!body_names.insert(body.name).second) throw LinkageError(path + ".name", "'" + body.name + "' names two bodies");
    if (!(std::isfinite(body.mass) && body.mass > 0.0)) throw LinkageError(path + ".mass", "must be finite and > 0");
    if (!(std::isfinite(body.inertia) && body.inertia >= 0.0)) throw LinkageError(path + ".inertia", "must be finite and >= 0");
    if (!body.com.allFinite()) throw LinkageError(path + ".com", "must be finite");
    extend(body.com);
  }
  // the tree: every body the child of exactly one joint, every parent reached from the ground
  joint_of_body_.assign(ix(nb), -1);
  std::set<std::string> joint_names;
  for (std::size_t j = 0; j < desc_.joints.size(); ++j) {
    LinkageJoint& joint = desc_.joints[j];
    const std::string path = indexed("joints", j);
    if (joint.name.empty()) throw LinkageError(path + ".name", "a joint needs a name (it names its coordinate)");
    if (!joint_names.insert(joint.name).second) throw LinkageError(path + ".name", "'" + joint.name + "' names two joints");
    require_body(joint.parent, nb, true, path + ".parent");
    require_body(joint.child, nb, false, path + ".child");
    if (joint.parent == joint.child) throw LinkageError(path, "joins a body to itself");
    if (joint_of_body_[ix(joint.child)] >= 0) {
      throw LinkageError(path + ".child", "body '" + desc_.bodies[ix(joint.child)].name + "' is already the child of joint '" +
                                              desc_.joints[ix(joint_of_body_[ix(joint.child)])].name +
                                              "': a second path to a body is a closure, not a tree joint");
    }
    joint_of_body_[ix(joint.child)] = static_cast<int>(j);
    require_finite(joint.parent_point, joint.child_point, joint.angle_offset, path);
    normalise_axis(joint.type, &joint.axis, path);
    extend(joint.parent_point);
    extend(joint.child_point);
    names_.push_back(joint.name);
  }
  for (int b = 0; b < nb; ++b) {
    if (joint_of_body_[ix(b)] < 0) throw LinkageError(indexed("bodies", ix(b)), "body '" + desc_.bodies[ix(b)].name + "' is the child of no joint");
  }
  std::vector<bool> placed(ix(nb), false);
  while (static_cast<int>(order_.size()) < nj) {
    bool progress = false;
    for (int j = 0; j < nj; ++j) {
      const LinkageJoint& joint = desc_.joints[ix(j)];
      if (placed[ix(joint.child)] || (joint.parent != kGround && !placed[ix(joint.parent)])) continue;
      placed[ix(joint.child)] = true;
      order_.push_back(j);
      progress = true;
    }
    if (!progress) {
      for (int j = 0; j < nj; ++j) {
        if (!placed[ix(desc_.joints[ix(j)].child)]) {
          throw LinkageError(indexed("joints", ix(j)), "joint '" + desc_.joints[ix(j)].name +
                                                       "' is on a cycle of tree joints that never reaches the ground");
        }
      }
    }
  }
  for (std::size_t k = 0; k < desc_.closures.size(); ++k) {
    LinkageClosure& c = desc_.closures[k];
    const std::string path = indexed("closures", k);
    require_body(c.body_a, nb, true, path + ".body_a");
    require_body(c.body_b, nb, true, path + ".body_b");
    if (c.body_a == c.body_b) throw LinkageError(path, "closes a body on itself");
    require_finite(c.point_a, c.point_b, c.angle_offset, path);
    normalise_axis(c.type, &c.axis, path);
    extend(c.point_a);
    extend(c.point_b);
    nc_ += 2;
  }
  for (std::size_t k = 0; k < desc_.springs.size(); ++k) {
    const LinkageSpring& s = desc_.springs[k];
    const std::string path = indexed("springs", k);
    require_body(s.body_a, nb, true, path + ".body_a");
    require_body(s.body_b, nb, true, path + ".body_b");
    if (s.body_a == s.body_b) throw LinkageError(path, "joins a body to itself");
    if (!(std::isfinite(s.stiffness) && s.stiffness >= 0.0)) throw LinkageError(path + ".stiffness", "must be finite and >= 0");
    if (!(std::isfinite(s.rest_length) && s.rest_length >= 0.0)) throw LinkageError(path + ".rest_length", "must be finite and >= 0");
    if (!(std::isfinite(s.damping) && s.damping >= 0.0)) throw LinkageError(path + ".damping", "must be finite and >= 0");
    require_finite(s.point_a, s.point_b, 0.0, path);
    extend(s.point_a);
    extend(s.point_b);
  }
  for (std::size_t k = 0; k < desc_.torques.size(); ++k) {
    const std::string path = indexed("torques", k);
    if (desc_.torques[k].joint < 0 || desc_.torques[k].joint >= nj) throw LinkageError(path + ".joint", "names no joint");
    if (!std::isfinite(desc_.torques[k].value)) throw LinkageError(path + ".value", "must be finite");
  }
  // independent coordinates: the actuated joints, then the free ones
  std::vector<bool> is_independent(ix(nj), false);
  auto take = [&](const std::vector<int>& list, const char* key) {
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string path = indexed(key, k);
      if (list[k] < 0 || list[k] >= nj) throw LinkageError(path, "names no joint");
      if (is_independent[ix(list[k])]) throw LinkageError(path, "joint '" + desc_.joints[ix(list[k])].name + "' is named twice among the independent coordinates");
      is_independent[ix(list[k])] = true;
      independent_.push_back(list[k]);
    }
  };
  take(desc_.actuated, "actuated");
  take(desc_.free, "free");
  if (static_cast<int>(independent_.size()) != nj - nc_) {
    throw LinkageError("actuated", std::to_string(nj) + " coordinates and " + std::to_string(nc_) +
                                       " closure equations leave " + std::to_string(nj - nc_) +
                                       " independent coordinates, but the actuated and free joints number " +
                                       std::to_string(independent_.size()));
  }
  for (int j = 0; j < nj; ++j) {
    if (!is_independent[ix(j)]) dependent_.push_back(j);
  }
  tolerance_ = 1e-12 * std::max(scale, 1.0);
  length_scale_ = scale;
  for (const LinkageBody& body : desc_.bodies) mass_scale_ += body.mass;
}

std::unique_ptr<MechanismData> PlanarLinkage::make_data() const {
  auto d = std::make_unique<LinkageData>();
  size_data(*d);
  const int nb = static_cast<int>(desc_.bodies.size());
  const int n = nq();
  for (std::vector<double>* v : {&d->angle, &d->cos_angle, &d->sin_angle, &d->rate}) v->assign(ix(nb), 0.0);
  for (std::vector<Vec2>* v : {&d->origin, &d->pivot, &d->origin_acc0, &d->arm_parent, &d->arm_child, &d->axis_world}) {
    v->assign(ix(nb), Vec2::Zero());
  }
  d->moved.assign(ix(nb), 1);
  d->base_angle.assign(ix(nb), std::numeric_limits<double>::quiet_NaN());
  d->base_cos.assign(ix(nb), 1.0);
  d->base_sin.assign(ix(nb), 0.0);
  d->chain.assign(ix(nb), {});
  d->angle_jac = MatX::Zero(nb, n);
  for (int j : order_) {
    const LinkageJoint& joint = desc_.joints[ix(j)];
    std::vector<ChainLink>& chain = d->chain[ix(joint.child)];
    if (joint.parent != kGround) chain = d->chain[ix(joint.parent)];
    chain.push_back({j, joint.child, joint.type == LinkageJointType::revolute});
    for (const ChainLink& link : chain) {
      if (link.revolute) d->angle_jac(joint.child, link.joint) = 1.0;
    }
  }
  d->point_jac = Eigen::Matrix<double, 2, Eigen::Dynamic>::Zero(2, n);
  d->point_jac_b = Eigen::Matrix<double, 2, Eigen::Dynamic>::Zero(2, n);
  for (int k = 0; k < nu(); ++k) d->actuation(desc_.actuated[ix(k)], k) = 1.0;
  return d;
}

namespace {

/// cos and sin of body c's angle theta into *cos_theta, *sin_theta. Within kSmallTurn of
/// the last angle the library's cos and sin were taken at (the body's base),
/// they come from the base's by the angle-sum formulas, with the Taylor
/// series of the turn's cos and sin carried to the rounding floor (at
/// |delta| <= 1e-3 the first omitted terms, delta^6 / 720 and delta^7 /
/// 5040, are below 1e-20): a Newton correction or an integrator's stage
/// moves an angle by far less, and the library's sincos was a third of a
/// reduced evaluation. Always from a library value, so errors of a few
/// units in the last place do not accumulate.
constexpr double kSmallTurn = 1e-3;  // [rad]
void turn(double theta, int c, LinkageData& d, double* cos_theta, double* sin_theta) {
  const double delta = theta - d.base_angle[ix(c)];
  if (std::abs(delta) <= kSmallTurn) {  // false for the first pose (a NaN base)
    const double d2 = delta * delta;
    const double sin_delta = delta * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0));  // delta - delta^3/6 + delta^5/120
    const double cos_delta = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0);            // 1 - delta^2/2 + delta^4/24
    const double cb = d.base_cos[ix(c)], sb = d.base_sin[ix(c)];
    *cos_theta = cb * cos_delta - sb * sin_delta;
    *sin_theta = sb * cos_delta + cb * sin_delta;
    return;
  }
  *cos_theta = std::cos(theta);
  *sin_theta = std::sin(theta);
  d.base_angle[ix(c)] = theta;
  d.base_cos[ix(c)] = *cos_theta;
  d.base_sin[ix(c)] = *sin_theta;
}

/// Body poses down the tree at q: those whose joint's coordinate or whose
/// parent's pose changed since the last posing (all on the first).
void calc_positions(const LinkageDescription& desc, const std::vector<int>& order, const VecX& q, LinkageData& d) {
  const bool all = d.posed_q.size() != q.size();
  for (int j : order) {
    const LinkageJoint& joint = desc.joints[ix(j)];
    const int c = joint.child;
    const int p = joint.parent;
    const bool ground = p == kGround;
    const bool moved = all || q(j) != d.posed_q(j) || (!ground && d.moved[ix(p)]);
    d.moved[ix(c)] = moved;
    if (!moved) continue;
    const double theta_p = ground ? 0.0 : d.angle[ix(p)];
    const double cp = ground ? 1.0 : d.cos_angle[ix(p)];
    const double sp = ground ? 0.0 : d.sin_angle[ix(p)];
    const Vec2 origin_p = ground ? Vec2::Zero() : d.origin[ix(p)];
    const bool revolute = joint.type == LinkageJointType::revolute;
    const Vec2 rho = revolute ? joint.parent_point : Vec2(joint.parent_point + q(j) * joint.axis);
    const Vec2 arm_p = rotate(cp, sp, rho);  // R_p rho
    const double theta_c = theta_p + joint.angle_offset + (revolute ? q(j) : 0.0);
    double cc = 0.0, sc = 0.0;
    turn(theta_c, c, d, &cc, &sc);
    const Vec2 arm_c = rotate(cc, sc, joint.child_point);  // R_c r_c
    d.angle[ix(c)] = theta_c;
    d.cos_angle[ix(c)] = cc;
    d.sin_angle[ix(c)] = sc;
    d.pivot[ix(c)] = origin_p + arm_p;
    d.origin[ix(c)] = origin_p + arm_p - arm_c;
    d.arm_parent[ix(c)] = arm_p;
    d.arm_child[ix(c)] = arm_c;
    if (!revolute) d.axis_world[ix(c)] = rotate(cp, sp, joint.axis);
  }
  d.posed_q = q;
  d.closures_current = false;
}

/// Body rates and origin accelerations at a = 0 (every theta is linear in
/// q, so its second derivative at a = 0 is zero), from the poses.
void calc_rates(const LinkageDescription& desc, const std::vector<int>& order, const VecX& v, LinkageData& d) {
  for (int j : order) {
    const LinkageJoint& joint = desc.joints[ix(j)];
    const int c = joint.child;
    const int p = joint.parent;
    const bool ground = p == kGround;
    const double w_p = ground ? 0.0 : d.rate[ix(p)];
    const double w_c = w_p + (joint.type == LinkageJointType::revolute ? v(j) : 0.0);
    d.rate[ix(c)] = w_c;
    Vec2 acc = ground ? Vec2::Zero() : d.origin_acc0[ix(p)];
    acc -= w_p * w_p * d.arm_parent[ix(c)];
    if (joint.type != LinkageJointType::revolute) acc += 2.0 * w_p * v(j) * perp(d.axis_world[ix(c)]);
    acc += w_c * w_c * d.arm_child[ix(c)];
    d.origin_acc0[ix(c)] = acc;
  }
}

/// Body poses (and, with v, rates and accelerations at a = 0) down the
/// tree; the poses only where q differs from the last posed one.
void calc_poses(const LinkageDescription& desc, const std::vector<int>& order, const VecX& q, const VecX* v, LinkageData& d) {
  if (!(d.posed_q.size() == q.size() && d.posed_q == q)) calc_positions(desc, order, q, d);
  if (v != nullptr) calc_rates(desc, order, *v, d);
}

/// Position, acceleration at a = 0 and Jacobian (into jac) of a body point.
/// The Jacobian is the tree's geometric one: a revolute joint on the path
/// from the ground turns the point about its pivot, d p / dq_j = perp(p -
/// pivot_j); a prismatic one moves it along its axis, d p / dq_j = axis_j;
/// the other columns are zero.
/// A null jac: the position (and acceleration) only.
PointEval eval_point(int body, const Vec2& r, const LinkageData& d, Eigen::Matrix<double, 2, Eigen::Dynamic>* jac, bool with_rates) {
  PointEval e;
  if (jac) jac->setZero();
  if (body == kGround) {
    e.position = r;
    return e;
  }
  const Vec2 arm = rotate(d.cos_angle[ix(body)], d.sin_angle[ix(body)], r);
  e.position = d.origin[ix(body)] + arm;
  if (jac) {
    for (const ChainLink& link : d.chain[ix(body)]) {
      jac->col(link.joint) = link.revolute ? perp(e.position - d.pivot[ix(link.body)]) : d.axis_world[ix(link.body)];
    }
  }
  if (with_rates) e.acc0 = d.origin_acc0[ix(body)] - d.rate[ix(body)] * d.rate[ix(body)] * arm;
  return e;
}

double body_angle(int body, const LinkageData& d) { return body == kGround ? 0.0 : d.angle[ix(body)]; }
double body_rate(int body, const LinkageData& d) { return body == kGround ? 0.0 : d.rate[ix(body)]; }

/// phi, phi_q (and, with rates, gamma) of every closure.
void calc_closures(const LinkageDescription& desc, const VecX* v, LinkageData& d) {
  int row = 0;
  const bool rates = v != nullptr;
  for (const LinkageClosure& c : desc.closures) {
    // phi and phi_q of a revolute cut are left as they are where they are
    // of the posed q already (calc_dynamics after assemble()): gamma needs
    // the points' accelerations only
    const bool kinematics = !d.closures_current || c.type != LinkageJointType::revolute || !rates;
    const PointEval a = eval_point(c.body_a, c.point_a, d, kinematics ? &d.point_jac : nullptr, rates);
    const PointEval b = eval_point(c.body_b, c.point_b, d, kinematics ? &d.point_jac_b : nullptr, rates);
    if (c.type == LinkageJointType::revolute) {
      if (kinematics) {
        d.phi.segment<2>(row) = a.position - b.position;
        d.phi_q.middleRows(row, 2) = d.point_jac - d.point_jac_b;
      }
      if (rates) d.gamma.segment<2>(row) = a.acc0 - b.acc0;
    } else {
      const double ta = body_angle(c.body_a, d);
      const Vec2 n = perp(rotate(std::cos(ta), std::sin(ta), c.axis));  // the axis' normal in the world
      const Vec2 gap = b.position - a.position;
      d.phi(row) = n.dot(gap);
      d.phi(row + 1) = body_angle(c.body_b, d) - ta - c.angle_offset;
      d.phi_q.row(row) = n.x() * (d.point_jac_b.row(0) - d.point_jac.row(0)) + n.y() * (d.point_jac_b.row(1) - d.point_jac.row(1));
      d.phi_q.row(row + 1).setZero();
      if (c.body_a != kGround) {
        d.phi_q.row(row) += perp(n).dot(gap) * d.angle_jac.row(c.body_a);
        d.phi_q.row(row + 1) -= d.angle_jac.row(c.body_a);
      }
      if (c.body_b != kGround) d.phi_q.row(row + 1) += d.angle_jac.row(c.body_b);
      if (rates) {
        const double w = body_rate(c.body_a, d);
        const Vec2 gap_rate = (d.point_jac_b - d.point_jac) * (*v);
        d.gamma(row) = -w * w * n.dot(gap) + 2.0 * w * perp(n).dot(gap_rate) + n.dot(b.acc0 - a.acc0);
        d.gamma(row + 1) = 0.0;
      }
    }
    row += 2;
  }
  d.closures_current = true;
}

}  // namespace

void PlanarLinkage::calc_constraint(const VecX& q, MechanismData& md) const {
  LinkageData& d = cast(md);
  calc_poses(desc_, order_, q, nullptr, d);
  calc_closures(desc_, nullptr, d);
}

bool PlanarLinkage::calc_velocity_product(const VecX& q, const VecX& w, MechanismData& md) const {
  LinkageData& d = cast(md);
  calc_poses(desc_, order_, q, &w, d);  // the rates of w; the poses are of q already
  calc_closures(desc_, &w, d);          // a revolute cut's gamma alone: its phi_q is of q
  return true;
}

bool PlanarLinkage::dissipative() const {
  return std::any_of(desc_.springs.begin(), desc_.springs.end(), [](const LinkageSpring& s) { return s.damping > 0.0; });
}

void PlanarLinkage::calc_dynamics(const VecX& q, const VecX& v, MechanismData& md) const {
  LinkageData& d = cast(md);
  calc_poses(desc_, order_, q, &v, d);
  calc_closures(desc_, &v, d);
  // M = sum m Jc^T Jc + I Jtheta^T Jtheta;  h = sum m Jc^T (c''(a = 0) + g0 e_y) - Q_applied
  d.mass.setZero();
  d.bias.setZero();
  d.dissipation = 0.0;
  const Vec2 up(0.0, desc_.gravity);
  for (int b = 0; b < static_cast<int>(desc_.bodies.size()); ++b) {
    const LinkageBody& body = desc_.bodies[ix(b)];
    const PointEval com = eval_point(b, body.com, d, &d.point_jac, true);
    // only the columns of the joints above the body are non-zero: the
    // products over those pairs, the mass matrix's lower triangle mirrored
    const std::vector<ChainLink>& chain = d.chain[ix(b)];
    const Vec2 load = body.mass * (com.acc0 + up);
    for (std::size_t k = 0; k < chain.size(); ++k) {
      const int jk = chain[k].joint;
      const Vec2 ck = d.point_jac.col(jk);
      d.bias(jk) += ck.dot(load);
      for (std::size_t l = 0; l <= k; ++l) {
        const int jl = chain[l].joint;
        double m = body.mass * ck.dot(Vec2(d.point_jac.col(jl)));
        if (chain[k].revolute && chain[l].revolute) m += body.inertia;
        d.mass(jk, jl) += m;
        if (jl != jk) d.mass(jl, jk) += m;
      }
    }
  }
  for (const LinkageSpring& s : desc_.springs) {
    const PointEval a = eval_point(s.body_a, s.point_a, d, &d.point_jac, false);
    const PointEval b = eval_point(s.body_b, s.point_b, d, &d.point_jac_b, false);
    const Vec2 gap = b.position - a.position;
    const double length = gap.norm();
    if (!(length > 0.0)) continue;  // no direction: the force has no line to act on
    d.point_jac_b -= d.point_jac;   // d gap / dq
    const double length_rate = gap.dot(d.point_jac_b * v) / length;
    const double force = s.stiffness * (length - s.rest_length) + s.damping * length_rate;
    d.bias.noalias() += (force / length) * d.point_jac_b.transpose() * gap;
    d.dissipation += s.damping * length_rate * length_rate;
  }
  for (const LinkageTorque& t : desc_.torques) d.bias(t.joint) -= t.value;
}

double PlanarLinkage::kinetic_energy(const VecX& q, const VecX& v, MechanismData& md) const {
  LinkageData& d = cast(md);
  calc_poses(desc_, order_, q, &v, d);
  double t = 0.0;
  for (int b = 0; b < static_cast<int>(desc_.bodies.size()); ++b) {
    const LinkageBody& body = desc_.bodies[ix(b)];
    eval_point(b, body.com, d, &d.point_jac, false);
    const Vec2 velocity = d.point_jac * v;
    t += 0.5 * body.mass * velocity.squaredNorm() + 0.5 * body.inertia * d.rate[ix(b)] * d.rate[ix(b)];
  }
  return t;
}

double PlanarLinkage::potential_energy(const VecX& q, MechanismData& md) const {
  LinkageData& d = cast(md);
  calc_poses(desc_, order_, q, nullptr, d);
  double e = 0.0;
  for (int b = 0; b < static_cast<int>(desc_.bodies.size()); ++b) {
    const LinkageBody& body = desc_.bodies[ix(b)];
    e += body.mass * desc_.gravity * eval_point(b, body.com, d, nullptr, false).position.y();
  }
  for (const LinkageSpring& s : desc_.springs) {
    const double length = (eval_point(s.body_b, s.point_b, d, nullptr, false).position -
                           eval_point(s.body_a, s.point_a, d, nullptr, false).position)
                              .norm();
    e += 0.5 * s.stiffness * (length - s.rest_length) * (length - s.rest_length);
  }
  for (const LinkageTorque& t : desc_.torques) e -= t.value * q(t.joint);
  return e;
}

LinkageOutline linkage_outline(const LinkageDescription& description) {
  LinkageOutline o;
  o.bodies.resize(description.bodies.size());
  auto add = [&](int body, const Vec2& point) {
    std::vector<Vec2>& list = body == kGround ? o.ground : o.bodies[ix(body)];
    for (const Vec2& p : list) {
      if ((p - point).norm() <= 1e-12 * std::max(1.0, point.norm())) return;
    }
    list.push_back(point);
  };
  for (const LinkageJoint& j : description.joints) {
    add(j.child, j.child_point);
    add(j.parent, j.parent_point);
  }
  for (const LinkageClosure& c : description.closures) {
    add(c.body_a, c.point_a);
    add(c.body_b, c.point_b);
  }
  for (const LinkageSpring& s : description.springs) {
    add(s.body_a, s.point_a);
    add(s.body_b, s.point_b);
  }
  for (std::size_t b = 0; b < o.bodies.size(); ++b) {
    if (o.bodies[b].size() < 2) add(static_cast<int>(b), description.bodies[b].com);
  }
  return o;
}

std::vector<std::vector<Vec2>> PlanarLinkage::outline_positions(const VecX& q, const LinkageOutline& outline, MechanismData& md) const {
  LinkageData& d = cast(md);
  calc_poses(desc_, order_, q, nullptr, d);
  std::vector<std::vector<Vec2>> world(outline.bodies.size());
  for (std::size_t b = 0; b < outline.bodies.size(); ++b) {
    for (const Vec2& p : outline.bodies[b]) world[b].push_back(eval_point(static_cast<int>(b), p, d, nullptr, false).position);
  }
  return world;
}

Vec2 PlanarLinkage::point_position(const VecX& q, int body, const Vec2& point, MechanismData& md) const {
  LinkageData& d = cast(md);
  calc_poses(desc_, order_, q, nullptr, d);
  return eval_point(body, point, d, nullptr, false).position;
}

}  // namespace fivebar::model
