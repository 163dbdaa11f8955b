#include "validation/mechanism_file.hpp"

#include <cstdlib>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "plant/row.hpp"
#include "validation/input_file.hpp"
#include "validation/scenario.hpp"
#include "validation/yaml_reader.hpp"

namespace fivebar::validation {
namespace {

using model::kGround;

/// The node a LinkageError's path ("joints[2].parent") names, from
/// `start` on, or the deepest one of it the file has. (Recursive: assigning
/// a yaml-cpp node would write through to the document.)
YAML::Node node_at(const YAML::Node& at, const std::string& path, std::size_t start = 0) {
  if (start >= path.size()) return at;
  std::size_t end = path.find('.', start);
  if (end == std::string::npos) end = path.size();
  std::string part = path.substr(start, end - start);
  long index = -1;
  if (const std::size_t bracket = part.find('['); bracket != std::string::npos) {
    index = std::strtol(part.c_str() + bracket + 1, nullptr, 10);
    part = part.substr(0, bracket);
  }
  const YAML::Node next = at[part];
  if (!next) return at;
  if (index < 0) return node_at(next, path, end + 1);
  if (!next.IsSequence() || static_cast<std::size_t>(index) >= next.size()) return next;
  return node_at(next[static_cast<std::size_t>(index)], path, end + 1);
}

class MechanismReader {
 public:
  MechanismReader(const Reader& r, const YAML::Node& root) : r_(r), root_(root) {}

  MechanismFile read(const std::string& source) {
    r_.require_map(root_, "", {"kind", "gravity", "bodies", "joints", "closures", "springs", "torques", "actuated", "free",
                               "configuration", "singularity_threshold"});
    if (!root_["kind"]) r_.fail(root_, "", "missing 'kind' (a mechanism file says kind: linkage)");
    if (r_.text(root_["kind"], "kind") != "linkage") r_.fail(root_["kind"], "kind", "expected 'linkage'");
    model::LinkageDescription d;
    if (root_["gravity"]) d.gravity = r_.nonnegative(root_["gravity"], "gravity");
    read_bodies(&d);
    read_joints(&d);
    read_closures(&d);
    read_springs(&d);
    read_torques(&d);
    d.actuated = joint_list("actuated");
    d.free = joint_list("free");
    MechanismFile file;
    file.source = source;
    try {
      file.mechanism = std::make_shared<const model::PlanarLinkage>(std::move(d));
    } catch (const model::LinkageError& e) {
      r_.fail(node_at(root_, e.path()), e.path(), std::string(e.what()).substr(e.path().size() + 2));
    }
    // a run's rows hold every coordinate, constraint and input inline
    for (const auto& [key, n, what] : {std::tuple{"joints", file.mechanism->nq(), "coordinates"},
                                       {"closures", file.mechanism->nc(), "closure constraints"},
                                       {"actuated", file.mechanism->nu(), "actuators"}}) {
      if (const std::string error = plant::row_capacity_error(n, what); !error.empty()) r_.fail(root_[key], key, error);
    }
    read_configuration(&file);
    if (const YAML::Node t = root_["singularity_threshold"]) {
      file.singularity_threshold = r_.positive(t, "singularity_threshold");
      if (file.singularity_threshold >= 1.0) r_.fail(t, "singularity_threshold", "must be below 1 (the measure lies in [0, 1])");
    }
    return file;
  }

 private:
  /// root[key], a list of at most kMaxLinkageItems (or undefined when
  /// absent and not required)
  YAML::Node list(const char* key, bool required) {
    const YAML::Node l = root_[key];
    if (!l) {
      if (required) r_.fail(root_, "", std::string("missing '") + key + "'");
      return l;
    }
    if (!l.IsSequence()) r_.fail(l, key, "expected a list");
    if (l.size() > kMaxLinkageItems) {
      r_.fail(l, key, std::to_string(l.size()) + " entries exceed the limit of " + std::to_string(kMaxLinkageItems) + " per list");
    }
    return l;
  }

  std::string item(const char* key, std::size_t i) { return std::string(key) + "[" + std::to_string(i) + "]"; }

  int body(const YAML::Node& n, const std::string& path, bool ground_allowed) {
    if (!n) r_.fail(n, path, "missing");
    const std::string name = r_.text(n, path);
    if (name == "ground") {
      if (!ground_allowed) r_.fail(n, path, "the ground cannot be a joint's child");
      return kGround;
    }
    const auto it = bodies_.find(name);
    if (it == bodies_.end()) r_.fail(n, path, "'" + name + "' names no body (bodies: " + body_names() + ")");
    return it->second;
  }

  int joint(const YAML::Node& n, const std::string& path) {
    const std::string name = r_.text(n, path);
    const auto it = joints_.find(name);
    if (it == joints_.end()) r_.fail(n, path, "'" + name + "' names no joint");
    return it->second;
  }

  std::string body_names() const {
    std::string out;
    for (const auto& [name, index] : bodies_) out += (out.empty() ? "" : ", ") + name;
    return out;
  }

  model::LinkageJointType joint_type(const YAML::Node& n, const std::string& path) {
    if (!n) return model::LinkageJointType::revolute;
    const std::string t = r_.text(n, path);
    if (t == "revolute") return model::LinkageJointType::revolute;
    if (t == "prismatic") return model::LinkageJointType::prismatic;
    r_.fail(n, path, "expected 'revolute' or 'prismatic', got '" + t + "'");
  }

  /// angle_offset (radians) or angle_offset_deg, default 0
  double offset(const YAML::Node& n, const std::string& path) {
    if (n["angle_offset"] && n["angle_offset_deg"]) r_.fail(n["angle_offset_deg"], path + ".angle_offset_deg", "give either 'angle_offset' or 'angle_offset_deg', not both");
    if (n["angle_offset"]) return r_.number(n["angle_offset"], path + ".angle_offset");
    if (n["angle_offset_deg"]) return r_.number(n["angle_offset_deg"], path + ".angle_offset_deg") * kDegToRad;
    return 0.0;
  }

  Vec2 point(const YAML::Node& n, const char* key, const std::string& path) {
    return n[key] ? r_.pair(n[key], path + "." + key) : Vec2::Zero();
  }

  void read_bodies(model::LinkageDescription* d) {
    const YAML::Node l = list("bodies", true);
    for (std::size_t i = 0; i < l.size(); ++i) {
      const std::string path = item("bodies", i);
      const YAML::Node n = l[i];
      r_.require_map(n, path, {"name", "mass", "com", "inertia"});
      if (!n["name"]) r_.fail(n, path, "missing 'name'");
      if (!n["mass"]) r_.fail(n, path, "missing 'mass' (kg)");
      if (!n["inertia"]) r_.fail(n, path, "missing 'inertia' (kg m^2, about the centre of mass)");
      model::LinkageBody b;
      b.name = r_.text(n["name"], path + ".name");
      b.mass = r_.positive(n["mass"], path + ".mass");
      b.com = point(n, "com", path);
      b.inertia = r_.nonnegative(n["inertia"], path + ".inertia");
      if (!bodies_.emplace(b.name, static_cast<int>(i)).second) {
        r_.fail(n["name"], path + ".name", "'" + b.name + "' names two bodies");
      }
      d->bodies.push_back(b);
    }
  }

  void read_joints(model::LinkageDescription* d) {
    const YAML::Node l = list("joints", true);
    for (std::size_t i = 0; i < l.size(); ++i) {
      const std::string path = item("joints", i);
      const YAML::Node n = l[i];
      r_.require_map(n, path, {"name", "type", "parent", "child", "parent_point", "child_point", "axis", "angle_offset", "angle_offset_deg"});
      if (!n["name"]) r_.fail(n, path, "missing 'name' (it names the joint's coordinate)");
      model::LinkageJoint j;
      j.name = r_.text(n["name"], path + ".name");
      j.type = joint_type(n["type"], path + ".type");
      j.parent = body(n["parent"], path + ".parent", true);
      j.child = body(n["child"], path + ".child", false);
      j.parent_point = point(n, "parent_point", path);
      j.child_point = point(n, "child_point", path);
      if (n["axis"]) {
        if (j.type != model::LinkageJointType::prismatic) r_.fail(n["axis"], path + ".axis", "only a prismatic joint has an axis");
        j.axis = r_.pair(n["axis"], path + ".axis");
      }
      j.angle_offset = offset(n, path);
      if (!joints_.emplace(j.name, static_cast<int>(i)).second) r_.fail(n["name"], path + ".name", "'" + j.name + "' names two joints");
      d->joints.push_back(j);
    }
  }

  void read_closures(model::LinkageDescription* d) {
    const YAML::Node l = list("closures", false);
    if (!l) return;
    for (std::size_t i = 0; i < l.size(); ++i) {
      const std::string path = item("closures", i);
      const YAML::Node n = l[i];
      r_.require_map(n, path, {"name", "type", "body_a", "point_a", "body_b", "point_b", "axis", "angle_offset", "angle_offset_deg"});
      model::LinkageClosure c;
      c.name = n["name"] ? r_.text(n["name"], path + ".name") : path;
      c.type = joint_type(n["type"], path + ".type");
      c.body_a = body(n["body_a"], path + ".body_a", true);
      c.body_b = body(n["body_b"], path + ".body_b", true);
      c.point_a = point(n, "point_a", path);
      c.point_b = point(n, "point_b", path);
      if (n["axis"]) {
        if (c.type != model::LinkageJointType::prismatic) r_.fail(n["axis"], path + ".axis", "only a prismatic closure has an axis");
        c.axis = r_.pair(n["axis"], path + ".axis");
      }
      c.angle_offset = offset(n, path);
      d->closures.push_back(c);
    }
  }

  void read_springs(model::LinkageDescription* d) {
    const YAML::Node l = list("springs", false);
    if (!l) return;
    for (std::size_t i = 0; i < l.size(); ++i) {
      const std::string path = item("springs", i);
      const YAML::Node n = l[i];
      r_.require_map(n, path, {"name", "body_a", "point_a", "body_b", "point_b", "stiffness", "rest_length", "damping"});
      model::LinkageSpring s;
      s.name = n["name"] ? r_.text(n["name"], path + ".name") : path;
      s.body_a = body(n["body_a"], path + ".body_a", true);
      s.body_b = body(n["body_b"], path + ".body_b", true);
      s.point_a = point(n, "point_a", path);
      s.point_b = point(n, "point_b", path);
      if (n["stiffness"]) s.stiffness = r_.nonnegative(n["stiffness"], path + ".stiffness");
      if (n["rest_length"]) s.rest_length = r_.nonnegative(n["rest_length"], path + ".rest_length");
      if (n["damping"]) s.damping = r_.nonnegative(n["damping"], path + ".damping");
      if (!n["stiffness"] && !n["damping"]) r_.fail(n, path, "give a 'stiffness' (N/m), a 'damping' (N s/m) or both");
      d->springs.push_back(s);
    }
  }

  void read_torques(model::LinkageDescription* d) {
    const YAML::Node l = list("torques", false);
    if (!l) return;
    for (std::size_t i = 0; i < l.size(); ++i) {
      const std::string path = item("torques", i);
      const YAML::Node n = l[i];
      r_.require_map(n, path, {"joint", "value"});
      if (!n["joint"] || !n["value"]) r_.fail(n, path, "a torque needs 'joint' and 'value' (N m, or N on a prismatic joint)");
      d->torques.push_back({joint(n["joint"], path + ".joint"), r_.number(n["value"], path + ".value")});
    }
  }

  std::vector<int> joint_list(const char* key) {
    std::vector<int> out;
    const YAML::Node l = list(key, false);
    if (!l) return out;
    for (std::size_t i = 0; i < l.size(); ++i) out.push_back(joint(l[i], item(key, i)));
    return out;
  }

  void read_configuration(MechanismFile* file) {
    const model::PlanarLinkage& m = *file->mechanism;
    const int nq = m.nq();
    const YAML::Node c = root_["configuration"];
    if (!c) r_.fail(root_, "", "missing 'configuration' (q or q_deg: all " + std::to_string(nq) + " coordinates, near the assembly wanted)");
    std::vector<bool> revolute;
    for (const model::LinkageJoint& j : m.description().joints) revolute.push_back(j.type == model::LinkageJointType::revolute);
    const std::vector<double> values = r_.coordinates(c, "configuration", revolute, "joint in the order of 'joints'");
    file->configuration = Eigen::Map<const model::VecX>(values.data(), nq);
    auto data = m.make_data();
    file->assembly = m.assemble(&file->configuration, *data);
    if (file->assembly.outcome != model::AssemblyOutcome::ok) {
      std::ostringstream os;
      os << "the closures cannot be assembled from this configuration: Newton "
         << (file->assembly.outcome == model::AssemblyOutcome::singular ? "met a singular constraint Jacobian"
                                                                         : "did not converge")
         << " after " << file->assembly.iterations << " iterations, max |phi| = " << file->assembly.residual
         << " (move the dependent coordinates nearer an assembly, or check the closures' points)";
      const bool rad = static_cast<bool>(c["q"]);
      r_.fail(rad ? c["q"] : c["q_deg"], rad ? "configuration.q" : "configuration.q_deg", os.str());
    }
  }

  const Reader& r_;
  const YAML::Node& root_;
  std::map<std::string, int> bodies_;
  std::map<std::string, int> joints_;
};

}  // namespace

MechanismFile parse_mechanism_text(const std::string& text, const std::string& source) {
  if (text.size() > kMaxScenarioBytes) {
    throw ScenarioError(source + ": " + std::to_string(text.size()) + " bytes exceeds the limit of " +
                        std::to_string(kMaxScenarioBytes) + " bytes for a mechanism file");
  }
  const YAML::Node root = load_single_document(text, source, "a mechanism file");
  const Reader r(source);
  try {
    return MechanismReader(r, root).read(source);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": unexpected YAML structure: " << e.msg;
    throw ScenarioError(os.str());
  }
}

MechanismFile parse_mechanism_node(const YAML::Node& node, const std::string& source, const std::string& key_path) {
  const Reader r(source, key_path);
  try {
    return MechanismReader(r, node).read(source);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": " << key_path << ": unexpected YAML structure: " << e.msg;
    throw ScenarioError(os.str());
  }
}

MechanismFile parse_mechanism_file(const std::string& path) {
  if (const std::string bad = text_problem(path); !bad.empty()) {
    throw ScenarioError("the mechanism file's path " + bad + "; rename the file");
  }
  try {
    return parse_mechanism_text(read_bounded_file(path, kMaxScenarioBytes, "mechanism file"), path);
  } catch (const InputFileError& e) {
    throw ScenarioError(e.what());
  }
}

}  // namespace fivebar::validation
