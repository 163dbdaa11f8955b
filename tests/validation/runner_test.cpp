#include "validation/runner.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "controller/baselines.hpp"
#include "validation/output.hpp"
#include "validation/testing/matchers.hpp"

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
              good.metrics.max_model_disagreement_q, bad.metrics.max_model_disagreement_q, limits_in_force(s).max_model_disagreement);
  // the simulation verdict: this 1 s cut of the move ends before the PD
  // requirements can hold, which is the controller verdict's business
  EXPECT_EQ(good.simulation_verdict, "pass");
  EXPECT_EQ(bad.simulation_verdict, "fail");
  EXPECT_GT(bad.metrics.max_model_disagreement_q, limits_in_force(s).max_model_disagreement);
  EXPECT_THAT(bad.failed_checks, ::testing::Contains(::testing::Field(&Check::name, "max_model_disagreement_q")));
}

TEST(Runner, PlainIndex1OverALongRunFailsTheDriftCheck) {
  Scenario s = shipped("pd-gravity.yaml");
  s.dae.formulation = dae::Formulation::index1;  // no Baumgarte terms
  const Result r = run_scenario(s);
  std::printf("index1, 3 s PD move: max |phi| %.2e m (threshold %.1e)\n", r.metrics.max_constraint_drift_position,
              limits_in_force(s).max_constraint_drift);
  EXPECT_EQ(r.verdict, "fail");
  EXPECT_THAT(r.failed_checks, ::testing::Contains(::testing::Field(&Check::name, ::testing::StartsWith("max_constraint_drift"))));
}

TEST(Runner, AStoppedRunIsJudgedOnWhatItComputed) {
  // the saturated compensator drives the linkage into the singularity: the
  // simulation checks hold up to the stop, the paper's motion claim fails
  const Result r = run_scenario(shipped("paper-fig3-saturated.yaml"));
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.verdict, "fail");
  EXPECT_EQ(r.simulation_verdict, "pass");
  EXPECT_EQ(r.controller_verdict, "fail");
  ASSERT_TRUE(r.stop.has_value());
  EXPECT_EQ(r.stop->cls, "singular");
  EXPECT_NEAR(r.stop->t, 0.5604, 2e-3);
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
  // the plants restart at each of the 1000 samples: their counters cover the
  // whole run (IDA's own start from zero at each restart), so at least one
  // step per sample period
  EXPECT_GE(r.dae.stats.steps, 1000);
  EXPECT_GE(r.ode.stats.steps, 1000);
  EXPECT_GT(r.dae.stats.rhs_evals, r.dae.stats.steps);
}

TEST(Runner, AScenarioWithoutAStepperRunsAutoAndSaysWhatItChose) {
  // pd-gravity names no ODE stepper: auto, whose rule picks dopri5 for the
  // PD loop (pole ~46 1/s); the files say what was asked and what ran
  const Result r = run_scenario(shipped("pd-gravity.yaml"));
  EXPECT_EQ(r.scenario.ode.stepper, ode::Stepper::automatic);
  EXPECT_EQ(r.ode.method, "dopri5");
  EXPECT_THAT(r.ode.method_choice, ::testing::StartsWith("auto: at the start, fastest linearised pole"));
  const nlohmann::json j = make_summary(r);
  EXPECT_EQ(j["scenario"]["simulation"]["ode"]["stepper"], "auto");
  EXPECT_EQ(j["scenario"]["simulation"]["ode"]["jacobian"], "analytic");
  // the Newton coefficient in force, from the rule when the file names none
  // (ggl at the default rtol 1e-8: 0.02, docs/dae.md)
  ASSERT_EQ(r.scenario.dae.formulation, dae::Formulation::ggl);
  ASSERT_DOUBLE_EQ(r.scenario.dae.rtol, 1e-8);
  EXPECT_DOUBLE_EQ(j["scenario"]["simulation"]["dae"]["newton_coefficient"].get<double>(), 0.02);
  EXPECT_EQ(j["solver"]["ode"]["method"], "dopri5");
  EXPECT_THAT(j["solver"]["ode"]["method_choice"].get<std::string>(), ::testing::HasSubstr(": dopri5"));
  // a stepper named in the file runs as named, with no choice recorded
  const Result named = run_scenario(shipped("paper-fig4.yaml"));
  EXPECT_EQ(named.ode.method, "rosenbrock4");
  EXPECT_TRUE(named.ode.method_choice.empty());
  EXPECT_FALSE(make_summary(named)["solver"]["ode"].contains("method_choice"));
}

/// Zero torque until t_bad, then a NaN torque: a controller that breaks mid-run.
class NanAfter final : public controller::Controller {
 public:
  explicit NanAfter(double t_bad) : t_bad_(t_bad) {}
  std::string name() const override { return "nan-after"; }
  Vec2 torque(double t, std::span<const double>, const controller::Measurement&) const override {
    return t > t_bad_ ? Vec2::Constant(std::numeric_limits<double>::quiet_NaN()) : Vec2::Zero();
  }
  std::unique_ptr<controller::Controller> clone() const override { return std::make_unique<NanAfter>(*this); }

 private:
  double t_bad_;
};

bool all_finite(const std::vector<Row>& rows) {
  return std::all_of(rows.begin(), rows.end(), [](const Row& r) {
    return r.q.allFinite() && r.dq.allFinite() && r.u.allFinite() && std::isfinite(r.energy) && std::isfinite(r.work);
  });
}

TEST(Runner, ANonFiniteTorqueStopsBothPlantsAsDivergedKeepingTheFiniteRows) {
  Scenario s = shipped("free-fall.yaml");
  s.t_end = 0.2;
  const Result r = run_scenario(s, NanAfter(0.0505));
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.verdict, "aborted");
  // the first plant to meet the NaN (the ODE's step may look past an output
  // time) stops as diverged; the other stops with it in lockstep
  const bool dae_first = r.dae.status == "diverged";
  const PlantRun& first = dae_first ? r.dae : r.ode;
  EXPECT_EQ(first.status, "diverged");
  EXPECT_THAT(first.reason, ::testing::HasSubstr("torque (nan, nan) N m is not finite"));
  EXPECT_THAT((dae_first ? r.ode : r.dae).status, ::testing::AnyOf("diverged", "partner_stopped"));
  for (const PlantRun* p : {&r.dae, &r.ode}) {
    EXPECT_TRUE(all_finite(p->rows)) << p->plant;
    // rows up to an output time before the fault, and none after it
    ASSERT_FALSE(p->rows.empty());
    EXPECT_LE(p->rows.back().t, 0.0505) << p->plant;
    EXPECT_GE(p->rows.back().t, 0.040) << p->plant;
    EXPECT_EQ(p->row_count, static_cast<long>(p->rows.size()));
  }
}

/// Zero torque until t_bad, then a ControllerError (what a Python
/// controller's exception becomes).
class ThrowsAfter final : public controller::Controller {
 public:
  explicit ThrowsAfter(double t_bad) : t_bad_(t_bad) {}
  std::string name() const override { return "throws-after"; }
  Vec2 torque(double t, std::span<const double>, const controller::Measurement&) const override {
    if (t > t_bad_) throw controller::ControllerError("the user's law failed at t = " + std::to_string(t));
    return Vec2::Zero();
  }
  std::unique_ptr<controller::Controller> clone() const override { return std::make_unique<ThrowsAfter>(*this); }

 private:
  double t_bad_;
};

TEST(Runner, AControllerErrorReachesTheCallerFromEitherPlantUnretried) {
  Scenario s = shipped("free-fall.yaml");
  s.t_end = 0.2;
  for (const Plants plants : {Plants::dae_only, Plants::ode_only, Plants::both}) {
    RunOptions o;
    o.plants = plants;
    o.replay = false;
    EXPECT_THROW(
        {
          try {
            run_scenario(s, ThrowsAfter(0.05), o);
          } catch (const controller::ControllerError& e) {
            EXPECT_THAT(e.what(), ::testing::HasSubstr("the user's law failed at t = 0.05"));
            throw;
          }
        },
        controller::ControllerError);
  }
}

TEST(Runner, ANonFiniteStartIsDivergedAtTimeZeroWithNoRow) {
  Scenario s = shipped("free-fall.yaml");
  s.dq0 = Vec2(1e300, 0.0);  // finite, but its kinetic energy is not
  const Result r = run_scenario(s);
  EXPECT_EQ(r.dae.status, "diverged");
  EXPECT_THAT(r.dae.reason, ::testing::HasSubstr("is not finite at t = 0"));
  EXPECT_EQ(r.dae.row_count, 0);
  EXPECT_EQ(r.verdict, "aborted");
  EXPECT_NO_THROW(make_summary(r).dump());
}

TEST(Runner, TheWholeRunStepBudgetIsACleanStop) {
  Scenario s = shipped("pd-gravity.yaml");
  s.max_steps = 40;  // the move takes several hundred steps
  const Result r = run_scenario(s);
  // the DAE, first in lockstep, runs out first; the ODE stops with it
  EXPECT_EQ(r.dae.status, "step_limit");
  EXPECT_THAT(r.dae.reason, ::testing::HasSubstr("more than max_steps = 40 accepted steps"));
  EXPECT_EQ(r.dae.stats.steps, 41);
  EXPECT_GT(r.dae.rows.size(), 1u);
  EXPECT_THAT(r.ode.status, ::testing::AnyOf("step_limit", "partner_stopped"));
  EXPECT_EQ(r.verdict, "aborted");
  s.max_steps = 10'000;
  EXPECT_EQ(run_scenario(s).verdict, "pass");
}

TEST(Runner, ATimeoutAndAnInterruptStopAtTheNextStep) {
  Scenario s = shipped("pd-gravity.yaml");
  RunOptions o;
  o.timeout_s = 0.0;
  const Result late = run_scenario(s, o);
  EXPECT_EQ(late.dae.status, "timeout");
  EXPECT_LT(late.dae.t_reached, 0.1);
  // an interrupt raised while the run goes (as a signal handler would)
  std::atomic<bool> flag{false};
  RunOptions i;
  i.interrupt = &flag;
  i.on_row = [&](const PlantRun&, const Row& row) {
    if (row.t >= 0.1) flag = true;
  };
  const Result stopped = run_scenario(s, i);
  for (const PlantRun* p : {&stopped.dae, &stopped.ode}) {
    EXPECT_EQ(p->status, "interrupted") << p->plant;
    EXPECT_GE(p->t_reached, 0.1);
    EXPECT_LT(p->t_reached, 0.2);  // at the next step, not at t_end = 3 s
  }
  EXPECT_FALSE(stopped.complete);
}

TEST(Runner, AnInterruptSeenInsideOnePlantsStepStopsItsPartnerAsInterrupted) {
  // The paper's L = 800 start takes tens of ODE steps per output interval:
  // an interrupt raised at the DAE's row reaches the ODE plant inside its
  // next step. The cause is the run's, so the DAE, which saw no step of its
  // own after it, is interrupted too, not "partner_stopped".
  Scenario s = shipped("paper-fig3.yaml");
  s.t_end = 0.01;
  std::atomic<bool> flag{false};
  RunOptions o;
  o.interrupt = &flag;
  o.on_row = [&](const PlantRun& p, const Row& row) {
    if (p.plant == "dae" && row.t >= 0.002) flag = true;
  };
  const Result r = run_scenario(s, o);
  EXPECT_EQ(r.ode.status, "interrupted");
  EXPECT_LT(r.ode.t_reached, 0.002);  // inside its step toward the DAE's row
  EXPECT_EQ(r.dae.status, "interrupted") << r.dae.reason;
  EXPECT_FALSE(r.complete);
}

TEST(Runner, MetricsFoldedOnTheFlyEqualThoseOfTheKeptRows) {
  // The rows are streamed (keep_rows false) and folded as they come; the
  // independent route recomputes the metrics from the kept rows of the same
  // run. Bit-for-bit: the same operations on the same numbers.
  Scenario s = shipped("pd-gravity.yaml");
  s.t_end = 0.5;
  RunOptions kept;
  const Result a = run_scenario(s, kept);
  RunOptions streamed;
  streamed.keep_rows = false;
  std::vector<Row> seen_dae, seen_ode;
  streamed.on_row = [&](const PlantRun& p, const Row& row) { (p.plant == "dae" ? seen_dae : seen_ode).push_back(row); };
  const Result b = run_scenario(s, streamed);
  EXPECT_TRUE(b.dae.rows.empty());
  EXPECT_EQ(b.dae.row_count, static_cast<long>(a.dae.rows.size()));
  ASSERT_EQ(seen_dae.size(), a.dae.rows.size());
  ASSERT_EQ(seen_ode.size(), a.ode.rows.size());
  double drift = 0, dis = 0, res_dae = 0, res_ode = 0, peak_u = 0;
  for (std::size_t k = 0; k < a.dae.rows.size(); ++k) {
    const Row& d = a.dae.rows[k];
    const Row& o = a.ode.rows[k];
    EXPECT_EQ(d.q, seen_dae[k].q);
    drift = std::max(drift, d.phi.norm());
    for (int i = 0; i < 4; ++i) dis = std::max(dis, std::abs(std::remainder(d.q(i) - o.q(i), 2 * M_PI)));
    res_dae = std::max(res_dae, std::abs(d.energy - a.dae.rows.front().energy - d.work));
    res_ode = std::max(res_ode, std::abs(o.energy - a.ode.rows.front().energy - o.work));
    peak_u = std::max(peak_u, d.u.cwiseAbs().maxCoeff());
  }
  for (const Metrics* m : {&a.metrics, &b.metrics}) {
    EXPECT_EQ(m->max_constraint_drift_position, drift);
    EXPECT_EQ(m->max_model_disagreement_q, dis);
    EXPECT_EQ(m->energy_balance_residual_dae, res_dae);
    EXPECT_EQ(m->energy_balance_residual_ode, res_ode);
    EXPECT_EQ(m->peak_torque, peak_u);
  }
  EXPECT_EQ(a.metrics.settling_time_dae, b.metrics.settling_time_dae);
  EXPECT_EQ(a.metrics.replay_disagreement_q, b.metrics.replay_disagreement_q);
}

TEST(RunDirectoryTest, IsLockedStagedPrivatelyAndCommittedAsAWhole) {
  namespace fs = std::filesystem;
  const fs::path parent = fs::temp_directory_path() / "fivebar_run_directory_test";
  fs::remove_all(parent);
  const fs::path dir = parent / "run";
  {
    RunDirectory a(dir, false);
    EXPECT_EQ(a.run_id().size(), 32u);
    EXPECT_FALSE(fs::exists(dir));  // nothing visible before commit
    EXPECT_EQ(fs::status(a.staging()).permissions() & fs::perms::others_write, fs::perms::none);
    // a second run on the same directory, even in this process, is refused at once
    EXPECT_THAT([&] { RunDirectory b(dir, true); }, ::testing::ThrowsMessage<OutputDirError>(::testing::HasSubstr("in use by another fivebar run (pid")));
    OutputFile f(a.staging() / "summary.json");
    f.write("first\n");
    f.close();
    EXPECT_EQ(f.digest(), fnv1a64("first\n"));
    a.commit();
  }
  // FNV-1a 64 of "a", the published test vector
  EXPECT_EQ(fnv1a64("a"), "af63dc4c8601ec8c");
  {
    RunDirectory again(dir, true);
    OutputFile f(again.staging() / "summary.json");
    f.write("second\n");
    f.close();
    // not committed: dropped with the object, the first run untouched
  }
  std::ifstream in(dir / "summary.json");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "first");
  {
    RunDirectory replace(dir, true);
    OutputFile f(replace.staging() / "summary.json");
    f.write("third\n");
    f.close();
    replace.commit();
  }
  std::ifstream in3(dir / "summary.json");
  std::getline(in3, line);
  EXPECT_EQ(line, "third");
  // only the run and nothing staged, no lock left
  std::vector<std::string> entries;
  for (const auto& e : fs::directory_iterator(parent)) entries.push_back(e.path().filename().string());
  EXPECT_THAT(entries, ::testing::ElementsAre("run"));
  fs::remove_all(parent);
}

/// A judged Result built by hand: the metrics are set, not computed, so the
/// verdict's rules are tested apart from the plants.
Result judged(const Metrics& m, bool complete = true, const std::string& dae_status = "complete", long dae_rows = 100) {
  Result r;
  r.scenario = shipped("pd-gravity.yaml");  // thresholds from rtol 1e-8, its requirements
  r.metrics = m;
  r.complete = complete;
  r.dae.plant = "dae", r.ode.plant = "ode";
  r.dae.status = dae_status;
  r.dae.row_count = dae_rows;
  r.dae.t_reached = complete ? 3.0 : 0.0;
  r.ode.status = complete ? "complete" : "partner_stopped";
  judge(&r, Plants::both);
  return r;
}

Metrics good_metrics() {
  Metrics m;
  m.max_constraint_drift_position = 1e-9, m.max_constraint_drift_velocity = 1e-8, m.max_model_disagreement_q = 1e-8;
  m.energy_balance_dae = m.energy_balance_ode = 1e-9;
  m.model_self_check = 1e-9, m.dae_start_residual = 1e-15;
  m.model_cross_check = 1e-14, m.model_cross_check_rows = 64;
  m.settling_time_dae = 0.8, m.final_error = 1e-9, m.peak_torque = 20, m.peak_velocity = 10, m.min_singularity_margin = 0.6;
  return m;
}

const Check& check_named(const Result& r, const std::string& name) {
  for (const Check& c : r.checks) {
    if (c.name == name) return c;
  }
  throw std::runtime_error("no check " + name);
}

TEST(Verdict, EachCheckReadsItsOwnMetricAndBothVerdictsFollow) {
  const Result ok = judged(good_metrics());
  EXPECT_EQ(ok.verdict, "pass");
  EXPECT_EQ(ok.simulation_verdict, "pass");
  EXPECT_EQ(ok.controller_verdict, "pass");
  EXPECT_FALSE(ok.stop.has_value());
  // one metric at a time past its limit fails exactly its own check
  struct Case {
    const char* check;
    void (*spoil)(Metrics*);
    const char* verdict;  // which of the two verdicts fails
  };
  const Case cases[] = {
      {"max_constraint_drift_position", [](Metrics* m) { m->max_constraint_drift_position = 1e-6; }, "simulation"},
      {"max_constraint_drift_velocity", [](Metrics* m) { m->max_constraint_drift_velocity = 1e-4; }, "simulation"},
      {"max_model_disagreement_q", [](Metrics* m) { m->max_model_disagreement_q = 1e-4; }, "simulation"},
      {"energy_balance_dae", [](Metrics* m) { m->energy_balance_dae = 1e-3; }, "simulation"},
      {"model_self_check", [](Metrics* m) { m->model_self_check = 1e-3; }, "simulation"},
      {"model_cross_check", [](Metrics* m) { m->model_cross_check = 1e-6; }, "simulation"},
      {"dae_start_residual", [](Metrics* m) { m->dae_start_residual = 1e-6; }, "simulation"},
      {"energy_balance_ode", [](Metrics* m) { m->energy_balance_ode = 1e-5; }, "simulation"},
      {"settle_within", [](Metrics* m) { m->settling_time_dae.reset(); }, "controller"},
      {"final_error", [](Metrics* m) { m->final_error = 6e-3; }, "controller"},
  };
  for (const Case& c : cases) {
    Metrics m = good_metrics();
    c.spoil(&m);
    const Result r = judged(m);
    EXPECT_EQ(r.verdict, "fail") << c.check;
    EXPECT_EQ(std::string(c.verdict) == "simulation" ? r.simulation_verdict : r.controller_verdict, "fail") << c.check;
    EXPECT_EQ(std::string(c.verdict) == "simulation" ? r.controller_verdict : r.simulation_verdict, "pass") << c.check;
    for (const Check& k : r.checks) EXPECT_EQ(k.status, k.name == c.check ? "fail" : "pass") << c.check << " / " << k.name;
    ASSERT_EQ(r.failed_checks.size(), 1u);
    EXPECT_EQ(r.failed_checks[0].name, c.check);
    EXPECT_EQ(r.failed_checks[0].status, "fail");
  }
}

TEST(Verdict, AFailureBeforeAStopIsFailAndAStopAloneIsAborted) {
  Metrics m = good_metrics();
  m.settling_time_dae.reset();  // an incomplete run has none
  // stopped by a solver failure at the start: the motion is not judged
  const Result start = judged(m, false, "solver_failure", 1);
  EXPECT_EQ(start.verdict, "aborted");
  ASSERT_TRUE(start.stop.has_value());
  EXPECT_EQ(start.stop->cls, "solver_failure_at_start");
  EXPECT_EQ(check_named(start, "settle_within").status, "not_checked");
  EXPECT_EQ(start.controller_verdict, "not_checked");
  // the same stop later in the run is a plain solver failure
  EXPECT_EQ(judged(m, false, "solver_failure", 50).stop->cls, "solver_failure");
  // drift past its limit before the stop: fail, not aborted
  m.max_constraint_drift_position = 1e-5;
  const Result drifted = judged(m, false, "timeout", 50);
  EXPECT_EQ(drifted.verdict, "fail");
  EXPECT_EQ(drifted.stop->cls, "timeout");
  // at the singularity the motion is judged: it never settled
  Metrics s = good_metrics();
  s.settling_time_dae.reset();
  s.final_error = 0.4;
  const Result singular = judged(s, false, "singular", 50);
  EXPECT_EQ(singular.verdict, "fail");
  EXPECT_EQ(check_named(singular, "settle_within").status, "fail");
  EXPECT_EQ(check_named(singular, "final_error").status, "fail");
}

TEST(Requirements, ThePapersPremisesAreNotJudgedOnAUsersController) {
  // paper-fig3.yaml asks for v2_nonincreasing; handed a user's PD controller, the
  // premise of the compensator's proof does not apply (it ran with default gains before)
  const Scenario s = shipped("paper-fig3.yaml");
  ASSERT_TRUE(s.requirements.premises.count("v2_nonincreasing"));
  controller::PdGravityGains gains;
  gains.kp = Vec2(20, 20), gains.kd = Vec2(2, 2);
  const controller::PdGravity pd(s.robot, s.target, gains);
  const Result r = run_scenario(s, pd);
  const Check& v2 = check_named(r, "v2_nonincreasing");
  EXPECT_EQ(v2.status, "not_checked");
  EXPECT_THAT(v2.note, ::testing::HasSubstr("a premise of the paper's compensator; the controller is user 'pd_gravity'"));
  EXPECT_FALSE(r.metrics.max_v2_increase.has_value());
}

TEST(Requirements, APdGravityCompensationWithTheWrongGravityFailsTheController) {
  // The plant has g = 9.81; the controller compensates gravity for 9.18 (a
  // transposed digit). The simulation is sound, the controller is not: it
  // ends off target by the uncompensated gravity torque over Kp.
  const Scenario s = shipped("pd-gravity.yaml");
  model::Parameters wrong = s.robot;
  wrong.gravity = 9.18;
  const controller::PdGravity pd(wrong, s.target, s.controller.pd);
  const Result r = run_scenario(s, pd);
  std::printf("PD with g = 9.18: final error %.2e rad (requirement %.0e), verdicts %s / %s\n", r.metrics.final_error.value_or(-1),
              *s.requirements.final_error, r.simulation_verdict.c_str(), r.controller_verdict.c_str());
  EXPECT_EQ(r.simulation_verdict, "pass");
  EXPECT_EQ(r.controller_verdict, "fail");
  EXPECT_EQ(check_named(r, "final_error").status, "fail");
  EXPECT_EQ(r.verdict, "fail");
  // the result names the user's controller, not the scenario's section
  EXPECT_EQ(r.scenario.controller.type, "user");
  EXPECT_EQ(r.scenario.controller.name, "pd_gravity");
  EXPECT_EQ(make_summary(r)["scenario"]["controller"]["name"], "pd_gravity");
  // the right gravity passes the same requirements
  EXPECT_EQ(run_scenario(s).controller_verdict, "pass");
}

TEST(Requirements, ThePrintedSecondLineOf31FailsTheCompensatorScenarios) {
  // the erratum's sign undone (docs/paper-erratum.md): the compensator does
  // not do what the paper claims, on the move and on the way back
  for (const char* file : {"paper-fig3.yaml", "paper-fig4.yaml"}) {
    Scenario s = shipped(file);
    s.controller.law = controller::ControlLaw::printed_second_line;
    const Result r = run_scenario(s);
    std::printf("%s with the printed second line: verdict %s (controller %s), stop %s\n", file, r.verdict.c_str(),
                r.controller_verdict.c_str(), r.stop ? r.stop->cls.c_str() : "none");
    EXPECT_EQ(r.verdict, "fail") << file;
    EXPECT_EQ(r.controller_verdict, "fail") << file;
  }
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
  // a failed expectation prints the result as a sentence, not as bytes
  EXPECT_EQ(::testing::PrintToString(r).rfind("Result of scenario 'pd-gravity': verdict pass (simulation pass, controller pass), ", 0), 0U)
      << ::testing::PrintToString(r);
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
