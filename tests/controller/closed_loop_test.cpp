/// Closed-loop behaviour of the controllers on both plants.

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "controller/baselines.hpp"
#include "controller/gain_design.hpp"
#include "controller/output_feedback.hpp"
#include "controller/sampled.hpp"
#include "controller/saturation.hpp"
#include "support/closed_loop.hpp"
#include "support/configurations.hpp"

namespace fivebar::controller {
namespace {

using fivebar::testing::LoopRun;
using fivebar::testing::LoopSample;
using fivebar::testing::PlantKind;
using fivebar::testing::paper_final;
using fivebar::testing::paper_initial;
using fivebar::testing::run_loop;
using fivebar::testing::settling_time;

OutputFeedbackGains paper_gains(double L) {
  OutputFeedbackGains g;  // a = 2, b = 1, c1 = 1 (the project's defaults, docs/controller.md)
  g.L = L;
  return g;
}

OutputFeedback compensator(double L, const Vec2& qd, ControlLaw law = ControlLaw::first_line) {
  OutputFeedbackOptions o;
  o.law = law;
  return OutputFeedback(model::Parameters{}, qd, paper_gains(L), o);
}

class BothPlants : public ::testing::TestWithParam<PlantKind> {};

std::string plant_name(const ::testing::TestParamInfo<PlantKind>& param_info) {
  return fivebar::testing::to_string(param_info.param);
}

/// Largest |z2 - z2hat| (true actuated velocity minus its estimate) at the last sample.
double final_observer_error(const LoopRun& r) {
  const LoopSample& s = r.samples.back();
  return (s.dq.head<2>() - Vec2(s.xi[2], s.xi[3])).cwiseAbs().maxCoeff();
}

TEST_P(BothPlants, PaperMoveConvergesWithL20InBothDirections) {
  for (const auto& [from, to] : {std::pair{paper_initial(), paper_final()}, std::pair{paper_final(), paper_initial()}}) {
    const LoopRun r = run_loop(GetParam(), compensator(20.0, to), from, 1.0);
    const double t_settle = settling_time(r, to, 1e-4);
    std::printf("%s L = 20: settles (|q - qd| < 1e-4) at t = %.3f s, final observer error %.2e rad/s, %ld steps\n",
                r.plant.c_str(), t_settle, final_observer_error(r), r.stats.steps);
    ASSERT_EQ(r.status, plant::Status::ok);
    EXPECT_GT(t_settle, 0.0);
    EXPECT_LT(t_settle, 1.0);
    // the estimate of the velocity converges with the state: below 1e-3 rad/s at 1 s
    EXPECT_LT(final_observer_error(r), 1e-3);
  }
}

TEST_P(BothPlants, LyapunovFunctionDecreasesAlongTheWholeMove) {
  // V2 of the proof along the run. The bound (32) on its derivative needs
  // Assumption 1, ||dq|| <= k_v with k_v = c1 / (6 ||P|| k_phi) (Remark 1),
  // which the move violates by four orders of magnitude (printed). What is
  // asserted is stronger than what the theorem gives: V2 never increases
  // from one 1 ms sample to the next (beyond 1e-9 relative, the integration
  // error) over the whole move, until it reaches the floor 1e-14 V2(0).
  const OutputFeedbackGains g = paper_gains(20.0);
  const GainDesign d = design_gains(model::Parameters{}, g);
  const double k_v = g.c1 / (6.0 * d.p_norm * d.k_phi);
  const LoopRun r = run_loop(GetParam(), compensator(20.0, paper_final()), paper_initial(), 1.0);
  ASSERT_EQ(r.status, plant::Status::ok);
  auto v2 = [&](const LoopSample& s) {
    const Vec2 z1 = s.q.head<2>() - paper_final();
    return calc_lyapunov_v2(g, d.p_matrix, z1, s.dq.head<2>(), Vec2(s.xi[0], s.xi[1]), Vec2(s.xi[2], s.xi[3]));
  };
  const double floor = 1e-14 * v2(r.samples.front());
  double largest_increase = 0.0;
  double peak_speed = 0.0;
  for (std::size_t k = 1; k < r.samples.size(); ++k) {
    peak_speed = std::max(peak_speed, r.samples[k].dq.head<2>().norm());
    const double prev = v2(r.samples[k - 1]), next = v2(r.samples[k]);
    if (prev < floor) break;
    largest_increase = std::max(largest_increase, (next - prev) / prev);
  }
  std::printf("%s: k_v = %.3e rad/s against peak ||dq|| = %.1f rad/s; V2(0) = %.3e, largest relative increase %.2e\n",
              r.plant.c_str(), k_v, peak_speed, v2(r.samples.front()), largest_increase);
  EXPECT_GT(peak_speed, k_v);  // the premise is violated during the transient
  EXPECT_LE(largest_increase, 1e-9);
}

TEST_P(BothPlants, PaperMoveConvergesWithTheStiffL800) {
  const LoopRun r = run_loop(GetParam(), compensator(800.0, paper_final()), paper_initial(), 1.0);
  const double t_settle = settling_time(r, paper_final(), 1e-4);
  double peak_u = 0.0;
  for (const LoopSample& s : r.samples) peak_u = std::max(peak_u, s.u.cwiseAbs().maxCoeff());
  std::printf("%s L = 800: settles at t = %.3f s, peak torque %.3g N m, %ld steps\n", r.plant.c_str(), t_settle,
              peak_u, r.stats.steps);
  ASSERT_EQ(r.status, plant::Status::ok);
  EXPECT_GT(t_settle, 0.0);
  EXPECT_LT(t_settle, 0.1);
}

TEST_P(BothPlants, PrintedSecondLineOf31DoesNotConverge) {
  // docs/paper-erratum.md: the printed line feeds position back with the
  // wrong sign; the move runs away into the singularity.
  const LoopRun r = run_loop(GetParam(), compensator(20.0, paper_final(), ControlLaw::printed_second_line),
                             paper_initial(), 1.0);
  std::printf("%s printed (31): status %s at t = %.4f s\n", r.plant.c_str(),
              r.status == plant::Status::singular ? "singular" : "ok", r.samples.back().t);
  EXPECT_EQ(r.status, plant::Status::singular);
  EXPECT_LT(settling_time(r, paper_final(), 1e-4), 0.0);
}

TEST_P(BothPlants, SaturatedTorqueNeverExceedsTheLimitAndL20StillConverges) {
  const SaturatedController c(std::make_unique<OutputFeedback>(compensator(20.0, paper_final())), Vec2(5.0, 5.0));
  const LoopRun r = run_loop(GetParam(), c, paper_initial(), 1.0);
  double peak_u = 0.0;
  for (const LoopSample& s : r.samples) peak_u = std::max(peak_u, s.u.cwiseAbs().maxCoeff());
  const double t_settle = settling_time(r, paper_final(), 1e-4);
  std::printf("%s L = 20, |u| <= 5: peak %.6f N m, settles at %.3f s\n", r.plant.c_str(), peak_u, t_settle);
  ASSERT_EQ(r.status, plant::Status::ok);
  EXPECT_LE(peak_u, 5.0);
  EXPECT_GT(t_settle, 0.0);
  EXPECT_LT(t_settle, 1.0);
}

TEST_P(BothPlants, SaturatedL800RunsIntoTheSingularity) {
  // Measured and documented in docs/controller.md: with |u_i| <= 5 N m the
  // L = 800 loop does not converge; both plants stop singular at t = 0.560 s
  // with the paper's (commanded-v) observer, and at 0.546 s with the
  // applied-v observer.
  for (ObserverInput input : {ObserverInput::commanded, ObserverInput::applied}) {
    OutputFeedbackOptions o;
    o.observer_input = input;
    o.torque_limit = Vec2(5.0, 5.0);
    const SaturatedController c(std::make_unique<OutputFeedback>(model::Parameters{}, paper_final(), paper_gains(800.0), o),
                                Vec2(5.0, 5.0));
    const LoopRun r = run_loop(GetParam(), c, paper_initial(), 1.0);
    const double expected = input == ObserverInput::commanded ? 0.5604 : 0.5457;
    std::printf("%s L = 800, |u| <= 5, %s observer input: %s at t = %.4f s\n", r.plant.c_str(),
                input == ObserverInput::commanded ? "commanded" : "applied",
                r.status == plant::Status::singular ? "singular" : "ok", r.samples.back().t);
    EXPECT_EQ(r.status, plant::Status::singular);
    EXPECT_NEAR(r.samples.back().t, expected, 2e-3);
    for (const LoopSample& s : r.samples) ASSERT_LE(s.u.cwiseAbs().maxCoeff(), 5.0);
  }
}

TEST_P(BothPlants, PdGravityConverges) {
  const PdGravity c(model::Parameters{}, paper_final(), PdGravityGains{});
  const LoopRun r = run_loop(GetParam(), c, paper_initial(), 3.0);
  const double t_settle = settling_time(r, paper_final(), 1e-3);
  std::printf("%s pd_gravity Kp = 20, Kd = 2: settles (1e-3 rad) at %.3f s\n", r.plant.c_str(), t_settle);
  ASSERT_EQ(r.status, plant::Status::ok);
  EXPECT_GT(t_settle, 0.0);
}

SampledController sampled(double L, double period) {
  SamplingOptions s;
  s.period = period;
  return SampledController(std::make_unique<OutputFeedback>(compensator(L, paper_final())), s);
}

TEST_P(BothPlants, SampledAtOneKilohertzTheL20MoveConverges) {
  const LoopRun r = fivebar::testing::run_loop(GetParam(), sampled(20.0, 1e-3), paper_initial(), 1.0);
  const double t_settle = settling_time(r, paper_final(), 1e-4);
  std::printf("%s sampled Ts = 1 ms: settles at %.3f s\n", r.plant.c_str(), t_settle);
  ASSERT_EQ(r.status, plant::Status::ok);
  EXPECT_GT(t_settle, 0.0);
  EXPECT_LT(t_settle, 1.0);
}

TEST_P(BothPlants, SampledTooSlowlyTheMoveFailsWithoutCrashing) {
  const LoopRun r = fivebar::testing::run_loop(GetParam(), sampled(20.0, 5e-3), paper_initial(), 1.0);
  std::printf("%s sampled Ts = 5 ms: status %s at t = %.4f s\n", r.plant.c_str(),
              r.status == plant::Status::singular ? "singular" : "ok", r.samples.back().t);
  EXPECT_LT(settling_time(r, paper_final(), 1e-4), 0.0);
  for (const LoopSample& s : r.samples) ASSERT_TRUE(s.q.allFinite() && s.u.allFinite()) << "t = " << s.t;
}

INSTANTIATE_TEST_SUITE_P(Plants, BothPlants, ::testing::Values(PlantKind::dae, PlantKind::ode), plant_name);

TEST(PdFiltered, NoiseRippleGrowsAsTheFilterTimeConstantShrinks) {
  // Sampled at 1 kHz with 1e-4 rad of measurement noise: the derivative
  // filter s / (tau s + 1) amplifies noise by ~1/tau, so the torque ripple
  // (standard deviation of u1 over [1.5, 2] s, after settling) must grow
  // as tau shrinks. ODE plant; the DAE sees the same controller output.
  double previous = 0.0;
  for (double tau : {0.05, 0.01, 0.002}) {
    SamplingOptions s;
    s.period = 1e-3;
    s.noise_std = 1e-4;
    s.seed = 42;
    const SampledController c(std::make_unique<PdFiltered>(model::Parameters{}, paper_final(), PdGravityGains{}, tau), s);
    const LoopRun r = fivebar::testing::run_loop(PlantKind::ode, c, paper_initial(), 2.0);
    ASSERT_EQ(r.status, plant::Status::ok);
    double sum = 0, sum_sq = 0;
    int n = 0;
    for (const LoopSample& x : r.samples) {
      if (x.t < 1.5) continue;
      sum += x.u(0);
      sum_sq += x.u(0) * x.u(0);
      ++n;
    }
    const double ripple = std::sqrt(std::max(0.0, sum_sq / n - (sum / n) * (sum / n)));
    std::printf("pd_filtered tau = %.3f s: torque ripple %.4f N m\n", tau, ripple);
    EXPECT_GT(ripple, 2.0 * previous);
    previous = ripple;
  }
}

TEST(SampledController, NoiseIsReproducibleForASeed) {
  auto run = [](unsigned seed) {
    SamplingOptions s;
    s.noise_std = 1e-3;
    s.seed = seed;
    SampledController c(std::make_unique<PdFiltered>(model::Parameters{}, paper_final(), PdGravityGains{}, 0.01), s);
    std::vector<double> u;
    for (int k = 0; k < 20; ++k) {
      Measurement y;
      y.q = paper_initial();
      c.sample(k * 1e-3, y);
      u.push_back(c.held_torque()(0));
    }
    return u;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

/// A static law u = (q1, -q2): what it was fed shows in what it returns.
class EchoAngles final : public Controller {
 public:
  std::string name() const override { return "echo"; }
  Vec2 torque(double, std::span<const double>, const Measurement& y) const override { return {y.q(0), -y.q(1)}; }
  std::unique_ptr<Controller> clone() const override { return std::make_unique<EchoAngles>(*this); }
};

TEST(SampledController, AnInputDelayHoldsTheTorqueOfDelaySamplesEarlier) {
  // Hand-computed: measurements q_k = (k, 2k) at t_k = k Ts give u_k = (k, -2k).
  // With a delay of 2 the held torques are u_0, u_0, u_0, u_1, u_2, u_3
  // (the first computed torque is held until u_(k-2) exists); with 0 they
  // are u_k themselves.
  for (const int delay : {0, 2}) {
    SamplingOptions s;
    s.delay = delay;
    SampledController c(std::make_unique<EchoAngles>(), s);
    std::vector<double> held;
    for (int k = 0; k < 6; ++k) {
      Measurement y;
      y.q = Vec2(k, 2 * k);
      c.sample(k * 1e-3, y);
      held.push_back(c.held_torque()(0));
      EXPECT_EQ(c.held_torque()(1), -2.0 * c.held_torque()(0));
    }
    EXPECT_EQ(held, delay == 0 ? (std::vector<double>{0, 1, 2, 3, 4, 5}) : (std::vector<double>{0, 0, 0, 1, 2, 3}));
  }
  SamplingOptions bad;
  bad.delay = -1;
  EXPECT_THROW(SampledController(std::make_unique<EchoAngles>(), bad), std::invalid_argument);
}

}  // namespace
}  // namespace fivebar::controller
