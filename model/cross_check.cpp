#include "model/cross_check.hpp"

#include <algorithm>
#include <cmath>

#include "model/kinematics.hpp"
#include "model/reduced_dynamics.hpp"

namespace fivebar::model {

ModelCrossCheck::ModelCrossCheck(const Parameters& p)
    : params_(p),
      closed_(p),
      linkage_(make_five_bar_linkage(p)),
      closed_data_(closed_.make_data()),
      linkage_data_(linkage_.make_data()) {}

std::optional<double> ModelCrossCheck::mismatch(const Vec2& q, const Vec2& dq) {
  const Assembly assembly = try_assemble(params_, q);
  if (assembly.status != AssemblyStatus::ok) return std::nullopt;
  if (calc_singularity_margin(assembly.trig) < params_.singularity_threshold) return std::nullopt;
  const VecX qf = assembly.q_full;
  VecX vf = VecX::Zero(4);
  vf.head<2>() = dq;
  if (!closed_.complete_velocity(qf, &vf, *closed_data_)) return std::nullopt;
  if (!calc_reduced_terms(linkage_, qf, vf, *linkage_data_, &a_)) return std::nullopt;
  if (!calc_reduced_terms(closed_, qf, vf, *closed_data_, &b_)) return std::nullopt;
  ReducedTerms c;
  calc_reduced_terms(with_relaxed_threshold(params_), q, dq, &c);
  const double mass_scale = a_.mass.cwiseAbs().maxCoeff();
  const double bias_scale = std::max(a_.bias.cwiseAbs().maxCoeff(), mass_scale * 1.0);
  const Vec2 bias_c = c.coriolis_torque + c.gravity;
  const double worst = std::max({(b_.mass - a_.mass).cwiseAbs().maxCoeff() / mass_scale,
                                 (Mat2(c.mass) - Mat2(a_.mass)).cwiseAbs().maxCoeff() / mass_scale,
                                 (b_.bias - a_.bias).cwiseAbs().maxCoeff() / bias_scale,
                                 (bias_c - Vec2(a_.bias)).cwiseAbs().maxCoeff() / bias_scale});
  return worst;
}

}  // namespace fivebar::model
