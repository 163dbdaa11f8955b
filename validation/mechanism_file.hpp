#pragma once
/// Mechanism files (docs/mechanisms.md): a PlanarLinkage described in YAML,
///
///   kind: linkage
///   gravity: 9.81
///   bodies:   [{name, mass, com, inertia}, ...]
///   joints:   [{name, type, parent, child, parent_point, child_point, axis, angle_offset}, ...]
///   closures: [{name, type, body_a, point_a, body_b, point_b, axis, angle_offset}, ...]
///   springs:  [{name, body_a, point_a, body_b, point_b, stiffness, rest_length, damping}, ...]
///   torques:  [{joint, value}, ...]
///   actuated: [joint names]      free: [joint names]
///   configuration: {q: [...]} or {q_deg: [...]}   (all coordinates, in joint order)
///
/// Bodies and joints are named; "ground" is the fixed frame. The
/// configuration is where the mechanism is assembled when it is read: its
/// independent coordinates are kept, its dependent ones are Newton's first
/// guess and so choose the branch. Every error names the file, line,
/// column and key path, as scenario errors do (ScenarioError, exit 2).

#include <cstddef>
#include <memory>
#include <string>

#include "model/planar_linkage.hpp"

namespace YAML {
class Node;
}  // namespace YAML

namespace fivebar::validation {

/// The most entries a list of a mechanism file may have (bodies, joints,
/// closures, springs, torques): the general plants factor dense matrices of
/// the coordinates' size, so a larger mechanism would take minutes per
/// evaluation rather than fail.
inline constexpr std::size_t kMaxLinkageItems = 200;

struct MechanismFile {
  std::string source;  ///< the path or the name given for text
  std::shared_ptr<const model::PlanarLinkage> mechanism;
  /// the assembled configuration (all nq coordinates) [rad or m]
  model::VecX configuration;
  /// Newton's iterations and final max |phi| there
  model::AssemblyReport assembly;
  /// the reduced ODE's smallest admissible singularity measure (the file's
  /// `singularity_threshold`, default that of MechanismOdeOptions)
  double singularity_threshold = 1e-6;
};

/// Reads and checks a mechanism file. Throws ScenarioError.
MechanismFile parse_mechanism_file(const std::string& path);

/// The same from text; `source` names it in messages.
MechanismFile parse_mechanism_text(const std::string& text, const std::string& source);

/// A mechanism given inline, as the YAML mapping `node` of a larger file
/// (a scenario's robot): the keys of a mechanism file, messages naming
/// `source` and key paths under `key_path` ("robot.bodies[1].mass").
MechanismFile parse_mechanism_node(const YAML::Node& node, const std::string& source, const std::string& key_path);

}  // namespace fivebar::validation
