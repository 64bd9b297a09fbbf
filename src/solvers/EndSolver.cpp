#include "solvers/EndSolver.hpp"

#include <cmath>
#include <fmt/format.h>

namespace hemoloop::solvers {

namespace {

// Newton on g(A) = 0 with g' > 0 on the subsonic branch; steps are damped to keep A > 0.
// fd(A, g, g') evaluates both at once (they share Γ(A)).
template <class FD>
double newtonArea(FD fd, double A, double scale, const char* what) {
  for (int it = 0; it < 60; ++it) {
    double f, d;
    fd(A, f, d);
    if (!std::isfinite(f) || !std::isfinite(d) || d == 0.0)
      throw EndSolveError(fmt::format("{} end solve: non-finite residual at A = {:.6g} m^2", what, A));
    double step = f / d;
    if (A - step <= 0.0) step = 0.5 * A;
    A -= step;
    if (std::abs(step) <= 1e-14 * A && std::abs(f) <= 1e-10 * scale) return A;
    if (std::abs(f) <= 1e-14 * scale) return A;
  }
  throw EndSolveError(fmt::format("{} end solve did not converge (A = {:.6g} m^2)", what, A));
}

}  // namespace

EndState solveFlowEnd(const OutgoingRelation& rel, double Qt, double Aguess) {
  const double scale = std::abs(Qt) + 1e-3 * rel.wall().A0 * rel.law().referenceWaveSpeed(rel.wall(), rel.rho());
  const double A = newtonArea(
      [&](double a, double& f, double& d) {
        double q;
        rel.flowAndDerivative(a, q, d);
        f = q - Qt;
      },
      Aguess, scale, "flow");
  return {A, Qt};
}

EndState solvePressureEnd(const OutgoingRelation& rel, double Pt) {
  double A;
  try {
    A = rel.law().area(Pt, rel.wall());
  } catch (const std::domain_error& e) {
    throw EndSolveError(fmt::format("pressure end: {} (P = {:.6g} Pa)", e.what(), Pt));
  }
  return {A, rel.flow(A)};
}

EndState solveResistanceEnd(const OutgoingRelation& rel, double R, double Pc, double Aguess) {
  const double sigma = rel.s();
  const auto& law = rel.law();
  const auto& w = rel.wall();
  const double scale = std::abs(Pc) + w.K;
  const double A = newtonArea(
      [&](double a, double& f, double& d) {
        double q, dq;
        rel.flowAndDerivative(a, q, dq);
        f = law.pressure(a, w) - sigma * R * q - Pc;
        d = law.dPdA(a, w) - sigma * R * dq;
      },
      Aguess, scale, "resistance");
  return {A, rel.flow(A)};
}

EndState solveNonReflectingEnd(const OutgoingRelation& rel, double Win) {
  // Outlet: W_f = W (out), W_b = Win:  Γ = (W − Win)/2.  Inlet: W_b = W, W_f = Win: Γ = (Win − W)/2.
  const double g = rel.s() * (rel.W() - Win) / 2.0;
  double A;
  try {
    A = rel.law().areaFromGamma(g, rel.wall(), rel.rho(), rel.mode());
  } catch (const std::domain_error& e) {
    throw EndSolveError(fmt::format("non-reflecting end: {}", e.what()));
  }
  return {A, A * (rel.W() + Win) / 2.0};
}

}  // namespace hemoloop::solvers
