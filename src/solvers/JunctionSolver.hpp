#pragma once
// N = 2…4 vessel ends meeting at one point (docs/numerics.md §4, paper eq. 5–8, 11–12, 23).
//
// Unknowns: the end areas A_i. Each end's outgoing invariant W_i ties its flow to its area,
//   Q_i(A_i) = A_i (W_i − s_i Γ_i(A_i)),   s_i = +1 if the vessel meets the junction with its
//                                          outlet, −1 with its inlet;
// and the junction adds
//   mass:            Σ_i s_i Q_i = 0
//   total pressure:  P_i(A_i) + ρ/2 (Q_i/A_i)² = P_1(A_1) + ρ/2 (Q_1/A_1)²,  i = 2…N
//                    (or static pressure P_i = P_1 on request, as openBF does).
// Newton with the analytic Jacobian, started from the previous step's areas. One code path for
// 2-vessel joints, bifurcations, confluences and the 3-way celiac split.

#include <array>
#include <stdexcept>

#include "physics/TubeLaw.hpp"

namespace hemoloop::solvers {

struct JunctionEnd {
  const physics::TubeLaw* law;
  physics::Wall wall;
  double rho;
  physics::InvariantMode mode;
  double W;       ///< outgoing invariant from the vessel
  double s;       ///< +1 outlet, −1 inlet
  double Aguess;  ///< start of Newton (previous step's area)
};

constexpr int kMaxJunctionEnds = 4;

/// Fixed-size, so a junction solve allocates nothing.
struct JunctionEnds {
  std::array<JunctionEnd, kMaxJunctionEnds> end;
  int n = 0;
  void push(const JunctionEnd& e) { end[static_cast<std::size_t>(n++)] = e; }
};

struct JunctionResult {
  std::array<double, kMaxJunctionEnds> A{}, Q{};
  int iterations;
  double residual;  ///< final scaled residual (max norm)
};

struct JunctionSolveError : std::runtime_error {
  using std::runtime_error::runtime_error;
  double residual = 0;
};

class JunctionSolver {
 public:
  /// Converges to a scaled residual below `tol` or throws JunctionSolveError.
  /// totalPressure = false matches static pressures instead (openBF's junction condition).
  static JunctionResult solve(const JunctionEnds& ends, double tol = 1e-12, int maxIterations = 50,
                              bool totalPressure = true);
  /// Scaled residual of given areas (mass by A_ref·c_ref, pressures by ρ c_ref²).
  static double residual(const JunctionEnds& ends, const std::array<double, kMaxJunctionEnds>& A);
};

}  // namespace hemoloop::solvers
