#include "coupling/Couplers.hpp"

#include <fmt/format.h>

namespace hemoloop::coupling {

void EndCoupler::solve(double tNew, double dt, std::vector<Vessel>& v) {
  const auto s = c_->solve(tNew, dt, v[vessel_]);
  v[vessel_].setEnd(c_->end(), s.A, s.Q);
}

void JunctionCoupler::solve(double, double, std::vector<Vessel>& v) {
  solvers::JunctionEnds ends;
  for (const auto& e : spec_.ends) {
    const auto& vs = v[e.vessel];
    ends.push({&vs.law(), vs.endWall(e.end), vs.rho(), vs.invariantMode(), vs.outgoingInvariant(e.end),
               e.end == model::End::Outlet ? 1.0 : -1.0, vs.A[vs.endNode(e.end)]});
  }
  const auto r = solvers::JunctionSolver::solve(ends, 1e-12, 50, total_);
  double imb = 0;
  for (int i = 0; i < ends.n; ++i) {
    const auto& e = spec_.ends[static_cast<std::size_t>(i)];
    v[e.vessel].setEnd(e.end, r.A[i], r.Q[i]);
    imb += ends.end[i].s * r.Q[i];
  }
  imbalance_ = imb;
}

BedCoupler::BedCoupler(const model::BedSpec& spec) : spec_(spec), bed_(solvers::RlcBed::fromSpec(spec)) {}

void BedCoupler::advance(double, double dt, const std::vector<Vessel>& v) {
  const auto& a = v[spec_.artery];
  bed_.advanceCompartments(dt, a.Q[a.endNode(model::End::Outlet)]);
}

void BedCoupler::solve(double, double, std::vector<Vessel>& v) {
  auto& a = v[spec_.artery];
  const model::End e = model::End::Outlet;
  const solvers::OutgoingRelation rel(a.law(), a.endWall(e), a.rho(), a.invariantMode(), a.outgoingInvariant(e), 1.0);
  const auto s = solvers::solveResistanceEnd(rel, bed_.inletResistance(), bed_.arteriolePressure(), a.A[a.endNode(e)]);
  a.setEnd(e, s.A, s.Q);
}

std::vector<double> BedCoupler::state() const {
  const auto& s = bed_.state();
  return {s.P[0], s.P[1], s.P[2], s.Q[0], s.Q[1], s.Q[2]};
}

void BedCoupler::setState(const std::vector<double>& x) {
  solvers::RlcBed::State s;
  for (int k = 0; k < 3; ++k) s.P[k] = x.at(k), s.Q[k] = x.at(3 + k);
  bed_.setState(s);
}

void BedDrainCoupler::solve(double, double dt, std::vector<Vessel>& v) {
  // Σ_b G_b (Ps_b − P) = Q at the vein inlet: one resistance end with R = 1/ΣG and
  // Pc = ΣG_b Ps_b / ΣG, solved implicitly with the venule branches.
  double G = 0, GPs = 0;
  for (auto* b : beds_) {
    const auto c = b->bed().venuleCoupling(dt);
    G += c.G, GPs += c.G * c.Ps;
  }
  auto& w = v[vein_];
  const model::End e = model::End::Inlet;
  const solvers::OutgoingRelation rel(w.law(), w.endWall(e), w.rho(), w.invariantMode(), w.outgoingInvariant(e), -1.0);
  const auto s = solvers::solveResistanceEnd(rel, 1.0 / G, GPs / G, w.A[w.endNode(e)]);
  w.setEnd(e, s.A, s.Q);
  const double P = w.pressure(w.endNode(e));
  for (auto* b : beds_) b->mutableBed().setVenuleOutflowPressure(dt, P);
}

std::string BedDrainCoupler::describe() const {
  std::string ids;
  for (const auto* b : beds_) ids += (ids.empty() ? "" : ", ") + b->spec().id;
  return "vein inlet fed by bed(s) " + ids;
}

void HeartCoupler::advance(double t, double dt, const std::vector<Vessel>& v) {
  const auto& ao = v[spec_.aorta];
  double qvc = 0;
  for (int k : spec_.venaeCavae) qvc += v[k].Q[v[k].endNode(model::End::Outlet)];
  heart_.advance(t, dt, ao.pressure(ao.endNode(model::End::Inlet)), qvc);
}

void HeartCoupler::solve(double, double, std::vector<Vessel>& v) {
  {
    auto& ao = v[spec_.aorta];
    const model::End e = model::End::Inlet;
    const solvers::OutgoingRelation rel(ao.law(), ao.endWall(e), ao.rho(), ao.invariantMode(), ao.outgoingInvariant(e), -1.0);
    const auto s = solvers::solveFlowEnd(rel, heart_.aorticFlow(), ao.A[ao.endNode(e)]);
    ao.setEnd(e, s.A, s.Q);
  }
  for (int k : spec_.venaeCavae) {
    auto& vc = v[k];
    const model::End e = model::End::Outlet;
    const solvers::OutgoingRelation rel(vc.law(), vc.endWall(e), vc.rho(), vc.invariantMode(), vc.outgoingInvariant(e), 1.0);
    const auto s = solvers::solvePressureEnd(rel, heart_.rightAtrialPressure());
    vc.setEnd(e, s.A, s.Q);
  }
}

}  // namespace hemoloop::coupling
