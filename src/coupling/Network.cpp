#include "coupling/Network.hpp"

#include "solvers/EndSolver.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#include <algorithm>

namespace hemoloop::coupling {

namespace {

using CostedItems = std::vector<std::pair<double, int>>;  ///< (estimated cost, index)

void largestFirst(CostedItems& items) {
  std::stable_sort(items.begin(), items.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
}

/// Longest-processing-time-first: each item, largest first, to the least loaded of `workers`.
std::vector<std::vector<int>> lptChunks(CostedItems items, int workers) {
  largestFirst(items);
  std::vector<std::vector<int>> chunks(static_cast<std::size_t>(workers));
  std::vector<double> load(static_cast<std::size_t>(workers), 0.0);
  for (const auto& [cost, i] : items) {
    const auto w = static_cast<std::size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    load[w] += cost;
    chunks[w].push_back(i);
  }
  return chunks;
}

}  // namespace

double Network::interiorCostPerNode(int v) const {
  // From bench/kernels.cpp at the time of the estimate: a tapered vein's interior cost ~1.6x the
  // others'.
  const auto& ve = vessels_[static_cast<std::size_t>(v)];
  const bool heavy = ve.law().kind() == physics::LawKind::Vein && ve.wall(0).A0 != ve.wall(ve.cells()).A0;
  return heavy ? 1.6 : 1.0;
}

double Network::solveCost(int c) const {
  // A junction's Newton solve costs about three single-end solves (bench/kernels.cpp), the
  // heart's several.
  const Coupler* p = couplers_[static_cast<std::size_t>(c)].get();
  if (p == heart_) return 4.0;
  return dynamic_cast<const JunctionCoupler*>(p) ? 3.0 : 1.0;
}

Network::Network(const model::Model& m) {
  vessels_.reserve(m.vessels.size());
  for (const auto& v : m.vessels) vessels_.emplace_back(v, m.blood, m.numerics);
  local_ = m.numerics.timeStepping == model::Numerics::TimeStepping::Local;
  forcedStep_ = m.numerics.timeStep;
  vesselBoundaries_.assign(vessels_.size(), {});
  coupledEnd_.assign(vessels_.size(), {true, true});
  for (const auto& b : m.boundaries) {
    vesselBoundaries_[b.at.vessel].push_back(int(couplers_.size()));
    coupledEnd_[b.at.vessel][b.at.end == model::End::Inlet ? 0 : 1] = false;
    couplers_.push_back(std::make_unique<EndCoupler>(
        b.at.vessel, solvers::makeEndCondition(b),
        fmt::format("boundary at vessel '{}' {}", m.vessels[b.at.vessel].id, model::endName(b.at.end))));
  }
  for (const auto& j : m.junctions) {
    using JP = model::Numerics::JunctionPressure;
    const JP mode = m.numerics.junctionPressure;
    const bool total = mode == JP::Total || (mode == JP::OpenBF && j.ends.size() == 2);
    auto c = std::make_unique<JunctionCoupler>(j, total);
    junctions_.push_back(c.get());
    couplers_.push_back(std::move(c));
  }
  std::map<int, std::vector<BedCoupler*>> drains;
  for (const auto& b : m.beds) {
    auto c = std::make_unique<BedCoupler>(b);
    beds_.push_back(c.get());
    drains[b.vein].push_back(c.get());
    couplers_.push_back(std::move(c));
  }
  for (auto& [vein, beds] : drains) couplers_.push_back(std::make_unique<BedDrainCoupler>(vein, beds));
  if (m.heart) {
    auto c = std::make_unique<HeartCoupler>(*m.heart, m.run.period.value_or(1.0));
    heart_ = c.get();
    couplers_.push_back(std::move(c));
  }
  initialStableStep_ = stableStep(m.numerics.cfl).dt;
  for (std::size_t c = m.boundaries.size(); c < couplers_.size(); ++c) {
    coupled_.push_back(int(c));
    if (dynamic_cast<const BedCoupler*>(couplers_[c].get()) || couplers_[c].get() == heart_) zeroD_.push_back(int(c));
  }
}

void Network::partition(int workers) {
  // Longest-processing-time-first on estimated costs (grid nodes for a vessel; a few for a 0D
  // element), so the chunks of a phase take about the same time. Items ≥ nv are couplers.
  const int nv = int(vessels_.size());
  CostedItems items;
  for (int v = 0; v < nv; ++v) items.push_back({double(vessels_[v].nodes()) * interiorCostPerNode(v), v});
  for (std::size_t c = 0; c < couplers_.size(); ++c) items.push_back({couplers_[c].get() == heart_ ? 60.0 : 4.0, nv + int(c)});
  chunks_.assign(static_cast<std::size_t>(workers), {});
  const auto mixed = lptChunks(std::move(items), workers);
  for (std::size_t w = 0; w < mixed.size(); ++w)
    for (int i : mixed[w]) (i < nv ? chunks_[w].vessels : chunks_[w].couplers).push_back(i < nv ? i : i - nv);
  // The solve phase has only couplers.
  CostedItems solves;
  for (std::size_t c = 0; c < couplers_.size(); ++c) solves.push_back({solveCost(int(c)), int(c)});
  solveChunks_ = lptChunks(std::move(solves), workers);
  partitionedFor_ = workers;
}

void Network::partitionLocal(int workers) {
  // As `partition`, with a vessel's cost its nodes times its own sub-steps per interval (at the
  // initial state; the ratios barely change over a cycle). Vessels and coupled solves are handed
  // out dynamically, largest first (list scheduling: each free worker takes the next); their
  // measured times vary over a cycle by more than a static partition's ~5 % imbalance. 0D
  // advances are few and fixed: a static partition.
  CostedItems vs, zd, cs;
  for (std::size_t v = 0; v < vessels_.size(); ++v)
    vs.push_back({double(vessels_[v].nodes()) * interiorCostPerNode(int(v)) * vessels_[v].maxCharacteristicRate(), int(v)});
  for (int c : zeroD_) zd.push_back({couplers_[c].get() == heart_ ? 15.0 : 1.0, c});
  for (int c : coupled_) cs.push_back({solveCost(c), c});
  auto order = [](CostedItems items) {
    largestFirst(items);
    std::vector<int> o;
    for (const auto& it : items) o.push_back(it.second);
    return o;
  };
  vesselOrder_ = order(std::move(vs));
  coupledOrder_ = order(std::move(cs));
  zeroDChunks_ = lptChunks(std::move(zd), workers);
  localPartitionedFor_ = workers;
}

int Network::advanceVesselLocal(int vi, double dtc, double cfl) {
  Vessel& v = vessels_[vi];
  const int N = v.cells();
  // The interior's rate was taken at the end of the previous interval (its couplers change only
  // the two end nodes since).
  const double rate = interiorRate_[vi] > 0.0
                          ? std::max({interiorRate_[vi], v.maxCharacteristicRate(0, 0), v.maxCharacteristicRate(N, N)})
                          : v.maxCharacteristicRate();
  if (!std::isfinite(rate)) throw nonPhysical(vi);
  const int n = forcedStep_ ? std::max(1, int(std::lround(dtc / *forcedStep_)))
                            : std::max(1, int(std::ceil(dtc * rate / cfl - 1e-12)));
  const double h = dtc / n;
  // The incoming invariant of each coupled end, from the state its coupler left at t.
  static constexpr model::End kEnds[2] = {model::End::Inlet, model::End::Outlet};
  double win[2] = {0.0, 0.0};
  for (int e = 0; e < 2; ++e)
    if (coupledEnd_[vi][e]) {
      const int i = v.endNode(kEnds[e]);
      const double s = e == 0 ? -1.0 : 1.0;
      win[e] = v.Q[i] / v.A[i] - s * v.gamma(i, v.A[i]);
    }
  for (int s = 0; s < n; ++s) {
    const double ta = t_ + double(s) * h, tb = s + 1 == n ? t_ + dtc : t_ + double(s + 1) * h;
    for (int c : vesselBoundaries_[vi]) couplers_[c]->advance(ta, h, vessels_);
    v.computeOutgoingInvariants(h);
    v.stepInterior(h);
    for (int c : vesselBoundaries_[vi]) {
      try {
        couplers_[c]->solve(tb, h, vessels_);
      } catch (const std::runtime_error& err) {
        throw SimulationError(fmt::format("{}, t = {:.6f} s: {}", couplers_[c]->describe(), tb, err.what()));
      }
    }
    if (s + 1 == n) break;  // the coupled ends are solved by their couplers at t + Δt_c
    for (int e = 0; e < 2; ++e) {
      if (!coupledEnd_[vi][e]) continue;
      const model::End end = kEnds[e];
      const solvers::OutgoingRelation rel(v.law(), v.endWall(end), v.rho(), v.invariantMode(), v.outgoingInvariant(end),
                                          e == 0 ? -1.0 : 1.0);
      try {
        const auto st = solvers::solveNonReflectingEnd(rel, win[e]);
        v.setEnd(end, st.A, st.Q);
      } catch (const std::runtime_error& err) {
        throw SimulationError(fmt::format("vessel '{}' {} (local time stepping), t = {:.6f} s: {}", v.id(),
                                          model::endName(end), tb, err.what()));
      }
    }
  }
  // The next interval's interior rate, which is not finite exactly when a node is not physical.
  interiorRate_[vi] = v.maxCharacteristicRate(1, N - 1);
  badNode_[vi] = std::isfinite(interiorRate_[vi]) ? -1 : v.firstBadNode();
  return n;
}

Network::IntervalReport Network::advanceInterval(double dtc, double cfl) {
  const int workers = std::max(1, tbb::this_task_arena::max_concurrency());
  if (workers != localPartitionedFor_) partitionLocal(workers);
  if (zeroDSubsteps_ == 0) {
    // The 0D elements' RK4 step: the network's global step of the model's initial state (fixed
    // for the run, so a resumed run takes the same steps), as the cycle iteration does.
    zeroDSubsteps_ = forcedStep_ ? std::max(1, int(std::lround(dtc / *forcedStep_)))
                                 : std::max(1, int(std::ceil(dtc / initialStableStep_ - 1e-12)));
    substeps_.assign(vessels_.size(), 0);
    badNode_.assign(vessels_.size(), -1);
    interiorRate_.assign(vessels_.size(), 0.0);
  }
  const int zeroDSubsteps = zeroDSubsteps_;
  // A. 0D states over the interval from the 1D end values at t (phase B writes those ends).
  const double h0 = dtc / zeroDSubsteps;
  tbb::parallel_for(std::size_t(0), zeroDChunks_.size(), [&](std::size_t w) {
    for (int c : zeroDChunks_[w])
      for (int s = 0; s < zeroDSubsteps; ++s) couplers_[c]->advance(t_ + double(s) * h0, h0, vessels_);
  }, tbb::static_partitioner());
  // B. Every vessel alone over the interval.
  std::atomic<std::size_t> next{0};
  tbb::parallel_for(0, workers, [&](int) {
    for (std::size_t k; (k = next.fetch_add(1, std::memory_order_relaxed)) < vesselOrder_.size();) {
      const int v = vesselOrder_[k];
      substeps_[v] = advanceVesselLocal(v, dtc, cfl);
    }
  }, tbb::static_partitioner());
  // C. Coupled ends at t + Δt_c.
  const double tNew = t_ + dtc;
  next = 0;
  tbb::parallel_for(0, workers, [&](int) {
    for (std::size_t k; (k = next.fetch_add(1, std::memory_order_relaxed)) < coupledOrder_.size();) {
      Coupler& c = *couplers_[coupledOrder_[k]];
      try {
        c.solve(tNew, dtc, vessels_);
      } catch (const std::runtime_error& err) {
        throw SimulationError(fmt::format("{}, t = {:.6f} s: {}", c.describe(), tNew, err.what()));
      }
    }
  }, tbb::static_partitioner());
  t_ = tNew;
  IntervalReport rep{0, 1, zeroDSubsteps};
  for (std::size_t v = 0; v < vessels_.size(); ++v) {
    rep.nodeUpdates += (long long)substeps_[v] * vessels_[v].nodes();
    rep.finestSubsteps = std::max(rep.finestSubsteps, substeps_[v]);
  }
  checkedByInterval_ = true;
  return rep;
}

Network::StepLimit Network::stableStep(double cfl) const {
  // The sweep in parallel over vessels (it runs every coupling step of the global scheme), the
  // minimum and the limiting node serially: the same answer for any thread count.
  rates_.resize(vessels_.size());
  tbb::parallel_for(std::size_t(0), vessels_.size(), [&](std::size_t i) { rates_[i] = vessels_[i].maxCharacteristicRate(); });
  StepLimit lim{INFINITY, -1, -1};
  for (std::size_t i = 0; i < vessels_.size(); ++i) {
    if (!std::isfinite(rates_[i])) throw nonPhysical(int(i));
    const double dt = cfl / rates_[i];
    if (dt < lim.dt) lim = {dt, static_cast<int>(i), -1};
  }
  if (lim.vessel >= 0) lim.node = vessels_[lim.vessel].fastestNode();
  return lim;
}

void Network::step(double dt) {
  checkedByInterval_ = false;  // checkPhysical must sweep every grid again
  const int workers = std::max(1, tbb::this_task_arena::max_concurrency());
  if (workers != partitionedFor_) partition(workers);
  // Phase 1: each vessel's outgoing invariants and interior (they touch only that vessel), and
  // each 0D element's advance (it reads only end nodes, which phase 1 does not write).
  tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t w) {
    for (int v : chunks_[w].vessels) {
      vessels_[v].computeOutgoingInvariants(dt);
      vessels_[v].stepInterior(dt);
    }
    for (int c : chunks_[w].couplers) couplers_[c]->advance(t_, dt, vessels_);
  }, tbb::static_partitioner());
  // Phase 2: every end, from its invariant and its coupler's new state.
  const double tNew = t_ + dt;
  tbb::parallel_for(std::size_t(0), solveChunks_.size(), [&](std::size_t w) {
    for (int ci : solveChunks_[w]) {
      Coupler& c = *couplers_[ci];
      try {
        c.solve(tNew, dt, vessels_);
      } catch (const std::runtime_error& err) {  // EndSolveError, JunctionSolveError
        throw SimulationError(fmt::format("{}, t = {:.6f} s: {}", c.describe(), tNew, err.what()));
      }
    }
  }, tbb::static_partitioner());
  t_ = tNew;
}

double Network::volume() const {
  double s = 0.0;
  for (const auto& v : vessels_) s += v.volume();
  for (const auto& c : couplers_) s += c->volume();
  return s;
}

int Network::gridNodes() const {
  int n = 0;
  for (const auto& v : vessels_) n += v.nodes();
  return n;
}

void Network::checkPhysical() const {
  // After advanceInterval each vessel task has already scanned its interior; the ends its
  // couplers set are checked here. Otherwise every grid, in parallel.
  auto& bad = badNode_;
  if (checkedByInterval_) {
    for (std::size_t v = 0; v < vessels_.size(); ++v) {
      const auto& ve = vessels_[v];
      for (int i : {0, ve.cells()})
        if (bad[v] < 0 && !ve.physicalAt(i)) bad[v] = i;
    }
  } else {
    bad.resize(vessels_.size());
    tbb::parallel_for(std::size_t(0), vessels_.size(), [&](std::size_t v) { bad[v] = vessels_[v].firstBadNode(); });
  }
  checkedByInterval_ = false;
  for (std::size_t k = 0; k < vessels_.size(); ++k)
    if (bad[k] >= 0) throw nonPhysical(int(k), bad[k]);
}

SimulationError Network::nonPhysical(int vessel, int node) const {
  const auto& v = vessels_[vessel];
  const int i = node >= 0 ? node : std::max(0, v.firstBadNode());
  const int j = i > 0 ? i - 1 : (v.nodes() > 1 ? 1 : 0);
  return SimulationError(fmt::format(
      "non-physical state in vessel '{}' ({}) at node {} (x = {:.4g} m), t = {:.6f} s: A = {:.6g} m^2, "
      "Q = {:.6g} m^3/s (neighbour node {}: A = {:.6g}, Q = {:.6g}). Try a smaller cfl or time step, or check "
      "the vessel's parameters.",
      v.id(), v.name(), i, i * v.dx(), t_, v.A[i], v.Q[i], j, v.A[j], v.Q[j]));
}

}  // namespace hemoloop::coupling
