#include "coupling/Network.hpp"

#include <cmath>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

namespace hemoloop::coupling {

Network::Network(const model::Model& m) {
  vessels_.reserve(m.vessels.size());
  for (const auto& v : m.vessels) vessels_.emplace_back(v, m.blood, m.numerics);
  for (const auto& b : m.boundaries) ends_.push_back({b.at.vessel, solvers::makeEndCondition(b)});
}

template <class F>
void Network::forEachVessel(F&& f) {
  tbb::parallel_for(std::size_t(0), vessels_.size(), [&](std::size_t i) { f(vessels_[i]); });
}

template <class F>
void Network::forEachEnd(F&& f) {
  tbb::parallel_for(std::size_t(0), ends_.size(), [&](std::size_t i) { f(ends_[i]); });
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
  forEachVessel([&](solvers::Vessel& v) { v.computeOutgoingInvariants(dt); });
  forEachEnd([&](AttachedEnd& e) { e.condition->advance(t_, dt, vessels_[e.vessel]); });
  forEachVessel([&](solvers::Vessel& v) { v.stepInterior(dt); });
  const double tNew = t_ + dt;
  forEachEnd([&](AttachedEnd& e) {
    auto& v = vessels_[e.vessel];
    try {
      const auto s = e.condition->solve(tNew, dt, v);
      v.setEnd(e.condition->end(), s.A, s.Q);
    } catch (const solvers::EndSolveError& err) {
      throw SimulationError(fmt::format("vessel '{}' ({}), {}, t = {:.6f} s: {}", v.id(), v.name(),
                                        model::endName(e.condition->end()), tNew, err.what()));
    }
  });
  t_ = tNew;
}

double Network::volume() const {
  double s = 0.0;
  for (const auto& v : vessels_) s += v.volume();
  for (const auto& e : ends_) s += e.condition->volume();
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
