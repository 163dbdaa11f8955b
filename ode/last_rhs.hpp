#pragma once
/// The last right-hand side a system evaluated, kept for its Jacobian:
/// rosenbrock4 asks for f(t, x) and then for the Jacobian at the same (t, x),
/// whose forward differences need f there (ode::OdeSystem, ode::MechanismOde).

#include <algorithm>
#include <cstddef>
#include <vector>

namespace fivebar::ode {

class LastRhs {
 public:
  /// f = x'(t, x), n entries each (no allocation once sized).
  void remember(double t, const double* x, const double* f, std::size_t n) {
    x_.assign(x, x + n);
    f_.assign(f, f + n);
    t_ = t;
    valid_ = true;
  }
  /// The remembered f if it was evaluated at exactly this (t, x), else null.
  const double* at(double t, const double* x, std::size_t n) const {
    return valid_ && t_ == t && x_.size() == n && std::equal(x, x + n, x_.begin()) ? f_.data() : nullptr;
  }
  /// After a restart: an input held by the law may change at an unchanged (t, x).
  void forget() { valid_ = false; }

 private:
  std::vector<double> x_, f_;
  double t_ = 0.0;
  bool valid_ = false;
};

}  // namespace fivebar::ode
