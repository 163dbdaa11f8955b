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
    r.dq = Vec4::Zero();
    r.u = r.lambda = r.phi = r.dphi = Vec2::Zero();  // a DAE's row, sized as the five-bar's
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
  EXPECT_EQ(m.energy_balance_dae, 0.0);
  EXPECT_EQ(m.energy_balance_ode, 0.0);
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

TEST(Metrics, TheEnergyReferenceIsTheRobotsOwnScale) {
  // Table I by hand: links 1, 2 with m = 0.195 kg, links 3, 4 with
  // m = 0.2538 kg, all a = 0.46 m; sum m a (g0 + a / 2) with g0 = 9.81
  const double ma = 2.0 * 0.195 * 0.46 + 2.0 * 0.2538 * 0.46;
  EXPECT_NEAR(energy_reference(model::Parameters{}), ma * (9.81 + 0.5 * 0.46), 1e-14);
  // without gravity the kinetic part is left, not zero
  model::Parameters zero_g;
  zero_g.gravity = 0.0;
  EXPECT_NEAR(energy_reference(zero_g), ma * 0.23, 1e-14);
}

TEST(Metrics, AnEnergyLeakIsSeenPerPlantAndTheWorkBalancesIt) {
  const Scenario s = at_rest();
  const double e_ref = energy_reference(s.robot);
  const std::vector<Row> base = rows_at_rest(s, 20);
  // the DAE loses d = 1e-3 / 19 J in every interval with no work done: a leak
  const double d = 1e-3 / 19.0;
  std::vector<Row> leak = base;
  for (std::size_t k = 0; k < leak.size(); ++k) leak[k].energy -= d * static_cast<double>(k);
  Metrics m = fold(s, leak, base);
  EXPECT_NEAR(m.energy_balance_residual_dae, 1e-3, 1e-15);
  EXPECT_EQ(m.energy_balance_residual_ode, 0.0);
  // per interval: d / (E_ref + |E_k - E_0| + |dE| + |dW|), largest in the first (|E_1 - E_0| = d)
  EXPECT_NEAR(m.energy_balance_dae, d / (e_ref + d + d), 1e-16);
  EXPECT_EQ(m.energy_balance_ode, 0.0);
  // the same energy change with the motors' work equal to it balances
  std::vector<Row> worked = leak;
  for (std::size_t k = 0; k < worked.size(); ++k) worked[k].work = worked[k].energy - worked[0].energy;
  m = fold(s, worked, leak);
  EXPECT_NEAR(m.energy_balance_dae, 0.0, 1e-16);
  EXPECT_NEAR(m.energy_balance_ode, d / (e_ref + 2.0 * d), 1e-16);
}

TEST(Metrics, AnEnergyTransientDoesNotHideALeakElsewhere) {
  // Row 2 takes in 3000 J of motor work and row 3 gives it back (the
  // L = 800 start in miniature), exactly balanced; the ODE also leaks
  // 1e-6 J in interval 15 alone. The transient's intervals carry their own
  // scale; the leak is judged against E_ref + |E - E0| + 1e-6 J only.
  const Scenario s = at_rest();
  const double e_ref = energy_reference(s.robot);
  std::vector<Row> rows = rows_at_rest(s, 20);
  rows[2].energy += 3000.0, rows[2].work = 3000.0;
  for (std::size_t k = 3; k < rows.size(); ++k) rows[k].work = 0.0;
  std::vector<Row> ode = rows;
  for (std::size_t k = 15; k < ode.size(); ++k) ode[k].energy -= 1e-6;
  const Metrics m = fold(s, rows, ode);
  EXPECT_NEAR(m.energy_balance_dae, 0.0, 1e-16);
  // 1e-16: dE of energies near 2.5 J carries ~2.5 x 2.2e-16 J of round-off, over a ~4 J scale
  EXPECT_NEAR(m.energy_balance_ode, 1e-6 / (e_ref + 1e-6 + 1e-6), 1e-16);
  // 2.4e-7, above the ODE's default limit at rtol 1e-9 (1e-7); against the
  // whole run's max |W| = 3000 J it would have read 3e-10
  EXPECT_GT(m.energy_balance_ode, 1e-7);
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
