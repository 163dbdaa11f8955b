#pragma once
/// The immutable description of the five-bar: link data (Table I of the
/// paper), base distance, gravity and the singularity threshold. Conventions
/// are those of docs/model.md: O1 = (0, 0), O2 = (c, 0), y up, gravity -y.
///
/// Link indices are 0-based in code: links[0..3] are the paper's links 1..4.
/// Links 1 and 2 are the actuated proximal links; 3 and 4 the passive distal
/// links hinged at their far ends E1 and E2.

#include <array>

namespace fivebar::model {

/// One rigid link.
struct Link {
  /// m_i, mass [kg]
  double mass = 0.0;
  /// a_i, joint-to-joint length [m]
  double length = 0.0;
  /// l_i, distance from the proximal joint to the centre of mass, along the link [m]
  double com = 0.0;
  /// I_i, moment of inertia about the centre of mass, out of the plane [kg m^2]
  double inertia = 0.0;

  bool operator==(const Link&) const = default;
};

/// Everything about the robot that never changes during a run.
struct Parameters {
  /// Links 1..4; defaults are Table I of the paper.
  std::array<Link, 4> links{{
      {0.1950, 0.4600, 0.3367, 4.567e-3},
      {0.1950, 0.4600, 0.3367, 4.567e-3},
      {0.2538, 0.4600, 0.2400, 8.626e-3},
      {0.2538, 0.4600, 0.2400, 8.626e-3},
  }};
  /// c, distance between the motor shafts O1 and O2 along +x [m] (paper, Sec. IV)
  double base_distance = 0.424;
  /// g0, gravitational acceleration along -y [m/s^2] (docs/model.md)
  double gravity = 9.81;
  /// Smallest admissible singularity margin |sin(q1 + q3 - q2 - q4)| [-].
  /// Below it rho(q) is refused. The default 1e-2 keeps links 3 and 4 at
  /// least ~0.57 deg away from collinear, where ||rho|| grows like 1/margin
  /// to about 100 times its size on the paper's path (docs/model.md).
  double singularity_threshold = 1e-2;

  /// Throws std::invalid_argument naming the first offending field, e.g.
  /// "Parameters::links[2].mass = -1: must be > 0".
  void validate() const;

  /// every field equal, the threshold included
  bool operator==(const Parameters&) const = default;
};

/// The singularity threshold for evaluating the model inside a loop whose
/// plant guards the real one (Parameters::singularity_threshold) at every
/// step: the ODE plant's right-hand side and a model-based controller's
/// law. A trial stage, or the state where a plant stops at the crossing,
/// may lie a rounding error past the real threshold; the model still
/// evaluates there.
inline constexpr double kRelaxedSingularityThreshold = 1e-8;

/// p with its singularity threshold lowered to kRelaxedSingularityThreshold
/// (kept when already lower): the parameters a model-based law evaluates with.
inline Parameters with_relaxed_threshold(Parameters p) {
  if (p.singularity_threshold > kRelaxedSingularityThreshold) p.singularity_threshold = kRelaxedSingularityThreshold;
  return p;
}

}  // namespace fivebar::model
