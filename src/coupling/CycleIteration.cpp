#include "coupling/CycleIteration.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <stdexcept>

#include "parallel/Metrics.hpp"
#include "parallel/Scheduler.hpp"
#include "solvers/EndSolver.hpp"
#include "solvers/JunctionSolver.hpp"

namespace hemoloop::coupling {

using model::End;
using solvers::Vessel;

namespace {

constexpr End kEnds[2] = {End::Inlet, End::Outlet};
inline double endSign(End e) { return e == End::Outlet ? 1.0 : -1.0; }
inline int endIndex(End e) { return e == End::Inlet ? 0 : 1; }

/// x at fraction f ∈ [0, 1] of the interval (n−1, n] of a series.
inline double lerp(const std::vector<double>& x, long long n, double f) {
  return f >= 1.0 ? x[n] : (1.0 - f) * x[n - 1] + f * x[n];
}

/// An incoming invariant within (n−1, n]: held at sample n−1, sample n at the interval's end. The
/// monolithic scheme's local time stepping does the same (Network::advanceInterval), so the
/// fixed point uses only sample values and is its periodic state.
inline double hold(const std::vector<double>& x, long long n, double f) { return f >= 1.0 ? x[n] : x[n - 1]; }


const char* roleName(int kind) {
  static const char* names[] = {"boundary condition", "junction",        "bed artery outlet",
                                "bed-fed vein inlet", "heart: aortic root", "heart: vena cava"};
  return names[kind];
}

bool totalPressureAt(const model::Model& m, const model::JunctionSpec& j) {
  using JP = model::Numerics::JunctionPressure;
  const JP mode = m.numerics.junctionPressure;
  return mode == JP::Total || (mode == JP::OpenBF && j.ends.size() == 2);
}

}  // namespace

CycleIteration::CycleIteration(const model::Model& m, IterationOptions opt) : model_(m), opt_(std::move(opt)) {
  if (!m.run.period) throw std::invalid_argument(m.file + ": the cycle iteration needs run.period_s");
  if (opt_.threads < 1) throw std::invalid_argument("cycle iteration: threads must be >= 1");
  if (opt_.split < 1) throw std::invalid_argument("cycle iteration: split must be >= 1");
  (void)parallel::makeScheduler(opt_.scheduler);  // throws for an unknown name
  if (opt_.exchange != "characteristic" && opt_.exchange != "primitive")
    throw std::invalid_argument("cycle iteration: exchange must be 'characteristic' or 'primitive', not '" +
                                opt_.exchange + "'");
  characteristic_ = opt_.exchange == "characteristic";
  validate(opt_.acceleration);
  if (opt_.residualTolerance < 0) throw std::invalid_argument("cycle iteration: residual tolerance must be >= 0");
  const bool accelerated = opt_.acceleration.method != "none";
  if (accelerated && !characteristic_)
    throw std::invalid_argument("cycle iteration: acceleration needs the characteristic exchange");
  if (accelerated && opt_.relaxation != 1.0)
    throw std::invalid_argument("cycle iteration: --relax and an acceleration exclude each other");
  period_ = *m.run.period;
  dtc_ = m.numerics.couplingDt;
  N_ = std::llround(period_ / dtc_);
  if (N_ < 1 || std::abs(double(N_) * dtc_ - period_) > 1e-9 * period_)
    throw std::invalid_argument(fmt::format("{}: period {:g} s is not a multiple of coupling_dt_s {:g} s", m.file,
                                            period_, dtc_));
  every_ = std::max(1LL, std::llround(m.run.outputInterval / dtc_));

  vessels_.reserve(m.vessels.size());
  for (const auto& v : m.vessels) vessels_.emplace_back(v, m.blood, m.numerics);
  roles_.assign(vessels_.size(), {});
  std::vector<std::array<bool, 2>> owned(vessels_.size(), {false, false});
  auto own = [&](const model::EndRef& r, EndRole role) {
    auto& o = owned[r.vessel][endIndex(r.end)];
    if (o) throw std::invalid_argument(fmt::format("{}: vessel '{}' {} is closed twice", m.file, m.vessels[r.vessel].id,
                                                   model::endName(r.end)));
    o = true;
    roles_[r.vessel][endIndex(r.end)] = role;
  };
  for (std::size_t b = 0; b < m.boundaries.size(); ++b) {
    conds_.push_back(solvers::makeEndCondition(m.boundaries[b]));
    condVessel_.push_back(m.boundaries[b].at.vessel);
    own(m.boundaries[b].at, {EndKind::Boundary, int(b), -1});
  }
  for (std::size_t j = 0; j < m.junctions.size(); ++j)
    for (std::size_t e = 0; e < m.junctions[j].ends.size(); ++e)
      own(m.junctions[j].ends[e], {EndKind::Junction, int(j), int(e)});
  std::map<int, int> drainOf;
  for (std::size_t b = 0; b < m.beds.size(); ++b) {
    beds_.push_back(solvers::RlcBed::fromSpec(m.beds[b]));
    own({m.beds[b].artery, End::Outlet}, {EndKind::BedArtery, int(b), -1});
    auto it = drainOf.find(m.beds[b].vein);
    if (it == drainOf.end()) {
      it = drainOf.emplace(m.beds[b].vein, int(drains_.size())).first;
      drains_.emplace_back();
      drainVein_.push_back(m.beds[b].vein);
      own({m.beds[b].vein, End::Inlet}, {EndKind::BedDrain, it->second, -1});
    }
    drains_[it->second].push_back(int(b));
  }
  for (const auto& d : drains_) {
    double G = 0;
    for (int b : d) G += 1.0 / m.beds[b].c[2].R;
    drainResistance_.push_back(1.0 / G);
  }
  if (m.heart) {
    heart_ = std::make_unique<solvers::Heart>(*m.heart, period_);
    own({m.heart->aorta, End::Inlet}, {EndKind::HeartAorta, 0, -1});
    for (int k : m.heart->venaeCavae) own({k, End::Outlet}, {EndKind::HeartCava, 0, -1});
  }
  for (std::size_t v = 0; v < vessels_.size(); ++v)
    for (int e = 0; e < 2; ++e)
      if (!owned[v][e])
        throw std::invalid_argument(fmt::format("{}: vessel '{}' {} is not closed by anything", m.file, m.vessels[v].id,
                                                model::endName(kEnds[e])));
  vesselProbes_.assign(vessels_.size(), {});
  for (std::size_t p = 0; p < m.probes.size(); ++p) vesselProbes_[m.probes[p].vessel].push_back(int(p));

  // 0D sub-steps: the monolithic scheme's global step of the initial state (the finest vessel's).
  int ns = 1;
  for (const auto& v : vessels_) {
    const int n = m.numerics.timeStep ? int(std::lround(dtc_ / *m.numerics.timeStep))
                                      : int(std::ceil(dtc_ * v.maxCharacteristicRate() / m.numerics.cfl - 1e-12));
    ns = std::max(ns, n);
  }
  zeroDSubsteps_ = ns;
  vesselMinStep_.assign(vessels_.size(), 0.0);
  vesselMaxStep_.assign(vessels_.size(), 0.0);
  vesselSteps_.assign(vessels_.size(), 0);
  initialSeries();
  t0_ = 0.0;
  volume0_ = volume();
  buildTasks();
  if (accelerated) {
    std::vector<double> x;
    std::vector<std::size_t> blocks;
    gather(prev_, x, &blocks);
    accel_ = std::make_unique<Accelerator>(opt_.acceleration, std::move(blocks));
  }
}

CycleIteration::~CycleIteration() = default;

void CycleIteration::initialSeries() {
  // k = 0: the initial state held constant over the cycle.
  const auto n = static_cast<std::size_t>(N_ + 1);
  auto sizeSeries = [&](Series& s) {
    s.Wout.assign(vessels_.size(), {}), s.A.assign(vessels_.size(), {}), s.Q.assign(vessels_.size(), {}),
        s.P.assign(vessels_.size(), {}), s.WinEnd.assign(vessels_.size(), {});
    for (std::size_t v = 0; v < vessels_.size(); ++v)
      for (int e = 0; e < 2; ++e)
        s.Wout[v][e].assign(n, 0.0), s.A[v][e].assign(n, 0.0), s.Q[v][e].assign(n, 0.0), s.P[v][e].assign(n, 0.0);
    for (std::size_t v = 0; v < vessels_.size(); ++v)
      for (int e = 0; e < 2; ++e)
        if (characteristic_ && zeroDOwned(roles_[v][e])) s.WinEnd[v][e].assign(n, 0.0);
    s.Win.assign(model_.junctions.size(), {});
    for (std::size_t j = 0; j < model_.junctions.size(); ++j) s.Win[j].assign(model_.junctions[j].ends.size(), std::vector<double>(n, 0.0));
    s.Pal.assign(beds_.size(), std::vector<double>(n, 0.0));
    s.Qvn.assign(beds_.size(), std::vector<double>(n, 0.0));
    s.Qav.assign(n, 0.0), s.Pra.assign(n, 0.0);
  };
  sizeSeries(prev_);
  sizeSeries(cur_);
  lastWout_.assign(vessels_.size(), {0.0, 0.0});
  zeroDEnd_.assign(vessels_.size(), {});
  for (std::size_t v = 0; v < vessels_.size(); ++v) {
    const auto& vs = vessels_[v];
    for (int e = 0; e < 2; ++e) {
      const int i = vs.endNode(kEnds[e]);
      const double s = endSign(kEnds[e]);
      const double u = vs.Q[i] / vs.A[i], g = vs.gamma(i, vs.A[i]);
      lastWout_[v][e] = u + s * g;
      prev_.Wout[v][e].assign(n, u + s * g);
      prev_.A[v][e].assign(n, vs.A[i]);
      prev_.Q[v][e].assign(n, vs.Q[i]);
      prev_.P[v][e].assign(n, vs.pressure(i));
      zeroDEnd_[v][e] = {vs.A[i], vs.Q[i]};
      if (!prev_.WinEnd[v][e].empty()) prev_.WinEnd[v][e].assign(n, incomingInvariant(int(v), kEnds[e], zeroDEnd_[v][e]));
    }
  }
  for (std::size_t j = 0; j < model_.junctions.size(); ++j)
    for (std::size_t e = 0; e < model_.junctions[j].ends.size(); ++e) {
      const auto& r = model_.junctions[j].ends[e];
      const auto& vs = vessels_[r.vessel];
      const int i = vs.endNode(r.end);
      prev_.Win[j][e].assign(n, vs.Q[i] / vs.A[i] - endSign(r.end) * vs.gamma(i, vs.A[i]));
    }
  for (std::size_t b = 0; b < beds_.size(); ++b) {
    prev_.Pal[b].assign(n, beds_[b].arteriolePressure());
    prev_.Qvn[b].assign(n, beds_[b].outflow());
  }
  if (heart_) {
    prev_.Qav.assign(n, heart_->aorticFlow());
    prev_.Pra.assign(n, heart_->rightAtrialPressure());
  }
}

void CycleIteration::startFrom(const Network& net, const CycleRecord& last) {
  const auto& nv = net.vessels();
  if (nv.size() != vessels_.size() || net.beds().size() != beds_.size() || (net.heart() != nullptr) != (heart_ != nullptr) ||
      net.couplers().size() < conds_.size())
    throw std::invalid_argument("cycle iteration warm start: the run is not of this model");
  if (every_ != 1 || last.t.size() != std::size_t(N_ + 1) || last.A.size() != vessels_.size())
    throw std::invalid_argument(fmt::format(
        "cycle iteration warm start: needs the last cycle sampled every coupling_dt_s ({} samples), got {}", N_ + 1,
        last.t.size()));
  for (std::size_t v = 0; v < vessels_.size(); ++v) {
    if (nv[v].A.size() != vessels_[v].A.size())
      throw std::invalid_argument("cycle iteration warm start: vessel '" + vessels_[v].id() + "' has another grid");
    vessels_[v].A = nv[v].A, vessels_[v].Q = nv[v].Q;
  }
  // Network's couplers begin with the model's boundaries, in order (Network.cpp).
  for (std::size_t b = 0; b < conds_.size(); ++b) conds_[b]->setState(net.couplers()[b]->state());
  for (std::size_t b = 0; b < beds_.size(); ++b) beds_[b].setState(net.beds()[b]->bed().state());
  if (heart_) heart_->setState(net.heart()->heart().state());
  for (std::size_t v = 0; v < vessels_.size(); ++v)
    for (int e = 0; e < 2; ++e) {
      const End end = kEnds[e];
      const int site = e == 0 ? 0 : 2;
      const double s = endSign(end);
      for (long long n = 0; n <= N_; ++n) {
        const double A = last.A[v][site][n], Q = last.Q[v][site][n], g = vessels_[v].law().gamma(
                                                                            A, vessels_[v].endWall(end), vessels_[v].rho(),
                                                                            vessels_[v].invariantMode());
        prev_.Wout[v][e][n] = Q / A + s * g;
        prev_.A[v][e][n] = A, prev_.Q[v][e][n] = Q, prev_.P[v][e][n] = endPressure(int(v), end, A);
        if (!prev_.WinEnd[v][e].empty()) prev_.WinEnd[v][e][n] = Q / A - s * g;
      }
      const int i = vessels_[v].endNode(end);
      zeroDEnd_[v][e] = {vessels_[v].A[i], vessels_[v].Q[i]};
      lastWout_[v][e] = prev_.Wout[v][e][N_];
    }
  for (std::size_t j = 0; j < model_.junctions.size(); ++j)
    for (std::size_t e = 0; e < model_.junctions[j].ends.size(); ++e) {
      const auto& r = model_.junctions[j].ends[e];
      const int ei = endIndex(r.end);
      for (long long n = 0; n <= N_; ++n)
        prev_.Win[j][e][n] = prev_.Wout[r.vessel][ei][n] - 2.0 * endSign(r.end) *
                                                               vessels_[r.vessel].law().gamma(
                                                                   prev_.A[r.vessel][ei][n], vessels_[r.vessel].endWall(r.end),
                                                                   vessels_[r.vessel].rho(), vessels_[r.vessel].invariantMode());
    }
  for (std::size_t b = 0; b < beds_.size(); ++b)
    for (long long n = 0; n <= N_; ++n) prev_.Pal[b][n] = last.bedP[b][0][n], prev_.Qvn[b][n] = last.bedQ[b][2][n];
  if (heart_)
    for (long long n = 0; n <= N_; ++n) prev_.Qav[n] = last.valveQ[solvers::Aortic][n], prev_.Pra[n] = last.chamberP[solvers::RA][n];
  t0_ = net.time();
  volume0_ = volume();
}

void CycleIteration::buildTasks() {
  using parallel::Task;
  using parallel::TaskKind;
  std::vector<Task> whole;
  const double N = double(N_);
  for (std::size_t v = 0; v < vessels_.size(); ++v) {
    const double ns = std::ceil(dtc_ * vessels_[v].maxCharacteristicRate() / model_.numerics.cfl);
    whole.push_back({model_.vessels[v].id, TaskKind::F, 2e-8 * N * ns * vessels_[v].nodes(), 0, 1,
                     [this, v] { runVessel(int(v), prev_, cur_, rec_); }});
  }
  if (characteristic_) {
    // One C task per drain group: one bed wherever a vein inlet has a single bed.
    for (std::size_t d = 0; d < drains_.size(); ++d) {
      std::string id;
      for (int b : drains_[d]) id += (id.empty() ? "" : "+") + model_.beds[b].id;
      whole.push_back({id, TaskKind::C, 4e-7 * N * zeroDSubsteps_ * double(drains_[d].size()), 0, 1,
                       [this, d] { runDrainGroup(int(d), prev_, cur_, rec_); }});
    }
  } else {
    for (std::size_t b = 0; b < beds_.size(); ++b)
      whole.push_back({model_.beds[b].id, TaskKind::C, 2e-7 * N * zeroDSubsteps_, 0, 1,
                       [this, b] { runBed(int(b), prev_, cur_, rec_); }});
  }
  if (heart_)
    whole.push_back({"heart", TaskKind::H, 2e-6 * N * zeroDSubsteps_, 0, 1, [this] {
                       characteristic_ ? runHeartCharacteristic(prev_, cur_, rec_) : runHeart(prev_, cur_, rec_);
                     }});
  std::map<std::string, int> junctionIndex;
  for (std::size_t j = 0; j < model_.junctions.size(); ++j) {
    junctionIndex[model_.junctions[j].id] = int(j);
    whole.push_back({model_.junctions[j].id, TaskKind::R, 1e-6 * N * model_.junctions[j].ends.size(), 0, 1,
                     [this, j] { runJunction(int(j), 0, int(N_ + 1), prev_, cur_); }});
  }
  const long long samples = N_ + 1;
  tasks_ = parallel::splitTasks(whole, opt_.split, [this, junctionIndex, samples](const Task& t, int part, int parts) {
    const int j = junctionIndex.at(t.id);
    const int n0 = int(samples * part / parts), n1 = int(samples * (part + 1) / parts);
    return std::function<void()>([this, j, n0, n1] { runJunction(j, n0, n1, prev_, cur_); });
  });
}

void CycleIteration::runVessel(int vi, const Series& in, Series& out, CycleRecord* rec) {
  Vessel& v = vessels_[vi];
  const auto& roles = roles_[vi];
  const double cfl = model_.numerics.cfl;
  auto store = [&](long long n, bool start) {
    for (int e = 0; e < 2; ++e) {
      const int i = v.endNode(kEnds[e]);
      out.Wout[vi][e][n] = start ? lastWout_[vi][e] : v.outgoingInvariant(kEnds[e]);
      out.A[vi][e][n] = v.A[i], out.Q[vi][e][n] = v.Q[i], out.P[vi][e][n] = v.pressure(i);
    }
  };
  auto record = [&] {
    if (!rec) return;
    const int nodes[3] = {0, v.cells() / 2, v.cells()};
    for (int s = 0; s < 3; ++s) {
      const auto x = s == 1 ? v.sampleAt(0.5 * v.length()) : Vessel::Sample{v.A[nodes[s]], v.Q[nodes[s]], v.pressure(nodes[s])};
      rec->P[vi][s].push_back(x.P), rec->Q[vi][s].push_back(x.Q), rec->A[vi][s].push_back(x.A);
    }
    for (int p : vesselProbes_[vi]) {
      const auto x = v.sampleAt(model_.probes[p].x);
      rec->probeP[p].push_back(x.P), rec->probeQ[p].push_back(x.Q), rec->probeA[p].push_back(x.A);
    }
  };
  store(0, true);
  record();
  double hMin = INFINITY, hMax = 0;
  long long steps = 0;
  for (long long n = 1; n <= N_; ++n) {
    const int ns = model_.numerics.timeStep
                       ? std::max(1, int(std::lround(dtc_ / *model_.numerics.timeStep)))
                       : std::max(1, int(std::ceil(dtc_ * v.maxCharacteristicRate() / cfl - 1e-12)));
    if (model_.numerics.timeStep && dtc_ / ns * v.maxCharacteristicRate() > 1.0)
      throw SimulationError(fmt::format("forced time step {:.6g} s became unstable at t = {:.6f} s in vessel '{}' ({})",
                                        dtc_ / ns, t0_ + double(n - 1) * dtc_, v.id(), v.name()));
    const double h = dtc_ / ns;
    hMin = std::min(hMin, h), hMax = std::max(hMax, h);
    steps += ns;
    const double tStart = t0_ + double(n - 1) * dtc_;
    for (int s = 0; s < ns; ++s) {
      const double ta = tStart + double(s) * h;
      const double tb = s + 1 == ns ? t0_ + double(n) * dtc_ : tStart + double(s + 1) * h;
      const double f = double(s + 1) / ns;  // position of tb in (t_{n−1}, t_n]
      v.computeOutgoingInvariants(h);
      for (int e = 0; e < 2; ++e)
        if (roles[e].kind == EndKind::Boundary) conds_[roles[e].index]->advance(ta, h, v);
      v.stepInterior(h);
      for (int e = 0; e < 2; ++e) {
        const End end = kEnds[e];
        const EndRole& r = roles[e];
        const int i = v.endNode(end);
        const solvers::OutgoingRelation rel(v.law(), v.endWall(end), v.rho(), v.invariantMode(), v.outgoingInvariant(end),
                                            endSign(end));
        try {
          solvers::EndState st{};
          if (characteristic_ && zeroDOwned(r)) {
            // The 0D side solved this end from our W_out of k−1 and returned what enters here.
            st = solvers::solveNonReflectingEnd(rel, hold(in.WinEnd[vi][e], n, f));
            v.setEnd(end, st.A, st.Q);
            continue;
          }
          switch (r.kind) {
            case EndKind::Boundary: st = conds_[r.index]->solve(tb, h, v); break;
            case EndKind::Junction: st = solvers::solveNonReflectingEnd(rel, hold(in.Win[r.index][r.slot], n, f)); break;
            case EndKind::BedArtery:
              st = solvers::solveResistanceEnd(rel, beds_[r.index].inletResistance(), lerp(in.Pal[r.index], n, f), v.A[i]);
              break;
            case EndKind::BedDrain: {
              // Q = Q_vn^{k−1}(t) + (P^{k−1}(t) − P)/R_vn: the beds' outflow of k−1, corrected
              // through their venule resistance for the change of the vein's own inlet pressure.
              // At the fixed point P = P^{k−1} and this is exactly Q = Σ Q_vn. A plain flow end
              // (Dirichlet–Neumann) diverged on the whole-body model (a vein inlet's flow end
              // became unsolvable in iteration 7).
              double q = 0;
              for (int b : drains_[r.index]) q += lerp(in.Qvn[b], n, f);
              const double R = drainResistance_[r.index];
              st = solvers::solveResistanceEnd(rel, R, lerp(in.P[vi][0], n, f) + R * q, v.A[i]);
              break;
            }
            case EndKind::HeartAorta: st = solvers::solveFlowEnd(rel, lerp(in.Qav, n, f), v.A[i]); break;
            case EndKind::HeartCava: st = solvers::solvePressureEnd(rel, lerp(in.Pra, n, f)); break;
          }
          v.setEnd(end, st.A, st.Q);
        } catch (const std::runtime_error& err) {
          throw SimulationError(fmt::format("vessel '{}' {} ({}), t = {:.6f} s (cycle iteration {}): {}", v.id(),
                                            model::endName(end), roleName(int(r.kind)), tb, iteration_ + 1, err.what()));
        }
      }
    }
    const int bad = v.firstBadNode();
    if (bad >= 0)
      throw SimulationError(fmt::format(
          "non-physical state in vessel '{}' ({}) at node {} (x = {:.4g} m), t = {:.6f} s (cycle iteration {}): "
          "A = {:.6g} m^2, Q = {:.6g} m^3/s",
          v.id(), v.name(), bad, bad * v.dx(), t0_ + double(n) * dtc_, iteration_ + 1, v.A[bad], v.Q[bad]));
    store(n, false);
    if (recordsAt(n)) record();
  }
  for (int e = 0; e < 2; ++e) lastWout_[vi][e] = out.Wout[vi][e][N_];
  vesselMinStep_[vi] = hMin, vesselMaxStep_[vi] = hMax, vesselSteps_[vi] = steps;
}

void CycleIteration::runBed(int b, const Series& in, Series& out, CycleRecord* rec) {
  auto& bed = beds_[b];
  const auto& spec = model_.beds[b];
  const auto& Qin = in.Q[spec.artery][1];  // artery outlet
  const auto& Pout = in.P[spec.vein][0];   // vein inlet
  out.Pal[b][0] = bed.arteriolePressure(), out.Qvn[b][0] = bed.outflow();
  recordBed(b, rec);
  const int m = zeroDSubsteps_;
  const double h = dtc_ / m;
  for (long long n = 1; n <= N_; ++n) {
    for (int s = 0; s < m; ++s) bed.advance(h, lerp(Qin, n, double(s) / m), lerp(Pout, n, double(s + 1) / m));
    out.Pal[b][n] = bed.arteriolePressure(), out.Qvn[b][n] = bed.outflow();
    if (recordsAt(n)) recordBed(b, rec);
  }
}

void CycleIteration::runHeart(const Series& in, Series& out, CycleRecord* rec) {
  auto& h = *heart_;
  const auto& spec = *model_.heart;
  const auto& Pao = in.P[spec.aorta][0];  // aortic root = the aorta's inlet
  auto qvc = [&](long long n) {
    double q = 0;
    for (int k : spec.venaeCavae) q += in.Q[k][1][n];
    return q;
  };
  out.Qav[0] = h.aorticFlow(), out.Pra[0] = h.rightAtrialPressure();
  recordHeart(rec);
  const int m = zeroDSubsteps_;
  const double dt = dtc_ / m;
  for (long long n = 1; n <= N_; ++n) {
    const double q0 = qvc(n - 1), q1 = qvc(n);
    const double tStart = t0_ + double(n - 1) * dtc_;
    for (int s = 0; s < m; ++s) {
      const double f = double(s) / m;
      h.advance(tStart + s * dt, dt, lerp(Pao, n, f), (1 - f) * q0 + f * q1);
    }
    out.Qav[n] = h.aorticFlow(), out.Pra[n] = h.rightAtrialPressure();
    if (recordsAt(n)) recordHeart(rec);
  }
}

void CycleIteration::recordBed(int b, CycleRecord* rec) const {
  if (!rec) return;
  const auto& bed = beds_[b];
  for (int c = 0; c < 3; ++c) rec->bedP[b][c].push_back(bed.state().P[c]), rec->bedQ[b][c].push_back(bed.flow(bed.state(), c));
}

void CycleIteration::recordHeart(CycleRecord* rec) const {
  if (!rec) return;
  const auto& h = *heart_;
  for (int c = 0; c < 4; ++c) {
    rec->chamberP[c].push_back(h.chamberPressure(c));
    rec->chamberV[c].push_back(h.chamberVolume(c));
    rec->valveQ[c].push_back(h.valveFlow(c));
  }
  for (std::size_t k = 0; k < h.compartments(); ++k) rec->pulmonaryP[k].push_back(h.compartmentPressure(k));
}

solvers::OutgoingRelation CycleIteration::relation(int vi, End e, double W) const {
  const Vessel& v = vessels_[vi];  // law, wall and ρ only: immutable while the vessel's F task runs
  return {v.law(), v.endWall(e), v.rho(), v.invariantMode(), W, endSign(e)};
}

double CycleIteration::incomingInvariant(int vi, End e, const solvers::EndState& st) const {
  const Vessel& v = vessels_[vi];
  return st.Q / st.A - endSign(e) * v.law().gamma(st.A, v.endWall(e), v.rho(), v.invariantMode());
}

double CycleIteration::endPressure(int vi, End e, double A) const {
  return vessels_[vi].law().pressure(A, vessels_[vi].endWall(e));
}

void CycleIteration::runDrainGroup(int d, const Series& in, Series& out, CycleRecord* rec) {
  // Per interval t_{n−1} → t_n, as the monolithic scheme's local time stepping does with
  // BedCoupler and BedDrainCoupler (Network::advanceInterval): the compartments by RK4 sub-steps
  // with the artery outlet Q of t_{n−1}; at t_n the artery outlets (P − R_in Q = P_al) and the vein
  // inlet, implicit with the venule branches over the interval, from the vessels' W_out(t_n) of k−1.
  const auto& group = drains_[d];
  const int vein = drainVein_[d];
  auto fail = [&](const std::string& where, double t, const std::runtime_error& err) {
    std::string ids;
    for (int b : group) ids += (ids.empty() ? "'" : ", '") + model_.beds[b].id + "'";
    return SimulationError(fmt::format("bed(s) {}, {}, t = {:.6f} s (cycle iteration {}): {}", ids, where, t,
                                       iteration_ + 1, err.what()));
  };
  auto store = [&](long long n) {
    for (int b : group) {
      const int a = model_.beds[b].artery;
      out.WinEnd[a][1][n] = incomingInvariant(a, End::Outlet, zeroDEnd_[a][1]);
      out.Pal[b][n] = beds_[b].arteriolePressure(), out.Qvn[b][n] = beds_[b].outflow();
      if (recordsAt(n)) recordBed(b, rec);
    }
    out.WinEnd[vein][0][n] = incomingInvariant(vein, End::Inlet, zeroDEnd_[vein][0]);
  };
  store(0);
  const int m = zeroDSubsteps_;
  const double h = dtc_ / m;
  for (long long n = 1; n <= N_; ++n) {
    const double t = t0_ + double(n) * dtc_;
    for (int b : group) {
      const double qin = zeroDEnd_[model_.beds[b].artery][1].Q;
      for (int s = 0; s < m; ++s) beds_[b].advanceCompartments(h, qin);
    }
    for (int b : group) {
      const int a = model_.beds[b].artery;
      auto& st = zeroDEnd_[a][1];
      try {
        st = solvers::solveResistanceEnd(relation(a, End::Outlet, in.Wout[a][1][n]), beds_[b].inletResistance(),
                                         beds_[b].arteriolePressure(), st.A);
      } catch (const std::runtime_error& err) {
        throw fail(fmt::format("artery '{}' outlet", vessels_[a].id()), t, err);
      }
    }
    double G = 0, GPs = 0;
    for (int b : group) {
      const auto c = beds_[b].venuleCoupling(dtc_);
      G += c.G, GPs += c.G * c.Ps;
    }
    auto& st = zeroDEnd_[vein][0];
    try {
      st = solvers::solveResistanceEnd(relation(vein, End::Inlet, in.Wout[vein][0][n]), 1.0 / G, GPs / G, st.A);
    } catch (const std::runtime_error& err) {
      throw fail(fmt::format("vein '{}' inlet", vessels_[vein].id()), t, err);
    }
    const double P = endPressure(vein, End::Inlet, st.A);
    for (int b : group) beds_[b].setVenuleOutflowPressure(dtc_, P);
    store(n);
  }
}

void CycleIteration::runHeartCharacteristic(const Series& in, Series& out, CycleRecord* rec) {
  // Per interval, as HeartCoupler under local time stepping: RK4 sub-steps with the aortic-root P
  // and the caval ΣQ of t_{n−1} (the ends as this task solved them), then at t_n the aortic root
  // (Q = Q_av) and every vena cava (P = P_ra) from the vessels' W_out(t_n) of k−1.
  auto& h = *heart_;
  const auto& spec = *model_.heart;
  const int ao = spec.aorta;
  auto fail = [&](const std::string& where, double t, const std::runtime_error& err) {
    return SimulationError(
        fmt::format("heart, {}, t = {:.6f} s (cycle iteration {}): {}", where, t, iteration_ + 1, err.what()));
  };
  auto store = [&](long long n) {
    out.WinEnd[ao][0][n] = incomingInvariant(ao, End::Inlet, zeroDEnd_[ao][0]);
    for (int k : spec.venaeCavae) out.WinEnd[k][1][n] = incomingInvariant(k, End::Outlet, zeroDEnd_[k][1]);
    out.Qav[n] = h.aorticFlow(), out.Pra[n] = h.rightAtrialPressure();
    if (recordsAt(n)) recordHeart(rec);
  };
  store(0);
  const int m = zeroDSubsteps_;
  const double dt = dtc_ / m;
  for (long long n = 1; n <= N_; ++n) {
    const double tStart = t0_ + double(n - 1) * dtc_, t = t0_ + double(n) * dtc_;
    const double pao = endPressure(ao, End::Inlet, zeroDEnd_[ao][0].A);
    double qvc = 0;
    for (int k : spec.venaeCavae) qvc += zeroDEnd_[k][1].Q;
    for (int s = 0; s < m; ++s) h.advance(tStart + s * dt, dt, pao, qvc);
    auto& root = zeroDEnd_[ao][0];
    try {
      root = solvers::solveFlowEnd(relation(ao, End::Inlet, in.Wout[ao][0][n]), h.aorticFlow(), root.A);
    } catch (const std::runtime_error& err) {
      throw fail(fmt::format("aortic root (vessel '{}' inlet)", vessels_[ao].id()), t, err);
    }
    for (int k : spec.venaeCavae) {
      try {
        zeroDEnd_[k][1] = solvers::solvePressureEnd(relation(k, End::Outlet, in.Wout[k][1][n]), h.rightAtrialPressure());
      } catch (const std::runtime_error& err) {
        throw fail(fmt::format("vena cava '{}' outlet", vessels_[k].id()), t, err);
      }
    }
    store(n);
  }
}

void CycleIteration::runJunction(int j, int n0, int n1, const Series& in, Series& out) {
  const auto& spec = model_.junctions[j];
  const bool total = totalPressureAt(model_, spec);
  for (int n = n0; n < n1; ++n) {
    solvers::JunctionEnds ends;
    for (const auto& e : spec.ends) {
      const auto& vs = vessels_[e.vessel];  // only its immutable law, wall and ρ are read here
      const int ei = endIndex(e.end);
      ends.push({&vs.law(), vs.endWall(e.end), vs.rho(), vs.invariantMode(), in.Wout[e.vessel][ei][n], endSign(e.end),
                 in.A[e.vessel][ei][n]});
    }
    solvers::JunctionResult r;
    try {
      r = solvers::JunctionSolver::solve(ends, 1e-12, 50, total);
    } catch (const std::runtime_error& err) {
      throw SimulationError(fmt::format("junction '{}', t = {:.6f} s (cycle iteration {}): {}", spec.id,
                                        t0_ + double(n) * dtc_, iteration_ + 1, err.what()));
    }
    for (int i = 0; i < ends.n; ++i) {
      const auto& e = ends.end[i];
      out.Win[j][i][n] = r.Q[i] / r.A[i] - e.s * e.law->gamma(r.A[i], e.wall, e.rho, e.mode);
    }
  }
}

IterationTiming CycleIteration::iterate(CycleRecord* record) {
  if (record) {
    record->clear();
    const auto nv = vessels_.size();
    if (record->P.size() != nv) {
      record->P.resize(nv), record->Q.resize(nv), record->A.resize(nv);
      record->bedP.resize(beds_.size()), record->bedQ.resize(beds_.size());
      record->probeP.resize(model_.probes.size()), record->probeQ.resize(model_.probes.size()),
          record->probeA.resize(model_.probes.size());
      record->hasHeart = heart_ != nullptr;
      if (heart_) record->pulmonaryP.resize(heart_->compartments());
    }
    for (long long n = 0; n <= N_; ++n)
      if (recordsAt(n)) record->t.push_back(double(n) * dtc_);
  }
  rec_ = record;
  std::vector<double> xIn;  // the map's input: the series read and the states this iteration starts from
  if (accel_) gather(prev_, xIn, nullptr);
  parallel::Executor ex(opt_.scheduler, opt_.threads);
  IterationTiming it;
  it.report = ex.run(tasks_);
  rec_ = nullptr;
  it.residual = seriesResidual(prev_, cur_);
  if (accel_) {
    // After every task has finished, sequentially: the same bits for every scheduler and split.
    // The volume correction is folded into the map: G(x) is the tasks' end state corrected to the
    // start volume. Volume is linear in the state and every accelerated update is an affine
    // combination of such corrected outputs (x̃ + ΔX̃ c, x + ω(x̃ − x)), so it keeps the volume too.
    correctVolume(it);
    std::vector<double> xOut;
    gather(cur_, xOut, nullptr);
    const auto next = accel_->update(xIn, xOut);
    std::swap(prev_, cur_);
    scatter(next, prev_);
    it.omega = accel_->omega();
    it.columns = accel_->columns();
  } else if (opt_.relaxation != 1.0) {
    const double w = opt_.relaxation;
    auto blend = [w](std::vector<double>& now, const std::vector<double>& before) {
      for (std::size_t i = 0; i < now.size() && i < before.size(); ++i) now[i] = w * now[i] + (1.0 - w) * before[i];
    };
    for (std::size_t j = 0; j < cur_.Win.size(); ++j)
      for (std::size_t e = 0; e < cur_.Win[j].size(); ++e) blend(cur_.Win[j][e], prev_.Win[j][e]);
    for (std::size_t v = 0; v < cur_.WinEnd.size(); ++v)
      for (int e = 0; e < 2; ++e) blend(cur_.WinEnd[v][e], prev_.WinEnd[v][e]);
    for (std::size_t b = 0; b < cur_.Pal.size(); ++b) blend(cur_.Pal[b], prev_.Pal[b]), blend(cur_.Qvn[b], prev_.Qvn[b]);
    blend(cur_.Qav, prev_.Qav);
    blend(cur_.Pra, prev_.Pra);
  }
  if (!accel_) {
    std::swap(prev_, cur_);
    correctVolume(it);
  }
  t0_ += period_;
  ++iteration_;
  it.iteration = iteration_;
  it.makespan = it.report.makespanSeconds;
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const double s = it.report.tasks[i].seconds;
    it.taskSeconds += s;
    it.kindSeconds[static_cast<std::size_t>(tasks_[i].kind)] += s;
    tasks_[i].expectedSeconds = s;  // the next iteration plans with what this one measured
  }
  if (it.makespan > 0) {
    it.speedup = it.taskSeconds / it.makespan;
    it.efficiency = it.speedup / opt_.threads;
  }
  it.cLoss = parallel::cLoss(it.report.busySeconds);
  it.cVar = parallel::cVar(it.report.busySeconds);
  timings_.push_back(it);
  return it;
}

void CycleIteration::correctVolume(IterationTiming& it) {
  it.volume = volume();
  if (!opt_.volumeCorrection || beds_.empty()) return;
  // One pressure shift common to every bed compartment: it moves ΔV into the beds' compliances
  // without changing any branch flow (those depend on pressure differences within a bed).
  double C = 0;
  for (const auto& b : beds_)
    for (const auto& c : b.compartments()) C += c.C;
  const double dP = (volume0_ - it.volume) / C;
  for (auto& b : beds_) {
    auto st = b.state();
    for (auto& p : st.P) p += dP;
    b.setState(st);
  }
  it.volumeShift = dP;
}

void CycleIteration::gather(const Series& s, std::vector<double>& x, std::vector<std::size_t>* blocks) const {
  x.clear();
  auto block = [&] {
    if (blocks) blocks->push_back(x.size());
  };
  auto add = [&](const std::vector<double>& v) { x.insert(x.end(), v.begin(), v.end()); };
  // The exchanged series (all invariants, m/s): one block.
  block();
  for (const auto& j : s.Win)
    for (const auto& e : j) add(e);
  for (const auto& v : s.WinEnd)
    for (const auto& e : v) add(e);
  for (const auto& v : s.Wout)
    for (const auto& e : v) add(e);
  // The states the next iteration starts from.
  block();
  for (const auto& v : vessels_) add(v.A);
  block();
  for (const auto& v : vessels_) add(v.Q);
  block();
  for (std::size_t v = 0; v < vessels_.size(); ++v)
    for (int e = 0; e < 2; ++e)
      if (zeroDOwned(roles_[v][e])) x.push_back(zeroDEnd_[v][e].A);
  block();
  for (std::size_t v = 0; v < vessels_.size(); ++v)
    for (int e = 0; e < 2; ++e)
      if (zeroDOwned(roles_[v][e])) x.push_back(zeroDEnd_[v][e].Q);
  block();
  for (const auto& c : conds_) add(c->state());
  block();
  for (const auto& b : beds_) x.insert(x.end(), b.state().P.begin(), b.state().P.end());
  block();
  for (const auto& b : beds_) x.insert(x.end(), b.state().Q.begin(), b.state().Q.end());
  if (heart_) {
    // V ×4, valve Q ×4, [open ×4: not accelerated], compartment P, link Q, [last Q_vc, P ×4: derived].
    const auto h = heart_->state();
    const std::size_t np = heart_->compartments(), nl = h.size() - 12 - np - 5;
    block();
    x.insert(x.end(), h.begin(), h.begin() + 4);
    block();
    x.insert(x.end(), h.begin() + 4, h.begin() + 8);
    block();
    x.insert(x.end(), h.begin() + 12, h.begin() + 12 + long(np));
    block();
    x.insert(x.end(), h.begin() + 12 + long(np), h.begin() + 12 + long(np + nl));
  }
}

void CycleIteration::scatter(const std::vector<double>& x, Series& s) {
  std::size_t i = 0;
  auto take = [&](std::vector<double>& v) {
    std::copy(x.begin() + long(i), x.begin() + long(i + v.size()), v.begin());
    i += v.size();
  };
  for (auto& j : s.Win)
    for (auto& e : j) take(e);
  for (auto& v : s.WinEnd)
    for (auto& e : v) take(e);
  for (auto& v : s.Wout)
    for (auto& e : v) take(e);
  for (std::size_t v = 0; v < vessels_.size(); ++v)
    for (int e = 0; e < 2; ++e) lastWout_[v][e] = s.Wout[v][e][N_];
  for (auto& v : vessels_) take(v.A);
  for (auto& v : vessels_) take(v.Q);
  for (std::size_t v = 0; v < vessels_.size(); ++v)
    for (int e = 0; e < 2; ++e)
      if (zeroDOwned(roles_[v][e])) zeroDEnd_[v][e].A = x[i++];
  for (std::size_t v = 0; v < vessels_.size(); ++v)
    for (int e = 0; e < 2; ++e)
      if (zeroDOwned(roles_[v][e])) zeroDEnd_[v][e].Q = x[i++];
  for (auto& c : conds_) {
    auto st = c->state();
    take(st);
    c->setState(st);
  }
  std::vector<solvers::RlcBed::State> bs;
  for (auto& b : beds_) bs.push_back(b.state());
  for (auto& st : bs)
    for (auto& p : st.P) p = x[i++];
  for (auto& st : bs)
    for (auto& q : st.Q) q = x[i++];
  for (std::size_t b = 0; b < beds_.size(); ++b) beds_[b].setState(bs[b]);
  if (heart_) {
    auto h = heart_->state();
    const std::size_t np = heart_->compartments(), nl = h.size() - 12 - np - 5;
    for (std::size_t k = 0; k < 8; ++k) h[k] = x[i++];
    for (std::size_t k = 12; k < 12 + np + nl; ++k) h[k] = x[i++];
    heart_->setState(h);
  }
  if (i != x.size()) throw std::logic_error("cycle iteration: accelerated vector of the wrong size");
}

double CycleIteration::seriesResidual(const Series& in, const Series& out) const {
  double d = 0, n = 0;
  auto acc = [&](const std::vector<double>& a, const std::vector<double>& b) {
    for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) d += (b[i] - a[i]) * (b[i] - a[i]), n += b[i] * b[i];
  };
  for (std::size_t j = 0; j < out.Win.size(); ++j)
    for (std::size_t e = 0; e < out.Win[j].size(); ++e) acc(in.Win[j][e], out.Win[j][e]);
  for (std::size_t v = 0; v < out.WinEnd.size(); ++v)
    for (int e = 0; e < 2; ++e) acc(in.WinEnd[v][e], out.WinEnd[v][e]);
  for (std::size_t v = 0; v < out.Wout.size(); ++v)
    for (int e = 0; e < 2; ++e) acc(in.Wout[v][e], out.Wout[v][e]);
  return n > 0 ? std::sqrt(d / n) : 0.0;
}

double CycleIteration::volume() const {
  double s = 0;
  for (const auto& v : vessels_) s += v.volume();
  for (const auto& c : conds_) s += c->volume();
  for (const auto& b : beds_) s += b.volume();
  if (heart_) s += heart_->volume();
  return s;
}

Simulation::PeriodicReport CycleIteration::runPeriodic(int maxIterations, double tol,
                                                       const Simulation::CycleProgress& progress,
                                                       const std::atomic<bool>* stop) {
  Simulation::PeriodicReport rep;
  rep.run.volumeStart = volume();
  rep.run.minStep = INFINITY;
  analysis::CycleSignals prevSignals;
  CycleRecord cur, done;  // the iteration under way, the last complete one
  for (int k = 1; k <= maxIterations; ++k) {
    const auto w0 = std::chrono::steady_clock::now();
    // An iteration is the safe point: its tasks run to the end once started.
    if (!rep.cycle([&] {
          if (stop && stop->load()) throw Interrupted(fmt::format("interrupted before iteration {}", k));
          iterate(&cur);
        }))
      break;
    std::swap(cur, done);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    long long maxSteps = 0;
    for (std::size_t v = 0; v < vessels_.size(); ++v) {
      rep.run.minStep = std::min(rep.run.minStep, vesselMinStep_[v]);
      rep.run.maxStep = std::max(rep.run.maxStep, vesselMaxStep_[v]);
      maxSteps = std::max(maxSteps, vesselSteps_[v]);
      rep.run.nodeUpdates += vesselSteps_[v] * vessels_[v].nodes();
    }
    rep.run.steps += maxSteps;  // the finest vessel's steps (a monolithic step's count)
    rep.run.wallSeconds += wall;
    rep.cycles = k;
    rep.cycleWallSeconds.push_back(wall);
    auto signals = done.convergenceSignals();
    double J = NAN;
    if (k > 1) {
      J = analysis::cycleChange(prevSignals, signals);
      rep.J.push_back(J);
    }
    if (progress) progress({k, J, wall});
    prevSignals = std::move(signals);
    const bool close = opt_.residualTolerance > 0 ? timings_.back().residual < opt_.residualTolerance : J < tol;
    if (k > 1 && close) {
      rep.converged = true;
      break;
    }
  }
  rep.keepLastCycle(std::move(done));
  rep.run.endTime = t0_;
  rep.run.volumeEnd = volume();
  int nodes = 0;
  for (const auto& v : vessels_) nodes += v.nodes();
  rep.run.gridNodes = nodes;
  if (rep.run.steps == 0) rep.run.minStep = 0;
  return rep;
}

}  // namespace hemoloop::coupling
