#pragma once
// What closes vessel ends inside a network. A coupler owns a set of vessel ends (each end is
// owned by exactly one coupler) and, per step tⁿ → tⁿ⁺¹:
//   advance(tⁿ, Δt, vessels)   its own 0D state, by RK4, from the vessels' end values at tⁿ
//   solve(tⁿ⁺¹, Δt, vessels)   the ends it owns, from their outgoing invariants
// advance only reads vessels and solve writes only its own ends, so couplers run in parallel.

#include <memory>
#include <string>
#include <vector>

#include "model/Model.hpp"
#include "solvers/BoundaryConditions.hpp"
#include "solvers/Heart.hpp"
#include "solvers/JunctionSolver.hpp"
#include "solvers/RlcBed.hpp"
#include "solvers/Vessel.hpp"

namespace hemoloop::coupling {

using solvers::Vessel;

class Coupler {
 public:
  virtual ~Coupler() = default;
  virtual void advance(double /*t*/, double /*dt*/, const std::vector<Vessel>& /*v*/) {}
  virtual void solve(double tNew, double dt, std::vector<Vessel>& v) = 0;
  /// Blood held by the coupler's own compliances [m³].
  virtual double volume() const { return 0.0; }
  /// 0D state for checkpoints / convergence (flattened), and its restore.
  virtual std::vector<double> state() const { return {}; }
  virtual void setState(const std::vector<double>&) {}
  /// For messages: "junction 'J1'", "boundary at vessel '1' inlet", …
  virtual std::string describe() const = 0;
};

/// A single-end condition (flow, pressure, Windkessel, …) at one vessel end.
class EndCoupler final : public Coupler {
 public:
  EndCoupler(int vessel, std::unique_ptr<solvers::EndCondition> c, std::string what)
      : vessel_(vessel), c_(std::move(c)), what_(std::move(what)) {}
  void advance(double t, double dt, const std::vector<Vessel>& v) override { c_->advance(t, dt, v[vessel_]); }
  void solve(double tNew, double dt, std::vector<Vessel>& v) override;
  double volume() const override { return c_->volume(); }
  std::vector<double> state() const override { return c_->state(); }
  void setState(const std::vector<double>& s) override { c_->setState(s); }
  std::string describe() const override { return what_; }
  int vessel() const { return vessel_; }

 private:
  int vessel_;
  std::unique_ptr<solvers::EndCondition> c_;
  std::string what_;
};

/// Vessel ends meeting at a junction (JunctionSolver).
class JunctionCoupler final : public Coupler {
 public:
  JunctionCoupler(const model::JunctionSpec& spec, bool totalPressure) : spec_(spec), total_(totalPressure) {}
  void solve(double tNew, double dt, std::vector<Vessel>& v) override;
  std::string describe() const override { return "junction '" + spec_.id + "'"; }
  const model::JunctionSpec& spec() const { return spec_; }
  /// Σ s_i Q_i of the last solve (mass imbalance, m³/s) and Newton iterations taken.
  double lastImbalance() const { return imbalance_; }

 private:
  model::JunctionSpec spec_;
  bool total_;
  double imbalance_ = 0;
};

/// A microvascular bed: owns its artery's outlet (P(A) − R_in Q = P_al).
class BedCoupler final : public Coupler {
 public:
  BedCoupler(const model::BedSpec& spec);
  void advance(double t, double dt, const std::vector<Vessel>& v) override;
  void solve(double tNew, double dt, std::vector<Vessel>& v) override;
  double volume() const override { return bed_.volume(); }
  std::vector<double> state() const override;
  void setState(const std::vector<double>& s) override;
  std::string describe() const override { return "bed '" + spec_.id + "'"; }
  const solvers::RlcBed& bed() const { return bed_; }
  /// For the drain of its vein, which sets the venule flow (a field the bed's own solve never reads).
  solvers::RlcBed& mutableBed() { return bed_; }
  const model::BedSpec& spec() const { return spec_; }

 private:
  model::BedSpec spec_;
  solvers::RlcBed bed_;
};

/// The inlet of a vein fed by one or more beds: Q = Σ Q_vn.
class BedDrainCoupler final : public Coupler {
 public:
  BedDrainCoupler(int vein, std::vector<BedCoupler*> beds) : vein_(vein), beds_(std::move(beds)) {}
  void solve(double tNew, double dt, std::vector<Vessel>& v) override;
  std::string describe() const override;

 private:
  int vein_;
  std::vector<BedCoupler*> beds_;
};

/// The heart: feeds the aorta's inlet (Q = Q_av) and takes the venae cavae's outlets
/// (P = P_ra); sees the aortic root pressure and the caval outflow of the step's start.
class HeartCoupler final : public Coupler {
 public:
  HeartCoupler(const model::HeartSpec& spec, double period) : spec_(spec), heart_(spec, period) {}
  void advance(double t, double dt, const std::vector<Vessel>& v) override;
  void solve(double tNew, double dt, std::vector<Vessel>& v) override;
  double volume() const override { return heart_.volume(); }
  std::vector<double> state() const override { return heart_.state(); }
  void setState(const std::vector<double>& s) override { heart_.setState(s); }
  std::string describe() const override { return "heart"; }
  const solvers::Heart& heart() const { return heart_; }

 private:
  model::HeartSpec spec_;
  solvers::Heart heart_;
};

}  // namespace hemoloop::coupling
