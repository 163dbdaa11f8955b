#include "app/model_command.hpp"

#include <cmath>
#include <iomanip>
#include <numbers>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "model/constraint.hpp"
#include "model/kinematics.hpp"
#include "model/reduced_dynamics.hpp"
#include "model/serial_dynamics.hpp"

namespace fivebar::app {
namespace {

using nlohmann::json;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

template <typename Derived>
json to_json(const Eigen::MatrixBase<Derived>& m) {
  if (m.cols() == 1) {
    json v = json::array();
    for (Eigen::Index i = 0; i < m.rows(); ++i) v.push_back(m(i, 0));
    return v;
  }
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

/// One entry of the table: a label, the unit, and the JSON value (scalar,
/// vector or matrix).
void print_entry(std::ostream& os, const std::string& label, const std::string& unit,
                 const json& value) {
  // adding +0.0 prints a negative zero as 0
  const auto number = [&os](double x) { os << std::setw(13) << (x + 0.0); };
  os << "  " << std::left << std::setw(34) << (label + " [" + unit + "]") << std::right;
  if (value.is_number()) {
    number(value.get<double>());
    os << "\n";
  } else if (!value.empty() && value.front().is_array()) {
    bool first = true;
    for (const json& row : value) {
      if (!first) os << "  " << std::setw(34) << "";
      for (const json& x : row) number(x.get<double>());
      os << "\n";
      first = false;
    }
  } else {
    for (const json& x : value) number(x.get<double>());
    os << "\n";
  }
}

}  // namespace

json calc_model_report(const model::Parameters& p, const Vec2& q, const Vec2& dq) {
  model::ReducedTerms terms;
  model::calc_reduced_terms(p, q, dq, &terms);
  const Vec4& q_full = terms.chain.q_full;
  const Vec4& dq_full = terms.chain.dq_full;
  json r;
  r["q_full_rad"] = to_json(q_full);
  r["q_full_deg"] = to_json(Vec4(q_full * kRadToDeg));
  r["dq_full"] = to_json(dq_full);
  r["effector"] = to_json(model::calc_effector_position(p, q_full));
  r["phi"] = to_json(model::calc_constraint(p, q_full));
  r["singularity_margin"] = terms.chain.margin;
  r["singularity_threshold"] = p.singularity_threshold;
  r["serial_mass_matrix"] = to_json(model::calc_serial_mass_matrix(p, q_full));
  r["serial_gravity"] = to_json(model::calc_serial_gravity(p, q_full));
  r["reduced_mass_matrix"] = to_json(terms.mass);
  r["reduced_coriolis_torque"] = to_json(terms.coriolis_torque);
  r["reduced_gravity"] = to_json(terms.gravity);
  r["rho"] = to_json(terms.chain.rho);
  r["energy"] = model::calc_total_energy(p, q_full, dq_full);
  return r;
}

void print_model_table(std::ostream& os, const json& r) {
  const std::ios_base::fmtflags flags = os.flags();
  const std::streamsize precision = os.precision();
  os << std::setprecision(6);
  os << "five-bar model at q = (" << r["q_full_deg"][0].get<double>() << ", "
     << r["q_full_deg"][1].get<double>() << ") deg\n";
  print_entry(os, "q' = sigma(q)", "deg", r["q_full_deg"]);
  print_entry(os, "dq' = rho dq", "rad/s", r["dq_full"]);
  print_entry(os, "P, end effector", "m", r["effector"]);
  print_entry(os, "phi(q')", "m", r["phi"]);
  print_entry(os, "singularity margin", "-", r["singularity_margin"]);
  print_entry(os, "D'(q'), serial inertia", "kg m^2", r["serial_mass_matrix"]);
  print_entry(os, "g'(q'), serial gravity", "N m", r["serial_gravity"]);
  print_entry(os, "rho(q)", "-", r["rho"]);
  print_entry(os, "D(q), reduced inertia", "kg m^2", r["reduced_mass_matrix"]);
  print_entry(os, "C(q,dq) dq, reduced Coriolis", "N m", r["reduced_coriolis_torque"]);
  print_entry(os, "g(q), reduced gravity", "N m", r["reduced_gravity"]);
  print_entry(os, "E = T + V, total energy", "J", r["energy"]);
  os.flags(flags);
  os.precision(precision);
}

}  // namespace fivebar::app
