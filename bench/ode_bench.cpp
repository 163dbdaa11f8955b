/// One simulated second of the ODE plant, per stepper and tolerance, on the
/// same scenarios as BM_DaeOneSecond. Results: docs/benchmarks.md.

#include <cmath>
#include <memory>

#include <benchmark/benchmark.h>

#include "bench/paper_move.hpp"
#include "controller/baselines.hpp"
#include "controller/output_feedback.hpp"
#include "ode/ode_plant.hpp"

namespace {

using fivebar::Vec2;
namespace controller = fivebar::controller;
namespace model = fivebar::model;
namespace ode = fivebar::ode;

using fivebar::bench::kFinal;
using fivebar::bench::kInitial;

/// One simulated second from q^i at rest on the 1 ms output grid, a new
/// plant per iteration; the last run's solver counters as counters.
template <typename MakeController>
void run_one_second(benchmark::State& bench, const ode::OdeOptions& o, MakeController make) {
  ode::SolverStats stats;
  for (auto _ : bench) {
    ode::OdePlant plant(model::Parameters{}, o, make());
    plant.reset(kInitial, Vec2::Zero());
    for (int k = 1; k <= 1000; ++k) plant.advance_to(k * 1e-3);
    stats = plant.stats();
    benchmark::DoNotOptimize(plant.sample());
  }
  bench.counters["steps"] = static_cast<double>(stats.steps);
  bench.counters["rhs_evals"] = static_cast<double>(stats.rhs_evals);
  bench.counters["jac_evals"] = static_cast<double>(stats.jacobian_evals);
}

/// Args: scenario (0 free fall, 1 PD move q^i -> q^f), stepper (as
/// ode::Stepper: 1 rosenbrock4, 2 dopri5), -log10(rtol). atol = rtol / 100.
void BM_OdeOneSecond(benchmark::State& bench) {
  const bool pd = bench.range(0) == 1;
  ode::OdeOptions o;
  o.stepper = static_cast<ode::Stepper>(bench.range(1));
  o.rtol = std::pow(10.0, -static_cast<double>(bench.range(2)));
  o.atol = o.rtol * 1e-2;
  run_one_second(bench, o, [&]() -> std::unique_ptr<controller::Controller> {
    if (pd) return std::make_unique<controller::PdGravity>(model::Parameters{}, kFinal, controller::PdGravityGains{});
    return std::make_unique<controller::NoTorque>();
  });
  bench.SetLabel(std::string(pd ? "pd_move " : "free_fall ") + ode::to_string(o.stepper));
}
BENCHMARK(BM_OdeOneSecond)->ArgsProduct({{0, 1}, {1, 2}, {6, 8, 10}})->Unit(benchmark::kMillisecond);

/// The paper's move (scenarios/paper-fig3.yaml) with the compensator at
/// rtol 1e-8. Args: L, stepper (as ode::Stepper: 0 auto, 1 rosenbrock4).
void BM_OdePaperOneSecond(benchmark::State& bench) {
  ode::OdeOptions o;
  o.stepper = static_cast<ode::Stepper>(bench.range(1));
  o.rtol = 1e-8;
  o.atol = 1e-10;
  controller::OutputFeedbackGains g;
  g.L = static_cast<double>(bench.range(0));
  run_one_second(bench, o, [&] { return std::make_unique<controller::OutputFeedback>(model::Parameters{}, kFinal, g); });
  bench.SetLabel("paper L = " + std::to_string(bench.range(0)) + " " + ode::to_string(o.stepper));
}
BENCHMARK(BM_OdePaperOneSecond)->ArgsProduct({{20, 800}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace
