#pragma once
// The clinical units' conversions to SI, once for the whole program (docs/numerics.md §2).

namespace hemoloop::physics {

inline constexpr double kPaPerMmHg = 133.322;  ///< 1 mmHg in Pa
inline constexpr double kM3PerMl = 1e-6;       ///< 1 ml in m³

}  // namespace hemoloop::physics
