#pragma once
// Closing one vessel end (docs/numerics.md §3, paper eq. 24): the outgoing invariant W at the end is
// known from the interior, which ties the end flow to its area,
//
//   Q(A) = A (W − s Γ(A)),   s = +1 at an outlet (W = W_f = u + Γ), −1 at an inlet (W = W_b = u − Γ),
//
// and one more condition fixes the pair (A, Q): a flow, a pressure, a pressure behind a
// resistance (Windkessel R1, bed inlet R_in), or a null incoming wave (non-reflecting).

#include <stdexcept>
#include <string>

#include "physics/TubeLaw.hpp"

namespace hemoloop::solvers {

struct EndState {
  double A, Q;
};

/// Failure of an end solve; the caller adds which vessel and time.
struct EndSolveError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class OutgoingRelation {
 public:
  OutgoingRelation(const physics::TubeLaw& law, const physics::Wall& w, double rho, physics::InvariantMode mode,
                   double W, double s)
      : law_(law), w_(w), rho_(rho), mode_(mode), W_(W), s_(s) {}
  double flow(double A) const { return A * (W_ - s_ * law_.gamma(A, w_, rho_, mode_)); }
  double dFlowdA(double A) const {
    return W_ - s_ * law_.gamma(A, w_, rho_, mode_) - s_ * A * law_.dGammadA(A, w_, rho_, mode_);
  }
  /// flow(A) and dFlowdA(A) together, with one evaluation of Γ (the Newton solves' step).
  void flowAndDerivative(double A, double& Q, double& dQ) const {
    const double u = W_ - s_ * law_.gamma(A, w_, rho_, mode_);
    Q = A * u;
    dQ = u - s_ * A * law_.dGammadA(A, w_, rho_, mode_);
  }
  const physics::TubeLaw& law() const { return law_; }
  const physics::Wall& wall() const { return w_; }
  double rho() const { return rho_; }
  physics::InvariantMode mode() const { return mode_; }
  double W() const { return W_; }
  double s() const { return s_; }

 private:
  const physics::TubeLaw& law_;
  physics::Wall w_;
  double rho_;
  physics::InvariantMode mode_;
  double W_, s_;
};

/// Q(A) = Qtarget.
EndState solveFlowEnd(const OutgoingRelation& rel, double Qtarget, double Aguess);
/// P(A) = Ptarget.
EndState solvePressureEnd(const OutgoingRelation& rel, double Ptarget);
/// P(A) − σ R Q(A) = Pc, σ = +1 at an outlet (flow leaves through R into Pc), −1 at an inlet.
EndState solveResistanceEnd(const OutgoingRelation& rel, double R, double Pc, double Aguess);
/// Incoming invariant held at Win (its rest value 0 makes the end non-reflecting).
EndState solveNonReflectingEnd(const OutgoingRelation& rel, double Win);

}  // namespace hemoloop::solvers
