#include "app/gains_command.hpp"

#include <cmath>
#include <iomanip>
#include <numbers>
#include <ostream>

#include <nlohmann/json.hpp>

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

json gain_design_to_json(const controller::GainDesign& d) {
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
  j["k_phi_sampling"] = {{"q_min_deg", {d.box.q_min(0) * kRadToDeg, d.box.q_min(1) * kRadToDeg}},
                         {"q_max_deg", {d.box.q_max(0) * kRadToDeg, d.box.q_max(1) * kRadToDeg}},
                         {"grid", d.box.grid},
                         {"directions", d.box.directions},
                         {"samples", d.k_phi_samples},
                         {"skipped_grid_points", d.k_phi_skipped}};
  j["velocity_bound_implied"] = d.gains.c1 / (6.0 * d.p_norm * d.k_phi);
  j["L_star"] = d.l_star;
  j["L_exceeds_L_star"] = d.l_exceeds_l_star;
  return j;
}

void print_gain_table(std::ostream& os, const controller::GainDesign& d) {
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
  os << "    sampled over q1 in [" << d.box.q_min(0) * kRadToDeg << ", " << d.box.q_max(0) * kRadToDeg << "] deg, q2 in ["
     << d.box.q_min(1) * kRadToDeg << ", " << d.box.q_max(1) * kRadToDeg << "] deg: " << d.box.grid << "x" << d.box.grid
     << " grid, " << d.box.directions << " velocity directions, " << d.k_phi_samples << " samples, " << d.k_phi_skipped
     << " grid points skipped (not assemblable or singular); an estimate, not a bound\n";
  row("k_v implied by c1 [rad/s]", d.gains.c1 / (6.0 * d.p_norm * d.k_phi));
  row("L* = max{c1 d1^2, 3 c1 / 2}", d.l_star);
  row("L > L*", d.l_exceeds_l_star ? "yes" : "NO");
  os.flags(flags);
}

}  // namespace fivebar::app
