// Mechanism files: the shipped ones (scenarios/robots/) each against an
// independent route, and bad files refused with file:line:column and the
// key path.

#include <atomic>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <fstream>
#include <sstream>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dae/mechanism_dae.hpp"
#include "model/five_bar_mechanism.hpp"
#include "ode/mechanism_ode.hpp"
#include "support/andrews.hpp"
#include "support/eigen_compare.hpp"
#include "validation/mechanism_file.hpp"
#include "validation/mechanism_output.hpp"
#include "validation/mechanism_run.hpp"
#include "validation/scenario.hpp"

namespace fivebar::validation {
namespace {

namespace fs = std::filesystem;
using model::VecX;
using testing::matrices_near;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string robot(const std::string& name) { return std::string(FIVEBAR_SCENARIO_DIR) + "/robots/" + name; }

double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

TEST(MechanismFile, EveryShippedMechanismReadsAndAssembles) {
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(FIVEBAR_SCENARIO_DIR) + "/robots")) {
    if (e.path().extension() != ".yaml") continue;
    const MechanismFile f = parse_mechanism_file(e.path().string());
    EXPECT_EQ(f.assembly.outcome, model::AssemblyOutcome::ok) << e.path();
    EXPECT_LE(f.assembly.residual, 1e-14) << e.path();
    ++files;
  }
  EXPECT_GE(files, 5);
}

TEST(MechanismFile, TheFiveBarFileIsTheClosedFormRobotOfTableOne) {
  const MechanismFile f = parse_mechanism_file(robot("five-bar.yaml"));
  const model::FiveBarMechanism closed{model::Parameters{}};
  auto df = f.mechanism->make_data();
  auto dc = closed.make_data();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> x(-3.0, 3.0);
  for (int k = 0; k < 100; ++k) {
    VecX q(4), v(4);
    for (int i = 0; i < 4; ++i) q(i) = x(rng), v(i) = x(rng);
    f.mechanism->calc_dynamics(q, v, *df);
    closed.calc_dynamics(q, v, *dc);
    // the same sums in another order (tests/model/planar_linkage_test.cpp)
    ASSERT_TRUE(matrices_near(df->mass, dc->mass, 1e-12 * dc->mass.cwiseAbs().maxCoeff()));
    ASSERT_TRUE(matrices_near(df->bias, dc->bias, 1e-12 * dc->bias.cwiseAbs().maxCoeff()));
    ASSERT_TRUE(matrices_near(df->phi_q, dc->phi_q, 1e-12));
    ASSERT_TRUE(matrices_near(df->gamma, dc->gamma, 1e-12 * std::max(1.0, dc->gamma.cwiseAbs().maxCoeff())));
  }
  // assembled on the closed form's branch at the paper's q^i
  VecX qc = f.configuration;
  closed.assemble(&qc, *dc);
  EXPECT_NEAR(wrap(f.configuration(2) - qc(2)), 0.0, 1e-12);
  EXPECT_NEAR(wrap(f.configuration(3) - qc(3)), 0.0, 1e-12);
}

TEST(MechanismFile, AndrewsFileHasThePublishedTermsAndStart) {
  namespace a = testing::andrews;
  const MechanismFile f = parse_mechanism_file(robot("andrews.yaml"));
  auto d = f.mechanism->make_data();
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(f.configuration(i), a::q0[static_cast<std::size_t>(i)], 1e-15);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-1e3, 1e3);
  for (int k = 0; k < 100; ++k) {
    VecX q(7), v(7);
    for (int i = 0; i < 7; ++i) q(i) = angle(rng), v(i) = rate(rng);
    f.mechanism->calc_dynamics(q, v, *d);
    const Eigen::MatrixXd m = a::published_mass(q);
    const Eigen::VectorXd force = a::published_forces(q, v);
    // the file's decimal data differ from the test set's expressions (e - ea
    // written out) by an ulp: 1e-12 relative holds
    ASSERT_TRUE(matrices_near(d->mass, m, 1e-12 * m.cwiseAbs().maxCoeff()));
    ASSERT_TRUE(matrices_near(d->bias, -force, 1e-12 * force.cwiseAbs().maxCoeff()));
    ASSERT_TRUE(matrices_near(d->phi, a::published_constraints(q), 1e-13));
  }
}

TEST(MechanismFile, TheFourBarFollowsTheClosedFormPositionAnalysisThroughFullCrankTurns) {
  const MechanismFile f = parse_mechanism_file(robot("four-bar.yaml"));
  const double a = 0.1, b = 0.35, c = 0.25, d = 0.3;
  auto data = f.mechanism->make_data();
  VecX q = f.configuration;
  for (int k = 0; k <= 72; ++k) {
    q(0) = f.configuration(0) + k * std::numbers::pi / 18.0;  // two turns in 10 deg steps
    ASSERT_EQ(f.mechanism->assemble(&q, *data).outcome, model::AssemblyOutcome::ok);
    // B: the intersection of the circles (A, b) and (O4, c) on the open branch
    const double t2 = q(0);
    const double ax = a * std::cos(t2), ay = a * std::sin(t2);
    const double ex = d - ax, ey = -ay, e = std::hypot(ex, ey);
    const double along = (b * b - c * c + e * e) / (2 * e), h = std::sqrt(b * b - along * along);
    const double bx = ax + along * ex / e - h * ey / e, by = ay + along * ey / e + h * ex / e;
    EXPECT_NEAR(wrap(q(0) + q(1) - std::atan2(by - ay, bx - ax)), 0.0, 1e-12) << "crank at " << t2;
    EXPECT_NEAR(wrap(q(2) - std::atan2(by, bx - d)), 0.0, 1e-12) << "crank at " << t2;
  }
}

TEST(MechanismFile, TheSliderCrankFollowsTheClosedFormSliderPosition) {
  const MechanismFile f = parse_mechanism_file(robot("slider-crank.yaml"));
  const double r = 0.05, l = 0.2;
  auto data = f.mechanism->make_data();
  VecX q = f.configuration;
  for (int k = 0; k <= 72; ++k) {
    q(0) = f.configuration(0) + k * std::numbers::pi / 18.0;
    ASSERT_EQ(f.mechanism->assemble(&q, *data).outcome, model::AssemblyOutcome::ok);
    const double s = r * std::sin(q(0));
    EXPECT_NEAR(q(2), r * std::cos(q(0)) + std::sqrt(l * l - s * s), 1e-13);
    EXPECT_NEAR(wrap(q(0) + q(1) + std::asin(s / l)), 0.0, 1e-12);
  }
}

/// T + V at the plant's state
double energy(const model::Mechanism& m, const VecX& q, const VecX& v) {
  auto d = m.make_data();
  return m.kinetic_energy(q, v, *d) + m.potential_energy(q, *d);
}

TEST(MechanismFile, BothPlantsHoldTheEnergyOfTheFourBarAndTheSliderCrank) {
  // rtol 1e-9 over 1 s, T reaching 0.4 J (four-bar) and 1.3 J (slider-crank):
  // the energy drifts by about 100 rtol times the energy exchanged, measured
  // up to 1.4e-7 J (DAE) and 2e-8 J (ODE), so 1e-6 J bounds it 7 times over,
  // while a wrong force term (a sign, a factor 2) moves E by its own size,
  // 1e-2 J or more. The plants' angles differ by up to 4.4e-6 rad (the
  // crank turning at up to 10 rad/s): 3e-5 bounds it 7 times over.
  for (const char* name : {"four-bar.yaml", "slider-crank.yaml"}) {
    const MechanismFile f = parse_mechanism_file(robot(name));
    const model::Mechanism& m = *f.mechanism;
    const VecX v0 = VecX::Zero(m.nq());
    const double e0 = energy(m, f.configuration, v0);
    dae::MechanismDae dae(m, {1e-9, 1e-11, 1000000});
    dae.reset(0.0, f.configuration, v0);
    ode::MechanismOdeOptions oo;
    oo.rtol = 1e-9;
    oo.atol = 1e-11;
    ode::MechanismOde ode(m, oo);
    ode.reset(0.0, f.configuration, v0);
    double exchanged = 0.0;
    for (int k = 1; k <= 10; ++k) {
      dae.advance_to(0.1 * k);
      ode.advance_to(0.1 * k);
      auto d = m.make_data();
      exchanged = std::max(exchanged, m.kinetic_energy(ode.q(), ode.v(), *d));
      EXPECT_NEAR(energy(m, dae.q(), dae.v()), e0, 1e-6) << name << " DAE at t = " << 0.1 * k;
      EXPECT_NEAR(energy(m, ode.q(), ode.v()), e0, 1e-6) << name << " ODE at t = " << 0.1 * k;
      EXPECT_TRUE(matrices_near(dae.q(), ode.q(), 3e-5)) << name << " at t = " << 0.1 * k;
    }
    EXPECT_GT(exchanged, 1e-2) << name << ": the run must move for its energy check to mean anything";
  }
}

TEST(MechanismFile, OtherActuationGivesTheSameMotionThroughOtherIndependentCoordinates) {
  // the same free swing, partitioned as (q1, q2) and as (q1, q3): the
  // reduced ODEs differ, the motion does not
  const MechanismFile proximal = parse_mechanism_file(robot("five-bar.yaml"));
  const MechanismFile distal = parse_mechanism_file(robot("five-bar-distal.yaml"));
  ASSERT_EQ(distal.mechanism->independent(), (std::vector<int>{0, 2}));
  // the distal file keeps q1, q3 = -23.1335 deg: q2 lands within 1e-4 deg of 100
  EXPECT_NEAR(distal.configuration(1), 100.0 * std::numbers::pi / 180.0, 2e-6);
  ode::MechanismOdeOptions oo;
  oo.rtol = 1e-10;
  oo.atol = 1e-12;
  ode::MechanismOde a(*proximal.mechanism, oo);
  ode::MechanismOde b(*distal.mechanism, oo);
  const VecX v0 = VecX::Zero(4);
  a.reset(0.0, proximal.configuration, v0);
  b.reset(0.0, proximal.configuration, v0);
  a.advance_to(0.3);
  b.advance_to(0.3);
  // rtol 1e-10 on angles of ~2 rad moving ~1 rad: 1e-7 bounds both errors
  EXPECT_TRUE(matrices_near(a.q(), b.q(), 1e-7));
  EXPECT_TRUE(matrices_near(a.v(), b.v(), 1e-6));
  EXPECT_GT((a.q() - proximal.configuration).cwiseAbs().maxCoeff(), 0.1);  // it swung
}

TEST(MechanismFile, TheFreeFiveBarCrossesItsSingularityOnTheDaeAndStopsTheOde) {
  // the free swing from q^i reaches links 3 and 4 collinear at t = 1.03 s:
  // the reduced ODE stops there (rho does not exist), the GGL DAE holds the
  // closure through the crossing and beyond
  const MechanismFile f = parse_mechanism_file(robot("five-bar.yaml"));
  MechanismRunOptions o;
  o.t_end = 1.5;
  int crossings = 0;
  double last = 0.0;
  const MechanismRunResult r = run_mechanism(f, o, [&](const std::string& plant, const Row& row) {
    if (plant != "dae") return;
    const double s = std::sin(row.q(0) + row.q(2) - row.q(1) - row.q(3));
    if (last != 0.0 && s * last < 0.0) ++crossings;
    last = s;
  });
  EXPECT_EQ(r.ode_status, "singular") << r.ode_reason;
  EXPECT_NEAR(r.ode_t, 1.03, 0.01);
  EXPECT_EQ(r.dae_status, "complete") << r.dae_reason;
  EXPECT_GE(crossings, 1);
  for (const MechanismCheck& c : r.checks) EXPECT_NE(c.status, "fail") << c.name << " " << c.value << " > " << c.limit;
  EXPECT_EQ(r.verdict, "aborted");
}

TEST(MechanismFile, TheGeneralOdeStopsAtTheCrossingOfItsThresholdLocatedOnTheDenseOutput) {
  // The free five-bar's reduced ODE on its 1 ms grid: the driver bisects the
  // crossing inside the step where the measure fell to the threshold. At the
  // stop the measure is the threshold to the bisection's resolution (a few
  // ulps of t times the measure's rate, some 40 1/s here: below 1e-13),
  // checked by the closed form |sin(q1 + q3 - q2 - q4)| of the five-bar's
  // measure, and the stop lies after the last output the plant gave.
  const MechanismFile f = parse_mechanism_file(robot("five-bar.yaml"));
  ode::MechanismOdeOptions o;
  o.singularity_threshold = f.singularity_threshold;
  ode::MechanismOde plant(*f.mechanism, o);
  plant.reset(0.0, f.configuration, VecX::Zero(f.mechanism->nq()));
  double last_ok = 0.0;
  plant::Status s = plant::Status::ok;
  for (int k = 1; k <= 1500 && s == plant::Status::ok; ++k) {
    s = plant.advance_to(1e-3 * k);
    if (s == plant::Status::ok) last_ok = plant.time();
  }
  ASSERT_EQ(s, plant::Status::singular) << plant.stop_reason();
  EXPECT_GT(plant.time(), last_ok);
  EXPECT_LT(plant.time(), last_ok + 1e-3);
  const VecX& q = plant.q();
  EXPECT_NEAR(std::abs(std::sin(q(0) + q(2) - q(1) - q(3))), f.singularity_threshold, 1e-13);
  // stopped: a later call returns the same status at the same time
  const double at = plant.time();
  EXPECT_EQ(plant.advance_to(1.6), plant::Status::singular);
  EXPECT_EQ(plant.time(), at);
}

TEST(MechanismFile, TheGeneralPlantsSpendTheirStepBudgetAsAStepLimitStop) {
  // a budget of 20 accepted steps over the run: the watch stops each plant
  // at its 21st step, with its cause, instead of throwing
  const MechanismFile f = parse_mechanism_file(robot("four-bar.yaml"));
  const VecX v0 = VecX::Zero(f.mechanism->nq());
  dae::MechanismDaeOptions dae_options;
  dae_options.max_steps = 20;
  dae::MechanismDae dae(*f.mechanism, dae_options);
  dae.reset(0.0, f.configuration, v0);
  ode::MechanismOdeOptions ode_options;
  ode_options.max_steps = 20;
  ode::MechanismOde ode(*f.mechanism, ode_options);
  ode.reset(0.0, f.configuration, v0);
  plant::Status a = plant::Status::ok, b = plant::Status::ok;
  for (int k = 1; k <= 2000 && (a == plant::Status::ok || b == plant::Status::ok); ++k) {
    if (a == plant::Status::ok) a = dae.advance_to(1e-3 * k);
    if (b == plant::Status::ok) b = ode.advance_to(1e-3 * k);
  }
  EXPECT_EQ(a, plant::Status::stopped);
  EXPECT_EQ(dae.stop_cause(), plant::StopCause::step_limit);
  EXPECT_EQ(dae.stats().steps, 21);
  EXPECT_EQ(b, plant::Status::stopped);
  EXPECT_EQ(ode.stop_cause(), plant::StopCause::step_limit);
  EXPECT_EQ(ode.stats().steps, 21);
  // the run reports it as the step limit
  MechanismRunOptions o;
  o.t_end = 2.0;
  o.max_steps = 20;
  const MechanismRunResult r = run_mechanism(f, o, [](const std::string&, const Row&) {});
  EXPECT_EQ(r.dae_status, "step_limit") << r.dae_reason;
  EXPECT_EQ(r.ode_status, "step_limit") << r.ode_reason;
  EXPECT_EQ(r.verdict, "aborted");
}

TEST(MechanismFile, AnInterruptStopsBothGeneralPlantsAtTheirNextStepWithTheRowsSoFar) {
  // the flag raised while the 10th DAE row is written (as a signal handler
  // would): neither plant gives a row after the next output time, both are
  // interrupted, the verdict is aborted
  const MechanismFile f = parse_mechanism_file(robot("four-bar.yaml"));
  std::atomic<bool> flag{false};
  MechanismRunOptions o;
  o.t_end = 1.0;
  o.interrupt = &flag;
  int dae_rows = 0, ode_rows = 0;
  const MechanismRunResult r = run_mechanism(f, o, [&](const std::string& plant, const Row&) {
    if (plant == "dae" && ++dae_rows == 10) flag = true;
    if (plant == "ode") ++ode_rows;
  });
  EXPECT_EQ(r.dae_status, "interrupted") << r.dae_reason;
  EXPECT_EQ(r.ode_status, "interrupted") << r.ode_reason;
  EXPECT_EQ(r.verdict, "aborted");
  EXPECT_GE(dae_rows, 10);
  EXPECT_LE(dae_rows, 11);
  EXPECT_GE(ode_rows, 9);
  EXPECT_LE(ode_rows, 11);
  // a deadline already passed: stopped as timeout after the first rows
  o.interrupt = nullptr;
  o.timeout_s = 1e-9;
  const MechanismRunResult t = run_mechanism(f, o, [](const std::string&, const Row&) {});
  EXPECT_EQ(t.dae_status, "timeout") << t.dae_reason;
  EXPECT_EQ(t.ode_status, "timeout") << t.ode_reason;
  EXPECT_LE(t.rows, 2);
}

TEST(MechanismFile, AnInputThatTurnsNonFiniteStopsBothGeneralPlantsAsDivergedWithFiniteRows) {
  // a torque that becomes NaN from t = 0.05 s: the ODE's state turns
  // non-finite in a step, the DAE's residual is NaN at a finite state; each
  // plant stops as diverged, its last output the last finite one, and the
  // run's rows stay finite
  const MechanismFile f = parse_mechanism_file(robot("four-bar.yaml"));
  MechanismRunOptions o;
  o.t_end = 0.2;
  o.input = [](double t, const VecX&, const VecX&, VecX* u) {
    (*u)(0) = t < 0.05 ? 0.1 : std::numeric_limits<double>::quiet_NaN();
  };
  bool finite = true;
  const MechanismRunResult r = run_mechanism(f, o, [&](const std::string&, const Row& row) {
    finite = finite && row.q.allFinite() && row.dq.allFinite() && std::isfinite(row.energy) && std::isfinite(row.work);
  });
  EXPECT_EQ(r.dae_status, "diverged") << r.dae_reason;
  EXPECT_EQ(r.ode_status, "diverged") << r.ode_reason;
  EXPECT_TRUE(finite);
  // the last finite rows: at 0.049 s, or at 0.05 s itself where the last
  // step's evaluations all fell before it (IDA ends a step at its stop time
  // 4 ulps short, then interpolates)
  for (const double reached : {r.dae_t, r.ode_t}) {
    EXPECT_GE(reached, 0.049);
    EXPECT_LE(reached, 0.05);
  }
}

TEST(MechanismFile, TheStaticLoadIsTheVirtualWorkOfThePotential) {
  // Virtual work: at rest, the input that holds a one-actuator mechanism is
  // the slope of its potential along its assembled configurations, dV/dq_a
  // (gravity, the slider-crank's spring and its constant 0.2 N m torque).
  // Central differences of V at q_a +- 1e-4, each configuration assembled
  // by Newton: their error, h^2 / 6 times the third derivative of V, is
  // below 1e-8 of the load here
  for (const char* name : {"four-bar.yaml", "slider-crank.yaml"}) {
    const MechanismFile f = parse_mechanism_file(robot(name));
    const model::PlanarLinkage& m = *f.mechanism;
    auto d = m.make_data();
    model::ReducedMechanismTerms terms;
    VecX u;
    const int a = m.independent()[0];
    for (const double offset : {0.0, 0.3, -0.4, 1.1}) {
      VecX q = f.configuration;
      q(a) += offset;
      ASSERT_EQ(m.assemble(&q, *d).outcome, model::AssemblyOutcome::ok) << name;
      auto potential = [&](double h) {
        VecX qh = q;
        qh(a) += h;
        EXPECT_EQ(m.assemble(&qh, *d).outcome, model::AssemblyOutcome::ok);
        return m.potential_energy(qh, *d);
      };
      const double h = 1e-4;
      const double slope = (potential(h) - potential(-h)) / (2 * h);
      ASSERT_TRUE(model::calc_static_load(m, q, *d, &terms, &u)) << name;
      EXPECT_NEAR(u(0), slope, 1e-8 * std::abs(slope) + 1e-12) << name << " at offset " << offset;
    }
  }
  // not fully actuated: refused by name
  std::string text = slurp(robot("five-bar.yaml"));
  const std::string actuated = "actuated: [q1, q2]";
  text.replace(text.find(actuated), actuated.size(), "actuated: [q1]\nfree: [q2]");
  const MechanismFile under = parse_mechanism_text(text, "under-actuated.yaml");
  MechanismRunOptions o;
  o.pd = MechanismPd{{1.0}, {0.1}, {1.5}, true};
  EXPECT_THAT([&] { validate_mechanism_run(under, o); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("gravity (--gravity): the static load can be compensated only on a fully actuated")));
}

TEST(MechanismFile, PdWithTheStaticLoadSettlesTheFiveBarOnItsTargetAndPdAloneDoesNot) {
  // u = kp (target - q) - kd v + load(q): the target is an equilibrium, and
  // near it the loop is a damped PD on the positive definite D(q), so it
  // settles there; PD alone stops where kp (target - q) = g(q), off target
  // by about g / kp (measured: 3e-14 rad on the DAE and 4e-12 on the ODE
  // with the load, 6.5e-2 rad on both without)
  const MechanismFile f = parse_mechanism_file(robot("five-bar.yaml"));
  const std::vector<double> target = {150.0 * std::numbers::pi / 180.0, 160.0 * std::numbers::pi / 180.0};
  for (const bool gravity : {true, false}) {
    MechanismRunOptions o;
    o.t_end = 3.0;
    o.pd = MechanismPd{{30, 30}, {3, 3}, target, gravity};
    Row last_dae, last_ode;
    double settled_from = -1.0;  // the DAE rows' own settling time, counted here
    const MechanismRunResult r = run_mechanism(f, o, [&](const std::string& plant, const Row& row) {
      (plant == "dae" ? last_dae : last_ode) = row;
      if (plant != "dae") return;
      const double e = std::max(std::abs(row.q(0) - target[0]), std::abs(row.q(1) - target[1]));
      if (e > kMechanismSettleTolerance) settled_from = -1.0;
      else if (settled_from < 0.0) settled_from = row.t;
    });
    ASSERT_EQ(r.verdict, "pass") << gravity;
    ASSERT_TRUE(r.dae_metrics.final_error.has_value());
    EXPECT_EQ(*r.dae_metrics.final_error, std::max(std::abs(last_dae.q(0) - target[0]), std::abs(last_dae.q(1) - target[1])));
    EXPECT_GT(r.dae_metrics.peak_input, 0.0);
    if (gravity) {
      ASSERT_TRUE(r.dae_metrics.settling_time.has_value());
      EXPECT_EQ(*r.dae_metrics.settling_time, settled_from);
      EXPECT_GT(settled_from, 0.1);  // the 1 rad move takes a while
    } else {
      EXPECT_FALSE(r.dae_metrics.settling_time.has_value());  // 6.5e-2 rad off: never within 1e-3
      // the end is the static equilibrium of PD against gravity, kp (target
      // - q) = g(q): the load at the final configuration by the model,
      // against the PD's pull (the transient has decayed to 1e-12 by 3 s)
      auto d = f.mechanism->make_data();
      model::ReducedMechanismTerms terms;
      VecX load;
      ASSERT_TRUE(model::calc_static_load(*f.mechanism, last_dae.q, *d, &terms, &load));
      for (int k = 0; k < 2; ++k) {
        const double pull = 30.0 * (target[static_cast<std::size_t>(k)] - last_dae.q(k)) - 3.0 * last_dae.dq(k);
        EXPECT_NEAR(pull, load(k), 1e-8 * load.cwiseAbs().maxCoeff()) << k;
      }
    }
    for (const Row* row : {&last_dae, &last_ode}) {
      const double error = std::max(std::abs(row->q(0) - target[0]), std::abs(row->q(1) - target[1]));
      if (gravity) {
        EXPECT_LT(error, 1e-6);
      } else {
        EXPECT_GT(error, 1e-3);
      }
    }
  }
}

TEST(MechanismFile, TheCompensatorMovesTheFourBarAndTheSliderCrankOntoTheirTargetsFromTheAnglesAlone) {
  // the paper's compensator on one-degree-of-freedom linkages: u = D v + g
  // of their reduced models, the rate estimated by the observer; a 10 deg
  // move at L = 20 (observer poles near -20 1/s) settles within the 1e-3
  // tolerance well inside 2 s, and the observer's rate estimate z2hat
  // converges on the true rate (both checked on the rows); the run's
  // ordinary checks (drift, agreement, energy with the inputs' work) pass
  for (const char* name : {"four-bar.yaml", "slider-crank.yaml"}) {
    const MechanismFile f = parse_mechanism_file(robot(name));
    const int a = f.mechanism->independent()[0];
    MechanismRunOptions o;
    o.t_end = 2.0;
    MechanismCompensatorSpec c;
    c.gains.L = 20.0;
    c.target = {f.configuration(a) + 10.0 * std::numbers::pi / 180.0};
    o.compensator = c;
    const std::unique_ptr<model::MechanismLaw> law = make_mechanism_law(f, o);
    ASSERT_EQ(law->state_size(), 2);
    const std::string coordinate = f.mechanism->coordinate_names()[static_cast<std::size_t>(a)];
    EXPECT_EQ(law->state_name(0), "z1hat_" + coordinate);
    EXPECT_THAT(mechanism_csv_header(f, o, false), ::testing::HasSubstr(",z1hat_" + coordinate + ",z2hat_" + coordinate + ",energy"));
    // the DAE's file carries its multipliers, one column per row of phi; the ODE's has none
    EXPECT_THAT(mechanism_csv_header(f, o, true), ::testing::EndsWith(",velocity_closure,lambda1,lambda2\n"));
    EXPECT_THAT(mechanism_csv_header(f, o, false), ::testing::EndsWith(",velocity_closure\n"));
    double worst_rate_estimate_late = 0.0, peak_rate = 0.0;
    Row last;
    const MechanismRunResult r = run_mechanism(f, o, [&](const std::string& plant, const Row& row) {
      ASSERT_EQ(row.xi.size(), 2u);
      if (plant != "ode") return;
      last = row;
      peak_rate = std::max(peak_rate, std::abs(row.dq(a)));
      if (row.t >= 1.0) worst_rate_estimate_late = std::max(worst_rate_estimate_late, std::abs(row.xi[1] - row.dq(a)));
    });
    EXPECT_EQ(r.verdict, "pass") << name;
    for (const MechanismMetrics* m : {&r.dae_metrics, &r.ode_metrics}) {
      ASSERT_TRUE(m->settling_time.has_value()) << name;
      EXPECT_LT(*m->settling_time, 1.5) << name;
      EXPECT_LT(*m->final_error, 1e-4) << name;
    }
    EXPECT_GT(peak_rate, 0.1) << name;  // the move is made
    EXPECT_LT(worst_rate_estimate_late, 1e-2 * peak_rate) << name;
    EXPECT_NEAR(last.xi[0], last.q(a) - c.target[0], 1e-4) << name;  // z1hat: the measured error
  }
}

TEST(MechanismFile, RequirementsJudgeTheDaePlantsMetricsIntoTheControllerVerdict) {
  // each requirement at the value the DAE rows give (settling time and peak
  // input counted here from the rows) passes, and just below it fails the
  // controller verdict and the run; a run that never settles gives +inf
  // (null in summary.json)
  const MechanismFile f = parse_mechanism_file(robot("four-bar.yaml"));
  const int a = f.mechanism->independent()[0];
  MechanismRunOptions o;
  o.t_end = 1.0;
  o.compensator = MechanismCompensatorSpec{{f.configuration(a) + 0.1}, {}};
  double peak = 0.0, settled = -1.0;
  run_mechanism(f, o, [&](const std::string& plant, const Row& row) {
    if (plant != "dae") return;
    peak = std::max(peak, std::abs(row.u(0)));
    const double e = std::abs(row.q(a) - o.compensator->target[0]);
    if (e > kMechanismSettleTolerance) settled = -1.0;
    else if (settled < 0.0) settled = row.t;
  });
  ASSERT_GT(settled, 0.0);
  for (const double scale : {1.0, 1.0 - 1e-9}) {
    o.requirements = {settled * scale, std::nullopt, peak * scale};
    const MechanismRunResult r = run_mechanism(f, o, [](const std::string&, const Row&) {});
    const bool met = scale == 1.0;
    EXPECT_EQ(r.controller_verdict, met ? "pass" : "fail");
    EXPECT_EQ(r.verdict, met ? "pass" : "fail");
    int requirements = 0;
    for (const MechanismCheck& c : r.checks) {
      if (c.kind != "controller") continue;
      ++requirements;
      EXPECT_EQ(c.status, met ? "pass" : "fail") << c.name;
    }
    EXPECT_EQ(requirements, 2);
  }
  // never settled within 0.05 s: +inf, a failed requirement
  o.t_end = 0.05;
  o.requirements = {0.05, 1e-3, std::nullopt};
  const MechanismRunResult early = run_mechanism(f, o, [](const std::string&, const Row&) {});
  EXPECT_EQ(early.controller_verdict, "fail");
  EXPECT_TRUE(std::isinf(early.checks[early.checks.size() - 2].value));
  EXPECT_TRUE(make_mechanism_summary(f, o, early)["checks"][early.checks.size() - 2]["value"].is_null());
  // a DAE plant that stops early: settling and the final error are not checked
  o.t_end = 1.0;
  o.max_steps = 20;
  const MechanismRunResult stopped = run_mechanism(f, o, [](const std::string&, const Row&) {});
  ASSERT_EQ(stopped.dae_status, "solver_failure");
  EXPECT_EQ(stopped.controller_verdict, "not_checked");
  EXPECT_EQ(stopped.checks.back().status, "not_checked");
  EXPECT_THAT(stopped.checks.back().note, ::testing::HasSubstr("the DAE plant stopped (solver_failure)"));
  // settling needs a target
  MechanismRunOptions passive;
  passive.requirements.settle_within = 1.0;
  EXPECT_THAT([&] { validate_mechanism_run(f, passive); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("need a target")));
}

// MechanismRunOptions::plants: one plant alone gives that plant's rows of
// the both-plant run, bit for bit (neither plant reads the other); the
// checks that need the other plant are not_checked, and the requirements
// are judged on the plant that ran; a written run holds the other's CSV
// with its header alone.
TEST(MechanismRun, OnePlantAloneGivesItsRowsOfTheBothPlantRunAndLeavesTheOthersChecksUnchecked) {
  const MechanismFile f = parse_mechanism_file(robot("four-bar.yaml"));
  const int a = f.mechanism->independent()[0];
  MechanismRunOptions o;
  o.t_end = 0.3;
  o.output_dt = 0.01;
  o.compensator = MechanismCompensatorSpec{{f.configuration(a) + 0.1}, {}};
  o.requirements.max_input = 1e6;
  std::map<std::string, std::vector<VecX>> rows;
  auto record = [&](const std::string& plant, const Row& row) {
    VecX x(2 * row.q.size());
    x << row.q, row.dq;
    rows[plant].push_back(x);
  };
  const MechanismRunResult both = run_mechanism(f, o, record);
  const std::map<std::string, std::vector<VecX>> reference = rows;
  for (const Plants plants : {Plants::dae_only, Plants::ode_only}) {
    const bool dae = plants == Plants::dae_only;
    const std::string ran = dae ? "dae" : "ode", missing = dae ? "ode" : "dae";
    rows.clear();
    o.plants = plants;
    const MechanismRunResult r = run_mechanism(f, o, record);
    EXPECT_EQ(rows.count(missing), 0u);
    ASSERT_EQ(rows[ran].size(), reference.at(ran).size());
    for (std::size_t k = 0; k < rows[ran].size(); ++k) EXPECT_TRUE(rows[ran][k] == reference.at(ran)[k]) << ran << " row " << k;
    EXPECT_EQ(dae ? r.ode_status : r.dae_status, "not_run");
    EXPECT_EQ(dae ? r.dae_status : r.ode_status, "complete");
    EXPECT_EQ(r.verdict, "pass");
    ASSERT_EQ(r.checks.size(), both.checks.size());
    for (std::size_t k = 0; k < r.checks.size(); ++k) {
      const MechanismCheck& c = r.checks[k];
      const bool gap = c.name == "max_model_disagreement_q", ode_check = c.name == "energy_balance_ode";
      const bool dae_check = c.kind == "simulation" && !gap && !ode_check;
      const bool needs_missing = gap || (dae ? ode_check : dae_check);
      if (needs_missing) {
        EXPECT_EQ(c.status, "not_checked") << c.name;
        EXPECT_THAT(c.note, ::testing::HasSubstr(dae ? "the ODE plant did not run" : "the DAE plant did not run"));
      } else {
        EXPECT_EQ(c.status, "pass") << c.name;
        // the same rows; the energy balances relative to the reference
        // plant's peak kinetic energy (the ODE's when it runs alone), which
        // agrees with the DAE's to the plants' global error (100 rtol)
        if (c.kind == "simulation" && c.name.rfind("energy_balance", 0) == 0) {
          EXPECT_NEAR(c.value, both.checks[k].value, 100 * o.rtol * both.checks[k].value) << c.name;
        } else if (c.kind == "simulation") {
          EXPECT_EQ(c.value, both.checks[k].value) << c.name;
        }
      }
    }
    EXPECT_THAT(r.checks.back().label, ::testing::StartsWith(dae ? "DAE peak input" : "ODE peak input"));
    EXPECT_EQ(r.controller_verdict, "pass");
    // written: the plant's CSV with its rows, the other's with its header
    // alone, the other's metrics null
    const fs::path dir = fs::temp_directory_path() / ("fivebar-one-plant-" + ran);
    fs::remove_all(dir);
    const MechanismOutputs w = write_mechanism_run(f, o, dir, false);
    EXPECT_EQ(w.summary.at("plants").at(missing).at("status"), "not_run");
    EXPECT_TRUE(w.summary.at("metrics").at(missing).is_null());
    EXPECT_TRUE(w.summary.at("metrics").at(ran).at("peak_input").is_number());
    EXPECT_EQ(w.summary.at("run").at("files").at(missing + ".csv").at("rows"), 0);
    EXPECT_EQ(w.summary.at("run").at("files").at(ran + ".csv").at("rows"), static_cast<long>(reference.at(ran).size()));
    fs::remove_all(dir);
  }
}

TEST(MechanismFile, TheCompensatorRefusesAnUnderactuatedMechanismBeforeItRuns) {
  const MechanismFile f = parse_mechanism_file(robot("andrews.yaml"));
  MechanismRunOptions o;
  o.compensator = MechanismCompensatorSpec{{0.0}, {}};
  EXPECT_THAT([&] { validate_mechanism_run(f, o); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("needs a fully actuated mechanism")));
  const MechanismFile four = parse_mechanism_file(robot("four-bar.yaml"));
  o.compensator = MechanismCompensatorSpec{{0.0, 1.0}, {}};
  EXPECT_THAT([&] { validate_mechanism_run(four, o); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("target (--target-deg) needs 1 values")));
  o.compensator = MechanismCompensatorSpec{{0.0}, {}};
  o.pd = MechanismPd{{1}, {1}, {0}, false};
  EXPECT_THAT([&] { validate_mechanism_run(four, o); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("one input law")));
}

TEST(MechanismFile, AnInputLawThatGivesUpStopsTheRunOnBothPlants) {
  // a law of the caller's (as the Python module hands in) that fails at
  // t > 0.05 s: neither plant retries the step, the run passes the error on
  const MechanismFile f = parse_mechanism_file(robot("four-bar.yaml"));
  MechanismRunOptions o;
  o.t_end = 0.2;
  o.input = [&](double t, const VecX&, const VecX&, VecX* u) {
    if (t > 0.05) throw model::InputError("the law gave up at t = " + std::to_string(t));
    u->setZero();
  };
  long rows = 0;
  double last_row = 0.0;
  EXPECT_THAT([&] {
    run_mechanism(f, o, [&](const std::string&, const Row& row) {
      ++rows;
      last_row = std::max(last_row, row.t);
    });
  }, ::testing::ThrowsMessage<model::InputError>(::testing::HasSubstr("the law gave up")));
  // no row is handed over once the law has given up (a retried step would
  // have let the plants go on past it)
  EXPECT_LE(last_row, 0.05 + 1e-12);
  // the rows before it were handed over: at most the 51 per plant up to
  // 0.05 s, fewer where a plant's step reached past an output time first
  EXPECT_GE(rows, 60);
  EXPECT_LE(rows, 2 * 51);
  o.pd = MechanismPd{{1.0}, {0.1}, {1.5}, false};
  EXPECT_THROW(validate_mechanism_run(f, o), std::invalid_argument);  // a PD and a law of its own
}

TEST(MechanismFile, EveryDaeFormCrossesTheFiveBarsSingularity) {
  // the same free swing with the two other forms: each DAE holds its
  // constraint through the crossing (index1 the accelerations', index3 the
  // positions') and reaches t_end, where the reduced ODE cannot go; what
  // each form pays is in the drift it leaves (docs/mechanisms.md)
  const MechanismFile f = parse_mechanism_file(robot("five-bar.yaml"));
  for (const dae::Formulation form : {dae::Formulation::index1, dae::Formulation::index3}) {
    MechanismRunOptions o;
    o.t_end = 1.2;
    o.formulation = form;
    int crossings = 0;
    double last = 0.0, drift = 0.0;
    const MechanismRunResult r = run_mechanism(f, o, [&](const std::string& plant, const Row& row) {
      if (plant != "dae") return;
      const double s = std::sin(row.q(0) + row.q(2) - row.q(1) - row.q(3));
      if (last != 0.0 && s * last < 0.0) ++crossings;
      last = s;
      drift = std::max(drift, row.closure());
    });
    EXPECT_EQ(r.dae_status, "complete") << dae::to_string(form) << ": " << r.dae_reason;
    EXPECT_EQ(r.ode_status, "singular") << dae::to_string(form);
    EXPECT_GE(crossings, 1) << dae::to_string(form);
    // index1's drift grows with the integration error (measured 1.9e-7 m
    // over 1.5 s at rtol 1e-8), index3's stays at its Newton tolerance
    EXPECT_LT(drift, form == dae::Formulation::index1 ? 1e3 * o.rtol : 10 * o.rtol) << dae::to_string(form);
  }
}

TEST(MechanismFile, ThePlantsIntegrateTheWorkOfAPdLawAndADamperForTheEnergyBalance) {
  // The slider-crank with a damper beside its spring, its crank driven to
  // 90 deg by a PD law: T + V is no longer held, it changes by W (the PD
  // law's work less the damper's dissipation). Both plants' E - E0 - W stay
  // at integration error (rtol 1e-9; the run's limit is 1e3 rtol of the scale),
  // while E - E0 itself moves by a good part of the scale, so the balance
  // is not held by accident.
  std::string text = slurp(robot("slider-crank.yaml"));
  const std::string spring = "stiffness: 200, rest_length: 0.1";
  text.replace(text.find(spring), spring.size(), spring + ", damping: 4");
  const MechanismFile f = parse_mechanism_text(text, "damped-slider-crank.yaml");
  MechanismRunOptions o;
  o.t_end = 1.0;
  o.rtol = 1e-9;
  o.pd = MechanismPd{{0.5}, {0.05}, {std::numbers::pi / 2}};
  double largest_change = 0.0, largest_work = 0.0, e0 = std::nan("");
  const MechanismRunResult r = run_mechanism(f, o, [&](const std::string& plant, const Row& row) {
    if (plant != "dae") return;
    if (std::isnan(e0)) e0 = row.energy;
    largest_change = std::max(largest_change, std::abs(row.energy - e0));
    largest_work = std::max(largest_work, std::abs(row.work));
  });
  ASSERT_EQ(r.verdict, "pass");
  for (const MechanismCheck& c : r.checks) {
    if (c.name.rfind("energy_balance", 0) != 0) continue;
    EXPECT_EQ(c.status, "pass") << c.name;
    // at integration error: 100 rtol (measured 2.8e-9 on the DAE, 5e-10 on
    // the ODE), ten times inside the run's own limit of 1e3 rtol
    EXPECT_LT(c.value, 100 * o.rtol) << c.name;
  }
  EXPECT_GT(largest_work, 1e-2);
  EXPECT_GT(largest_change, 1e-2);
}

TEST(MechanismRun, AShortPassiveRunFromRestHoldsItsEnergyBalance) {
  // 2 ms from rest: T reaches only ~1e-5 J while the integration error in E
  // goes with m g dq; judged against T alone the DAE's balance read 5e-5
  // (a false failure). The scale E_m = m L (g + L / 2 s^-2) of the
  // four-bar: 0.6 kg in all, its size 0.35 m (the coupler's far pin).
  const MechanismFile f = parse_mechanism_file(robot("four-bar.yaml"));
  EXPECT_NEAR(f.mechanism->energy_reference(), 0.6 * 0.35 * (9.81 + 0.175), 1e-12);
  MechanismRunOptions o;
  o.t_end = 0.002;
  const MechanismRunResult r = run_mechanism(f, o, [](const std::string&, const Row&) {});
  EXPECT_EQ(r.verdict, "pass");
  for (const MechanismCheck& c : r.checks) {
    if (c.name.rfind("energy_balance", 0) != 0) continue;
    EXPECT_LT(c.value, 10 * o.rtol) << c.name;  // integration error, 100 times inside the limit
  }
}

TEST(MechanismFile, TheSingularityThresholdOfTheFileStopsTheOdeWhereItSays) {
  // the free five-bar's measure |sin(q1 + q3 - q2 - q4)| falls from 0.52
  // at t = 0.99 s to 0 at 1.03 s (0.013 per 1 ms output step there): with
  // a threshold of 0.3 the ODE stops before the default's 1.03 s, where
  // the measure passes 0.3 (the DAE's rows show it), its last row within
  // two output steps of the crossing
  std::string text = slurp(robot("five-bar.yaml"));
  text += "singularity_threshold: 0.3\n";
  const MechanismFile f = parse_mechanism_text(text, "five-bar-0.3.yaml");
  EXPECT_EQ(f.singularity_threshold, 0.3);
  MechanismRunOptions o;
  o.t_end = 1.5;
  double measure_at_stop = -1.0;
  MechanismRunResult r;
  std::vector<std::pair<double, double>> dae_measure;
  r = run_mechanism(f, o, [&](const std::string& plant, const Row& row) {
    if (plant == "dae") dae_measure.emplace_back(row.t, std::abs(std::sin(row.q(0) + row.q(2) - row.q(1) - row.q(3))));
  });
  EXPECT_EQ(r.ode_status, "singular") << r.ode_reason;
  EXPECT_LE(r.ode_t, 1.02 + 1e-12);
  for (const auto& [t, m] : dae_measure) {
    if (t <= r.ode_t) measure_at_stop = m;
  }
  // the last ODE row is before the crossing of 0.3, the next output time after it
  EXPECT_GE(measure_at_stop, 0.3);
  EXPECT_LT(measure_at_stop, 0.3 + 2 * 0.013);
  // out of range: refused at its line with the key
  for (const char* bad : {"singularity_threshold: 0\n", "singularity_threshold: 1.5\n"}) {
    try {
      parse_mechanism_text(slurp(robot("five-bar.yaml")) + bad, "bad.yaml");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(": singularity_threshold: "), std::string::npos) << e.what();
    }
  }
}

TEST(MechanismFile, RefusesListsLongerThanTheLimit) {
  std::string text = "kind: linkage\nbodies:\n";
  for (std::size_t i = 0; i <= kMaxLinkageItems; ++i) text += "  - {name: b" + std::to_string(i) + ", mass: 1, inertia: 1}\n";
  try {
    parse_mechanism_text(text, "big.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("big.yaml:3:3: bodies: 201 entries exceed the limit of 200"), std::string::npos) << e.what();
  }
}

struct BadFile {
  const char* text;
  const char* where;  ///< "line:column: key path" expected in the message
  const char* what;
};

TEST(MechanismFile, RefusesBadFilesWithLineColumnAndKeyPath) {
  const std::string head =
      "kind: linkage\n"                                                               // 1
      "bodies:\n"                                                                     // 2
      "  - {name: crank, mass: 0.1, com: [0.05, 0], inertia: 1e-4}\n"                 // 3
      "  - {name: rod, mass: 0.3, com: [0.1, 0], inertia: 1e-3}\n"                    // 4
      "  - {name: slider, mass: 1, inertia: 1e-3}\n";                                 // 5
  const std::string joints =
      "joints:\n"                                                                     // 6
      "  - {name: theta, parent: ground, child: crank}\n"                             // 7
      "  - {name: phi, parent: crank, child: rod, parent_point: [0.05, 0]}\n"         // 8
      "  - {name: x, type: prismatic, parent: ground, child: slider}\n";              // 9
  const std::string rest =
      "closures:\n"                                                                   // 10
      "  - {name: pin, body_a: rod, point_a: [0.2, 0], body_b: slider}\n"             // 11
      "actuated: [theta]\n"                                                           // 12
      "configuration: {q_deg: [30, -37, 0.24]}\n";                                    // 13
  ASSERT_NO_THROW(parse_mechanism_text(head + joints + rest, "ok.yaml"));
  const BadFile cases[] = {
      {"kind: linkage\nbodies:\n  - {name: a, mas: 1, inertia: 1}\n", "3:15: bodies[0].mas", "did you mean 'mass'"},
      {"kind: linkage\nbodies:\n  - {name: a, mass: -1, inertia: 1}\n", "3:21: bodies[0].mass", "must be > 0"},
      {"kind: four_bar\n", "1:7: kind", "expected 'linkage'"},
      {nullptr, "7:42: joints[0].child", "'crnk' names no body"},
      {nullptr, "8:", "joints[1].child", },
      {nullptr, "13:", "cannot be assembled"},
      {nullptr, "12:", "leave 1 independent coordinates, but the actuated and free joints number 2"},
      {nullptr, "13:24: configuration.q_deg", "expected a list of 3 numbers"},
  };
  std::string texts[8];
  texts[3] = head + "joints:\n  - {name: theta, parent: ground, child: crnk}\n"
                    "  - {name: phi, parent: crank, child: rod, parent_point: [0.05, 0]}\n"
                    "  - {name: x, type: prismatic, parent: ground, child: slider}\n" + rest;
  // a second parent for the crank (rod's joint names the crank as child)
  texts[4] = head + "joints:\n  - {name: theta, parent: ground, child: crank}\n"
                    "  - {name: phi, parent: rod, child: crank}\n"
                    "  - {name: x, type: prismatic, parent: ground, child: slider}\n" + rest;
  // a rod too short to reach the slider's line from the crank
  texts[5] = head + joints + "closures:\n  - {name: pin, body_a: rod, point_a: [0.2, 0], body_b: slider, point_b: [0, 1]}\n"
                             "actuated: [theta]\nconfiguration: {q_deg: [30, -37, 0.24]}\n";
  texts[6] = head + joints + "closures:\n  - {name: pin, body_a: rod, point_a: [0.2, 0], body_b: slider}\n"
                             "actuated: [theta, x]\nconfiguration: {q_deg: [30, -37, 0.24]}\n";
  texts[7] = head + joints + "closures:\n  - {name: pin, body_a: rod, point_a: [0.2, 0], body_b: slider}\n"
                             "actuated: [theta]\nconfiguration: {q_deg: [30, -37]}\n";
  for (std::size_t i = 0; i < std::size(cases); ++i) {
    const std::string text = cases[i].text ? std::string(cases[i].text) : texts[i];
    try {
      parse_mechanism_text(text, "m.yaml");
      ADD_FAILURE() << "case " << i << " accepted";
    } catch (const ScenarioError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(std::string("m.yaml:") + cases[i].where), std::string::npos) << "case " << i << ": " << msg;
      EXPECT_NE(msg.find(cases[i].what), std::string::npos) << "case " << i << ": " << msg;
    }
  }
}

}  // namespace
}  // namespace fivebar::validation

namespace fivebar::validation {
namespace {

/// A hanging chain of n pendulum links, every joint free (nc = 0).
std::string chain_text(int n) {
  std::ostringstream bodies, joints, free, q;
  bodies << "bodies:\n";
  joints << "joints:\n";
  free << "free: [";
  q << "configuration: {q_deg: [";
  for (int i = 0; i < n; ++i) {
    bodies << "  - {name: b" << i << ", mass: 1, com: [0.05, 0], inertia: 1e-3}\n";
    joints << "  - {name: j" << i << ", parent: ";
    if (i == 0) {
      joints << "ground, child: b0}\n";
    } else {
      joints << "b" << i - 1 << ", child: b" << i << ", parent_point: [0.1, 0]}\n";
    }
    free << (i ? ", j" : "j") << i;
    q << (i ? ", 1" : "-80");
  }
  return "kind: linkage\ngravity: 9.81\n" + bodies.str() + joints.str() + free.str() + "]\n" + q.str() + "]}\n";
}

TEST(MechanismFile, AMechanismOfMoreCoordinatesThanARowHoldsIsRefusedWhereItsJointsAre) {
  // the rows hold plant::kRowCapacity coordinates inline: that many run,
  // one more is refused by the reader at the joints list (its first item: line n + 5)
  const int n = plant::kRowCapacity + 1;
  try {
    parse_mechanism_text(chain_text(n), "chain.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    const std::string expected = "chain.yaml:" + std::to_string(n + 5) + ":3: joints: 17 coordinates exceed the 16";
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
  const MechanismFile f = parse_mechanism_text(chain_text(plant::kRowCapacity), "chain.yaml");
  ASSERT_EQ(f.mechanism->nq(), plant::kRowCapacity);
  MechanismRunOptions o;
  o.t_end = 0.01;
  o.output_dt = 0.005;
  int rows = 0;
  const MechanismRunResult r = run_mechanism(f, o, [&](const std::string&, const Row& row) {
    ++rows;
    EXPECT_EQ(row.q.size(), plant::kRowCapacity);
    EXPECT_EQ(row.dq.size(), plant::kRowCapacity);
    EXPECT_EQ(row.phi.size(), 0);  // no loop
  });
  EXPECT_EQ(r.dae_status, "complete") << r.dae_reason;
  EXPECT_EQ(r.ode_status, "complete") << r.ode_reason;
  EXPECT_EQ(rows, 6);  // t = 0, 0.005, 0.01 for each plant
}

TEST(MechanismFile, ARunOfAMechanismBuiltInCodeWithMoreCoordinatesThanARowHoldsIsRefusedBeforeItStarts) {
  // no file reader in between: run_mechanism's own check names the source
  model::LinkageDescription d;
  d.gravity = 0.0;
  const auto named = [](const char* prefix, int i) {
    std::string name(prefix);
    name += std::to_string(i);
    return name;
  };
  for (int i = 0; i <= plant::kRowCapacity; ++i) {
    d.bodies.push_back({named("b", i), 1.0, Vec2(0.05, 0.0), 1e-3});
    model::LinkageJoint j;
    j.name = named("j", i);
    j.parent = i == 0 ? model::kGround : i - 1;
    j.child = i;
    j.parent_point = i == 0 ? Vec2::Zero() : Vec2(0.1, 0.0);
    d.joints.push_back(j);
    d.free.push_back(i);
  }
  MechanismFile f;
  f.source = "code";
  f.mechanism = std::make_shared<const model::PlanarLinkage>(std::move(d));
  f.configuration = model::VecX::Zero(f.mechanism->nq());
  bool called = false;
  try {
    run_mechanism(f, MechanismRunOptions{}, [&](const std::string&, const Row&) { called = true; });
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("code: 17 coordinates exceed the 16 a run's output rows hold"));
  }
  EXPECT_FALSE(called);
}

}  // namespace
}  // namespace fivebar::validation
