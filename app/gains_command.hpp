#pragma once
/// `fivebar gains`: the gain design of the paper's compensator.

#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "controller/gain_design.hpp"

namespace fivebar::app {

/// Where k_phi was sampled, for the JSON and the table.
struct KPhiSampling {
  nlohmann::json json;  ///< "k_phi_sampling"
  std::string text;     ///< the table's "sampled over ..." line, without the counts
};

/// The five-bar's sampling (GainDesign::box).
KPhiSampling five_bar_sampling(const controller::GainDesign& d);

/// The design as JSON (every field of GainDesign), with the sampling given
/// or the five-bar's.
nlohmann::json gain_design_to_json(const controller::GainDesign& d, const KPhiSampling* sampling = nullptr);

/// The design as a readable table, with the sampling given or the five-bar's.
void print_gain_table(std::ostream& os, const controller::GainDesign& d, const KPhiSampling* sampling = nullptr);

/// `fivebar gains --mechanism FILE`: the design with k_phi estimated on a
/// fully actuated mechanism (controller::design_mechanism_gains).
struct MechanismGainsArgs {
  std::string file;
  std::vector<double> box_min, box_max;  ///< per independent coordinate [deg, or m]; empty: 10 deg (1 cm) about the configuration
  int grid = 21;
  int directions = 72;
  controller::OutputFeedbackGains gains;
  double velocity_bound = 0.0;  ///< 0: use c1
  bool as_json = false;
};

/// Prints the design (table or JSON) to out; returns the exit code.
int run_mechanism_gains(const MechanismGainsArgs& args, std::ostream& out);

/// `fivebar gains SCENARIO` for a scenario on a linkage: the design for its
/// mechanism (assembled at the scenario's start) with its output_feedback
/// gains, over the default box about that start.
int run_linkage_scenario_gains(const std::string& path, bool as_json, std::ostream& out);

}  // namespace fivebar::app
