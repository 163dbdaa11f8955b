#include "dae/options.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "model/errors.hpp"

namespace fivebar::dae {

std::string to_string(Formulation f) {
  switch (f) {
    case Formulation::ggl: return "ggl";
    case Formulation::index1: return "index1";
    case Formulation::index3: return "index3";
  }
  return "unknown";
}

Formulation parse_formulation(const std::string& name) {
  if (name == "ggl") return Formulation::ggl;
  if (name == "index1") return Formulation::index1;
  if (name == "index3") return Formulation::index3;
  throw std::invalid_argument("unknown DAE formulation '" + name + "': expected ggl, index1 or index3");
}

double newton_coefficient_for(Formulation f, double rtol) {
  return f == Formulation::ggl ? std::clamp(1e-11 / rtol, 0.02, kIdaNewtonCoefficient) : kIdaNewtonCoefficient;
}

void DaeOptions::validate() const {
  require_field("DaeOptions", std::isfinite(rtol) && rtol > 0.0 && rtol < 1.0, "rtol", rtol, "in (0, 1)");
  require_field("DaeOptions", std::isfinite(atol) && atol > 0.0, "atol", atol, "finite and > 0");
  require_field("DaeOptions", std::isfinite(algebraic_atol) && algebraic_atol > 0.0, "algebraic_atol", algebraic_atol, "finite and > 0");
  require_field("DaeOptions", std::isfinite(baumgarte_alpha) && baumgarte_alpha >= 0.0, "baumgarte_alpha", baumgarte_alpha,
          "finite and >= 0");
  require_field("DaeOptions", std::isfinite(baumgarte_beta) && baumgarte_beta >= 0.0, "baumgarte_beta", baumgarte_beta,
          "finite and >= 0");
  require_field("DaeOptions", formulation == Formulation::index1 || (baumgarte_alpha == 0.0 && baumgarte_beta == 0.0),
          "baumgarte_alpha", baumgarte_alpha, "0 unless formulation is index1 (Baumgarte terms apply to index1 only)");
  require_field("DaeOptions", std::isfinite(initial_step) && initial_step >= 0.0, "initial_step", initial_step, "finite and >= 0 (0: automatic)");
  require_field("DaeOptions", max_steps > 0, "max_steps", max_steps, "> 0");
  require_field("DaeOptions", std::isfinite(newton_coefficient) && newton_coefficient >= 0.0 && newton_coefficient <= 1.0,
                "newton_coefficient", newton_coefficient, "in (0, 1], or 0 for newton_coefficient_for(formulation, rtol)");
}

}  // namespace fivebar::dae
