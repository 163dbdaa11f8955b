#include "app/gains_command.hpp"

#include <cmath>
#include <iomanip>
#include <numbers>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/exit_codes.hpp"
#include "controller/mechanism_compensator.hpp"
#include "validation/linkage_scenario.hpp"
#include "validation/mechanism_file.hpp"
#include "validation/mechanism_output.hpp"

namespace fivebar::app {
namespace {

using nlohmann::json;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

json matrix_json(const Mat4& m) {
  json rows = json::array();
  for (int i = 0; i < 4; ++i) {
    json row = json::array();
    for (int j = 0; j < 4; ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

KPhiSampling five_bar_sampling(const controller::GainDesign& d) {
  KPhiSampling s;
  s.json = {{"q_min_deg", {d.box.q_min(0) * kRadToDeg, d.box.q_min(1) * kRadToDeg}},
            {"q_max_deg", {d.box.q_max(0) * kRadToDeg, d.box.q_max(1) * kRadToDeg}},
            {"grid", d.box.grid},
            {"directions", d.box.directions},
            {"samples", d.k_phi_samples},
            {"skipped_grid_points", d.k_phi_skipped}};
  std::ostringstream os;
  os << "q1 in [" << d.box.q_min(0) * kRadToDeg << ", " << d.box.q_max(0) * kRadToDeg << "] deg, q2 in [" << d.box.q_min(1) * kRadToDeg
     << ", " << d.box.q_max(1) * kRadToDeg << "] deg: " << d.box.grid << "x" << d.box.grid << " grid, " << d.box.directions
     << " velocity directions";
  s.text = os.str();
  return s;
}

json gain_design_to_json(const controller::GainDesign& d, const KPhiSampling* sampling) {
  json j;
  j["L"] = d.gains.L;
  j["a"] = d.gains.a;
  j["b"] = d.gains.b;
  j["c1"] = d.gains.c1;
  j["c1_source"] = d.velocity_bound ? "velocity_bound (Remark 1: c1 = 6 ||P|| k_v k_phi)" : "given";
  if (d.velocity_bound) j["velocity_bound"] = *d.velocity_bound;
  j["d1"] = d.d1;
  j["d2"] = d.d2;
  j["A"] = matrix_json(d.a_matrix);
  json eig = json::array();
  for (int i = 0; i < 4; ++i) eig.push_back({{"re", d.eigenvalues(i).real()}, {"im", d.eigenvalues(i).imag()}});
  j["A_eigenvalues"] = eig;
  j["A_hurwitz"] = d.hurwitz;
  j["P"] = matrix_json(d.p_matrix);
  j["lyapunov_residual"] = d.lyapunov_residual;
  j["P_positive_definite"] = d.p_positive_definite;
  j["P_norm"] = d.p_norm;
  j["k_phi_estimate"] = d.k_phi;
  j["k_phi_sampling"] = sampling ? sampling->json : five_bar_sampling(d).json;
  j["velocity_bound_implied"] = d.gains.c1 / (6.0 * d.p_norm * d.k_phi);
  j["L_star"] = d.l_star;
  j["L_exceeds_L_star"] = d.l_exceeds_l_star;
  return j;
}

void print_gain_table(std::ostream& os, const controller::GainDesign& d, const KPhiSampling* sampling) {
  const std::ios_base::fmtflags flags = os.flags();
  os << std::setprecision(6);
  auto row = [&os](const char* label, auto value) { os << "  " << std::left << std::setw(44) << label << value << "\n"; };
  os << "gain design of the output-feedback compensator (paper, Section III)\n";
  row("L, observer gain [1/s]", d.gains.L);
  row("a, b (observer polynomial s^2 + a s + b)", std::to_string(d.gains.a) + ", " + std::to_string(d.gains.b));
  row(d.velocity_bound ? "c1 = 6 ||P|| k_v k_phi (Remark 1)" : "c1 (given)", d.gains.c1);
  if (d.velocity_bound) row("k_v, velocity bound [rad/s]", *d.velocity_bound);
  row("d1 = 2 + a^2/4", d.d1);
  row("d2 = (b + a d1)^2 + d1 + 1/4", d.d2);
  row("A of (29) Hurwitz", d.hurwitz ? "yes" : "NO");
  row("max eigenvalue real part of A", d.eigenvalues.real().maxCoeff());
  row("P: residual max|A^T P + P A + I|", d.lyapunov_residual);
  row("P positive definite", d.p_positive_definite ? "yes" : "NO");
  row("||P|| (spectral norm)", d.p_norm);
  row("k_phi estimate [1/rad] (sampled, see below)", d.k_phi);
  os << "    sampled over " << (sampling ? sampling->text : five_bar_sampling(d).text) << ", " << d.k_phi_samples << " samples, "
     << d.k_phi_skipped << " grid points skipped (not assemblable or singular); an estimate, not a bound\n";
  row("k_v implied by c1 [rad/s]", d.gains.c1 / (6.0 * d.p_norm * d.k_phi));
  row("L* = max{c1 d1^2, 3 c1 / 2}", d.l_star);
  row("L > L*", d.l_exceeds_l_star ? "yes" : "NO");
  os.flags(flags);
}

namespace {

int design_for(const validation::MechanismFile& f, const MechanismGainsArgs& args, std::ostream& out);

}  // namespace

int run_mechanism_gains(const MechanismGainsArgs& args, std::ostream& out) {
  return design_for(validation::parse_mechanism_file(args.file), args, out);
}

int run_linkage_scenario_gains(const std::string& path, bool as_json, std::ostream& out) {
  const validation::LinkageScenario s = validation::parse_linkage_scenario_file(path);
  if (!s.options.compensator) throw std::invalid_argument(path + ": controller.type is not output_feedback; gain design applies to it only");
  MechanismGainsArgs args;
  args.gains = s.options.compensator->gains;
  args.as_json = as_json;
  // the design is the controller's: on its own model where it has one
  return design_for(s.controller_model ? *s.controller_model : s.mechanism, args, out);
}

namespace {

int design_for(const validation::MechanismFile& f, const MechanismGainsArgs& args, std::ostream& out) {
  const model::Mechanism& m = *f.mechanism;
  const std::vector<int>& ind = m.independent();
  const auto ni = ind.size();
  for (const auto& [name, list] : {std::pair{"--box-min", &args.box_min}, std::pair{"--box-max", &args.box_max}}) {
    if (!list->empty() && list->size() != ni) {
      throw std::invalid_argument(std::string(name) + " needs " + std::to_string(ni) + " values, one per independent coordinate; got " +
                                  std::to_string(list->size()));
    }
  }
  // the box in SI; by default 10 deg (or 1 cm) either side of the file's configuration
  controller::MechanismBox box;
  box.q_min.resize(static_cast<Eigen::Index>(ni));
  box.q_max.resize(static_cast<Eigen::Index>(ni));
  box.grid = args.grid;
  box.directions = args.directions;
  for (std::size_t k = 0; k < ni; ++k) {
    const bool revolute = validation::is_revolute(f, ind[k]);
    const double unit = revolute ? 1.0 / kRadToDeg : 1.0;
    const double half = revolute ? 10.0 / kRadToDeg : 0.01;
    const auto i = static_cast<Eigen::Index>(k);
    box.q_min(i) = args.box_min.empty() ? f.configuration(ind[k]) - half : args.box_min[k] * unit;
    box.q_max(i) = args.box_max.empty() ? f.configuration(ind[k]) + half : args.box_max[k] * unit;
  }
  const std::optional<double> bound = args.velocity_bound > 0.0 ? std::optional<double>(args.velocity_bound) : std::nullopt;
  const controller::GainDesign d = controller::design_mechanism_gains(m, f.configuration, box, args.gains, f.singularity_threshold, bound);
  KPhiSampling sampling;
  json coords = json::array();
  std::ostringstream text;
  for (std::size_t k = 0; k < ni; ++k) {
    const bool revolute = validation::is_revolute(f, ind[k]);
    const double scale = revolute ? kRadToDeg : 1.0;
    const auto i = static_cast<Eigen::Index>(k);
    const std::string& name = m.coordinate_names()[model::ix(ind[k])];
    coords.push_back({{"name", name}, {"min", box.q_min(i) * scale}, {"max", box.q_max(i) * scale}, {"unit", revolute ? "deg" : "m"}});
    text << (k ? ", " : "") << name << " in [" << box.q_min(i) * scale << ", " << box.q_max(i) * scale << "] " << (revolute ? "deg" : "m");
  }
  text << ": " << box.grid << " points per coordinate, " << (ni == 1 ? 1 : box.directions) << " velocity directions";
  sampling.json = {{"mechanism", f.source},         {"coordinates", coords},         {"grid", box.grid},
                   {"directions", ni == 1 ? 1 : box.directions}, {"samples", d.k_phi_samples}, {"skipped_grid_points", d.k_phi_skipped}};
  sampling.text = text.str();
  if (args.as_json) {
    out << gain_design_to_json(d, &sampling).dump(2) << "\n";
  } else {
    print_gain_table(out, d, &sampling);
  }
  return kExitOk;
}

}  // namespace

}  // namespace fivebar::app
