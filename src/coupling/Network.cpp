#include "coupling/Network.hpp"

#include "coupling/CycleRecorder.hpp"
#include "coupling/VesselStepper.hpp"
#include "solvers/EndSolver.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

namespace hemoloop::coupling {

using model::End;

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
  const Coupler* p = el_.couplers[static_cast<std::size_t>(c)];
  if (p == el_.heart) return 4.0;
  return dynamic_cast<const JunctionCoupler*>(p) ? 3.0 : double(p->ends().size()) / 2.0;
}

Network::Network(const model::Model& m) : topo_(m) {
  vessels_.reserve(m.vessels.size());
  for (const auto& v : m.vessels) vessels_.emplace_back(v, m.blood, m.numerics);
  local_ = m.numerics.timeStepping == model::Numerics::TimeStepping::Local;
  cfl_ = m.numerics.cfl;
  forcedStep_ = m.numerics.timeStep;
  el_ = buildElements(m, topo_, vessels_);
  conditions_.assign(vessels_.size(), {nullptr, nullptr});
  for (auto* b : el_.boundaries) conditions_[std::size_t(b->vessel())][b->condition().end() == End::Inlet ? 0 : 1] = b;
  for (std::size_t c = 0; c < el_.couplers.size(); ++c) {
    const std::size_t n = el_.couplers[c]->ends().size();
    at_.emplace_back(n), out_.emplace_back(n), in_.emplace_back(n);
    if (el_.couplers[c]->dynamic()) dynamic_.push_back(int(c));
  }
  endCoupler_.assign(vessels_.size(), {-1, -1});
  for (std::size_t c = 0; c < el_.couplers.size(); ++c)
    for (const auto& r : el_.couplers[c]->ends())
      endCoupler_[std::size_t(r.vessel)][r.end == End::Inlet ? 0 : 1] = int(c);
  pending_ = std::make_unique<std::atomic<int>[]>(el_.couplers.size());
  const auto lim = stableStep(m.numerics.cfl);
  initialRate_ = lim.rate;
}

void Network::partition(int workers) {
  // Longest-processing-time-first on estimated costs (grid nodes for a vessel; a few for a 0D
  // element), so the chunks of a phase take about the same time. Items ≥ nv are couplers.
  const int nv = int(vessels_.size());
  CostedItems items;
  for (int v = 0; v < nv; ++v) items.push_back({double(vessels_[v].nodes()) * interiorCostPerNode(v), v});
  for (int c : dynamic_) items.push_back({el_.couplers[std::size_t(c)] == el_.heart ? 60.0 : 4.0, nv + c});
  chunks_.assign(static_cast<std::size_t>(workers), {});
  const auto mixed = lptChunks(std::move(items), workers);
  for (std::size_t w = 0; w < mixed.size(); ++w)
    for (int i : mixed[w]) (i < nv ? chunks_[w].vessels : chunks_[w].couplers).push_back(i < nv ? i : i - nv);
  // The solve phase has only couplers.
  CostedItems solves;
  for (std::size_t c = 0; c < el_.couplers.size(); ++c) solves.push_back({solveCost(int(c)), int(c)});
  solveChunks_ = lptChunks(std::move(solves), workers);
  partitionedFor_ = workers;
}

void Network::partitionLocal(int workers) {
  // As `partition`, with a vessel's cost its nodes times its own sub-steps per interval (at the
  // initial state; the ratios barely change over a cycle). Vessels are handed out dynamically,
  // largest first (list scheduling: each free worker takes the next); their measured times vary
  // over a cycle by more than a static partition's ~5 % imbalance. The coupled solves follow
  // their vessels (advanceInterval). 0D advances are few and fixed: a static partition.
  CostedItems vs, zd;
  for (std::size_t v = 0; v < vessels_.size(); ++v)
    vs.push_back(
        {double(vessels_[v].nodes()) * interiorCostPerNode(int(v)) * vessels_[v].maxCharacteristicRate(), int(v)});
  for (int c : dynamic_) zd.push_back({el_.couplers[std::size_t(c)] == el_.heart ? 15.0 : 1.0, c});
  auto order = [](CostedItems items) {
    largestFirst(items);
    std::vector<int> o;
    for (const auto& it : items) o.push_back(it.second);
    return o;
  };
  vesselOrder_ = order(std::move(vs));
  zeroDChunks_ = lptChunks(std::move(zd), workers);
  localPartitionedFor_ = workers;
}

void Network::captureEnds(int c) {
  const Coupler& cp = *el_.couplers[std::size_t(c)];
  auto& at = at_[std::size_t(c)];
  for (std::size_t i = 0; i < at.size(); ++i) {
    const auto& r = cp.ends()[i];
    const auto& v = vessels_[std::size_t(r.vessel)];
    const int k = v.endNode(r.end);
    at[i] = {v.A[k], v.Q[k]};
  }
}

void Network::advanceCaptured(int c, double t, double dt) {
  el_.couplers[std::size_t(c)]->advance(t, dt, at_[std::size_t(c)]);
}

void Network::advanceCoupler(int c, double t, double dt) {
  captureEnds(c);
  advanceCaptured(c, t, dt);
}

void Network::solveCoupler(int c, double tNew, double dt) {
  Coupler& cp = *el_.couplers[std::size_t(c)];
  auto& in = in_[std::size_t(c)];
  auto& out = out_[std::size_t(c)];
  for (std::size_t i = 0; i < in.size(); ++i) {
    const auto& r = cp.ends()[i];
    const auto& v = vessels_[std::size_t(r.vessel)];
    in[i] = {v.outgoingInvariant(r.end), v.A[v.endNode(r.end)]};
  }
  try {
    cp.solve(tNew, dt, in, out);
  } catch (const std::runtime_error& err) {  // EndSolveError, JunctionSolveError
    throw SimulationError(fmt::format("{}, t = {:.6f} s: {}", cp.describe(), tNew, err.what()));
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto& r = cp.ends()[i];
    vessels_[std::size_t(r.vessel)].setEnd(r.end, out[i].A, out[i].Q);
  }
}

void Network::advanceVessel(int vi, double dt, int n, const double (&win)[2]) {
  auto& v = vessels_[std::size_t(vi)];
  const auto& cond = conditions_[std::size_t(vi)];
  const EndSource src[2] = {cond[0] ? EndSource::boundary(cond[0]->condition()) : EndSource::invariant(win[0]),
                            cond[1] ? EndSource::boundary(cond[1]->condition()) : EndSource::invariant(win[1])};
  double* fv = nullptr;
  if (!faceVolume_.empty()) {
    auto& f = faceVolume_[std::size_t(vi)];
    std::fill(f.begin(), f.end(), 0.0);
    fv = f.data();
  }
  try {
    coupling::advanceVessel(v, t_, dt, t_ + dt, n, src, fv);
  } catch (const EndStepError& err) {
    if (err.byCondition)
      throw SimulationError(
          fmt::format("{}, t = {:.6f} s: {}", cond[err.end == End::Inlet ? 0 : 1]->describe(), err.time, err.what()));
    throw SimulationError(fmt::format("vessel '{}' {} (local time stepping), t = {:.6f} s: {}", v.id(),
                                      model::endName(err.end), err.time, err.what()));
  }
}

int Network::advanceVesselLocal(int vi, double dtc, double cfl) {
  Vessel& v = vessels_[vi];
  const int N = v.cells();
  // The Courant rate in one pass with the first sub-step's fluxes (which that step then skips).
  const double rate = v.maxCharacteristicRateAndFluxes();
  if (!std::isfinite(rate)) throw nonPhysical(vi);
  const int n = substepCount(dtc, rate, cfl, forcedStep_);
  // The incoming invariant of each coupled end, from the state its coupler left at t.
  double win[2] = {0.0, 0.0};
  for (int e = 0; e < 2; ++e)
    if (!conditions_[vi][e]) {
      const int i = e == 0 ? 0 : N;
      const double s = e == 0 ? -1.0 : 1.0;
      win[e] = v.Q[i] / v.A[i] - s * v.gamma(i, v.A[i]);
    }
  advanceVessel(vi, dtc, n, win);
  // The interior's check for checkPhysical (its couplers set the two end nodes after this).
  badNode_[vi] = v.allPhysical(1, N - 1) ? -1 : v.firstBadNode();
  return n;
}

void Network::coupledInputReady(int c, double tNew, double dtc) {
  // The last of a coupler's inputs (its vessels' ends, its own 0D advance) solves it, on the
  // thread that finished that input: its result does not depend on which thread that is.
  if (pending_[std::size_t(c)].fetch_sub(1, std::memory_order_acq_rel) == 1) solveCoupler(c, tNew, dtc);
}

Network::IntervalReport Network::advanceInterval(double dtc, double cfl) {
  const int workers = std::max(1, tbb::this_task_arena::max_concurrency());
  if (workers != localPartitionedFor_) partitionLocal(workers);
  if (zeroDSubsteps_ == 0) {
    // The 0D elements' RK4 step: the network's global step of the model's initial state (fixed
    // for the run, so a resumed run takes the same steps), as the cycle iteration does.
    zeroDSubsteps_ = substepCount(dtc, initialRate_, cfl_, forcedStep_);
    substeps_.assign(vessels_.size(), 0);
    badNode_.assign(vessels_.size(), -1);
  }
  const int zeroDSubsteps = zeroDSubsteps_;
  const double h0 = dtc / zeroDSubsteps;
  const double tNew = t_ + dtc;
  // A. The 1D end values at t each 0D state advances from, taken before any vessel moves.
  for (int c : dynamic_) captureEnds(c);
  // Each coupler waits for its ends' vessels and its 0D advance (C below).
  for (std::size_t c = 0; c < el_.couplers.size(); ++c)
    pending_[c].store(int(el_.couplers[c]->ends().size()) + (el_.couplers[c]->dynamic() ? 1 : 0),
                      std::memory_order_relaxed);
  // One parallel region per interval:
  //   A. each worker's static share of the 0D advances over the interval (from the values above);
  //   B. every vessel alone over the interval, handed out largest first; a sample pending from
  //      the last interval's end is recorded first (the vessel's state is still that of t);
  //   C. each coupler's ends at t + Δt_c, solved as soon as its vessels and its 0D state are done.
  std::atomic<std::size_t> next{0};
  double* row = rowPending_ ? stagedRow(stagedRows_) : nullptr;
  tbb::parallel_for(
      0, workers,
      [&](int w) {
        for (int c : zeroDChunks_[std::size_t(w)]) {
          for (int s = 0; s < zeroDSubsteps; ++s) advanceCaptured(c, t_ + double(s) * h0, h0);
          coupledInputReady(c, tNew, dtc);
        }
        for (std::size_t k; (k = next.fetch_add(1, std::memory_order_relaxed)) < vesselOrder_.size();) {
          const int v = vesselOrder_[k];
          if (row) recorder::vesselSample(vessels_[std::size_t(v)], row + std::size_t(v) * recorder::kVesselValues);
          substeps_[v] = advanceVesselLocal(v, dtc, cfl);
          for (int e = 0; e < 2; ++e)
            if (const int c = endCoupler_[std::size_t(v)][e]; c >= 0) coupledInputReady(c, tNew, dtc);
        }
      },
      tbb::static_partitioner());
  if (rowPending_) ++stagedRows_, rowPending_ = false;
  t_ = tNew;
  IntervalReport rep{0, 1, zeroDSubsteps};
  for (std::size_t v = 0; v < vessels_.size(); ++v) {
    rep.nodeUpdates += (long long)substeps_[v] * vessels_[v].nodes();
    rep.finestSubsteps = std::max(rep.finestSubsteps, substeps_[v]);
  }
  checkedByInterval_ = true;
  return rep;
}

double* Network::stagedRow(int k) {
  const std::size_t width = vessels_.size() * recorder::kVesselValues;
  if (stage_.size() < std::size_t(kStagedRows) * width) stage_.resize(std::size_t(kStagedRows) * width);
  return stage_.data() + std::size_t(k) * width;
}

void Network::recordVesselsAtNextInterval(CycleRecord& r) {
  if (rowPending_ || stagedRows_ == kStagedRows || (pendingRecord_ && pendingRecord_ != &r)) flushRecord();
  pendingRecord_ = &r;
  rowPending_ = true;
}

void Network::flushRecord() {
  if (!pendingRecord_) return;
  if (rowPending_) {
    double* row = stagedRow(stagedRows_);
    for (std::size_t v = 0; v < vessels_.size(); ++v)
      recorder::vesselSample(vessels_[v], row + v * recorder::kVesselValues);
    ++stagedRows_, rowPending_ = false;
  }
  // Each vessel's block of rows into its series (a sample's rows side by side in the stage: the
  // vessel tasks write theirs next to each other, not into 9 series each).
  const std::size_t width = vessels_.size() * recorder::kVesselValues;
  for (std::size_t v = 0; v < vessels_.size(); ++v)
    recorder::appendVessel(*pendingRecord_, v, stage_.data() + v * recorder::kVesselValues, std::size_t(stagedRows_),
                           width);
  stagedRows_ = 0;
  pendingRecord_ = nullptr;
}

void Network::dropRecord() {
  pendingRecord_ = nullptr;
  stagedRows_ = 0;
  rowPending_ = false;
}

Network::StepLimit Network::stableStep(double cfl) const {
  // The sweep in parallel over vessels (it runs every coupling step of the global scheme), the
  // minimum and the limiting node serially: the same answer for any thread count.
  rates_.resize(vessels_.size());
  tbb::parallel_for(std::size_t(0), vessels_.size(),
                    [&](std::size_t i) { rates_[i] = vessels_[i].maxCharacteristicRate(); });
  StepLimit lim{INFINITY, -1, -1, 0.0};
  for (std::size_t i = 0; i < vessels_.size(); ++i) {
    if (!std::isfinite(rates_[i])) throw nonPhysical(int(i));
    const double dt = cfl / rates_[i];
    if (dt < lim.dt) lim = {dt, static_cast<int>(i), -1, rates_[i]};
  }
  if (lim.vessel >= 0) lim.node = vessels_[lim.vessel].fastestNode();
  return lim;
}

void Network::step(double dt) {
  checkedByInterval_ = false;  // checkPhysical must sweep every grid again
  const int workers = std::max(1, tbb::this_task_arena::max_concurrency());
  if (workers != partitionedFor_) partition(workers);
  // Phase 1: each vessel with its own boundary conditions (it touches only that vessel), and
  // each 0D element's advance (it reads only the end nodes of coupled ends, which phase 1 does
  // not write).
  const double none[2] = {0.0, 0.0};
  tbb::parallel_for(
      std::size_t(0), chunks_.size(),
      [&](std::size_t w) {
        for (int v : chunks_[w].vessels) advanceVessel(v, dt, 1, none);
        for (int c : chunks_[w].couplers) advanceCoupler(c, t_, dt);
      },
      tbb::static_partitioner());
  // Phase 2: every coupled end, from its invariant and its coupler's new state.
  const double tNew = t_ + dt;
  tbb::parallel_for(
      std::size_t(0), solveChunks_.size(),
      [&](std::size_t w) {
        for (int c : solveChunks_[w]) solveCoupler(c, tNew, dt);
      },
      tbb::static_partitioner());
  t_ = tNew;
}

double Network::volume() const {
  // Vessels, then boundary conditions, beds (model order) and heart.
  double s = 0.0;
  for (const auto& v : vessels_) s += v.volume();
  for (const auto* b : el_.boundaries) s += b->volume();
  for (const auto* b : el_.beds) s += b->volume();
  if (el_.heart) s += el_.heart->volume();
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
