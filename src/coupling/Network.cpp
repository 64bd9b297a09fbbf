#include "coupling/Network.hpp"

#include <cmath>
#include <map>
#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#include <algorithm>

namespace hemoloop::coupling {

Network::Network(const model::Model& m) {
  vessels_.reserve(m.vessels.size());
  for (const auto& v : m.vessels) vessels_.emplace_back(v, m.blood, m.numerics);
  for (const auto& b : m.boundaries)
    couplers_.push_back(std::make_unique<EndCoupler>(
        b.at.vessel, solvers::makeEndCondition(b),
        fmt::format("boundary at vessel '{}' {}", m.vessels[b.at.vessel].id, model::endName(b.at.end))));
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
}

void Network::partition(int workers) {
  // Longest-processing-time-first on estimated costs (grid nodes for a vessel; a few for a 0D
  // element), so the chunks of a phase take about the same time.
  struct Item {
    double cost;
    int index;
    bool vessel;
  };
  std::vector<Item> items;
  // Per-node cost from bench/kernels.cpp: a tapered vein's interior costs ~1.6x the others'.
  for (std::size_t v = 0; v < vessels_.size(); ++v) {
    const auto& ve = vessels_[v];
    const bool heavy = ve.law().kind() == physics::LawKind::Vein && ve.wall(0).A0 != ve.wall(ve.cells()).A0;
    items.push_back({double(ve.nodes()) * (heavy ? 1.6 : 1.0), int(v), true});
  }
  for (std::size_t c = 0; c < couplers_.size(); ++c) items.push_back({couplers_[c].get() == heart_ ? 60.0 : 4.0, int(c), false});
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.cost > b.cost; });
  chunks_.assign(static_cast<std::size_t>(workers), {});
  std::vector<double> load(static_cast<std::size_t>(workers), 0.0);
  for (const auto& it : items) {
    const auto w = static_cast<std::size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    load[w] += it.cost;
    (it.vessel ? chunks_[w].vessels : chunks_[w].couplers).push_back(it.index);
  }
  // The solve phase has only couplers: a junction's Newton solve costs about three single-end
  // solves (bench/kernels.cpp), the heart's several.
  solveChunks_.assign(static_cast<std::size_t>(workers), {});
  std::vector<std::pair<double, int>> solves;
  for (std::size_t c = 0; c < couplers_.size(); ++c) {
    const Coupler* p = couplers_[c].get();
    const bool junction = std::find(junctions_.begin(), junctions_.end(), p) != junctions_.end();
    solves.push_back({junction ? 3.0 : (p == heart_ ? 4.0 : 1.0), int(c)});
  }
  std::stable_sort(solves.begin(), solves.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<double> sload(static_cast<std::size_t>(workers), 0.0);
  for (const auto& [cost, c] : solves) {
    const auto w = static_cast<std::size_t>(std::min_element(sload.begin(), sload.end()) - sload.begin());
    sload[w] += cost;
    solveChunks_[w].push_back(c);
  }
  partitionedFor_ = workers;
}

Network::StepLimit Network::stableStep(double cfl) const {
  StepLimit lim{INFINITY, -1, -1};
  for (std::size_t i = 0; i < vessels_.size(); ++i) {
    const double rate = vessels_[i].maxCharacteristicRate();
    const double dt = cfl / rate;
    if (dt < lim.dt) lim = {dt, static_cast<int>(i), vessels_[i].fastestNode()};
  }
  return lim;
}

void Network::step(double dt) {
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
  for (const auto& v : vessels_) {
    const int i = v.firstBadNode();
    if (i < 0) continue;
    const int j = i > 0 ? i - 1 : (v.nodes() > 1 ? 1 : 0);
    throw SimulationError(fmt::format(
        "non-physical state in vessel '{}' ({}) at node {} (x = {:.4g} m), t = {:.6f} s: A = {:.6g} m^2, "
        "Q = {:.6g} m^3/s (neighbour node {}: A = {:.6g}, Q = {:.6g}). Try a smaller cfl or time step, or check "
        "the vessel's parameters.",
        v.id(), v.name(), i, i * v.dx(), t_, v.A[i], v.Q[i], j, v.A[j], v.Q[j]));
  }
}

}  // namespace hemoloop::coupling
