#include "coupling/Network.hpp"

#include <cmath>
#include <map>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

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

template <class F>
void Network::forEachVessel(F&& f) {
  tbb::parallel_for(std::size_t(0), vessels_.size(), [&](std::size_t i) { f(vessels_[i]); });
}

template <class F>
void Network::forEachCoupler(F&& f) {
  tbb::parallel_for(std::size_t(0), couplers_.size(), [&](std::size_t i) { f(*couplers_[i]); });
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
  forEachCoupler([&](Coupler& c) { c.advance(t_, dt, vessels_); });
  forEachVessel([&](solvers::Vessel& v) { v.stepInterior(dt); });
  const double tNew = t_ + dt;
  forEachCoupler([&](Coupler& c) {
    try {
      c.solve(tNew, dt, vessels_);
    } catch (const std::runtime_error& err) {  // EndSolveError, JunctionSolveError
      throw SimulationError(fmt::format("{}, t = {:.6f} s: {}", c.describe(), tNew, err.what()));
    }
  });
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
