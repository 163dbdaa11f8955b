// plant::Driver against a stepper whose motion is known exactly: the state
// (s, v) = (t, 2t) in steps of fixed length, its dense output the exact
// line, its margin 1 - s. The margin falls to a threshold th at t = 1 - th,
// which the driver must find by bisection on the dense output whatever the
// step and output grids are.
#include "plant/driver.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace fivebar::plant {
namespace {

constexpr double kThreshold = 0.25;
constexpr double kCrossing = 1.0 - kThreshold;  // margin 1 - t = threshold

class LineStepper final : public Stepper {
 public:
  double h = 0.3;            ///< step length
  bool honour_stop = true;   ///< shortens the step to an exact stop
  double nan_after = 1e300;  ///< a step ending past this time gives NaN
  std::function<void(double)> before_step;  ///< may throw StepFailure
  int steps = 0, restarts = 0;
  double restart_t = std::numeric_limits<double>::quiet_NaN();

  void init(double t0) {
    t_ = prev_ = t0;
    exact(t0, x_.data());
  }
  int size() const override { return 2; }
  double stepper_time() const override { return t_; }
  const double* stepper_state() const override { return x_.data(); }
  void step(double t_goal, bool stop) override {
    if (before_step) before_step(t_);
    prev_ = t_;
    t_ += stop && honour_stop ? std::min(h, t_goal - t_) : h;
    exact(t_, x_.data());
    if (t_ > nan_after) x_[1] = std::numeric_limits<double>::quiet_NaN();
    ++steps;
  }
  void interpolate(double t, double* x) override {
    // the dense output is asked for inside the last step only
    EXPECT_GE(t, prev_);
    EXPECT_LE(t, t_);
    exact(t, x);
  }
  void restart(double t, const double* x) override {
    ++restarts;
    restart_t = t;
    t_ = prev_ = t;
    x_ = {x[0], x[1]};
  }
  double margin(const double* x) const override {
    ++margins;
    return 1.0 - x[0];
  }
  mutable int margins = 0;  ///< margin evaluations
  double speed(const double* x) const override { return x[1]; }
  std::string component_name(int i) const override { return i == 0 ? "s" : "v"; }
  std::string describe() const override { return "line stepper"; }

 private:
  static void exact(double t, double* x) {
    x[0] = t;
    x[1] = 2.0 * t;
  }
  double t_ = 0.0, prev_ = 0.0;
  std::vector<double> x_ = {0.0, 0.0};
};

struct Fixture : ::testing::Test {
  LineStepper stepper;
  Driver driver{stepper, {kThreshold, 1000, "TOO_MANY_STEPS"}};
  void SetUp() override {
    stepper.init(0.0);
    driver.reset(0.0);
  }
  /// the bisection's resolution at t ~ 1: a few ulps
  static double ulps(int n) { return n * std::numeric_limits<double>::epsilon(); }
};

using DriverTest = Fixture;

TEST_F(DriverTest, OutputsAreTheDenseOutputAtTheirTimes) {
  for (int k = 1; k <= 5; ++k) {
    const double t = 0.1 * k;
    ASSERT_EQ(driver.advance_to(t, false), Status::ok);
    EXPECT_EQ(driver.time(), t);
    EXPECT_EQ(driver.state()[0], t);
    EXPECT_EQ(driver.state()[1], 2.0 * t);
  }
  EXPECT_EQ(stepper.steps, 2);  // 0.3 and 0.6 cover 0.1 .. 0.5
  EXPECT_EQ(driver.steps(), 2);
}

TEST_F(DriverTest, ACrossingInsideAStepIsFoundByBisection) {
  // steps 0.3, 0.6, 0.9: the margin at 0.9 is below the threshold
  EXPECT_EQ(driver.advance_to(1.0, false), Status::singular);
  EXPECT_NEAR(driver.time(), kCrossing, ulps(8));
  EXPECT_NEAR(stepper.margin(driver.state().data()), kThreshold, ulps(8));
  EXPECT_EQ(driver.stop_reason(), "singularity margin fell to the threshold");
  // the peaks leave out the step that ended past the crossing: the speed 2t at t = 0.6
  EXPECT_EQ(driver.step_peaks().velocity, 1.2);
  // a stopped driver stays stopped
  EXPECT_EQ(driver.advance_to(2.0, false), Status::singular);
}

TEST_F(DriverTest, ACrossingBeyondTheOutputTimeInsideTheLastStepStopsTheNextCall) {
  // The step to 0.9 covers the outputs 0.7 and 0.8 and the crossing at 0.75
  // between them: 0.7 is delivered, the call for 0.8 stops at the crossing
  // without stepping (a plant that forgot the crossing would deliver 0.8,
  // past it).
  for (const double t : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7}) ASSERT_EQ(driver.advance_to(t, false), Status::ok) << t;
  EXPECT_EQ(driver.state()[0], 0.7);
  const int steps = stepper.steps;
  EXPECT_EQ(driver.advance_to(0.72, false), Status::ok);  // still before the crossing
  EXPECT_EQ(driver.advance_to(0.8, false), Status::singular);
  EXPECT_EQ(stepper.steps, steps);
  EXPECT_NEAR(driver.time(), kCrossing, ulps(8));
}

TEST_F(DriverTest, AnExactStopIsAShortStepOrARestartAtTheStop) {
  // a stepper that honours the stop lands on it
  ASSERT_EQ(driver.advance_to(0.1, true), Status::ok);
  EXPECT_EQ(stepper.stepper_time(), 0.1);
  EXPECT_EQ(stepper.restarts, 0);
  // one that steps past is restarted at the stop, from the output state
  stepper.honour_stop = false;
  ASSERT_EQ(driver.advance_to(0.2, true), Status::ok);
  EXPECT_EQ(stepper.restarts, 1);
  EXPECT_EQ(stepper.restart_t, 0.2);
  EXPECT_EQ(stepper.stepper_time(), 0.2);
  EXPECT_EQ(stepper.stepper_state()[0], 0.2);
  // a stepper already past the stop at the call is restarted there without a step
  ASSERT_EQ(driver.advance_to(0.25, false), Status::ok);  // steps to 0.5
  const int steps = stepper.steps;
  ASSERT_EQ(driver.advance_to(0.3, true), Status::ok);
  EXPECT_EQ(stepper.steps, steps);
  EXPECT_EQ(stepper.restarts, 2);
  EXPECT_EQ(stepper.restart_t, 0.3);
}

TEST_F(DriverTest, AFailureInsideTheSingularBandIsASingularStop) {
  // the band: margin < 2 threshold = 0.5, i.e. t > 0.5
  stepper.before_step = [](double t) {
    if (t > 0.55) throw StepFailure("FLAG", " (solver detail)", "; band detail");
  };
  EXPECT_EQ(driver.advance_to(1.0, false), Status::singular);
  EXPECT_EQ(driver.time(), 0.6);  // the last accepted step
  EXPECT_EQ(driver.state()[0], 0.6);
  EXPECT_NE(driver.stop_reason().find("FLAG at t = 0.6 s"), std::string::npos) << driver.stop_reason();
  EXPECT_NE(driver.stop_reason().find("the run reached the singular band; band detail"), std::string::npos);
}

TEST_F(DriverTest, AFailureOutsideTheBandIsASolverErrorWithItsFlagTimeAndState) {
  stepper.before_step = [](double t) {
    if (t > 0.25) throw StepFailure("FLAG", " (solver detail)", "; band detail");
  };
  try {
    driver.advance_to(1.0, false);
    FAIL() << "no SolverError";
  } catch (const SolverError& e) {
    EXPECT_EQ(e.flag_name(), "FLAG");
    EXPECT_EQ(e.time(), 0.3);
    EXPECT_EQ(e.last_state(), (std::vector<double>{0.3, 0.6}));
    EXPECT_EQ(std::string(e.what()), "line stepper failed at t = 0.3 s on the way to 1 s: FLAG (solver detail)");
  }
}

TEST_F(DriverTest, TooManyStepsInOneCallIsAFailureWithTheLimitsFlag) {
  LineStepper s;
  s.h = 0.01;
  Driver d(s, {kThreshold, 5, "TOO_MANY_STEPS"});
  s.init(0.0);
  d.reset(0.0);
  ASSERT_EQ(d.advance_to(0.05, false), Status::ok);  // five steps
  try {
    d.advance_to(0.2, false);
    FAIL() << "no SolverError";
  } catch (const SolverError& e) {
    EXPECT_EQ(e.flag_name(), "TOO_MANY_STEPS");
    EXPECT_NEAR(e.time(), 0.1, 1e-15);  // five more steps were taken
  }
}

TEST_F(DriverTest, ANonFiniteStateIsADivergenceThatKeepsTheLastOutput) {
  stepper.nan_after = 0.5;
  ASSERT_EQ(driver.advance_to(0.3, false), Status::ok);
  EXPECT_EQ(driver.advance_to(0.5, false), Status::diverged);  // the step to 0.6 gives NaN
  EXPECT_EQ(driver.time(), 0.3);
  EXPECT_EQ(driver.state()[1], 0.6);
  EXPECT_EQ(driver.stop_reason(), "the state component v became non-finite in the step from t = 0.300000 s");
}

TEST_F(DriverTest, AnEvaluationsNonFiniteErrorIsADivergence) {
  stepper.before_step = [](double t) {
    if (t > 0.25) throw NonFiniteError("the controller's torque is not finite");
  };
  EXPECT_EQ(driver.advance_to(1.0, false), Status::diverged);
  EXPECT_EQ(driver.stop_reason(), "the controller's torque is not finite");
}

TEST_F(DriverTest, TheWatchsStepBudgetStopsAtTheStepJustTaken) {
  const RunWatch watch(2, std::nullopt, nullptr);
  driver.set_watch(&watch);
  EXPECT_EQ(driver.advance_to(1.0, false), Status::stopped);
  EXPECT_EQ(driver.stop_cause(), StopCause::step_limit);
  EXPECT_NEAR(driver.time(), 0.9, 1e-15);  // the third step exceeded the budget of two
  EXPECT_EQ(driver.state()[0], driver.time());
}

TEST_F(DriverTest, AnInterruptStopsAfterTheNextStep) {
  std::atomic<bool> interrupt{false};
  const RunWatch watch(1000, std::nullopt, &interrupt);
  driver.set_watch(&watch);
  ASSERT_EQ(driver.advance_to(0.3, false), Status::ok);
  interrupt = true;
  EXPECT_EQ(driver.advance_to(0.5, false), Status::stopped);
  EXPECT_EQ(driver.stop_cause(), StopCause::interrupted);
  EXPECT_EQ(driver.time(), 0.6);
}

TEST_F(DriverTest, ARestartedPlantForgetsACrossingOfItsOldIntegration) {
  for (const double t : {0.3, 0.6, 0.7}) ASSERT_EQ(driver.advance_to(t, false), Status::ok);  // crossing 0.75 pending
  stepper.restart(0.7, driver.state().data());
  driver.restarted();
  stepper.h = 0.01;  // the new integration meets the crossing again, in short steps
  EXPECT_EQ(driver.advance_to(0.74, false), Status::ok);
  EXPECT_EQ(driver.advance_to(0.8, false), Status::singular);
  EXPECT_NEAR(driver.time(), kCrossing, ulps(8));
}

TEST_F(DriverTest, DiscreteUpdatesComeAtTheirInstantsWithTheStepperStoppedThere) {
  // updates every 0.04 from t0 = 0, outputs every 0.1, steps of 0.3 cut at
  // each instant: the update sees the state at its instant exactly
  LineStepper s;
  Driver d(s, {kThreshold, 1000, "TOO_MANY_STEPS"});
  std::vector<double> at, seen;
  d.set_discrete_update(0.04, [&](double t) {
    at.push_back(t);
    seen.push_back(d.state()[0]);
    s.restart(t, d.state().data());  // as a plant restarts with the new input
    d.restarted();
  });
  s.init(0.0);
  d.reset(0.0);
  for (const double t : {0.1, 0.2}) ASSERT_EQ(d.advance_to(t, false), Status::ok);
  // 0.04 k for k = 1..5; 0.2 = 5 x 0.04 to within 1e-12 is taken at the output time itself
  ASSERT_EQ(at.size(), 5u);
  for (std::size_t k = 0; k < at.size(); ++k) {
    const double instant = k + 1 == at.size() ? 0.2 : 0.04 * static_cast<double>(k + 1);
    EXPECT_EQ(at[k], instant) << k;
    EXPECT_EQ(seen[k], instant) << k;  // the stepper stopped there: its state is the line's at the instant
  }
  // a stop before the next instant: no update after it
  ASSERT_EQ(d.advance_to(1.0, false), Status::singular);
  EXPECT_NEAR(d.time(), kCrossing, ulps(8));
  EXPECT_EQ(at.size(), 18u);  // 0.04 k <= 0.75 for k <= 18
}

TEST_F(DriverTest, ANegativeThresholdMeansNoSingularityStopAndNoMarginEvaluation) {
  // a plant that holds its constraints through singularities (the general
  // DAE): past the line's margin 0.25 at t = 0.75, no stop, no band, and the
  // margin never asked for; a failure is then a SolverError wherever it is
  LineStepper s;
  Driver d(s, {-1.0, 1000, "TOO_MANY_STEPS"});
  s.init(0.0);
  d.reset(0.0);
  EXPECT_EQ(d.advance_to(1.2, false), Status::ok);
  EXPECT_EQ(s.margins, 0);
  s.before_step = [](double) { throw StepFailure("FLAG", " (detail)"); };
  EXPECT_THROW(d.advance_to(2.0, false), SolverError);
  EXPECT_EQ(s.margins, 0);
}

TEST_F(DriverTest, TimeMustNotGoBack) {
  ASSERT_EQ(driver.advance_to(0.3, false), Status::ok);
  EXPECT_THROW(driver.advance_to(0.2, false), std::invalid_argument);
  EXPECT_EQ(driver.advance_to(0.3, false), Status::ok);  // the same time: nothing to do
}

}  // namespace
}  // namespace fivebar::plant
