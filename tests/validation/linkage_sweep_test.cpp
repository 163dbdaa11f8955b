// Sweeps over a scenario on a linkage (docs/sweeps.md, "Sweeps over a
// linkage"): the samples run on the general plants, their records checked
// against a static equilibrium solved here, against the closed-form
// five-bar's sweep over the same starts, and against the extracted sample's
// own run; what a linkage sweep cannot take is refused by key path.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "report/run_files.hpp"
#include "report/sweep_report.hpp"
#include "validation/linkage_scenario.hpp"
#include "validation/sweep.hpp"
#include "validation/sweep_run.hpp"

namespace fivebar::validation {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kDeg = std::numbers::pi / 180.0;

/// A uniform 0.5 m, 1 kg bar on an actuated pivot under PD alone (no static
/// load): from rest at 0 to 45 deg above the horizontal.
const char* const kPendulum = R"(base:
  name: bar
  robot:
    kind: linkage
    gravity: 9.81
    bodies:
      - {name: bar, mass: 1.0, com: [0.25, 0], inertia: 0.0208333}
    joints:
      - {name: theta, parent: ground, child: bar, parent_point: [0, 0]}
    actuated: [theta]
    configuration: {q_deg: [0]}
  target: {q_deg: [45]}
  controller: {type: pd, kp: [20], kd: [2]}
  simulation: {t_end: 2.0, output_dt: 0.01}
)";

SweepSpec pendulum_sweep(const std::string& body) { return parse_sweep_text("name: s\n" + std::string(kPendulum) + body, "s.yaml", "."); }

std::string refusal(const std::string& text) {
  try {
    parse_sweep_text(text, "s.yaml", fs::path(FIVEBAR_SCENARIO_DIR) / "sweeps");
  } catch (const SweepError& e) {
    return e.what();
  }
  return "(accepted)";
}

// `plants: dae` or `ode` runs that plant alone: its record is that
// plant's part of the both-plant run (the plants do not depend on each
// other, so to the bit), and the checks of the plant that did not run are
// left empty.
TEST(LinkageSweep, OnePlantSamplesAreThatPlantsPartOfTheBothPlantRun) {
  const std::string grid = "grid:\n  - {path: \"controller.kp[0]\", values: [20, 4000]}\n";
  const SweepSpec both = pendulum_sweep(grid);
  const SweepSpec dae = pendulum_sweep("plants: dae\n" + grid), ode = pendulum_sweep("plants: ode\n" + grid);
  ASSERT_EQ(dae.plants, Plants::dae_only);
  ASSERT_EQ(ode.plants, Plants::ode_only);
  for (std::size_t i = 0; i < both.samples(); ++i) {
    const SampleRecord b = run_sweep_sample(both, SampleBuilder(both), i);
    const SampleRecord d = run_sweep_sample(dae, SampleBuilder(dae), i);
    const SampleRecord o = run_sweep_sample(ode, SampleBuilder(ode), i);
    // the ODE's own metrics, from the same run with both plants
    LinkageScenario s = SampleBuilder(both).linkage(sample_axes(both, i));
    const MechanismRunResult r = run_mechanism(s.mechanism, s.options, [](const std::string&, const Row&) {});
    EXPECT_EQ(d.outcome, b.outcome);
    EXPECT_EQ(o.outcome, b.outcome);
    EXPECT_EQ(d.final_error, b.final_error);  // the both-plant record's motion is the DAE's
    EXPECT_EQ(d.settling_time, b.settling_time);
    EXPECT_EQ(d.drift, b.drift);
    EXPECT_EQ(d.energy_dae, b.energy_dae);
    EXPECT_EQ(o.final_error, r.ode_metrics.final_error);
    EXPECT_EQ(o.settling_time, r.ode_metrics.settling_time);
    // the energy balance is relative to the reference plant's peak kinetic
    // energy: the ODE's own here, the DAE's in the both-plant run, which
    // agree to the plants' global error (100 rtol relative)
    ASSERT_TRUE(o.energy_ode && b.energy_ode);
    EXPECT_NEAR(*o.energy_ode, *b.energy_ode, 100 * 1e-8 * *b.energy_ode);
    EXPECT_FALSE(d.energy_ode || d.disagreement);
    EXPECT_FALSE(o.drift || o.energy_dae || o.disagreement);
    EXPECT_EQ(o.simulation_verdict, "pass");
  }
}

TEST(LinkageSweep, PdAloneEndsAtTheStaticEquilibriumOfEachGain) {
  // PD alone stops where kp (target - q) balances gravity's torque
  // m g (l / 2) cos q. Solved here by bisection for each kp; the samples'
  // final error must be that offset. The transient decays as exp(-kd t /
  // (2 I)), I = m l^2 / 3 about the pivot: exp(-24) of the 45 deg start by
  // 2 s, so the bound is the plants' accuracy at rtol 1e-8 (100 rtol rad).
  const SweepSpec spec = pendulum_sweep("grid:\n  - {path: \"controller.kp[0]\", values: [20, 200, 4000]}\n");
  ASSERT_TRUE(spec.linkage.has_value());
  const SampleBuilder builder(spec);
  const double target = 45.0 * kDeg, load = 1.0 * 9.81 * 0.25;
  for (std::size_t i = 0; i < spec.samples(); ++i) {
    const double kp = spec.grid[0].values[i];
    double lo = 0.0, hi = target;  // f(q) = kp (target - q) - load cos q: f(0) > 0 > f(target)
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      (kp * (target - mid) - load * std::cos(mid) > 0.0 ? lo : hi) = mid;
    }
    const double offset = target - 0.5 * (lo + hi);
    const SampleRecord r = run_sweep_sample(spec, builder, i);
    ASSERT_TRUE(r.final_error.has_value()) << "kp " << kp;
    EXPECT_NEAR(*r.final_error, offset, 1e-6) << "kp " << kp;
    // settled: within 1e-3 rad of the target, which only the stiffest gain reaches
    EXPECT_EQ(r.outcome, offset < kMechanismSettleTolerance ? Outcome::converged : Outcome::not_converged) << "kp " << kp;
    EXPECT_EQ(r.simulation_verdict, "pass");
    EXPECT_EQ(r.controller_verdict, "not_checked");  // no requirements given
    // from rest at 0: the first row's input is kp * target
    EXPECT_GE(*r.peak_torque, kp * target * (1.0 - 1e-12));
    EXPECT_GT(*r.peak_velocity, 0.0);
    EXPECT_EQ(*r.min_margin, 1.0);  // a tree: no loop, nothing to become singular
    ASSERT_TRUE(r.drift && r.disagreement && r.energy_dae && r.energy_ode);
    EXPECT_EQ(*r.drift, 0.0);
  }
  EXPECT_EQ(run_sweep_sample(spec, builder, 0).outcome, Outcome::not_converged);
  EXPECT_EQ(run_sweep_sample(spec, builder, 2).outcome, Outcome::converged);
}

TEST(LinkageSweep, RobotAxesChangeThePlantsWhileTheStaticLoadStaysNominal) {
  // PD plus the static load of the base's bar (1 kg) on bars of other
  // masses: the load misses (m - 1 kg) g (l / 2) cos q, so the bar stops
  // where kp (target - q) makes it up (solved here by bisection; 0 for the
  // nominal bar). Bound as for PD alone: 100 rtol rad.
  std::string base = kPendulum;
  base.replace(base.find("type: pd,"), 9, "type: pd_gravity,");
  const SweepSpec spec = parse_sweep_text("name: s\n" + base + "grid:\n  - {path: \"robot.bodies[0].mass\", values: [0.8, 1.0, 1.3]}\n",
                                          "s.yaml", ".");
  const SampleBuilder builder(spec);
  const double target = 45.0 * kDeg, kp = 20.0;
  for (std::size_t i = 0; i < spec.samples(); ++i) {
    const double mass = spec.grid[0].values[i];
    const LinkageScenario sample = builder.linkage(sample_axes(spec, i));
    ASSERT_TRUE(sample.options.controller_model);
    EXPECT_EQ(sample.mechanism.mechanism->mass_scale(), mass);         // the plants' bar
    EXPECT_EQ(sample.options.controller_model->mass_scale(), 1.0);     // the controller's, nominal
    const double missing = (mass - 1.0) * 9.81 * 0.25;
    double lo = target - 0.5, hi = target + 0.5;  // f(q) = kp (target - q) - missing cos q, decreasing in q here
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      (kp * (target - mid) - missing * std::cos(mid) > 0.0 ? lo : hi) = mid;
    }
    const SampleRecord r = run_sweep_sample(spec, builder, i);
    ASSERT_TRUE(r.final_error.has_value()) << "mass " << mass;
    EXPECT_NEAR(*r.final_error, std::abs(target - 0.5 * (lo + hi)), 1e-6) << "mass " << mass;
  }
  EXPECT_EQ(run_sweep_sample(spec, builder, 1).outcome, Outcome::converged);
  EXPECT_EQ(run_sweep_sample(spec, builder, 2).outcome, Outcome::not_converged);
}

// The shipped linkage basin's start (60, 110) deg reaches the singularity
// threshold after 5.5 ms, where the compensator's inputs make the DAE's
// steps collapse. The DAE plant stops there at its step floor (64 eps t)
// instead of spending its budget of 200000 steps of 2e-20 s that do not
// move t (5 s where the sample's other plant took 0.01 s).
TEST(LinkageSweep, ADaeWhoseStepsCollapseStopsAtItsStepFloorNotItsBudget) {
  const SweepSpec spec = parse_sweep_file((fs::path(FIVEBAR_SCENARIO_DIR) / "sweeps" / "five-bar-linkage-basin.yaml").string());
  const SampleAxes axes = sample_axes(spec, 4);
  ASSERT_EQ(axes.values, (std::vector<double>{60.0, 110.0}));
  LinkageScenario s = SampleBuilder(spec).linkage(axes);
  s.options.plants = Plants::dae_only;
  const MechanismRunResult r = run_mechanism(s.mechanism, s.options, [](const std::string&, const Row&) {});
  EXPECT_EQ(r.dae_status, "solver_failure");
  EXPECT_LT(r.dae_t, 0.01);
  EXPECT_THAT(r.dae_reason, Not(HasSubstr("budget")));
  EXPECT_THAT(r.dae_reason, HasSubstr("the step fell to the floor 64 eps t"));
}

TEST(LinkageSweep, TheFiveBarAsALinkageGivesTheClosedFormSweepsOutcomes) {
  // the same starts under the paper's compensator (L = 20) on the closed-form
  // five-bar (paper-fig3) and on robots/five-bar.yaml through the general
  // plants: same outcome; where they converge, final errors, settling times
  // and singularity margins alike. The starts at q2 = 300 deg cannot be
  // assembled (the distal links cannot reach: infeasible on both).
  const std::string grid = "grid:\n  - {path: \"initial.q_deg[0]\", values: [70, 115]}\n  - {path: \"initial.q_deg[1]\", values: [85, 125, 300]}\n";
  const std::string shortened = "set:\n  simulation.t_end: 0.6\n  controller.L: 20\n  robot.singularity_threshold: 0.01\n";
  const fs::path dir = fs::path(FIVEBAR_SCENARIO_DIR) / "sweeps";
  const SweepSpec general = parse_sweep_text("name: g\nbase: ../linkages/five-bar-compensator.yaml\n" + shortened + grid, "g.yaml", dir);
  const SweepSpec closed = parse_sweep_text("name: c\nbase: ../paper-fig3.yaml\n" + shortened + grid, "c.yaml", dir);
  ASSERT_TRUE(general.linkage.has_value());
  ASSERT_FALSE(closed.linkage.has_value());
  const SampleBuilder gb(general), cb(closed);
  int converged = 0, infeasible = 0, singular = 0;
  for (std::size_t i = 0; i < general.samples(); ++i) {
    const SampleRecord g = run_sweep_sample(general, gb, i), c = run_sweep_sample(closed, cb, i);
    EXPECT_EQ(g.outcome, c.outcome) << "sample " << i;
    converged += g.outcome == Outcome::converged;
    infeasible += g.outcome == Outcome::infeasible_start;
    singular += g.outcome == Outcome::singular;
    if (g.outcome != Outcome::converged) continue;
    // both DAE plants at rtol 1e-8 on terms equal to 1e-12: their global
    // errors (measured 1.8e-7 rad on the paper's move) bound the difference
    ASSERT_TRUE(g.final_error && c.final_error);
    EXPECT_NEAR(*g.final_error, *c.final_error, 2e-6) << "sample " << i;
    ASSERT_EQ(g.settling_time.has_value(), c.settling_time.has_value()) << "sample " << i;
    if (g.settling_time) {
      EXPECT_NEAR(*g.settling_time, *c.settling_time, 1.001e-3) << "sample " << i;
    }
    // the measure |det Phi_d| over its column norms is the five-bar's
    // |sin(q1 + q3 - q2 - q4)|, Lipschitz 1 in its argument: four angles
    // each within 2e-6 rad bound it by 8e-6 (measured 5e-9)
    EXPECT_NEAR(*g.min_margin, *c.min_margin, 8e-6) << "sample " << i;
  }
  // (70, 125) deg is in the corner of low q1 and high q2 whose motion
  // crosses the parallel singularity (docs/sweeps.md, basin-L)
  EXPECT_EQ(infeasible, 2);
  EXPECT_EQ(singular, 1);
  EXPECT_EQ(converged, 3);
}

TEST(LinkageSweep, AnExtractedSampleStandsAloneAndRunsTheSame) {
  // the robot file is written inline: the sample's file runs where it is
  // written, as `fivebar validate` would run it, and gives the sweep's record
  const SweepSpec spec = parse_sweep_text(
      "name: x\nbase: ../linkages/slider-crank-pd-gravity.yaml\nset:\n  simulation.t_end: 0.5\n"
      "grid:\n  - {path: \"initial.q_deg[0]\", values: [140, 160]}\n  - {path: \"controller.kp[0]\", values: [2, 4]}\n",
      "x.yaml", fs::path(FIVEBAR_SCENARIO_DIR) / "sweeps");
  const SampleBuilder b(spec);
  const std::string text = b.yaml(sample_axes(spec, 3));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("file:")));
  const fs::path p = fs::temp_directory_path() / "fivebar-linkage-sweep-sample.yaml";
  std::ofstream(p) << text;
  const LinkageScenario s = parse_linkage_scenario_file(p.string());
  EXPECT_NEAR(s.mechanism.configuration(0), 160.0 * kDeg, 1e-15);
  EXPECT_EQ(s.options.pd->kp, std::vector<double>{4.0});
  const MechanismRunResult r = run_mechanism(s.mechanism, s.options, [](const std::string&, const Row&) {});
  const SampleRecord rec = run_sweep_sample(spec, b, 3);
  ASSERT_TRUE(rec.final_error && r.dae_metrics.final_error);
  EXPECT_EQ(*rec.final_error, *r.dae_metrics.final_error);
  EXPECT_EQ(rec.controller_verdict, r.controller_verdict);
  fs::remove(p);
}

TEST(LinkageSweep, ARunWritesEverySampleAndItsSummary) {
  const SweepSpec spec = pendulum_sweep("grid:\n  - {path: \"initial.q_deg[0]\", values: [-30, 0, 30, 60]}\nset:\n  simulation.t_end: 0.2\n");
  const fs::path dir = fs::temp_directory_path() / "fivebar-linkage-sweep-run";
  fs::remove_all(dir);
  SweepRunOptions o;
  o.jobs = 2;
  const SweepRunResult r = run_sweep(spec, dir, o);
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.summary["overall"]["n"], 4);
  std::ifstream in(dir / "samples.csv");
  std::string line;
  int rows = -1;  // the header
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 4);
  // the page names a linkage's units (its coordinates may be prismatic)
  EXPECT_EQ(read_sweep_json(dir / "sweep.json")["sweep"]["base_kind"], "linkage");
  const std::string html = report::read_text_file(report::write_sweep_report(dir));
  EXPECT_THAT(html, HasSubstr("<th>peak input [N m or N]</th>"));
  EXPECT_THAT(html, HasSubstr("<th>final error [rad or m]</th>"));
  fs::remove_all(dir);
}

TEST(LinkageSweep, WhatALinkageSweepCannotTakeIsRefusedByKeyPath) {
  const std::string base = "name: s\nbase: ../linkages/slider-crank-pd-gravity.yaml\n";
  // radians and metres mixed: no conversion of the base's degrees
  EXPECT_THAT(refusal(base + "grid:\n  - {path: \"target.q[0]\", values: [2.0]}\n"),
              HasSubstr("path: the base scenario gives 'q_deg' here"));
  EXPECT_THAT(refusal(base + "grid:\n  - {path: simulation.rtol, values: [0.5]}\n"),
              HasSubstr("simulation.rtol = 0.5 is refused by the scenario: rtol (--rtol) must be within [1e-13, 1e-3]"));
  // a passive linkage: nothing to converge to
  EXPECT_THAT(refusal("name: s\n" + std::string(kPendulum).substr(0, std::string(kPendulum).find("  target:")) +
                      "  simulation: {t_end: 1}\ngrid:\n  - {path: simulation.t_end, values: [1]}\n"),
              HasSubstr("has no controller with a target"));
  // robot axes under PD alone change only the plant: accepted, and reach the inline robot
  const SweepSpec mass = pendulum_sweep("grid:\n  - {path: \"robot.bodies[0].mass\", values: [2.0]}\n");
  EXPECT_EQ(SampleBuilder(mass).linkage(sample_axes(mass, 0)).mechanism.mechanism->mass_scale(), 2.0);
}

}  // namespace
}  // namespace fivebar::validation
