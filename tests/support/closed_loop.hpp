#pragma once
/// Runs a controller against either plant on a 1 ms grid, for closed-loop tests.

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "controller/controller.hpp"
#include "controller/sampled.hpp"
#include "dae/dae_plant.hpp"
#include "model/parameters.hpp"
#include "ode/ode_plant.hpp"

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

template <typename Plant>
LoopRun run_plant(Plant& plant, const Vec2& q0, double t_end, const char* name) {
  plant.reset(q0, Vec2::Zero());
  LoopRun r;
  r.plant = name;
  auto push = [&r](const auto& s) { r.samples.push_back({s.t, s.q, s.dq, s.u, s.controller_state}); };
  push(plant.sample());
  const int n = static_cast<int>(std::lround(t_end / 1e-3));
  for (int k = 1; k <= n; ++k) {
    r.status = plant.advance_to(k * 1e-3);
    push(plant.sample());
    if (r.status != plant::Status::ok) break;
  }
  r.stats = plant.stats();
  return r;
}

/// The closed loop of controller c from q0 at rest for t_end seconds, on the
/// DAE (ggl) or ODE (rosenbrock4) plant at rtol 1e-8 (the defaults).
inline LoopRun run_loop(PlantKind kind, const controller::Controller& c, const Vec2& q0, double t_end) {
  const model::Parameters p;
  if (kind == PlantKind::dae) {
    dae::DaePlant plant(p, dae::DaeOptions{}, c.clone());
    return run_plant(plant, q0, t_end, "dae");
  }
  ode::OdePlant plant(p, ode::OdeOptions{}, c.clone());
  return run_plant(plant, q0, t_end, "ode");
}

/// A sampled-data loop: the plant is advanced exactly to every sample
/// instant k Ts, the SampledController it owns takes the measurement there,
/// and the plant restarts with the new held torque; output every 1 ms.
template <typename Plant>
LoopRun run_sampled_plant(Plant& plant, const Vec2& q0, double t_end, const char* name) {
  auto& sampler = dynamic_cast<controller::SampledController&>(plant.controller());
  const double ts = sampler.options().period;
  auto measure = [](const auto& s) {
    controller::Measurement m;
    m.q = s.q.template head<2>();
    m.dq = s.dq.template head<2>();
    return m;
  };
  plant.reset(q0, Vec2::Zero());
  sampler.sample(0.0, measure(plant.sample()));
  plant.restart();
  LoopRun r;
  r.plant = name;
  auto push = [&r](const auto& s) { r.samples.push_back({s.t, s.q, s.dq, s.u, s.controller_state}); };
  push(plant.sample());
  int k_out = 1, k_sample = 1;
  while (true) {
    const double t_out = k_out * 1e-3, t_sample = k_sample * ts;
    const double t = std::min(t_out, t_sample);
    if (t > t_end + 1e-12) break;
    const bool is_sample = std::abs(t - t_sample) < 1e-12;
    r.status = plant.advance_to(t, is_sample);
    if (r.status != plant::Status::ok) {
      push(plant.sample());
      break;
    }
    if (is_sample) {
      sampler.sample(t, measure(plant.sample()));
      plant.restart();
      ++k_sample;
    }
    if (std::abs(t - t_out) < 1e-12) {
      push(plant.sample());
      ++k_out;
    }
  }
  r.stats = plant.stats();
  return r;
}

/// The sampled-data loop of `sampled` on the DAE (ggl) or ODE (rosenbrock4) plant.
inline LoopRun run_sampled_loop(PlantKind kind, const controller::SampledController& sampled, const Vec2& q0,
                                double t_end) {
  const model::Parameters p;
  if (kind == PlantKind::dae) {
    dae::DaePlant plant(p, dae::DaeOptions{}, sampled.clone());
    return run_sampled_plant(plant, q0, t_end, "dae");
  }
  ode::OdePlant plant(p, ode::OdeOptions{}, sampled.clone());
  return run_sampled_plant(plant, q0, t_end, "ode");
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
