#pragma once
/// The times of a run's output rows (the five-bar's runs and the general
/// mechanisms' alike).

#include <cmath>

namespace fivebar::validation {

/// The time of output row k on a grid of spacing dt from 0 [s]. Where dt is
/// a decimal of at most 15 places, m / 10^d, the row's time is (k m) / 10^d,
/// which is the double nearest the decimal k dt: row 699 at dt = 0.001 is
/// 0.699, where k * dt would give 0.6990000000000001, and a row can be
/// looked up by the time it is printed with. Both factors are exact: m is
/// kept below 10^6 and a run has at most 10^7 rows, so k m < 10^13 < 2^53,
/// and 10^d <= 10^15 is a double; the division rounds once. Other spacings
/// (1/3 s, or more than six significant digits) give k dt.
inline double output_time(long k, double dt) {
  double scale = 1.0;
  for (int d = 0; d <= 15; ++d, scale *= 10.0) {
    const double m = std::round(dt * scale);
    if (m >= 1.0 && m < 1e6 && std::abs(dt * scale - m) <= 1e-9 * m) return static_cast<double>(k) * m / scale;
  }
  return static_cast<double>(k) * dt;
}

}  // namespace fivebar::validation
