#pragma once
// Conditions that close a single vessel end on their own (no other vessel involved).
// Each owns its 0D state, if any; the coupling layer calls, per step tⁿ → tⁿ⁺¹:
//   advance(tⁿ, Δt, vessel)   0D state by RK4 from the end's values at tⁿ
//   solve(tⁿ⁺¹, Δt, vessel)   the end node's (A, Q) at tⁿ⁺¹ (outgoing invariant already computed)

#include <memory>

#include "model/Model.hpp"
#include "solvers/EndSolver.hpp"
#include "solvers/Vessel.hpp"

namespace hemoloop::solvers {

class EndCondition {
 public:
  explicit EndCondition(End e) : end_(e) {}
  virtual ~EndCondition() = default;
  End end() const { return end_; }
  /// +1 at an outlet, −1 at an inlet.
  double sign() const { return end_ == End::Outlet ? 1.0 : -1.0; }
  virtual void advance(double /*t*/, double /*dt*/, const Vessel& /*v*/) {}
  virtual EndState solve(double tNew, double dt, const Vessel& v) = 0;
  /// 0D state (for checkpoints and volume accounting); empty if none.
  virtual std::vector<double> state() const { return {}; }
  virtual void setState(const std::vector<double>&) {}
  /// Blood volume held by the condition's own compliance [m³] (0 if none).
  virtual double volume() const { return 0.0; }

 protected:
  OutgoingRelation relation(const Vessel& v) const {
    return OutgoingRelation(v.law(), v.endWall(end_), v.rho(), v.invariantMode(), v.outgoingInvariant(end_), sign());
  }
  double endA(const Vessel& v) const { return v.A[v.endNode(end_)]; }
  double endQ(const Vessel& v) const { return v.Q[v.endNode(end_)]; }
  End end_;
};

/// Prescribed flow Q(t) [m³/s], positive in +x. With `conservative`, the end area comes from the
/// mass balance of the end's half cell instead of the outgoing invariant (Olufsen's inflow
/// condition): ∫A dx then changes by exactly ∫(Q_in − Q_out) dt, which a closed end (Q ≡ 0) shows.
class PrescribedFlow final : public EndCondition {
 public:
  PrescribedFlow(End e, model::Waveform q, bool conservative)
      : EndCondition(e), q_(std::move(q)), conservative_(conservative) {}
  EndState solve(double tNew, double dt, const Vessel& v) override;

 private:
  model::Waveform q_;
  bool conservative_;
};

/// Prescribed pressure P(t) [Pa].
class PrescribedPressure final : public EndCondition {
 public:
  PrescribedPressure(End e, model::Waveform p) : EndCondition(e), p_(std::move(p)) {}
  EndState solve(double tNew, double dt, const Vessel& v) override;

 private:
  model::Waveform p_;
};

/// Incoming Riemann invariant held at its rest value: waves leave without reflection (tests).
class NonReflecting final : public EndCondition {
 public:
  explicit NonReflecting(End e) : EndCondition(e) {}
  EndState solve(double tNew, double dt, const Vessel& v) override;
};

/// Three-element Windkessel: R1 in series with (R2 ∥ C), draining to Pout.
///   P_end − R1 Q = Pc,   C dPc/dt = Q − (Pc − Pout)/R2
/// Q is the flow out of the vessel into the Windkessel. Steady state: P_end = Q (R1 + R2) + Pout.
class Windkessel3 final : public EndCondition {
 public:
  Windkessel3(End e, double R1, double R2, double C, double Pout, double Pc0)
      : EndCondition(e), R1_(R1), R2_(R2), C_(C), Pout_(Pout), Pc_(Pc0) {}
  void advance(double t, double dt, const Vessel& v) override;
  EndState solve(double tNew, double dt, const Vessel& v) override;
  std::vector<double> state() const override { return {Pc_}; }
  void setState(const std::vector<double>& s) override { Pc_ = s.at(0); }
  /// Stressed volume C·Pc (no unstressed volume, as the paper's 0D equations).
  double volume() const override { return C_ * Pc_; }
  double capacitorPressure() const { return Pc_; }

 private:
  double R1_, R2_, C_, Pout_, Pc_;
};

std::unique_ptr<EndCondition> makeEndCondition(const model::BoundarySpec& spec);

}  // namespace hemoloop::solvers
