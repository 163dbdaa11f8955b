/// The metrics on synthetic rows: each fault is put into one component of
/// one quantity, and the metric must see it at its known size. The values
/// are exact (no integration), so the comparisons are to round-off.

#include "validation/metrics.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace fivebar::validation {
namespace {

Scenario at_rest() {
  Scenario s;
  s.controller.type = "none";
  s.q0 = Vec2(1.5, 1.7);
  s.target = s.q0;
  s.checks.settle_tolerance = 1e-3;
  return s;
}

/// n rows 10 ms apart at q0, all quantities consistent and at rest.
std::vector<Row> rows_at_rest(const Scenario& s, int n) {
  std::vector<Row> rows(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    Row& r = rows[static_cast<std::size_t>(k)];
    r.t = 0.01 * k;
    r.q = Vec4(s.q0(0), s.q0(1), 0.3, -0.2);
    r.energy = 2.5;
    r.margin = 0.7;
  }
  return rows;
}

/// Folds the rows of both plants in lockstep and finishes.
Metrics fold(const Scenario& s, const std::vector<Row>& dae, const std::vector<Row>& ode) {
  MetricsFold f(s);
  PlantRun d, o;
  d.plant = "dae", o.plant = "ode";
  for (std::size_t k = 0; k < dae.size(); ++k) {
    f.add_dae(dae[k]);
    f.add_ode(ode[k]);
    f.add_pair(dae[k], ode[k]);
    d.last_q = dae[k].q, o.last_q = ode[k].q;
    ++d.row_count, ++o.row_count;
  }
  return f.finish(d, o, true);
}

TEST(Metrics, ConsistentRowsAtRestGiveZeros) {
  const Scenario s = at_rest();
  const std::vector<Row> rows = rows_at_rest(s, 20);
  const Metrics m = fold(s, rows, rows);
  EXPECT_EQ(m.max_constraint_drift_position, 0.0);
  EXPECT_EQ(m.max_constraint_drift_velocity, 0.0);
  EXPECT_EQ(m.max_model_disagreement_q, 0.0);
  EXPECT_EQ(m.energy_balance_residual_dae, 0.0);
  EXPECT_EQ(m.energy_balance_residual_ode, 0.0);
  EXPECT_EQ(m.energy_scale, 1.0);  // the 1 J floor
  ASSERT_TRUE(m.settling_time_dae.has_value());
  EXPECT_EQ(*m.settling_time_dae, 0.0);
  EXPECT_EQ(*m.final_error, 0.0);
  EXPECT_DOUBLE_EQ(m.min_singularity_margin, 0.7);
}

TEST(Metrics, EachMetricReadsEveryComponent) {
  const Scenario s = at_rest();
  const std::vector<Row> base = rows_at_rest(s, 20);
  // drift in either closure component alone, at row 7
  for (int i = 0; i < 2; ++i) {
    std::vector<Row> dae = base;
    dae[7].phi(i) = 3e-6;
    dae[9].dphi(i) = -4e-5;
    const Metrics m = fold(s, dae, base);
    EXPECT_DOUBLE_EQ(m.max_constraint_drift_position, 3e-6) << "phi" << i + 1;
    EXPECT_DOUBLE_EQ(m.max_constraint_drift_velocity, 4e-5) << "dphi" << i + 1;
  }
  // both components: the norm, not the larger one
  {
    std::vector<Row> dae = base;
    dae[3].phi = Vec2(3e-6, 4e-6);
    EXPECT_DOUBLE_EQ(fold(s, dae, base).max_constraint_drift_position, 5e-6);
  }
  // a disagreement in one coordinate alone, q1..q4 and dq1..dq4 and u1, u2
  for (int i = 0; i < 4; ++i) {
    std::vector<Row> ode = base;
    ode[11].q(i) += 2e-4;
    ode[12].dq(i) -= 3e-3;
    if (i < 2) {
      ode[13].u(i) += 0.5;
    }
    const Metrics m = fold(s, base, ode);
    EXPECT_NEAR(m.max_model_disagreement_q, 2e-4, 1e-15) << "q" << i + 1;
    EXPECT_NEAR(m.max_model_disagreement_dq, 3e-3, 1e-15) << "dq" << i + 1;
    if (i < 2) {
      EXPECT_DOUBLE_EQ(m.max_torque_disagreement, 0.5) << "u" << i + 1;
    }
  }
  // angles that differ by a whole turn agree
  {
    std::vector<Row> ode = base;
    ode[5].q(3) += 2.0 * std::numbers::pi;
    EXPECT_NEAR(fold(s, base, ode).max_model_disagreement_q, 0.0, 1e-15);
  }
  // peaks in one joint alone
  for (int i = 0; i < 2; ++i) {
    std::vector<Row> dae = base;
    dae[4].u(i) = -7.5;
    dae[6].dq(i) = 12.0;
    const Metrics m = fold(s, dae, base);
    EXPECT_DOUBLE_EQ(m.peak_torque, 7.5) << "u" << i + 1;
    EXPECT_DOUBLE_EQ(m.peak_velocity, 12.0) << "dq" << i + 1;
  }
  // the smallest margin of either plant
  {
    std::vector<Row> ode = base;
    ode[15].margin = 0.02;
    EXPECT_DOUBLE_EQ(fold(s, base, ode).min_singularity_margin, 0.02);
  }
}

TEST(Metrics, AnEnergyLeakIsSeenPerPlantAndTheWorkBalancesIt) {
  const Scenario s = at_rest();
  const std::vector<Row> base = rows_at_rest(s, 20);
  // the DAE loses 1e-3 J over the run with no work done: a leak
  std::vector<Row> leak = base;
  for (std::size_t k = 0; k < leak.size(); ++k) leak[k].energy -= 1e-3 * static_cast<double>(k) / 19.0;
  Metrics m = fold(s, leak, base);
  EXPECT_NEAR(m.energy_balance_residual_dae, 1e-3, 1e-15);
  EXPECT_EQ(m.energy_balance_residual_ode, 0.0);
  // the same energy change with the motors' work equal to it balances
  std::vector<Row> worked = leak;
  for (std::size_t k = 0; k < worked.size(); ++k) worked[k].work = worked[k].energy - worked[0].energy;
  m = fold(s, worked, leak);
  EXPECT_NEAR(m.energy_balance_residual_dae, 0.0, 1e-15);
  EXPECT_NEAR(m.energy_balance_residual_ode, 1e-3, 1e-15);
  // the scale: max(1 J, |E - E0|, |W|) over both plants
  std::vector<Row> big = base;
  big[10].work = 40.0;
  big[10].energy += 40.0;
  EXPECT_DOUBLE_EQ(fold(s, big, base).energy_scale, 40.0);
}

TEST(Metrics, SettlingIsTheStartOfTheLastStayWithinTheTolerance) {
  const Scenario s = at_rest();
  std::vector<Row> rows = rows_at_rest(s, 30);
  // off target by 2e-3 rad in q2 until row 9, back in by row 10, out again at row 14 for one row
  for (int k = 0; k < 10; ++k) rows[static_cast<std::size_t>(k)].q(1) += 2e-3;
  rows[14].q(1) -= 1.5e-3;
  const Metrics m = fold(s, rows, rows);
  ASSERT_TRUE(m.settling_time_dae.has_value());
  EXPECT_DOUBLE_EQ(*m.settling_time_dae, rows[15].t);
  // the final error is read on the last row, in either actuated joint
  rows.back().q(0) += 6e-3;
  EXPECT_NEAR(*fold(s, rows, rows).final_error, 6e-3, 1e-15);
  EXPECT_FALSE(fold(s, rows, rows).settling_time_dae.has_value());  // out at the end: never settled
}

}  // namespace
}  // namespace fivebar::validation
