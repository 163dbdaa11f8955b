#pragma once
/// Error types of the model room and the always-on invariant check.
///
/// Three tiers (docs/architecture.md): FIVEBAR_DEMAND for internal invariants,
/// std::invalid_argument for bad input, and the typed runtime errors below for
/// configurations the mechanism cannot take.

#include <sstream>
#include <stdexcept>
#include <string>

namespace fivebar {

/// Thrown by FIVEBAR_DEMAND: a broken internal invariant (a bug in fivebar).
class InvariantError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] void throw_invariant_error(const char* condition, const char* file, int line,
                                        const std::string& message);

/// Bad-input check of one field of a parameter or options struct: throws
/// std::invalid_argument("<owner>::<field> = <value>: must be <condition>")
/// unless ok. Every validate() of the project reports through it.
template <typename T>
void require_field(const char* owner, bool ok, const std::string& field, const T& value, const char* condition) {
  if (ok) return;
  std::ostringstream os;
  os << owner << "::" << field << " = " << value << ": must be " << condition;
  throw std::invalid_argument(os.str());
}

}  // namespace fivebar

/// Always-on check of an internal invariant; throws fivebar::InvariantError.
#define FIVEBAR_DEMAND(condition, message)                                          \
  do {                                                                              \
    if (!(condition)) {                                                             \
      ::fivebar::throw_invariant_error(#condition, __FILE__, __LINE__, (message)); \
    }                                                                               \
  } while (false)

namespace fivebar::model {

/// The two distal links cannot close the loop at the requested actuated angles:
/// the elbow distance |E1 - E2| is outside [|a3 - a4|, a3 + a4].
class AssemblyError : public std::runtime_error {
 public:
  AssemblyError(const std::string& what, double elbow_distance, double min_distance,
                double max_distance)
      : std::runtime_error(what),
        elbow_distance_(elbow_distance),
        min_distance_(min_distance),
        max_distance_(max_distance) {}
  /// |E1 - E2| at the failed configuration [m]
  double elbow_distance() const { return elbow_distance_; }
  /// |a3 - a4|, the smallest closable elbow distance [m]
  double min_distance() const { return min_distance_; }
  /// a3 + a4, the largest closable elbow distance [m]
  double max_distance() const { return max_distance_; }

 private:
  double elbow_distance_;
  double min_distance_;
  double max_distance_;
};

/// The configuration is at or too near the parallel (type-2) singularity, where
/// links 3 and 4 are collinear and rho(q) of (7) does not exist.
class SingularityError : public std::runtime_error {
 public:
  SingularityError(const std::string& what, double margin, double threshold)
      : std::runtime_error(what), margin_(margin), threshold_(threshold) {}
  /// |sin(q1 + q3 - q2 - q4)| at the failed configuration [-]
  double margin() const { return margin_; }
  /// Parameters::singularity_threshold in force [-]
  double threshold() const { return threshold_; }

 private:
  double margin_;
  double threshold_;
};

}  // namespace fivebar::model
