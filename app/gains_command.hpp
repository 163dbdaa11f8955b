#pragma once
/// `fivebar gains`: the gain design of the paper's compensator.

#include <iosfwd>

#include <nlohmann/json_fwd.hpp>

#include "controller/gain_design.hpp"

namespace fivebar::app {

/// The design as JSON (every field of GainDesign).
nlohmann::json gain_design_to_json(const controller::GainDesign& d);

/// The design as a readable table.
void print_gain_table(std::ostream& os, const controller::GainDesign& d);

}  // namespace fivebar::app
