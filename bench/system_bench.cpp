/// The functions the integrators call, one evaluation each: the DAE
/// residual and its Jacobian (ggl) and the ODE right-hand side and its
/// forward-difference Jacobian, with the PD-plus-gravity controller and
/// with the paper's compensator in the loop. Results: docs/benchmarks.md.

#include <vector>

#include <benchmark/benchmark.h>

#include "bench/paper_move.hpp"
#include "controller/baselines.hpp"
#include "controller/output_feedback.hpp"
#include "dae/system.hpp"
#include "ode/system.hpp"

namespace {

using fivebar::Vec2;
namespace controller = fivebar::controller;
namespace dae = fivebar::dae;
namespace model = fivebar::model;
namespace ode = fivebar::ode;

using fivebar::bench::kDeg;
using fivebar::bench::kFinal;
/// a state on the way of the paper's move, in motion
const Vec2 kQ(120.0 * kDeg, 130.0 * kDeg);
const Vec2 kDq(0.7, -0.4);

/// Arg 0: PD plus gravity; 1: the paper's compensator (L = 800).
std::unique_ptr<controller::Controller> make_controller(long which) {
  const model::Parameters p;
  if (which == 0) return std::make_unique<controller::PdGravity>(p, kFinal, controller::PdGravityGains{});
  controller::OutputFeedbackGains g;
  g.L = 800.0;
  return std::make_unique<controller::OutputFeedback>(p, kFinal, g);
}

void BM_DaeResidual(benchmark::State& bench) {
  const auto c = make_controller(bench.range(0));
  const dae::DaeSystem sys(model::Parameters{}, dae::DaeOptions{}, *c);
  const auto n = static_cast<std::size_t>(sys.layout().size);
  std::vector<double> y(n), yp(n), r(n);
  sys.consistent_initial_values(0.0, kQ, kDq, y.data(), yp.data());
  for (auto _ : bench) {
    sys.residual(0.0, y.data(), yp.data(), r.data());
    benchmark::DoNotOptimize(r.data());
  }
}
BENCHMARK(BM_DaeResidual)->Arg(0)->Arg(1);

void BM_DaeJacobian(benchmark::State& bench) {
  const auto c = make_controller(bench.range(0));
  const dae::DaeSystem sys(model::Parameters{}, dae::DaeOptions{}, *c);
  const auto n = static_cast<Eigen::Index>(sys.layout().size);
  std::vector<double> y(static_cast<std::size_t>(n)), yp(static_cast<std::size_t>(n)),
      jac(static_cast<std::size_t>(n * n));
  sys.consistent_initial_values(0.0, kQ, kDq, y.data(), yp.data());
  for (auto _ : bench) {
    sys.jacobian(0.0, 1e4, y.data(), yp.data(), dae::MatMap(jac.data(), n, n));
    benchmark::DoNotOptimize(jac.data());
  }
}
BENCHMARK(BM_DaeJacobian)->Arg(0)->Arg(1);

void BM_OdeRhs(benchmark::State& bench) {
  const auto c = make_controller(bench.range(0));
  const ode::OdeSystem sys(model::Parameters{}, *c);
  const auto n = static_cast<std::size_t>(sys.layout().size);
  std::vector<double> x(n), f(n);
  sys.initial_state(kQ, kDq, x.data());
  for (auto _ : bench) {
    sys.rhs(0.0, x.data(), f.data());
    benchmark::DoNotOptimize(f.data());
  }
}
BENCHMARK(BM_OdeRhs)->Arg(0)->Arg(1);

void BM_OdeJacobian(benchmark::State& bench) {
  const auto c = make_controller(bench.range(0));
  const ode::OdeSystem sys(model::Parameters{}, *c);
  const auto n = static_cast<std::size_t>(sys.layout().size);
  std::vector<double> x(n), jac(n * n), dfdt(n);
  sys.initial_state(kQ, kDq, x.data());
  for (auto _ : bench) {
    sys.forget_last_rhs();  // a Jacobian without the stepper's f at hand: the full cost
    sys.jacobian(0.0, x.data(), jac.data(), dfdt.data());
    benchmark::DoNotOptimize(jac.data());
  }
}
BENCHMARK(BM_OdeJacobian)->Arg(0)->Arg(1);

}  // namespace
