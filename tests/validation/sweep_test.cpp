#include "validation/sweep.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>

#include <unistd.h>

#include <yaml-cpp/yaml.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "validation/output.hpp"
#include "validation/run_directory.hpp"
#include "validation/sweep_run.hpp"

namespace fivebar::validation {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

/// A short base scenario: the compensator from the paper's start, 50 ms.
const char* const kBase = R"(base:
  name: b
  initial: {q_deg: [90, 100]}
  target: {q_deg: [150, 160]}
  controller: {type: output_feedback, L: 20}
  simulation: {t_end: 0.05, output_dt: 0.005}
)";

SweepSpec spec_of(const std::string& body) { return parse_sweep_text("name: s\n" + std::string(kBase) + body, "s.yaml", fs::path(".")); }

std::string refusal(const std::string& body) {
  try {
    spec_of(body);
  } catch (const SweepError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(SweepFile, GridAxesFromValuesOrARangeInFullFactorial) {
  const SweepSpec s = spec_of(
      "grid:\n  - path: initial.q_deg[0]\n    from: 80\n    to: 100\n    count: 3\n  - {path: controller.L, values: [5, 20]}\n");
  ASSERT_EQ(s.grid.size(), 2u);
  EXPECT_EQ(s.grid[0].values, (std::vector<double>{80, 90, 100}));
  EXPECT_EQ(s.samples(), 6u);
  // last axis fastest
  const SampleAxes a = sample_axes(s, 3);
  EXPECT_EQ(a.values, (std::vector<double>{90, 20}));
  const SampleBuilder b(s);
  const Scenario sc = b.scenario(a);
  EXPECT_NEAR(sc.q0(0), 90.0 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ(sc.controller.gains.L, 20.0);
  EXPECT_THROW(sample_axes(s, 6), std::invalid_argument);
  // the fingerprint is of the content: the same text under another name agrees, another value does not
  const std::string body = "name: s\n" + std::string(kBase) + "grid:\n  - {path: controller.L, values: [5, 20]}\n";
  EXPECT_EQ(parse_sweep_text(body, "a/s.yaml", ".").fingerprint, parse_sweep_text(body, "/elsewhere/s.yaml", ".").fingerprint);
  EXPECT_NE(parse_sweep_text(body, "s.yaml", ".").fingerprint,
            parse_sweep_text("name: s\n" + std::string(kBase) + "grid:\n  - {path: controller.L, values: [5, 21]}\n", "s.yaml", ".").fingerprint);
}

// set: one value for every sample, read as the scenario reads it; the
// samples and the extracted files carry it, the fingerprint follows it.
TEST(SweepFile, SetGivesEverySampleTheSameValue) {
  const std::string axes = "grid:\n  - {path: controller.L, values: [5, 20]}\n";
  const SweepSpec s = spec_of("set:\n  simulation.ode.stepper: rosenbrock4\n  controller.a: 3\n  initial.q[1]: 1.5\n" + axes);
  ASSERT_EQ(s.set.size(), 3u);
  EXPECT_EQ(s.set[0], (std::pair<std::string, std::string>{"simulation.ode.stepper", "rosenbrock4"}));
  const SampleBuilder b(s);
  for (std::size_t i = 0; i < s.samples(); ++i) {
    const Scenario sc = b.scenario(sample_axes(s, i));
    EXPECT_EQ(sc.ode.stepper, ode::Stepper::rosenbrock4);
    EXPECT_DOUBLE_EQ(sc.controller.gains.a, 3.0);
    EXPECT_DOUBLE_EQ(sc.q0(1), 1.5);  // the base gives q_deg: converted, as for an axis
    EXPECT_DOUBLE_EQ(sc.q0(0), 90.0 * std::numbers::pi / 180.0);
    EXPECT_EQ(parse_scenario_text(b.yaml(sample_axes(s, i)), "x").ode.stepper, ode::Stepper::rosenbrock4);
  }
  EXPECT_EQ(spec_of(axes).base.ode.stepper, ode::Stepper::automatic);  // what the base alone gives
  EXPECT_NE(s.fingerprint, spec_of("set:\n  simulation.ode.stepper: dopri5\n  controller.a: 3\n  initial.q[1]: 1.5\n" + axes).fingerprint);
  EXPECT_EQ(s.describe()["set"][1]["value"], "3");
  EXPECT_FALSE(spec_of(axes).describe().contains("set"));

  EXPECT_THAT(refusal("set:\n  simulation.ode.stepper: fast\n" + axes),
              HasSubstr("s.yaml:9:27: set.simulation.ode.stepper: simulation.ode.stepper = fast is refused by the scenario"));
  EXPECT_THAT(refusal("set:\n  controller.Lx: 3\n" + axes), AllOf(HasSubstr("s.yaml:9:18: set.controller.Lx"), HasSubstr("unknown key 'Lx'")));
  EXPECT_THAT(refusal("set:\n  controller.L: 3\n" + axes), HasSubstr("grid[0].path: 'controller.L' is also given by set:"));
  EXPECT_THAT(refusal("set:\n  initial.q_deg: [1, 2]\n" + axes), HasSubstr("set.initial.q_deg: expected one value"));
  EXPECT_THAT(refusal("set: 3\n" + axes), HasSubstr("set: expected a mapping of scenario key paths to values"));
}

TEST(SweepFile, AnAxisInDegreesOverABaseInRadiansIsConverted) {
  const std::string base_rad = R"(base:
  name: b
  initial: {q: [1.5, 1.7]}
  target: {q_deg: [150, 160]}
)";
  const SweepSpec s = parse_sweep_text("name: s\n" + base_rad + "grid:\n  - {path: \"initial.q_deg[0]\", values: [80]}\n", "s.yaml", ".");
  const Scenario sc = SampleBuilder(s).scenario(sample_axes(s, 0));
  EXPECT_NEAR(sc.q0(0), 80.0 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_NEAR(sc.q0(1), 1.7, 1e-15);  // the other element, converted there and back
}

TEST(SweepFile, RobotAxesPerturbThePlantAndLeaveTheControllerNominal) {
  const SweepSpec s = spec_of("grid:\n  - {path: \"robot.links[*].mass\", values: [0.3]}\n");
  const Scenario sc = SampleBuilder(s).scenario(sample_axes(s, 0));
  for (const model::Link& l : sc.robot.links) EXPECT_DOUBLE_EQ(l.mass, 0.3);
  ASSERT_TRUE(sc.controller.model);
  const model::Parameters nominal;
  for (std::size_t i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(sc.controller.model->links[i].mass, nominal.links[i].mass);
}

TEST(SweepFile, ARandomStarAxisIsOneIndependentAxisPerElement) {
  const SweepSpec s = spec_of("count: 2000\nseed: 7\nrandom:\n  - {path: \"robot.links[*].inertia\", relative_uniform: 0.2}\n");
  ASSERT_EQ(s.random.size(), 4u);
  const model::Parameters nominal;
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(s.random[i].path, "robot.links[" + std::to_string(i) + "].inertia");
    EXPECT_DOUBLE_EQ(s.random[i].base, nominal.links[i].inertia);
  }
  // within +-20 % of each base, and the four drawn apart
  double max_rel = 0.0;
  int equal = 0;
  for (std::size_t k = 0; k < s.samples(); ++k) {
    const SampleAxes a = sample_axes(s, k);
    for (std::size_t i = 0; i < 4; ++i) max_rel = std::max(max_rel, std::abs(a.values[i] / nominal.links[i].inertia - 1.0));
    equal += a.values[0] / nominal.links[0].inertia == a.values[1] / nominal.links[1].inertia;
  }
  EXPECT_LE(max_rel, 0.2);
  EXPECT_GT(max_rel, 0.19);
  EXPECT_EQ(equal, 0);
}

TEST(SweepFile, DrawsDependOnSeedAndIndexAloneWithTheirDistributionsMoments) {
  // Moments as an independent check of each distribution: over N = 20000
  // draws the sample mean is within 4 standard errors of the mean, and the
  // variance within 4 of its own (var (b-a)^2/12 for U(a, b); std^2 for
  // the normal, with sd(s^2) = s^2 sqrt(2 / N)).
  const std::string body = "count: 20000\nseed: 11\nrandom:\n  - {path: controller.L, uniform: {low: 10, high: 30}}\n"
                           "  - {path: controller.a, normal: {mean: 2, std: 0.1}}\n";
  const SweepSpec s = spec_of(body), again = spec_of(body), other = spec_of(body + "");
  const double n = static_cast<double>(s.samples());
  double sum[2] = {0, 0}, sq[2] = {0, 0};
  for (std::size_t k = 0; k < s.samples(); ++k) {
    const SampleAxes a = sample_axes(s, k);
    ASSERT_EQ(a.values, sample_axes(again, k).values);
    ASSERT_GE(a.values[0], 10.0);
    ASSERT_LT(a.values[0], 30.0);
    for (int j = 0; j < 2; ++j) sum[j] += a.values[static_cast<std::size_t>(j)], sq[j] += a.values[static_cast<std::size_t>(j)] * a.values[static_cast<std::size_t>(j)];
  }
  const double var_u = 400.0 / 12.0, var_n = 0.01;
  const double mean_u = sum[0] / n, mean_n = sum[1] / n;
  EXPECT_NEAR(mean_u, 20.0, 4.0 * std::sqrt(var_u / n));
  EXPECT_NEAR(mean_n, 2.0, 4.0 * std::sqrt(var_n / n));
  EXPECT_NEAR(sq[0] / n - mean_u * mean_u, var_u, 4.0 * var_u * std::sqrt(0.8 / n));  // uniform: sd(s^2) = var sqrt(0.8 / N)
  EXPECT_NEAR(sq[1] / n - mean_n * mean_n, var_n, 4.0 * var_n * std::sqrt(2.0 / n));
  // another seed, other draws; the same index, the same draw whatever else ran
  const SweepSpec seeded = spec_of("count: 20000\nseed: 12\nrandom:\n  - {path: controller.L, uniform: {low: 10, high: 30}}\n"
                                   "  - {path: controller.a, normal: {mean: 2, std: 0.1}}\n");
  EXPECT_NE(sample_axes(seeded, 5).values, sample_axes(s, 5).values);
  EXPECT_EQ(sample_axes(other, 12345).values, sample_axes(s, 12345).values);
}

TEST(SweepFile, RefusesWithFileLineAndKeyPath) {
  EXPECT_THAT(refusal("grid:\n  - {path: controller.Lx, values: [5]}\n"),
              AllOf(HasSubstr("s.yaml:9:5: grid[0]: controller.Lx = 5 is refused by the scenario: controller.Lx: unknown key 'Lx'")));
  EXPECT_THAT(refusal("grid:\n  - {path: controller.L, values: [5, 0.5]}\n"),
              HasSubstr("s.yaml:9:5: grid[0]: controller.L = 0.5 is refused by the scenario: controller.L: must be > 1"));
  EXPECT_THAT(refusal("grid:\n  - {path: controller.L, values: []}\n"), HasSubstr("grid[0].values: expected a non-empty list"));
  EXPECT_THAT(refusal("grid:\n  - {path: controller.L, from: 2, to: 3, count: 0}\n"), HasSubstr("grid[0].count: must be a whole number from 1"));
  EXPECT_THAT(refusal("grid:\n  - {path: \"initial.q_deg[2]\", values: [5]}\n"), HasSubstr("index 2 is beyond 'q_deg' (2 elements)"));
  EXPECT_THAT(refusal("grid:\n  - {path: controller.L, from: 2, to: 30, count: 1001}\n  - {path: controller.a, from: 1, to: 3, count: 1000}\n"),
              HasSubstr("defines 1.001e+06 samples, more than the limit of 1000000"));
  EXPECT_THAT(refusal("random:\n  - {path: controller.L, uniform: {low: 2, high: 3}}\n"), HasSubstr("random axes need 'count'"));
  EXPECT_THAT(refusal("count: 10\nrandom:\n  - {path: controller.a, normal: {mean: 0.2, std: 0.05}}\n"),
              HasSubstr("s.yaml:10:5: random: controller.a = -0.10000000000000003 is refused by the scenario: controller.a: must be > 0"));
  EXPECT_THAT(refusal("grid:\n  - {path: controller.L, values: [5]}\ngroup_by: [controller.a]\n"), HasSubstr("'controller.a' is not a grid axis"));
  EXPECT_THAT(refusal(""), HasSubstr("no axes"));
  EXPECT_THAT(refusal("grid:\n  - {path: controller.L.x, values: [5]}\n"),
              HasSubstr("s.yaml:9:12: path: 'controller.L.x' goes below a value of the base scenario that is not a mapping"));
  EXPECT_THAT(refusal("count: 3\nrandom:\n  - {path: controller.a, relative_uniform: 0.1}\n"),
              HasSubstr("relative_uniform needs a base value: the base scenario does not give 'controller.a'"));
}

TEST(SweepFile, EveryShippedSweepParsesAndDefinesWhatItsCommentSays) {
  const fs::path dir = fs::path(FIVEBAR_SCENARIO_DIR) / "sweeps";
  std::map<std::string, std::size_t> samples;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const SweepSpec s = parse_sweep_file(e.path().string());
    samples[s.name] = s.samples();
  }
  EXPECT_EQ(samples.at("basin-L"), 4u * 41u * 41u);
  EXPECT_EQ(samples.at("robust-mass"), 2000u);
  EXPECT_EQ(samples.at("robust-mass-pd"), 2000u);
  EXPECT_EQ(samples.at("noise-delay"), 4u * 4u * 20u);
  EXPECT_EQ(samples.at("five-bar-linkage-basin"), 7u * 7u);
}

TEST(SweepFile, ReplicatesOfANoisyLoopDifferThroughTheirSeeds) {
  const SweepSpec s = parse_sweep_file((fs::path(FIVEBAR_SCENARIO_DIR) / "sweeps" / "noise-delay.yaml").string());
  const SampleBuilder b(s);
  const Scenario a = b.scenario(sample_axes(s, 21)), c = b.scenario(sample_axes(s, 22));
  EXPECT_EQ(a.controller.noise_std, c.controller.noise_std);
  EXPECT_EQ(a.controller.delay, c.controller.delay);
  EXPECT_NE(a.controller.seed, c.controller.seed);
}

// SampleBuilder::scenario reads the sample's node directly; `fivebar sweep
// extract` writes its emitted text, which `fivebar validate` reads back.
// Both must give the same scenario (compared through summary.json's echo,
// which names every setting in force), for every shipped sweep: grid,
// random, robot and seeded axes.
TEST(SampleBuilder, NodeAndTextGiveTheSameScenario) {
  const fs::path dir = fs::path(FIVEBAR_SCENARIO_DIR) / "sweeps";
  int compared = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const SweepSpec s = parse_sweep_file(e.path().string());
    const SampleBuilder b(s);
    for (const std::size_t i : {std::size_t{0}, s.samples() / 3, s.samples() - 1}) {
      const SampleAxes a = sample_axes(s, i);
      if (s.linkage) {  // a sweep over a linkage: its sample's start and set point alike
        const LinkageScenario node = b.linkage(a);
        const LinkageScenario text = parse_linkage_scenario_node(YAML::Load(b.yaml(a)), node.source, {});
        EXPECT_EQ(node.mechanism.configuration, text.mechanism.configuration) << s.name << " sample " << i;
        EXPECT_EQ(node.mechanism.singularity_threshold, text.mechanism.singularity_threshold) << s.name << " sample " << i;
        ASSERT_TRUE(node.options.compensator && text.options.compensator);
        EXPECT_EQ(node.options.compensator->target, text.options.compensator->target);
        EXPECT_EQ(node.options.t_end, text.options.t_end);
        ++compared;
        continue;
      }
      Result from_node, from_text;
      from_node.scenario = b.scenario(a);
      from_text.scenario = parse_scenario_text(b.yaml(a), from_node.scenario.source);
      EXPECT_EQ(make_summary(from_node)["scenario"], make_summary(from_text)["scenario"]) << s.name << " sample " << i;
      ++compared;
    }
  }
  EXPECT_GE(compared, 12);
}

TEST(SweepStatistics, WilsonBoundsSolveTheirDefiningQuadraticAndMatchTheZeroCase) {
  // The Wilson interval is the set of p with |S - p| <= z sqrt(p (1 - p) / n):
  // its ends solve (S - p)^2 = z^2 p (1 - p) / n.
  GroupStats g;
  g.counts[Outcome::converged] = 90;
  g.counts[Outcome::not_converged] = 7;
  g.counts[Outcome::singular] = 3;
  g.counts[Outcome::infeasible_start] = 5;  // not judged
  finish_stats(&g);
  EXPECT_EQ(g.n, 100u);
  ASSERT_TRUE(g.converged_fraction);
  EXPECT_DOUBLE_EQ(*g.converged_fraction, 0.9);
  EXPECT_NEAR(*g.standard_error, std::sqrt(0.9 * 0.1 / 100.0), 1e-15);
  for (const double p : {*g.wilson_low, *g.wilson_high}) {
    EXPECT_NEAR((0.9 - p) * (0.9 - p), kZ95 * kZ95 * p * (1.0 - p) / 100.0, 1e-14);
  }
  EXPECT_LT(*g.wilson_low, 0.9);
  EXPECT_GT(*g.wilson_high, 0.9);
  EXPECT_FALSE(g.failure_upper_95);
  // none converged of 10: [0, z^2 / (n + z^2)] = [0, 0.2775]
  GroupStats none;
  none.counts[Outcome::not_converged] = 10;
  finish_stats(&none);
  EXPECT_EQ(*none.wilson_low, 0.0);
  EXPECT_NEAR(*none.wilson_high, kZ95 * kZ95 / (10.0 + kZ95 * kZ95), 1e-15);
  // all converged of 300: the rule of three, 3 / n
  GroupStats all;
  all.counts[Outcome::converged] = 300;
  finish_stats(&all);
  EXPECT_EQ(*all.wilson_high, 1.0);
  EXPECT_DOUBLE_EQ(*all.failure_upper_95, 0.01);
}

TEST(SweepOutcome, EachRunEndsAsExactlyOneOutcomeInOrderOfTrust) {
  Result r;
  r.simulation_verdict = "pass";
  r.metrics.settling_time_dae = 0.3;
  r.metrics.settling_time_ode = 0.3;
  EXPECT_EQ(classify(r, Plants::both), Outcome::converged);
  r.metrics.settling_time_ode.reset();
  EXPECT_EQ(classify(r, Plants::both), Outcome::not_converged);  // both plants must settle
  EXPECT_EQ(classify(r, Plants::dae_only), Outcome::converged);
  r.stop = StopInfo{};
  for (const auto& [cls, want] : std::vector<std::pair<std::string, Outcome>>{{"singular", Outcome::singular},
                                                                              {"diverged", Outcome::not_converged},
                                                                              {"solver_failure_at_start", Outcome::solver_failure},
                                                                              {"step_limit", Outcome::solver_failure}}) {
    r.stop->cls = cls;
    EXPECT_EQ(classify(r, Plants::both), want) << cls;
  }
  r.simulation_verdict = "fail";  // an untrusted run is that, whatever else
  EXPECT_EQ(classify(r, Plants::both), Outcome::verification_failed);
}

TEST(SweepCsv, RowsHaveNoNanAndSplitBack) {
  SampleRecord r;
  r.axes.index = 4;
  r.axes.values = {0.1, 20};
  r.outcome = Outcome::singular;
  r.peak_torque = std::nan("");
  r.final_error = 1e-3;
  const std::string row = samples_csv_row(r);
  EXPECT_EQ(row.find("nan"), std::string::npos);
  const std::vector<std::string> cells = split_csv_row(row);
  EXPECT_EQ(cells[0], "4");
  EXPECT_EQ(cells[4], "0.1");
  EXPECT_EQ(cells[6], "singular");
  EXPECT_EQ(cells[10], "0.001");
  EXPECT_EQ(cells[11], "");  // the NaN peak: an empty cell
  EXPECT_EQ(cells.size(), split_csv_row(samples_csv_header(SweepSpec{})).size() + 2);  // + the two axes
}

// A sample whose run fails a check names it: here the two plants'
// agreement, its limit set far below what any run reaches.
TEST(SweepCsv, AVerificationFailedSampleNamesTheChecksItFailed) {
  const SweepSpec s = spec_of("set:\n  checks.max_model_disagreement: 1.0e-30\ngrid:\n  - {path: controller.L, values: [20]}\n");
  const SampleBuilder b(s);
  const SampleRecord r = run_sweep_sample(s, b, 0);
  EXPECT_EQ(r.outcome, Outcome::verification_failed);
  const std::vector<std::string> header = split_csv_row(samples_csv_header(s)), cells = split_csv_row(samples_csv_row(r));
  ASSERT_EQ(cells.size(), header.size());
  EXPECT_EQ(cells[csv_column(header, "failed_checks")], "max_model_disagreement_q");
  const SweepSpec fine = spec_of("grid:\n  - {path: controller.L, values: [20]}\n");
  EXPECT_EQ(run_sweep_sample(fine, SampleBuilder(fine), 0).failed_checks, "");
}

// ---- running sweeps into directories ----

class SweepRun : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("fivebar-sweep-test-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  /// 12 samples of 50 ms: a grid over the start and L, with one start
  /// that cannot be assembled (q1 = 180 deg, q2 = 100 deg: the elbows are
  /// 0.923 m apart, a3 + a4 = 0.92 m).
  SweepSpec spec() const {
    return spec_of("grid:\n  - {path: \"initial.q_deg[0]\", values: [180, 80, 90, 100]}\n  - {path: controller.L, values: [5, 20, 40]}\n"
                   "group_by: [controller.L]\n");
  }
  static std::string without_wall_times(const fs::path& csv) {
    std::ifstream in(csv);
    std::string line, out;
    while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
    return out;
  }
  fs::path root_;
};

// An engine is free to deliver in any order (the MPI engine's ranks do):
// the writer puts samples.csv in index order all the same, and an engine
// that stops early leaves the run incomplete with the rows before the gap.
TEST_F(SweepRun, TheWriterOrdersWhatAnEngineDeliversAndKeepsWhatPrecedesAGap) {
  const SweepSpec s = spec();
  SweepRunOptions threads;
  threads.jobs = 1;
  run_sweep(s, root_ / "threads", threads);
  const std::string reference = without_wall_times(root_ / "threads" / "samples.csv");

  SweepRunOptions backwards;
  backwards.engine = [](const SweepSpec& sp, const std::vector<std::size_t>& todo, SampleSink& sink) {
    const SampleBuilder builder(sp);
    for (std::size_t p = todo.size(); p-- > 0;) {
      const SampleRecord r = run_sweep_sample(sp, builder, todo[p]);
      sink.deliver(p, samples_csv_row(r), r.outcome);
      sink.pump(std::chrono::milliseconds(0));
    }
  };
  backwards.engine_description = {{"kind", "backwards"}};
  const SweepRunResult b = run_sweep(s, root_ / "backwards", backwards);
  EXPECT_TRUE(b.complete);
  EXPECT_EQ(without_wall_times(root_ / "backwards" / "samples.csv"), reference);
  EXPECT_EQ(b.summary.at("engine").at("kind"), "backwards");

  // samples 0..4 and 6..7 delivered, 5 never: only 0..4 can be written
  SweepRunOptions gap;
  gap.engine = [](const SweepSpec& sp, const std::vector<std::size_t>& todo, SampleSink& sink) {
    const SampleBuilder builder(sp);
    for (std::size_t p = 0; p < 8; ++p) {
      if (p == 5) continue;
      const SampleRecord r = run_sweep_sample(sp, builder, todo[p]);
      sink.deliver(p, samples_csv_row(r), r.outcome);
    }
  };
  const SweepRunResult g = run_sweep(s, root_ / "gap", gap);
  EXPECT_FALSE(g.complete);
  EXPECT_EQ(g.progress.done, 5u);
  const std::string kept = without_wall_times(root_ / "gap" / "samples.csv");
  std::size_t lines = 0, at = 0;
  for (; lines < 6; ++lines) at = reference.find('\n', at) + 1;  // the header and rows 0..4
  EXPECT_EQ(kept, reference.substr(0, at));
  // --resume runs the rest with threads, to the same file
  SweepRunOptions resume;
  resume.jobs = 2;
  resume.resume = true;
  const SweepRunResult r = run_sweep(s, root_ / "gap", resume);
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.progress.resumed, 5u);
  EXPECT_EQ(without_wall_times(root_ / "gap" / "samples.csv"), reference);
}

TEST_F(SweepRun, SamplesCsvIsTheSameForAnyJobCountAndForMergedShards) {
  const SweepSpec s = spec();
  SweepRunOptions one;
  one.jobs = 1;
  const SweepRunResult a = run_sweep(s, root_ / "one", one);
  EXPECT_TRUE(a.complete);
  EXPECT_EQ(a.progress.done, 12u);
  SweepRunOptions two;
  two.jobs = 2;
  run_sweep(s, root_ / "two", two);
  const std::string reference = without_wall_times(root_ / "one" / "samples.csv");
  EXPECT_EQ(without_wall_times(root_ / "two" / "samples.csv"), reference);
  // three shards, merged
  std::vector<fs::path> shards;
  for (std::size_t k = 1; k <= 3; ++k) {
    SweepRunOptions o;
    o.jobs = 2;
    o.shard = k, o.shards = 3;
    const SweepRunResult r = run_sweep(s, root_ / ("shard" + std::to_string(k)), o);
    EXPECT_EQ(r.progress.total, 4u);
    shards.push_back(root_ / ("shard" + std::to_string(k)));
  }
  const nlohmann::json merged = merge_sweeps(shards, root_ / "merged", false);
  EXPECT_TRUE(merged.at("complete").get<bool>());
  EXPECT_EQ(without_wall_times(root_ / "merged" / "samples.csv"), reference);
  EXPECT_EQ(merged.at("groups"), a.summary.at("groups"));
  // the unassemblable start is counted apart, in every group
  for (const nlohmann::json& g : a.summary.at("groups")) {
    EXPECT_EQ(g.at("counts").at("infeasible_start"), 1);
    EXPECT_EQ(g.at("n"), 3);
  }
  EXPECT_THROW(merge_sweeps({shards[0], shards[0]}, root_ / "twice", false), SweepError);
}

TEST_F(SweepRun, AnInterruptedRunResumesToTheSameFileAndAHalfRowIsCut) {
  const SweepSpec s = spec();
  SweepRunOptions full;
  full.jobs = 2;
  run_sweep(s, root_ / "full", full);
  // stop once three samples are delivered. The flag is raised on the
  // worker that delivers the third, before it takes another sample, so at
  // most one more (the other worker's) runs: 3 or 4 rows, on any machine.
  // (Raising it from the progress callback raced the workers: on a fast
  // machine all 12 samples were done before run_sweep's thread reported.)
  std::atomic<bool> stop{false};
  std::atomic<int> delivered{0};
  SweepRunOptions o;
  o.jobs = 2;
  o.flush_rows = 1;
  o.interrupt = &stop;
  o.engine = [&](const SweepSpec& sp, const std::vector<std::size_t>& todo, SampleSink& sink) {
    run_samples_on_threads(
        sp, todo, 2, [&] { return sink.stop_requested(); },
        [&](std::size_t k, SampleRecord r) {
          sink.deliver(k, samples_csv_row(r), r.outcome);
          if (++delivered >= 3) stop = true;
        },
        [&] { sink.pump(std::chrono::milliseconds(50)); });
  };
  const SweepRunResult first = run_sweep(s, root_ / "part", o);
  EXPECT_FALSE(first.complete);
  EXPECT_GE(first.progress.done, 3u);
  EXPECT_LE(first.progress.done, 4u);
  EXPECT_FALSE(first.summary.at("complete").get<bool>());
  // a row cut short by a kill, then resumed
  { std::ofstream(root_ / "part" / "samples.csv", std::ios::app) << "7,7,0,123,90,2"; }
  SweepRunOptions again;
  again.jobs = 2;
  again.resume = true;
  const SweepRunResult second = run_sweep(s, root_ / "part", again);
  EXPECT_TRUE(second.complete);
  EXPECT_EQ(second.progress.resumed, first.progress.done);
  EXPECT_EQ(without_wall_times(root_ / "part" / "samples.csv"), without_wall_times(root_ / "full" / "samples.csv"));
}

TEST_F(SweepRun, NeverMixesADirectory) {
  const SweepSpec s = spec();
  SweepRunOptions o;
  o.jobs = 2;
  run_sweep(s, root_ / "d", o);
  EXPECT_THROW(run_sweep(s, root_ / "d", o), OutputExistsError);  // neither --resume nor --force
  o.resume = true;
  const SweepSpec other = spec_of("grid:\n  - {path: controller.L, values: [5]}\n");
  EXPECT_THAT([&] { run_sweep(other, root_ / "d", o); }, ::testing::ThrowsMessage<SweepError>(HasSubstr("holds a different sweep")));
  o.shard = 1, o.shards = 2;
  EXPECT_THAT([&] { run_sweep(s, root_ / "d", o); }, ::testing::ThrowsMessage<SweepError>(HasSubstr("holds shard 1/1 of this sweep, not 1/2")));
  // what a kill between writing and renaming summary.json or report.html
  // leaves is the sweep's own (the MPI dead-rank test met the second)
  { std::ofstream(root_ / "d" / "summary.json.tmp-Ab12Cd") << "{"; }
  { std::ofstream(root_ / "d" / "report.html.tmp-Ef34Gh") << "<"; }
  SweepRunOptions resume;
  resume.resume = true;
  EXPECT_TRUE(run_sweep(s, root_ / "d", resume).complete);
  EXPECT_FALSE(fs::exists(root_ / "d" / "summary.json.tmp-Ab12Cd"));
  EXPECT_FALSE(fs::exists(root_ / "d" / "report.html.tmp-Ef34Gh"));
  fs::create_directories(root_ / "busy");
  { std::ofstream(root_ / "busy" / "notes.txt") << "mine"; }
  SweepRunOptions fresh;
  EXPECT_THROW(run_sweep(s, root_ / "busy", fresh), OutputDirError);
  EXPECT_TRUE(fs::exists(root_ / "busy" / "notes.txt"));
}

}  // namespace
}  // namespace fivebar::validation
