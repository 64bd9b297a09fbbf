#include "coupling/CycleRecorder.hpp"

namespace hemoloop::coupling::recorder {

void size(CycleRecord& r, std::size_t nv, std::size_t nb, std::size_t np, const solvers::Heart* h) {
  if (r.P.size() == nv) return;
  r.P.resize(nv), r.Q.resize(nv), r.A.resize(nv);
  r.bedP.resize(nb), r.bedQ.resize(nb);
  r.probeP.resize(np), r.probeQ.resize(np), r.probeA.resize(np);
  r.hasHeart = h != nullptr;
  if (h) r.pulmonaryP.resize(h->compartments());
}

void vesselSample(const solvers::Vessel& ve, double* out) {
  const int nodes[3] = {0, ve.cells() / 2, ve.cells()};
  for (int s = 0; s < 3; ++s) {
    const auto x = s == 1 ? ve.sampleAt(0.5 * ve.length())
                          : solvers::Vessel::Sample{ve.A[nodes[s]], ve.Q[nodes[s]], ve.pressure(nodes[s])};
    out[3 * s] = x.P, out[3 * s + 1] = x.Q, out[3 * s + 2] = x.A;
  }
}

void appendVessel(CycleRecord& r, std::size_t v, const double* rows, std::size_t n, std::size_t stride) {
  for (int s = 0; s < 3; ++s) {
    auto &P = r.P[v][s], &Q = r.Q[v][s], &A = r.A[v][s];
    for (std::size_t k = 0; k < n; ++k) {
      const double* x = rows + k * stride + 3 * s;
      P.push_back(x[0]), Q.push_back(x[1]), A.push_back(x[2]);
    }
  }
}

void vessel(CycleRecord& r, std::size_t v, const solvers::Vessel& ve) {
  double x[kVesselValues];
  vesselSample(ve, x);
  appendVessel(r, v, x, 1, kVesselValues);
}

void probe(CycleRecord& r, std::size_t p, const solvers::Vessel& ve, double x) {
  const auto s = ve.sampleAt(x);
  r.probeP[p].push_back(s.P), r.probeQ[p].push_back(s.Q), r.probeA[p].push_back(s.A);
}

int probeSite(const solvers::Vessel& ve, double x) {
  if (x == 0.0) return 0;                           // sampleAt: θ = 0 at node 0
  if (x == 0.5 * ve.length()) return 1;             // the midpoint's own call
  if (x / ve.dx() >= double(ve.cells())) return 2;  // clamped to the last node: θ = 1 exactly
  return -1;
}

void bed(CycleRecord& r, std::size_t b, const solvers::RlcBed& bed) {
  for (int c = 0; c < 3; ++c)
    r.bedP[b][c].push_back(bed.state().P[c]), r.bedQ[b][c].push_back(bed.flow(bed.state(), c));
}

void heart(CycleRecord& r, const solvers::Heart& h) {
  for (int c = 0; c < 4; ++c) {
    r.chamberP[c].push_back(h.chamberPressure(c));
    r.chamberV[c].push_back(h.chamberVolume(c));
    r.valveQ[c].push_back(h.valveFlow(c));
  }
  for (std::size_t k = 0; k < h.compartments(); ++k) r.pulmonaryP[k].push_back(h.compartmentPressure(k));
}

}  // namespace hemoloop::coupling::recorder
