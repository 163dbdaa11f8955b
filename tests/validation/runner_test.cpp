#include "validation/runner.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "validation/output.hpp"

#ifndef FIVEBAR_SCENARIO_DIR
#error "FIVEBAR_SCENARIO_DIR must point to scenarios/"
#endif

namespace fivebar::validation {
namespace {

Scenario shipped(const std::string& name) { return parse_scenario_file(std::string(FIVEBAR_SCENARIO_DIR) + "/" + name); }

TEST(Runner, PaperScenariosPassTheirChecks) {
  for (const char* file : {"paper-fig3.yaml", "paper-fig4.yaml"}) {
    const Result r = run_scenario(shipped(file));
    std::printf("%s: verdict %s, drift %.2e m, disagreement %.2e rad, settles %.3f / %.3f s\n", file, r.verdict.c_str(),
                r.metrics.max_constraint_drift_position, r.metrics.max_model_disagreement_q,
                r.metrics.settling_time_dae.value_or(-1), r.metrics.settling_time_ode.value_or(-1));
    EXPECT_EQ(r.verdict, "pass") << ::testing::PrintToString(r.failed_checks);
    EXPECT_TRUE(r.complete);
    ASSERT_TRUE(r.metrics.settling_time_dae.has_value());
    EXPECT_LT(*r.metrics.settling_time_dae, 0.1);
    ASSERT_TRUE(r.metrics.assumption1_holds.has_value());
    EXPECT_FALSE(*r.metrics.assumption1_holds);  // the move's velocities exceed k_v (docs/controller.md)
    EXPECT_EQ(r.dae.rows.size(), 1001u);
    EXPECT_EQ(r.ode.rows.size(), 1001u);
  }
}

TEST(Runner, PeaksIncludeTheSolverStepsBetweenOutputTimes) {
  // The L = 800 move peaks inside its first millisecond. On a 10 ms output
  // grid the rows miss that; the plants' step peaks must not. The
  // independent route: the same run on a 20 us grid, whose rows resolve the
  // transient (the peak is smooth there, so the finer rows bound it to a
  // few per cent; the tolerance, 5 %, is that sampling, not a solver one).
  auto rows_peak = [](const PlantRun& p) {
    double v = 0;
    for (const Row& r : p.rows) v = std::max(v, r.dq.head<2>().norm());
    return v;
  };
  Scenario s = builtin_paper_fig3();
  s.t_end = 0.02;
  RunOptions o;
  o.replay = false;
  s.output_dt = 2e-5;
  const Result fine = run_scenario(s, o);
  s.output_dt = 1e-2;
  const Result coarse = run_scenario(s, o);
  const double truth = rows_peak(fine.dae);
  std::printf("peak ||dq||: 20 us rows %.1f, 10 ms rows %.1f, 10 ms run's DAE steps %.1f, ODE steps %.1f rad/s\n", truth,
              rows_peak(coarse.dae), coarse.dae.step_peaks.velocity, coarse.ode.step_peaks.velocity);
  EXPECT_LT(rows_peak(coarse.dae), 0.5 * truth);  // the coarse grid alone misses the peak
  EXPECT_NEAR(coarse.dae.step_peaks.velocity, truth, 0.05 * truth);
  EXPECT_NEAR(coarse.ode.step_peaks.velocity, truth, 0.05 * truth);
  EXPECT_NEAR(coarse.metrics.peak_velocity, truth, 0.05 * truth);
  EXPECT_GE(fine.metrics.peak_velocity, truth);
  // the torque is read on the rows; it peaks at t = 0, which every grid sees
  EXPECT_DOUBLE_EQ(coarse.metrics.peak_torque, fine.metrics.peak_torque);
}

TEST(Runner, AWrongInertiaInTheOdeModelFailsTheDisagreementCheck) {
  // A test-only broken ODE model: link 3's inertia 20 % too large.
  Scenario s = shipped("pd-gravity.yaml");
  s.t_end = 1.0;
  RunOptions o;
  model::Parameters wrong = s.robot;
  wrong.links[2].inertia *= 1.2;
  o.ode_robot = wrong;
  const Result good = run_scenario(s);
  const Result bad = run_scenario(s, o);
  std::printf("max_model_disagreement_q: right model %.2e rad, wrong inertia %.2e rad (threshold %.1e)\n",
              good.metrics.max_model_disagreement_q, bad.metrics.max_model_disagreement_q, s.checks.max_model_disagreement);
  EXPECT_EQ(good.verdict, "pass");
  EXPECT_EQ(bad.verdict, "fail");
  EXPECT_GT(bad.metrics.max_model_disagreement_q, s.checks.max_model_disagreement);
  EXPECT_THAT(bad.failed_checks, ::testing::Contains(::testing::HasSubstr("max_model_disagreement_q")));
}

TEST(Runner, PlainIndex1OverALongRunFailsTheDriftCheck) {
  Scenario s = shipped("pd-gravity.yaml");
  s.dae.formulation = dae::Formulation::index1;  // no Baumgarte terms
  const Result r = run_scenario(s);
  std::printf("index1, 3 s PD move: max |phi| %.2e m (threshold %.1e)\n", r.metrics.max_constraint_drift_position,
              s.checks.max_constraint_drift);
  EXPECT_EQ(r.verdict, "fail");
  EXPECT_THAT(r.failed_checks, ::testing::Contains(::testing::HasSubstr("max_constraint_drift")));
}

TEST(Runner, AnAbortedRunKeepsWhatItComputed) {
  const Result r = run_scenario(shipped("paper-fig3-saturated.yaml"));
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.verdict, "aborted");
  EXPECT_EQ(r.dae.status, "singular");
  EXPECT_GT(r.dae.rows.size(), 500u);  // 0.56 s of 1 ms rows
  EXPECT_NEAR(r.dae.t_reached, 0.5604, 2e-3);
  const nlohmann::json j = make_summary(r);
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_EQ(j["solver"]["dae"]["status"], "singular");
}

TEST(Runner, SampledScenarioPasses) {
  const Result r = run_scenario(shipped("sampled-1khz.yaml"));
  EXPECT_EQ(r.verdict, "pass") << ::testing::PrintToString(r.failed_checks);
  EXPECT_EQ(r.state_names.size(), 4u);  // the observer, through the sampler
  EXPECT_EQ(r.dae.rows.back().xi.size(), 4u);
}

TEST(Output, WritesTheThreeFilesAndRefusesToOverwrite) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fivebar_output_test";
  std::filesystem::remove_all(dir);
  Scenario s = shipped("free-fall.yaml");
  s.t_end = 0.01;
  const Result r = run_scenario(s);
  write_outputs(r, dir, false);
  for (const char* f : {"summary.json", "dae.csv", "ode.csv"}) EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json.tmp"));
  std::ifstream dae_csv(dir / "dae.csv");
  std::string header;
  std::getline(dae_csv, header);
  EXPECT_EQ(header, "t,q1,q2,q3,q4,dq1,dq2,dq3,dq4,u1,u2,lambda1,lambda2,phi1,phi2,dphi1,dphi2,energy,work");
  std::ifstream ode_csv(dir / "ode.csv");
  std::getline(ode_csv, header);
  EXPECT_EQ(header, "t,q1,q2,q3,q4,dq1,dq2,dq3,dq4,u1,u2,energy,work");
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  for (const char* k : {"max_constraint_drift_position", "max_constraint_drift_velocity", "max_model_disagreement_q",
                        "max_model_disagreement_dq", "max_torque_disagreement", "energy_balance_residual_dae",
                        "energy_balance_residual_ode", "settling_time_dae", "settling_time_ode", "peak_torque",
                        "peak_velocity", "min_singularity_margin"}) {
    EXPECT_TRUE(j["metrics"].contains(k)) << k;
  }
  for (const char* k : {"steps", "residual_evals", "jacobian_evals", "wall_time_s"}) EXPECT_TRUE(j["solver"]["dae"].contains(k)) << k;
  EXPECT_TRUE(j["solver"]["ode"].contains("rhs_evals"));
  EXPECT_THROW(write_outputs(r, dir, false), OutputExistsError);
  EXPECT_NO_THROW(write_outputs(r, dir, true));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fivebar::validation

#include "validation/testing/matchers.hpp"

namespace fivebar::validation {
namespace {

using testing::ConstraintDriftBelow;
using testing::ModelsAgreeWithin;
using testing::Passes;
using testing::SettlesWithin;

TEST(Matchers, ReadTheResultAndExplainAMismatch) {
  const Result r = run_scenario(shipped("pd-gravity.yaml"));
  EXPECT_THAT(r, Passes());
  EXPECT_THAT(r, ModelsAgreeWithin(1e-6));
  EXPECT_THAT(r, ConstraintDriftBelow(1e-7));
  EXPECT_THAT(r, SettlesWithin(2.0));
  EXPECT_THAT(r, ::testing::Not(ModelsAgreeWithin(1e-12)));
  EXPECT_THAT(r, ::testing::Not(SettlesWithin(0.1)));
  const std::string why = ::testing::DescribeMatcher<Result>(ModelsAgreeWithin(1e-12));
  EXPECT_THAT(why, ::testing::HasSubstr("agree within"));
  ::testing::StringMatchResultListener listener;
  EXPECT_FALSE(::testing::ExplainMatchResult(ModelsAgreeWithin(1e-12), r, &listener));
  EXPECT_THAT(listener.str(), ::testing::HasSubstr("max_model_disagreement_q = "));
}

TEST(Runner, ReplayOfASampledRunIsExactUpToTheIntegrator) {
  // Sampled at the output period, the DAE's torque history is exact
  // (zero-order hold), so the open-loop replay differs from the DAE run only
  // by integration error amplified by the open-loop mechanism: measured
  // 3.6e-5 rad against 2.3e-7 closed loop; the bound leaves a factor ~3.
  const Result r = run_scenario(shipped("sampled-1khz.yaml"));
  ASSERT_TRUE(r.metrics.replay_disagreement_q.has_value());
  std::printf("replay disagreement, sampled 1 kHz: %.2e rad (closed loop %.2e rad)\n", *r.metrics.replay_disagreement_q,
              r.metrics.max_model_disagreement_q);
  EXPECT_EQ(r.metrics.replay_status, "complete");
  EXPECT_LT(*r.metrics.replay_disagreement_q, 1e-4);
}

}  // namespace
}  // namespace fivebar::validation
