/// Micro-benchmarks of the model terms that the integrators call on every
/// residual or right-hand-side evaluation. Results: docs/benchmarks.md.

#include <numbers>

#include <benchmark/benchmark.h>

#include "model/constraint.hpp"
#include "model/kinematics.hpp"
#include "model/reduced_dynamics.hpp"
#include "model/serial_dynamics.hpp"

namespace {

using fivebar::Vec2;
using fivebar::Vec4;
namespace model = fivebar::model;

constexpr double kDeg = std::numbers::pi / 180.0;

/// A state on the paper's path, moving, so no term is trivially zero.
struct State {
  model::Parameters p;
  Vec2 q{120.0 * kDeg, 130.0 * kDeg};
  Vec2 dq{0.7, -0.4};
  Vec4 q_full = model::calc_sigma(p, q);
  Vec4 dq_full = model::calc_rho(p, q_full) * dq;
};

void BM_Sigma(benchmark::State& bench) {
  State s;
  for (auto _ : bench) {
    benchmark::DoNotOptimize(s.q);
    benchmark::DoNotOptimize(model::calc_sigma(s.p, s.q));
  }
}
BENCHMARK(BM_Sigma);

void BM_Rho(benchmark::State& bench) {
  State s;
  for (auto _ : bench) {
    benchmark::DoNotOptimize(s.q_full);
    benchmark::DoNotOptimize(model::calc_rho(s.p, s.q_full));
  }
}
BENCHMARK(BM_Rho);

void BM_SerialTerms(benchmark::State& bench) {
  // D', C' dq' and g': the serial part of the DAE residual.
  State s;
  for (auto _ : bench) {
    benchmark::DoNotOptimize(s.q_full);
    benchmark::DoNotOptimize(model::calc_serial_mass_matrix(s.p, s.q_full));
    benchmark::DoNotOptimize(model::calc_serial_coriolis_torque(s.p, s.q_full, s.dq_full));
    benchmark::DoNotOptimize(model::calc_serial_gravity(s.p, s.q_full));
  }
}
BENCHMARK(BM_SerialTerms);

void BM_DaeResidualIngredients(benchmark::State& bench) {
  // Everything a DAE residual evaluation needs from the model, the way the
  // residual computes it: one JointTrig, then D', C' dq', g', phi, Phi_q and
  // gamma = (d/dt Phi_q) dq' from it.
  State s;
  for (auto _ : bench) {
    benchmark::DoNotOptimize(s.q_full);
    const model::JointTrig t = model::calc_joint_trig(s.q_full);
    benchmark::DoNotOptimize(model::calc_serial_mass_matrix(s.p, t));
    benchmark::DoNotOptimize(model::calc_serial_coriolis_torque(s.p, t, s.dq_full));
    benchmark::DoNotOptimize(model::calc_serial_gravity(s.p, t));
    benchmark::DoNotOptimize(model::calc_constraint(s.p, t));
    benchmark::DoNotOptimize(model::calc_constraint_jacobian(s.p, t));
    benchmark::DoNotOptimize(model::calc_constraint_bias(s.p, t, s.dq_full));
  }
}
BENCHMARK(BM_DaeResidualIngredients);

void BM_ReducedAcceleration(benchmark::State& bench) {
  // ddq(q, dq, u) from (5): sigma, rho, rho-dot dq, D, C dq, g and the solve.
  State s;
  const Vec2 u(0.3, -0.2);
  for (auto _ : bench) {
    benchmark::DoNotOptimize(s.q);
    benchmark::DoNotOptimize(model::calc_reduced_acceleration(s.p, s.q, s.dq, u));
  }
}
BENCHMARK(BM_ReducedAcceleration);

}  // namespace
