#pragma once
/// PlanarLinkage: any planar mechanism of rigid bodies joined by revolute
/// and prismatic joints (docs/mechanisms.md).
///
/// The joints form a spanning tree rooted at the ground; each tree joint
/// contributes one coordinate, relative to its parent body (a revolute
/// joint's angle, a prismatic joint's displacement along its axis), in the
/// order the joints are listed. Loops are closed by cut joints (closures):
/// a revolute cut makes two body points coincide (2 rows of phi, [m]), a
/// prismatic cut keeps a point of body b on an axis of body a and the two
/// bodies' relative angle fixed (a row in [m], a row in [rad]).
///
/// Body frames: every body has its own frame; points, the centre of mass and
/// axes are given in it. The ground's frame is the world frame (x right, y
/// up, gravity along -y). A revolute tree joint puts the child frame's angle
/// at parent angle + offset + q and makes the parent point and the child
/// point coincide; a prismatic joint puts the child point at the parent point
/// + q * axis (axis a unit vector in the parent frame) with the child angle at
/// parent angle + offset.
///
/// Force elements: point-to-point springs with dampers (between points of
/// two bodies or of a body and the ground), constant torques on tree joints
/// (a drive), and joint actuators (B's columns are unit vectors). All terms
/// come from the bodies' point Jacobians (the virtual-work form of Lagrange's
/// equations), a derivation apart from the five-bar's closed forms, which
/// therefore check it and are checked by it (tests/model/planar_linkage_test.cpp).

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "model/mechanism.hpp"
#include "model/types.hpp"

namespace fivebar::model {

/// The ground's index wherever a body index is asked for.
inline constexpr int kGround = -1;

struct LinkageBody {
  std::string name;
  double mass = 0.0;       ///< [kg], > 0
  Vec2 com = Vec2::Zero(); ///< centre of mass in the body frame [m]
  double inertia = 0.0;    ///< about the centre of mass, out of the plane [kg m^2], >= 0
};

enum class LinkageJointType { revolute, prismatic };

/// A tree joint: one coordinate.
struct LinkageJoint {
  std::string name;  ///< the coordinate's name
  LinkageJointType type = LinkageJointType::revolute;
  int parent = kGround;               ///< body index or kGround
  int child = 0;                      ///< body index
  Vec2 parent_point = Vec2::Zero();   ///< in the parent frame [m]
  Vec2 child_point = Vec2::Zero();    ///< in the child frame [m]
  Vec2 axis = Vec2(1.0, 0.0);         ///< prismatic: unit direction in the parent frame
  double angle_offset = 0.0;          ///< child angle at q = 0 relative to the parent [rad]
};

/// A cut joint closing a loop.
struct LinkageClosure {
  std::string name;
  LinkageJointType type = LinkageJointType::revolute;
  int body_a = kGround;
  Vec2 point_a = Vec2::Zero();   ///< in body a's frame [m]
  int body_b = 0;
  Vec2 point_b = Vec2::Zero();   ///< in body b's frame [m]
  Vec2 axis = Vec2(1.0, 0.0);    ///< prismatic: unit direction in body a's frame
  double angle_offset = 0.0;     ///< prismatic: angle of b relative to a [rad]
};

/// A point-to-point spring and damper: force k (l - rest) + c dl/dt along
/// the line between the points, pulling them together when positive.
struct LinkageSpring {
  std::string name;
  int body_a = kGround;
  Vec2 point_a = Vec2::Zero();
  int body_b = 0;
  Vec2 point_b = Vec2::Zero();
  double stiffness = 0.0;    ///< k [N/m], >= 0
  double rest_length = 0.0;  ///< [m], >= 0
  double damping = 0.0;      ///< c [N s/m], >= 0
};

/// A constant generalized force on a tree joint's coordinate [N m or N].
struct LinkageTorque {
  int joint = 0;
  double value = 0.0;
};

struct LinkageDescription {
  std::vector<LinkageBody> bodies;
  std::vector<LinkageJoint> joints;
  std::vector<LinkageClosure> closures;
  std::vector<LinkageSpring> springs;
  std::vector<LinkageTorque> torques;
  /// the actuated tree joints, one input each, in input order
  std::vector<int> actuated;
  /// independent coordinates without an actuator
  std::vector<int> free;
  /// g0 along -y [m/s^2]
  double gravity = 9.81;
};

/// A description that cannot make a mechanism: `path` names the offending
/// item as a file would ("joints[2].parent"), what() says what is wrong.
class LinkageError : public std::invalid_argument {
 public:
  LinkageError(std::string path, const std::string& message)
      : std::invalid_argument(path + ": " + message), path_(std::move(path)) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// What a drawing of a linkage connects (the mechanism report): per body,
/// the body-frame points its tree joints, closures and springs attach at,
/// in that order and without repeats, and its centre of mass where that
/// leaves fewer than two points (a slider block is drawn as a segment); the
/// ground's attachment points apart.
struct LinkageOutline {
  std::vector<std::vector<Vec2>> bodies;  ///< one list per body, in body order
  std::vector<Vec2> ground;
};

LinkageOutline linkage_outline(const LinkageDescription& description);

class PlanarLinkage final : public Mechanism {
 public:
  /// Checks the description (throws LinkageError): masses, the tree (every
  /// body the child of exactly one joint, no cycle, every index known), the
  /// closures, the force elements, and that the actuated and free joints
  /// number nq - nc and are distinct.
  explicit PlanarLinkage(LinkageDescription description);

  const LinkageDescription& description() const { return desc_; }

  int nq() const override { return static_cast<int>(desc_.joints.size()); }
  int nc() const override { return nc_; }
  int nu() const override { return static_cast<int>(desc_.actuated.size()); }
  const std::vector<int>& independent() const override { return independent_; }
  const std::vector<int>& dependent() const override { return dependent_; }
  const std::vector<std::string>& coordinate_names() const override { return names_; }

  bool dissipative() const override;
  std::unique_ptr<MechanismData> make_data() const override;
  void calc_dynamics(const VecX& q, const VecX& v, MechanismData& d) const override;
  void calc_constraint(const VecX& q, MechanismData& d) const override;
  bool calc_velocity_product(const VecX& q, const VecX& w, MechanismData& d) const override;
  double kinetic_energy(const VecX& q, const VecX& v, MechanismData& d) const override;
  double potential_energy(const VecX& q, MechanismData& d) const override;

  /// The largest distance of a point, a centre of mass or a joint from its
  /// body's origin [m]: the mechanism's size, for tolerances and limits.
  double length_scale() const { return length_scale_; }
  /// The bodies' total mass [kg].
  double mass_scale() const { return mass_scale_; }
  /// The mechanism's own energy scale [J]: its total mass lifted by its
  /// size against gravity, plus the kinetic energy of that mass moving at
  /// its size per second, m L (g + L / (2 s^2)) (the five-bar's E_ref of
  /// docs/validation.md, with the linkage's total mass and size).
  double energy_reference() const { return mass_scale_ * length_scale_ * (desc_.gravity + 0.5 * length_scale_); }

  /// A point of body b (or the ground) in the world frame at q [m]: for
  /// drawings and for tests. Evaluates the body poses into d.
  Vec2 point_position(const VecX& q, int body, const Vec2& point, MechanismData& d) const;
  /// The outline's body points in the world frame at q, one list per body,
  /// from one evaluation of the poses [m].
  std::vector<std::vector<Vec2>> outline_positions(const VecX& q, const LinkageOutline& outline, MechanismData& d) const;

 protected:
  double assembly_tolerance() const override { return tolerance_; }

 private:
  LinkageDescription desc_;
  int nc_ = 0;
  std::vector<int> order_;  ///< joints in tree order: every parent before its child
  std::vector<int> joint_of_body_;
  std::vector<int> independent_;
  std::vector<int> dependent_;
  std::vector<std::string> names_;
  double tolerance_ = 1e-13;
  double length_scale_ = 0.0;
  double mass_scale_ = 0.0;
};

}  // namespace fivebar::model
