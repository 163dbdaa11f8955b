#pragma once
/// Deterministic sample configurations of the five-bar for property tests.

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "model/kinematics.hpp"
#include "model/parameters.hpp"
#include "model/types.hpp"

namespace fivebar::testing {

inline constexpr double kDeg = std::numbers::pi / 180.0;

/// The paper's initial configuration q^i = (90, 100) deg.
inline Vec2 paper_initial() { return Vec2(90.0 * kDeg, 100.0 * kDeg); }
/// The paper's final configuration q^f = (150, 160) deg.
inline Vec2 paper_final() { return Vec2(150.0 * kDeg, 160.0 * kDeg); }

/// A sampled state: actuated angles and velocities.
struct Sample {
  Vec2 q;
  Vec2 dq;
};

/// `count` assemblable configurations with margin >= min_margin, drawn
/// uniformly from q1 in [30, 180] deg, q2 in [0, 200] deg (wide around the
/// paper's path), velocities uniform in [-3, 3] rad/s. Seeded: the same
/// samples on every run.
inline std::vector<Sample> sample_states(int count, unsigned seed = 20261213u, double min_margin = 0.1) {
  const model::Parameters p;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> q1(30.0 * kDeg, 180.0 * kDeg);
  std::uniform_real_distribution<double> q2(0.0, 200.0 * kDeg);
  std::uniform_real_distribution<double> v(-3.0, 3.0);
  std::vector<Sample> out;
  while (static_cast<int>(out.size()) < count) {
    const Vec2 q(q1(rng), q2(rng));
    const Vec2 dq(v(rng), v(rng));
    const model::Assembly a = model::try_assemble(p, q);
    if (a.status != model::AssemblyStatus::ok) continue;
    if (model::calc_singularity_margin(p, a.q_full) < min_margin) continue;
    out.push_back({q, dq});
  }
  return out;
}

/// An assemblable configuration past the robot's singularity threshold,
/// margin between 0.1 and 0.9 of it (where a plant may stop a rounding
/// error past the crossing); zero if the scan finds none.
inline Vec2 state_past_threshold(const model::Parameters& p) {
  for (double q1 = 30.0; q1 <= 180.0; q1 += 0.25) {
    for (double q2 = 0.0; q2 <= 200.0; q2 += 0.25) {
      const Vec2 q(q1 * kDeg, q2 * kDeg);
      const model::Assembly a = model::try_assemble(p, q);
      const double margin = model::calc_singularity_margin(a.trig);
      if (a.status == model::AssemblyStatus::ok && margin > 0.1 * p.singularity_threshold && margin < 0.9 * p.singularity_threshold) return q;
    }
  }
  return Vec2::Zero();
}

}  // namespace fivebar::testing
