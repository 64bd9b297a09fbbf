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
  const auto r = solvers::JunctionSolver::solve(ends);
  double imb = 0;
  for (int i = 0; i < ends.n; ++i) {
    const auto& e = spec_.ends[static_cast<std::size_t>(i)];
    v[e.vessel].setEnd(e.end, r.A[i], r.Q[i]);
    imb += ends.end[i].s * r.Q[i];
  }
  imbalance_ = imb;
}

namespace {
solvers::RlcBed makeBed(const model::BedSpec& s) {
  std::array<solvers::RlcCompartment, 3> c;
  solvers::RlcBed::State init;
  for (int k = 0; k < 3; ++k) {
    c[k] = {s.c[k].R, s.c[k].L, s.c[k].C};
    init.P[k] = s.c[k].Pinit;
  }
  // Branch flows start at the steady values of the initial pressures.
  for (int k = 0; k < 2; ++k) init.Q[k] = (init.P[k] - init.P[k + 1]) / c[k].R;
  init.Q[2] = init.Q[1];
  return solvers::RlcBed(c, s.Rin, init);
}
}  // namespace

BedCoupler::BedCoupler(const model::BedSpec& spec) : spec_(spec), bed_(makeBed(spec)) {}

void BedCoupler::advance(double, double dt, const std::vector<Vessel>& v) {
  const auto& a = v[spec_.artery];
  const auto& w = v[spec_.vein];
  bed_.advance(dt, a.Q[a.endNode(model::End::Outlet)], w.pressure(w.endNode(model::End::Inlet)));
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

void BedDrainCoupler::solve(double, double, std::vector<Vessel>& v) {
  double q = 0;
  for (const auto* b : beds_) q += b->bed().outflow();
  auto& w = v[vein_];
  const model::End e = model::End::Inlet;
  const solvers::OutgoingRelation rel(w.law(), w.endWall(e), w.rho(), w.invariantMode(), w.outgoingInvariant(e), -1.0);
  const auto s = solvers::solveFlowEnd(rel, q, w.A[w.endNode(e)]);
  w.setEnd(e, s.A, s.Q);
}

std::string BedDrainCoupler::describe() const {
  std::string ids;
  for (const auto* b : beds_) ids += (ids.empty() ? "" : ", ") + b->spec().id;
  return "vein inlet fed by bed(s) " + ids;
}

}  // namespace hemoloop::coupling
