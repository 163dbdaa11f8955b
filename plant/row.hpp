#pragma once
/// The one output row of every plant: the five-bar's closed-form DAE and
/// ODE plants and the general mechanism plants (docs/architecture.md, "One
/// row type"). A field a plant does not evaluate stays empty (size 0): the
/// multipliers in an ODE's rows, the closure residuals in the five-bar
/// ODE's (its q' is assembled in closed form).
///
/// The vectors hold up to kRowCapacity entries inline (Eigen's fixed
/// maximum size): a row needs no heap for its coordinates, a run's rows are
/// one contiguous array with every field at a fixed offset (the Python
/// module's columns are strided views over it), and copying a row costs no
/// allocation. A mechanism with more coordinates, constraints or inputs than
/// that is refused when it is loaded (row_capacity_error).

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace fivebar::plant {

/// The most coordinates, closure constraints and inputs a row holds.
inline constexpr int kRowCapacity = 16;

/// A vector of at most kRowCapacity entries, stored inline.
using RowVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kRowCapacity, 1>;

struct Row {
  double t = 0.0;      ///< time [s]
  RowVector q;         ///< coordinates [rad or m]
  RowVector dq;        ///< their rates [rad/s or m/s]
  RowVector u;         ///< inputs [N m or N]
  RowVector lambda;    ///< the closure multipliers, in phi's row order (DAE rows; empty in an ODE's)
  RowVector phi;       ///< the closure residual phi(q) [m or rad] (empty where not evaluated)
  RowVector dphi;      ///< the velocity residual Phi_q dq [m/s or rad/s] (as phi)
  double energy = 0.0;   ///< T + V [J]
  double kinetic = 0.0;  ///< T [J]
  double work = 0.0;     ///< W: the inputs' work less the dampers' dissipation since the start [J]
  double margin = 1.0;   ///< the singularity margin (the mechanism's measure; 1 without a loop)
  std::vector<double> xi;  ///< the controller's or input law's own state (empty for a static law)

  /// max |phi| (0 where phi is empty)
  double closure() const { return phi.size() > 0 ? phi.cwiseAbs().maxCoeff() : 0.0; }
  /// max |Phi_q dq| (0 where dphi is empty)
  double velocity_closure() const { return dphi.size() > 0 ? dphi.cwiseAbs().maxCoeff() : 0.0; }
};

/// The first field of a row that is not finite ("q3", "u1", "energy",
/// "xi2"), or empty when every value is.
inline std::string nonfinite_field(const Row& r) {
  const auto first_bad = [](const RowVector& v, const char* name) -> std::string {
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v(i))) return name + std::to_string(i + 1);
    }
    return {};
  };
  for (const auto& [v, name] : {std::pair{&r.q, "q"}, {&r.dq, "dq"}, {&r.u, "u"}, {&r.lambda, "lambda"}, {&r.phi, "phi"}, {&r.dphi, "dphi"}}) {
    if (std::string bad = first_bad(*v, name); !bad.empty()) return bad;
  }
  for (const auto& [v, name] : {std::pair{r.energy, "energy"}, {r.kinetic, "kinetic"}, {r.work, "work"}, {r.margin, "margin"}}) {
    if (!std::isfinite(v)) return name;
  }
  for (std::size_t i = 0; i < r.xi.size(); ++i) {
    if (!std::isfinite(r.xi[i])) return "xi" + std::to_string(i + 1);
  }
  return {};
}

/// Empty when n entries of a kind (what: "coordinates") fit a row, else
/// what is wrong: "17 coordinates exceed the 16 a run's output rows hold".
inline std::string row_capacity_error(int n, const char* what) {
  if (n <= kRowCapacity) return {};
  return std::to_string(n) + " " + what + " exceed the " + std::to_string(kRowCapacity) + " a run's output rows hold";
}

}  // namespace fivebar::plant
