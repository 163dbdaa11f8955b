#pragma once
/// The paper's set-point move (Section IV, scenarios/paper-fig3.yaml), shared
/// by the benchmarks and the RODAS study: from q^i at rest to q^f.

#include <numbers>

#include "model/types.hpp"

namespace fivebar::bench {

inline constexpr double kDeg = std::numbers::pi / 180.0;
inline const Vec2 kInitial(90.0 * kDeg, 100.0 * kDeg);  ///< q^i [rad]
inline const Vec2 kFinal(150.0 * kDeg, 160.0 * kDeg);   ///< q^f [rad]

}  // namespace fivebar::bench
