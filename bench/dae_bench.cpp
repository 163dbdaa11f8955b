/// One simulated second of the DAE plant, per formulation and tolerance:
/// wall time, steps and residual evaluations. Results: docs/benchmarks.md.

#include <memory>

#include <benchmark/benchmark.h>

#include "bench/paper_move.hpp"
#include "controller/baselines.hpp"
#include "dae/dae_plant.hpp"

namespace {

using fivebar::Vec2;
namespace controller = fivebar::controller;
namespace dae = fivebar::dae;
namespace model = fivebar::model;

using fivebar::bench::kFinal;
using fivebar::bench::kInitial;

enum class Scenario { free_fall, pd_move };

std::unique_ptr<controller::Controller> make_controller(Scenario s) {
  if (s == Scenario::free_fall) return std::make_unique<controller::NoTorque>();
  return std::make_unique<controller::PdGravity>(model::Parameters{}, kFinal, controller::PdGravityGains{});
}

/// Args: scenario, formulation, -log10(rtol). atol = rtol / 100. Output grid 1 ms.
void BM_DaeOneSecond(benchmark::State& bench) {
  const auto scenario = static_cast<Scenario>(bench.range(0));
  dae::DaeOptions o;
  o.formulation = static_cast<dae::Formulation>(bench.range(1));
  o.rtol = std::pow(10.0, -static_cast<double>(bench.range(2)));
  o.atol = o.rtol * 1e-2;
  if (o.formulation == dae::Formulation::index1) o.baumgarte_alpha = o.baumgarte_beta = 10.0;
  dae::SolverStats stats;
  for (auto _ : bench) {
    dae::DaePlant plant(model::Parameters{}, o, make_controller(scenario));
    plant.reset(kInitial, Vec2::Zero());
    for (int k = 1; k <= 1000; ++k) plant.advance_to(k * 1e-3);
    stats = plant.stats();
    benchmark::DoNotOptimize(plant.sample());
  }
  bench.counters["steps"] = static_cast<double>(stats.steps);
  bench.counters["res_evals"] = static_cast<double>(stats.rhs_evals);
  bench.counters["jac_evals"] = static_cast<double>(stats.jacobian_evals);
  bench.SetLabel(std::string(scenario == Scenario::free_fall ? "free_fall " : "pd_move ") +
                 dae::to_string(o.formulation));
}
BENCHMARK(BM_DaeOneSecond)
    ->ArgsProduct({{0, 1}, {0, 1, 2}, {6, 8, 10}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
