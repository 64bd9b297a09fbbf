#include "coupling/CirculationTransport.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>

namespace hemoloop::coupling {

using model::End;
using model::EndOwner;

namespace {
int endIndex(model::EndRef r) { return 2 * r.vessel + (r.end == End::Inlet ? 0 : 1); }
}  // namespace

void CirculationTransport::addVessels(const model::Model& m, const Network& net, double transportDx) {
  const auto& vs = net.vessels();
  for (std::size_t v = 0; v < vs.size(); ++v) {
    const auto& ves = vs[v];
    const int N = ves.cells();
    // Grid nodes grouped g at a time into one control volume (g = 1: the flow grid itself); the
    // faces between groups are flow-grid faces, so their volumes are the scheme's own.
    const int g = transportDx > 0 ? std::clamp(int(std::lround(transportDx / ves.dx())), 1, N + 1) : 1;
    const int groups = (N + 1 + g - 1) / g;
    vesselBase_.push_back(g_.nodes());
    groupOf_.push_back(g);
    for (int k = 0; k < groups; ++k) {
      double V = 0;
      for (int i = k * g; i < std::min((k + 1) * g, N + 1); ++i)
        V += ((i == 0 || i == N) ? 0.5 : 1.0) * ves.A[std::size_t(i)] * ves.dx();
      g_.addVolume(V, fmt::format("vessel {} cell {}", m.vessels[v].id, k));
    }
    vesselFaceBase_.push_back(g_.faces());
    cellsOf_.push_back(N);
    lengthOf_.push_back(ves.length());
    const int b = vesselBase_.back();
    const double h = g * ves.dx();
    for (int k = 0; k + 1 < groups; ++k)
      g_.addFace(b + k, b + k + 1, k > 0 ? b + k - 1 : -1, k + 2 < groups ? b + k + 2 : -1, h);
  }
}

CirculationTransport::CirculationTransport(const model::Model& m, const Network& net, int solutes, double transportDx)
    : g_(solutes) {
  const auto& topo = net.topology();
  const auto& vs = net.vessels();
  if (!m.heart || !net.heart())
    throw std::invalid_argument("solute transport needs a closed circulation: this model has no heart");
  for (std::size_t v = 0; v < vs.size(); ++v)
    for (End e : {End::Inlet, End::Outlet})
      if (topo.boundaryAt(int(v), e))
        throw std::invalid_argument(fmt::format(
            "solute transport needs a closed circulation: vessel '{}' {} ends in a boundary condition, which "
            "brings blood of no known concentration",
            m.vessels[v].id, model::endName(e)));
  addVessels(m, net, transportDx);

  // 0D control volumes: beds, chambers, pulmonary compartments.
  for (std::size_t b = 0; b < m.beds.size(); ++b) {
    const auto& spec = m.beds[b];
    const auto& st = net.beds()[b]->state();
    bedBase_.push_back(g_.nodes());
    static const char* names[3] = {"arterioles", "capillaries", "venules"};
    for (int k = 0; k < 3; ++k) {
      const double V = spec.c[std::size_t(k)].V0 + spec.c[std::size_t(k)].C * st.P[std::size_t(k)];
      if (!(V > 0.0))
        throw std::invalid_argument(
            fmt::format("solute transport: bed '{}' {} holds no blood at the start ({:g} m³); "
                        "give it an unstressed volume V0",
                        spec.id, names[k], V));
      g_.addVolume(V, fmt::format("bed {} {}", spec.id, names[k]));
    }
  }
  const auto& H = net.heart()->heart();
  static const char* chamberNames[4] = {"right atrium", "right ventricle", "left atrium", "left ventricle"};
  for (int c = 0; c < 4; ++c) chamber_[std::size_t(c)] = g_.addVolume(H.chamberVolume(c), chamberNames[c]);
  const auto& hs = *m.heart;
  for (std::size_t k = 0; k < hs.compartments.size(); ++k) {
    const double V = hs.compartments[k].V0 + hs.compartments[k].C * H.compartmentPressure(k);
    if (!(V > 0.0))
      throw std::invalid_argument(fmt::format(
          "solute transport: pulmonary compartment '{}' holds no blood at the start; give it an unstressed volume V0",
          hs.compartments[k].id));
    pulmonary_.push_back(g_.addVolume(V, "pulmonary " + hs.compartments[k].id));
    pulmonaryC_.push_back(hs.compartments[k].C);
  }
  controlVolumes_ = g_.nodes();

  // Every vessel end meets its neighbours at a mixing point: the junction's, a stenosis', a bed's
  // inlet, a drain group, the heart's caval or aortic one. The face from the end cell to it carries
  // what the end cell's own volume change leaves (end()), so that every cell follows A Δx.
  endFace_.assign(2 * vs.size(), -1);
  auto endFace = [&](model::EndRef r, int mix) {
    const int cell = vesselNode(r.vessel, vs[std::size_t(r.vessel)].endNode(r.end));  // the end's group
    endFace_[std::size_t(endIndex(r))] = g_.addFace(cell, mix);
  };
  for (std::size_t j = 0; j < m.junctions.size(); ++j) {
    const int mix = g_.addMixingPoint("junction " + m.junctions[j].id);
    for (const auto& r : m.junctions[j].ends) endFace({r.vessel, r.end}, mix);
  }
  for (const auto& st : m.stenoses) {
    const int mix = g_.addMixingPoint("stenosis " + st.id);
    endFace({st.upstream, End::Outlet}, mix);
    endFace({st.downstream, End::Inlet}, mix);
  }
  // Beds and the drain groups.
  for (std::size_t b = 0; b < m.beds.size(); ++b) {
    const auto& spec = m.beds[b];
    Bed B{int(b), spec.artery, -1, -1, -1, {}};
    for (int k = 0; k < 3; ++k) B.C[std::size_t(k)] = spec.c[std::size_t(k)].C;
    const int mix = g_.addMixingPoint("inlet of bed " + spec.id);
    endFace({spec.artery, End::Outlet}, mix);
    B.inFace = g_.addFace(mix, bedNode(int(b), 0));
    B.firstInner = g_.addFace(bedNode(int(b), 0), bedNode(int(b), 1));
    g_.addFace(bedNode(int(b), 1), bedNode(int(b), 2));
    beds_.push_back(B);
  }
  for (const auto& d : topo.drains()) {
    const int mix = g_.addMixingPoint(fmt::format("drain into vessel {}", m.vessels[std::size_t(d.vein)].id));
    for (int b : d.beds) beds_[std::size_t(b)].outFace = g_.addFace(bedNode(b, 2), mix);
    endFace({d.vein, End::Inlet}, mix);
  }
  // Heart: venae cavae → right atrium → right ventricle → pulmonary → left atrium → left ventricle → aorta.
  const int caval = g_.addMixingPoint("venae cavae");
  for (int v : hs.venaeCavae) {
    endFace({v, End::Outlet}, caval);
    cavae_.push_back(v);
  }
  cavalFace_ = g_.addFace(caval, chamber_[0]);
  tricuspid_ = g_.addFace(chamber_[0], chamber_[1]);
  pulmonaryValve_ = g_.addFace(chamber_[1], pulmonary_.at(0));
  // The pulmonary links in flow order (a topological order from the first compartment).
  const std::size_t nc = hs.compartments.size();
  std::vector<int> indeg(nc, 0);
  pulmonaryOut_.assign(nc, {});
  for (std::size_t l = 0; l < hs.links.size(); ++l) {
    const auto& L = hs.links[l];
    if (L.to >= 0) ++indeg[std::size_t(L.to)];
  }
  std::vector<int> ready{0};
  if (indeg[0] != 0)
    throw std::invalid_argument("solute transport: the pulmonary valve's compartment receives a link (a cycle)");
  std::vector<bool> done(nc, false);
  while (!ready.empty()) {
    const int k = ready.back();
    ready.pop_back();
    done[std::size_t(k)] = true;
    pulmonaryOrder_.push_back(k);
    for (std::size_t l = 0; l < hs.links.size(); ++l) {
      const auto& L = hs.links[l];
      if (L.from != k) continue;
      const int to = L.to >= 0 ? pulmonary_[std::size_t(L.to)] : chamber_[2];
      const int face = g_.addFace(pulmonary_[std::size_t(k)], to);
      pulmonaryOut_[std::size_t(k)].push_back({face, int(l), L.to, false});
      if (L.to >= 0 && --indeg[std::size_t(L.to)] == 0) ready.push_back(L.to);
    }
    if (pulmonaryOut_[std::size_t(k)].empty())
      throw std::invalid_argument(
          fmt::format("solute transport: pulmonary compartment '{}' has no outgoing link", hs.compartments[k].id));
    pulmonaryOut_[std::size_t(k)].back().remainder = true;
  }
  for (std::size_t k = 0; k < nc; ++k)
    if (!done[k])
      throw std::invalid_argument(fmt::format(
          "solute transport: pulmonary compartment '{}' is not reached from the pulmonary valve in flow order "
          "(its links form a cycle)",
          hs.compartments[k].id));
  mitral_ = g_.addFace(chamber_[2], chamber_[3]);
  const int root = g_.addMixingPoint("aortic valve");
  aortic_ = g_.addFace(chamber_[3], root);
  endFace({hs.aorta, End::Inlet}, root);
  g_.acceptVolumeImbalance();  // the 1D ends' own non-conservation lands in the mixing points

  Qa_.assign(2 * vs.size(), 0.0);
  Aa_.assign(2 * vs.size(), 0.0);
  bedPa_.assign(m.beds.size(), {});
  pulPa_.assign(nc, 0.0);
  linkQa_.assign(hs.links.size(), 0.0);
  F_.assign(std::size_t(g_.faces()), 0.0);
}

int CirculationTransport::vesselNodeAt(int v, double x) const {
  const int N = cellsOf_.at(std::size_t(v));
  const double L = lengthOf_.at(std::size_t(v));
  const int i = int(std::lround(std::clamp(x / L, 0.0, 1.0) * N));
  return vesselNode(v, i);
}

int CirculationTransport::siteNode(const model::Model& m, const model::SoluteSite& s) const {
  using K = model::SoluteSite::Kind;
  switch (s.kind) {
    case K::Vessel: {
      const int v = m.vesselIndex(s.id);
      if (v < 0) throw std::invalid_argument("solute site: no vessel '" + s.id + "'");
      return vesselNodeAt(v, s.position * lengthOf_[std::size_t(v)]);
    }
    case K::Bed:
      for (std::size_t b = 0; b < m.beds.size(); ++b)
        if (m.beds[b].id == s.id) return bedNode(int(b), s.compartment);
      throw std::invalid_argument("solute site: no bed '" + s.id + "'");
    case K::Chamber: {
      static const char* names[4] = {"ra", "rv", "la", "lv"};
      for (int c = 0; c < 4; ++c)
        if (s.id == names[c]) return chamberNode(c);
      throw std::invalid_argument("solute site: no chamber '" + s.id + "'");
    }
    case K::Pulmonary:
      for (std::size_t k = 0; k < m.heart->compartments.size(); ++k)
        if (m.heart->compartments[k].id == s.id) return pulmonaryNode(k);
      throw std::invalid_argument("solute site: no pulmonary compartment '" + s.id + "'");
  }
  return -1;
}

void CirculationTransport::applySolutes(const model::Model& m) {
  if (int(m.solutes.size()) != g_.solutes())
    throw std::invalid_argument("applySolutes: the transport was built for another number of solutes");
  for (std::size_t si = 0; si < m.solutes.size(); ++si) {
    const auto& s = m.solutes[si];
    const int k = int(si);
    g_.setUniformConcentration(k, s.initial);
    if (s.diffusivity > 0) g_.setDiffusivity(k, s.diffusivity);
    if (s.volumetricSource > 0)
      for (int v = 0; v < controlVolumes_; ++v) g_.setVolumetricSource(k, v, s.volumetricSource);
    for (const auto& src : s.sources) {
      const int node = siteNode(m, src.site);
      if (!src.tableTime.empty()) {
        // Piecewise linear, sampled at each step's start, zero outside the table's span.
        std::vector<double> tt = src.tableTime, rr = src.tableRate;
        for (double& x : rr) x *= s.volumeUnit;
        g_.addReaction(node, [k, tt = std::move(tt), rr = std::move(rr)](double t, std::span<const double>, double,
                                                                         std::span<double> out) {
          if (t < tt.front() || t > tt.back()) return;
          const auto hi = std::upper_bound(tt.begin(), tt.end(), t);
          if (hi == tt.end()) {
            out[std::size_t(k)] += rr.back();
            return;
          }
          const std::size_t j = std::size_t(hi - tt.begin());
          const double w = (t - tt[j - 1]) / (tt[j] - tt[j - 1]);
          out[std::size_t(k)] += rr[j - 1] + w * (rr[j] - rr[j - 1]);
        });
        continue;
      }
      const double rate = src.rate * s.volumeUnit;  // amount/s → concentration unit · m³ / s
      const double t0 = src.start, t1 = src.start + src.duration;
      if (src.start == 0 && std::isinf(src.duration)) {
        g_.setSource(k, node, rate);
        continue;
      }
      // A time window: on for the steps whose start lies in [t0, t1) (a 1 s bolus at Δt 0.5 ms
      // delivers its amount to 1 part in 2000).
      g_.addReaction(node, [k, rate, t0, t1](double t, std::span<const double>, double, std::span<double> out) {
        out[std::size_t(k)] += (t >= t0 && t < t1) ? rate : 0.0;
      });
    }
    for (const auto& c : s.clearances) {
      if (c.extraction)
        g_.setExtraction(k, siteNode(m, c.site), *c.extraction);
      else
        g_.setClearance(k, siteNode(m, c.site), c.k);
    }
    for (const auto& f : s.fixed) g_.fixConcentration(k, siteNode(m, f.site), f.c);
  }
}

void CirculationTransport::begin(const Network& net) {
  const auto& vs = net.vessels();
  for (std::size_t v = 0; v < vs.size(); ++v) {
    Qa_[2 * v] = vs[v].Q.front();
    Qa_[2 * v + 1] = vs[v].Q.back();
    Aa_[2 * v] = vs[v].A.front();
    Aa_[2 * v + 1] = vs[v].A.back();
  }
  for (std::size_t b = 0; b < beds_.size(); ++b) bedPa_[b] = net.beds()[b]->state().P;
  const auto& H = net.heart()->heart();
  for (int c = 0; c < 4; ++c) Va_[std::size_t(c)] = H.chamberVolume(c);
  for (std::size_t k = 0; k < pulPa_.size(); ++k) pulPa_[k] = H.compartmentPressure(k);
  for (std::size_t l = 0; l < linkQa_.size(); ++l) linkQa_[l] = H.linkFlow(l);
}

void CirculationTransport::end(const Network& net, double ta, double dt) {
  const auto& vs = net.vessels();
  for (std::size_t v = 0; v < vs.size(); ++v) {
    const auto& fv = net.faceVolumes(int(v));
    const int g = groupOf_[v], N = cellsOf_[v];
    // Face between groups k and k + 1: the flow grid's face between nodes (k + 1) g − 1 and (k + 1) g.
    for (int k = 0, f = vesselFaceBase_[v]; (k + 1) * g <= N; ++k, ++f)
      F_[std::size_t(f)] = fv[std::size_t((k + 1) * g - 1)];
  }
  // What each end cell sends to its mixing point: inflow through the inner face minus its volume
  // change (outlet), or minus its volume change plus the inner face's outflow (inlet).
  for (std::size_t v = 0; v < vs.size(); ++v) {
    const auto& ves = vs[v];
    const auto& fv = net.faceVolumes(int(v));
    const double half = 0.5 * ves.dx();
    const double dVin = (ves.A.front() - Aa_[2 * v]) * half, dVout = (ves.A.back() - Aa_[2 * v + 1]) * half;
    F_[std::size_t(endFace_[2 * v])] = -(dVin + fv.front());
    F_[std::size_t(endFace_[2 * v + 1])] = fv.back() - dVout;
  }
  for (std::size_t b = 0; b < beds_.size(); ++b) {
    const Bed& B = beds_[b];
    const auto& P = net.beds()[b]->state().P;
    double F = dt * Qa_[std::size_t(endIndex({B.artery, End::Outlet}))];
    F_[std::size_t(B.inFace)] = F;  // mixing point → arterioles: what the bed's RK4 took in
    for (int k = 0; k < 3; ++k) {
      F -= B.C[std::size_t(k)] * (P[std::size_t(k)] - bedPa_[b][std::size_t(k)]);
      F_[std::size_t(k < 2 ? B.firstInner + k : B.outFace)] = F;
    }
  }
  // Heart, in flow order.
  const auto& H = net.heart()->heart();
  double Fra = 0;
  for (int v : cavae_) Fra += dt * Qa_[std::size_t(endIndex({v, End::Outlet}))];  // the heart's held Q_vc
  F_[std::size_t(cavalFace_)] = Fra;
  auto dV = [&](int c) { return H.chamberVolume(c) - Va_[std::size_t(c)]; };
  F_[std::size_t(tricuspid_)] = Fra - dV(0);
  F_[std::size_t(pulmonaryValve_)] = F_[std::size_t(tricuspid_)] - dV(1);
  inflow_.assign(pulmonary_.size(), 0.0);
  inflow_[0] = F_[std::size_t(pulmonaryValve_)];
  double Fla = 0;
  for (int k : pulmonaryOrder_) {
    const std::size_t ku = std::size_t(k);
    double keep = inflow_[ku] - pulmonaryC_[ku] * (H.compartmentPressure(ku) - pulPa_[ku]);
    for (const auto& L : pulmonaryOut_[ku]) {
      const double F = L.remainder ? keep : 0.5 * dt * (linkQa_[std::size_t(L.link)] + H.linkFlow(std::size_t(L.link)));
      keep -= F;
      F_[std::size_t(L.face)] = F;
      (L.to >= 0 ? inflow_[std::size_t(L.to)] : Fla) += F;
    }
  }
  F_[std::size_t(mitral_)] = Fla - dV(2);
  F_[std::size_t(aortic_)] = F_[std::size_t(mitral_)] - dV(3);

  if (onInterval_) onInterval_(ta, dt, F_);
  const int n = g_.advanceSplit(ta, dt, F_);  // sub-steps where the transport's Courant limit needs them
  substeps_ += n;
  if (sampler_) {
    const double tb = ta + dt;
    if (std::floor(tb / every_ + 1e-9) > std::floor(ta / every_ + 1e-9)) sampler_(tb);
  }
}

double CirculationTransport::volumeDrift(const Network& net) const {
  double worst = 0;
  const auto& vs = net.vessels();
  for (std::size_t v = 0; v < vs.size(); ++v) {
    const int N = cellsOf_[v], g = groupOf_[v];
    for (int k = 0; k * g <= N; ++k) {
      double V = 0;
      for (int i = k * g; i < std::min((k + 1) * g, N + 1); ++i)
        V += ((i == 0 || i == N) ? 0.5 : 1.0) * vs[v].A[std::size_t(i)] * vs[v].dx();
      worst = std::max(worst, std::abs(g_.volume(vesselBase_[v] + k) - V) / V);
    }
  }
  return worst;
}

int CirculationTransport::bedInflowFace(int bed) const {
  for (const auto& b : beds_)
    if (b.bed == bed) return b.inFace;
  throw std::out_of_range(fmt::format("transport: no bed {}", bed));
}

}  // namespace hemoloop::coupling
