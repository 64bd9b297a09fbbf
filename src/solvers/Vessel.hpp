#pragma once
// One 1D vessel: conservation form ∂U/∂t + ∂F/∂x = S on a uniform grid, two-step Lax–Wendroff
// (paper eq. 18–20), docs/numerics.md §3.
//
//   U = (A, Q),  F = (Q, Q²/A + B̃(A)),  S = (0, −f + s_taper)
//
// B̃ is the tube law's flux term measured from rest and s_taper the matching source, so that a
// tapered vessel at rest (A = A0(x), Q = 0) stays at rest exactly (TubeLaw::taperSource).
// The scheme updates nodes 1 … N−1; the two end nodes are set by whatever closes each end, from
// the outgoing Riemann invariant at the foot of its characteristic (eq. 24), which
// `computeOutgoingInvariants` takes from the state at tⁿ before the interior is advanced.

#include <cmath>
#include <string>
#include <vector>

#include "model/Model.hpp"
#include "physics/TubeLaw.hpp"

namespace hemoloop::solvers {

using model::End;
using physics::Wall;

class Vessel {
 public:
  Vessel(const model::VesselSpec& spec, const model::Blood& blood, const model::Numerics& num);

  const std::string& id() const { return id_; }
  const std::string& name() const { return name_; }
  const physics::TubeLaw& law() const { return law_; }
  physics::InvariantMode invariantMode() const { return mode_; }
  double rho() const { return rho_; }
  int cells() const { return n_; }
  int nodes() const { return n_ + 1; }
  double dx() const { return dx_; }
  double length() const { return length_; }

  // State (structure of arrays), node i at x = i·dx.
  std::vector<double> A, Q;

  const Wall& wall(int i) const { return wall_[static_cast<std::size_t>(i)]; }
  int endNode(End e) const { return e == End::Inlet ? 0 : n_; }
  const Wall& endWall(End e) const { return wall(endNode(e)); }
  double pressure(int i) const { return law_.pressure(A[i], wall(i)); }
  double waveSpeed(int i) const { return law_.waveSpeed(A[i], wall(i), rho_); }
  /// Γ(A) at node i with this vessel's invariant mode.
  double gamma(int i, double Ai) const { return law_.gamma(Ai, wall(i), rho_, mode_); }

  /// Linear interpolation of (A, Q, P) at position x ∈ [0, L].
  struct Sample {
    double A, Q, P;
  };
  Sample sampleAt(double x) const;

  /// Largest (|u| + c)/Δx over the nodes: the stable step is cfl / that.
  double maxCharacteristicRate() const;
  /// The same over nodes first … last. Not finite exactly when one of them is not physical
  /// (A ≤ 0, NaN, Inf in A or Q), so it doubles as the check of firstBadNode.
  double maxCharacteristicRate(int first, int last) const;
  /// maxCharacteristicRate() in one pass with the first half of the next stepInterior (fluxes and
  /// sources at the nodes, which depend on the state alone), which that step then skips: the
  /// caller changes neither A nor Q in between. (No flag in setEnd: two couplers set a vessel's
  /// two ends concurrently.)
  double maxCharacteristicRateAndFluxes();
  /// Node at which (|u| + c)/Δx is largest.
  int fastestNode() const;

  /// Outgoing invariants at the feet of the end characteristics (eq. 24), from the state at tⁿ:
  /// inlet W_b = u − Γ at x = −λ_b Δt, outlet W_f = u + Γ at x = L − λ_f Δt, each carried to
  /// the end with its source along the characteristic (trapezoid rule), which eq. 24 omits:
  ///   dW_{f,b}/dt = −f/A − (1/ρ) ∂P/∂x|_A ± λ_{f,b} ∂Γ/∂x|_A.
  /// Without it a viscous or tapered vessel's end is off its steady state by O(Δx).
  void computeOutgoingInvariants(double dt);
  double outgoingInvariant(End e) const { return e == End::Inlet ? wIn_ : wOut_; }

  /// Advances nodes 1 … N−1 by dt (Lax–Wendroff). End nodes are left at tⁿ.
  void stepInterior(double dt);
  /// Q at the half node next to an end, at t^{n+1/2}, from the last stepInterior
  /// (the mass flux through the inner face of the end's half cell).
  double halfStepFlow(End e) const { return e == End::Inlet ? Qh_.front() : Qh_.back(); }
  /// Q at every half node i + 1/2 (i = 0 … N−1), at t^{n+1/2}, from the last stepInterior: the mass
  /// flux through the face between nodes i and i + 1 with which the scheme updated A.
  const std::vector<double>& halfStepFlows() const { return Qh_; }

  void setEnd(End e, double Ae, double Qe) {
    const int i = endNode(e);
    A[i] = Ae;
    Q[i] = Qe;
  }

  /// ∫A dx by the trapezoid rule (the quantity the scheme conserves) [m³].
  double volume() const;
  /// ∫A0 dx [m³].
  double referenceVolume() const;

  /// Whether node i's state is physical: finite, with A > 0.
  bool physicalAt(int i) const { return A[i] > 0.0 && std::isfinite(A[i]) && std::isfinite(Q[i]); }
  /// Whether nodes first … last are all physicalAt (one pass that vectorises).
  bool allPhysical(int first, int last) const;
  /// Index of the first node that is not physicalAt, or −1.
  int firstBadNode() const;

 private:
  /// Source of the invariant W = u + sign·Γ along its characteristic, at node i, whose wave
  /// speed c and Γ the caller has.
  double invariantSource(int i, double sign, double c, double g) const;
  double flux(double Ai, double Qi, const Wall& w) const { return Qi * Qi / Ai + law_.fluxTerm(Ai, w, rho_); }
  double source(double Ai, double Qi, const Wall& w, double dA0, double dK) const {
    return -friction_(Ai, Qi, w.A0) + law_.taperSource(Ai, w, dA0, dK, rho_);
  }

  /// Per-point coefficients of the interior kernel, computed once (structure of arrays).
  struct Coefficients {
    std::vector<double> A0, invA0, KA0r, Tk, Ta;  ///< A0, 1/A0, K·A0/ρ, K'·A0/ρ, K·A0'/ρ
    void resize(std::size_t n) { A0.resize(n), invA0.resize(n), KA0r.resize(n), Tk.resize(n), Ta.resize(n); }
  };
  template <bool Vein, bool Tapered, bool SqrtFriction>
  void stepInteriorKernel(double dt);
  using Kernel = void (Vessel::*)(double);
  Kernel kernel_ = nullptr;
  template <bool Vein, bool Tapered, bool SqrtFriction>
  double rateAndFluxesKernel();
  using RateKernel = double (Vessel::*)();
  RateKernel rateKernel_ = nullptr;
  bool fluxesReady_ = false;  ///< G_, S_ hold the fluxes of the current state (maxCharacteristicRateAndFluxes)
  Coefficients cN_, cH_;      ///< nodes, half nodes

  std::string id_, name_;
  physics::TubeLaw law_;
  physics::InvariantMode mode_;
  physics::Friction friction_;
  double rho_;
  int n_;
  double dx_, length_;
  bool tapered_;
  // Per-node and per-half-node coefficients, computed once.
  std::vector<Wall> wall_, wallH_;
  std::vector<double> dA0_, dK_, dA0H_, dKH_;
  // Scratch for the step (no allocation per step).
  std::vector<double> G_, S_, Ah_, Qh_, Gh_, Sh_;
  mutable std::vector<double> rate_;  ///< scratch of maxCharacteristicRate (one vessel, one thread)
  double wIn_ = 0, wOut_ = 0;
};

}  // namespace hemoloop::solvers
