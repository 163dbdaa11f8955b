// Smoke test of the work-precision study: one scenario, one tolerance, one
// repeat. Checks the CSV's columns and that every numeric cell is finite,
// and the one physical fact the study must get right: ggl holds the
// closure at the constraint tolerance while plain index1 does not do better.
// No timing is asserted.

#include <cmath>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "bench/work_precision.hpp"

namespace fivebar::bench {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string c;
  while (std::getline(in, c, ',')) cells.push_back(c);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

TEST(WorkPrecision, OneScenarioOneTolerance) {
  StudyOptions o;
  o.scenario_dir = FIVEBAR_SCENARIO_DIR;
  o.scenarios = {"free_fall"};
  o.rtols = {1e-6};
  o.repeats = 1;
  const Study study = run_study(o);
  ASSERT_EQ(study.rows.size(), all_configs().size());
  ASSERT_EQ(study.references.size(), 1U);
  // the reference's own accuracy: ggl against rosenbrock4, both at 1e-12
  ASSERT_TRUE(study.references[0].cross_check.has_value());
  EXPECT_LT(*study.references[0].cross_check, 1e-7);

  std::stringstream csv(study_csv(study));
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(split(line), study_columns());
  EXPECT_THAT(study_columns(), ::testing::IsSupersetOf({"error_q_max", "wall_ms_per_sim_s", "steps", "rhs_evals",
                                                        "jacobian_evals", "peak_drift_position"}));
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> cells = split(line);
    ASSERT_EQ(cells.size(), study_columns().size()) << line;
    EXPECT_EQ(cells[5], "complete") << line;
    for (std::size_t i = 3; i < cells.size(); ++i) {
      if (i == 5) continue;  // status
      ASSERT_FALSE(cells[i].empty()) << study_columns()[i] << " in " << line;
      const double v = std::stod(cells[i]);
      EXPECT_TRUE(std::isfinite(v)) << study_columns()[i] << " in " << line;
      EXPECT_GE(v, 0.0) << study_columns()[i] << " in " << line;
    }
    ++rows;
  }
  EXPECT_EQ(rows, static_cast<int>(all_configs().size()));

  // every configuration at rtol 1e-6 lands within 1e-3 rad of the reference
  // over the 0.5 s fall (a loose bound: the error is of order rtol times the
  // growth of perturbations along the fall), and ggl's closure holds far
  // better than index1's, which only controls the acceleration level
  double ggl_drift = 0, index1_drift = 0;
  for (const StudyRow& r : study.rows) {
    ASSERT_TRUE(r.error.has_value()) << r.config.name;
    EXPECT_LT(*r.error, 1e-3) << r.config.name;
    if (r.config.name == "dae-ggl") ggl_drift = r.m.peak_drift_position;
    if (r.config.name == "dae-index1") index1_drift = r.m.peak_drift_position;
  }
  EXPECT_LT(ggl_drift, index1_drift);
}

TEST(WorkPrecision, UnknownScenarioIsRefusedByName) {
  EXPECT_THROW(study_scenario("moonwalk", FIVEBAR_SCENARIO_DIR), std::invalid_argument);
}

}  // namespace
}  // namespace fivebar::bench
