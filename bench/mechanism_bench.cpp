/// The general mechanism route against the five-bar's closed forms
/// (docs/benchmarks.md, "General mechanisms"): the terms of one evaluation,
/// and the reduced right-hand side a general ODE plant evaluates (Newton
/// assembly from the tangent predictor, the dependent rates, the reduced
/// model's solve) at stage states 1 mrad apart, for the
/// five-bar as a linkage, the five-bar's closed forms behind the same
/// interface, and Andrews' seven bodies.

#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>

#include "controller/mechanism_compensator.hpp"
#include "model/five_bar_mechanism.hpp"
#include "model/kinematics.hpp"
#include "model/reduced_dynamics.hpp"
#include "ode/mechanism_ode.hpp"
#include "../tests/support/andrews.hpp"

namespace {

using fivebar::Vec2;
namespace model = fivebar::model;
using model::VecX;

constexpr double kDeg = std::numbers::pi / 180.0;

/// The same moving state as model_bench.cpp's, as all four coordinates.
struct FiveBarState {
  model::Parameters p;
  Vec2 q{120.0 * kDeg, 130.0 * kDeg};
  Vec2 dq{0.7, -0.4};
  VecX q_full = VecX(model::calc_sigma(p, q));
  VecX v_full = VecX(model::calc_rho(p, model::calc_sigma(p, q)) * dq);
};

void dynamics(benchmark::State& bench, const model::Mechanism& m, const VecX& q, const VecX& v) {
  auto d = m.make_data();
  for (auto _ : bench) {
    m.calc_dynamics(q, v, *d);
    benchmark::DoNotOptimize(d->bias.data());
  }
}

void BM_FiveBarTermsClosedForm(benchmark::State& bench) {
  const FiveBarState s;
  dynamics(bench, model::FiveBarMechanism(s.p), s.q_full, s.v_full);
}
BENCHMARK(BM_FiveBarTermsClosedForm);

void BM_FiveBarTermsLinkage(benchmark::State& bench) {
  const FiveBarState s;
  dynamics(bench, model::PlanarLinkage(model::make_five_bar_linkage(s.p)), s.q_full, s.v_full);
}
BENCHMARK(BM_FiveBarTermsLinkage);

void BM_AndrewsTermsLinkage(benchmark::State& bench) {
  namespace a = fivebar::testing::andrews;
  const VecX q = Eigen::Map<const VecX>(a::q0.data(), 7);
  VecX v = VecX::Zero(7);
  v(0) = 100.0;
  dynamics(bench, model::PlanarLinkage(a::linkage()), q, v);
}
BENCHMARK(BM_AndrewsTermsLinkage);

/// Every reduced right-hand side below is evaluated at kStages states in
/// turn, the independent coordinates kStageStep apart (as an integrator's
/// stages are), so that the general route's Newton has a step to take from
/// the last evaluation's dependent coordinates (one state over and over
/// would leave it nothing to do and measure no assembly at all).
constexpr int kStages = 8;
constexpr double kStageStep = 1e-3;  // [rad or m]

/// the closed-form reduced right-hand side: D^-1 (u - C dq - g) of (5)
void BM_FiveBarReducedRhsClosedForm(benchmark::State& bench) {
  const FiveBarState s;
  model::ReducedTerms t;
  int k = 0;
  for (auto _ : bench) {
    const Vec2 q = s.q + Vec2::Constant(k * kStageStep);
    model::calc_reduced_terms(s.p, q, s.dq, &t, model::PassiveAngles::skipped);
    benchmark::DoNotOptimize(model::calc_reduced_acceleration(t, Vec2::Zero()));
    k = (k + 1) % kStages;
  }
}
BENCHMARK(BM_FiveBarReducedRhsClosedForm);

void reduced_rhs(benchmark::State& bench, const model::Mechanism& m, const VecX& q, const VecX& v, const model::MechanismLaw* law = nullptr) {
  fivebar::ode::MechanismOde plant(m, {}, law);
  plant.reset(0.0, q, v);
  const int ni = m.nq() - m.nc();
  // x = [q_i, v_i, xi, W] (xi and W only with a law)
  const int ns = law ? law->state_size() : 0;
  const int nx = 2 * ni + ns + (law ? 1 : 0);
  VecX x = VecX::Zero(nx), dx(nx);
  for (int k = 0; k < ni; ++k) x(k) = q(m.independent()[model::ix(k)]), x(ni + k) = v(m.independent()[model::ix(k)]);
  for (int k = 0; k < ns; ++k) x(2 * ni + k) = plant.law_state()(k);
  std::vector<VecX> stages(kStages, x);
  for (int k = 0; k < kStages; ++k) stages[model::ix(k)].head(ni).array() += k * kStageStep;
  int k = 0;
  for (auto _ : bench) {
    plant.rhs(0.0, stages[model::ix(k)].data(), dx.data());
    benchmark::DoNotOptimize(dx.data());
    k = (k + 1) % kStages;
  }
  bench.counters["newton_per_rhs"] =
      static_cast<double>(plant.stats().newton_iterations) / static_cast<double>(std::max(1L, plant.stats().rhs));
}

void BM_FiveBarReducedRhsGeneralClosedTerms(benchmark::State& bench) {
  const FiveBarState s;
  reduced_rhs(bench, model::FiveBarMechanism(s.p), s.q_full, s.v_full);
}
BENCHMARK(BM_FiveBarReducedRhsGeneralClosedTerms);

void BM_FiveBarReducedRhsLinkage(benchmark::State& bench) {
  const FiveBarState s;
  reduced_rhs(bench, model::PlanarLinkage(model::make_five_bar_linkage(s.p)), s.q_full, s.v_full);
}
BENCHMARK(BM_FiveBarReducedRhsLinkage);

/// the same under the paper's compensator (L = 20, the paper's target): the
/// law's assembly of q' from the angles and its reduced terms at rest on top
void BM_FiveBarReducedRhsLinkageCompensator(benchmark::State& bench) {
  const FiveBarState s;
  const model::PlanarLinkage m(model::make_five_bar_linkage(s.p));
  fivebar::controller::OutputFeedbackGains g;
  g.L = 20.0;
  const fivebar::controller::MechanismCompensator law(m, VecX(Vec2(150.0, 160.0) * (std::numbers::pi / 180.0)), g);
  reduced_rhs(bench, m, s.q_full, s.v_full, &law);
}
BENCHMARK(BM_FiveBarReducedRhsLinkageCompensator);

void BM_AndrewsReducedRhsLinkage(benchmark::State& bench) {
  namespace a = fivebar::testing::andrews;
  const model::PlanarLinkage m(a::linkage());
  const VecX q = Eigen::Map<const VecX>(a::q0.data(), 7);
  reduced_rhs(bench, m, q, VecX::Zero(7));
}
BENCHMARK(BM_AndrewsReducedRhsLinkage);

}  // namespace
