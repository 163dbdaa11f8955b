#pragma once
/// Closed-loop runs of a controller against one plant, for controller tests:
/// a thin layer over the validation runner (validation/runner.hpp), which
/// owns the loop (continuous or sampled) and its 1 ms output grid.

#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "controller/controller.hpp"
#include "validation/runner.hpp"

namespace fivebar::testing {

/// What both plants sample, in one shape.
struct LoopSample {
  double t = 0.0;
  Vec4 q = Vec4::Zero();
  Vec4 dq = Vec4::Zero();
  Vec2 u = Vec2::Zero();
  std::vector<double> xi;
};

struct LoopRun {
  std::string plant;  ///< "dae" or "ode"
  std::vector<LoopSample> samples;
  plant::Status status = plant::Status::ok;
  plant::SolverStats stats;
};

enum class PlantKind { dae, ode };

inline std::string to_string(PlantKind k) { return k == PlantKind::dae ? "dae" : "ode"; }
/// Keeps ctest's test names readable.
inline void PrintTo(PlantKind k, std::ostream* os) { *os << to_string(k); }

/// The closed loop of controller c (continuous, or a SampledController) from
/// q0 at rest for t_end seconds, on the DAE (ggl) or ODE (rosenbrock4) plant
/// at the default tolerances (rtol 1e-8), output every 1 ms.
inline LoopRun run_loop(PlantKind kind, const controller::Controller& c, const Vec2& q0, double t_end) {
  validation::Scenario s;
  s.q0 = q0;
  s.t_end = t_end;
  validation::RunOptions o;
  o.plants = kind == PlantKind::dae ? validation::Plants::dae_only : validation::Plants::ode_only;
  const validation::Result r = validation::run_scenario(s, c, o);
  const validation::PlantRun& p = kind == PlantKind::dae ? r.dae : r.ode;
  LoopRun out;
  out.plant = p.plant;
  out.status = p.status == "complete" ? plant::Status::ok : plant::Status::singular;
  if (p.status == "solver_failure" || p.status == "model_error") throw std::runtime_error(p.reason);
  out.stats = p.stats;
  for (const validation::Row& row : p.rows) out.samples.push_back({row.t, row.q, row.dq, row.u, row.xi});
  return out;
}

/// First sample time after which |q - qd| stays below tol for the rest of the
/// run; negative if it never settles.
inline double settling_time(const LoopRun& r, const Vec2& qd, double tol) {
  double settled = -1.0;
  for (const LoopSample& s : r.samples) {
    if ((s.q.head<2>() - qd).cwiseAbs().maxCoeff() < tol) {
      if (settled < 0.0) settled = s.t;
    } else {
      settled = -1.0;
    }
  }
  return settled;
}

}  // namespace fivebar::testing
