#pragma once
/// `fivebar model`: prints the model terms at one configuration.

#include <iosfwd>

#include <nlohmann/json_fwd.hpp>

#include "model/parameters.hpp"
#include "model/types.hpp"

namespace fivebar::app {

/// The model terms at one (q, dq), as `fivebar model` reports them.
/// Throws AssemblyError / SingularityError for a configuration the robot cannot take.
nlohmann::json calc_model_report(const model::Parameters& p, const Vec2& q, const Vec2& dq);

/// Human-readable table of a report made by calc_model_report.
void print_model_table(std::ostream& os, const nlohmann::json& report);

}  // namespace fivebar::app
