#pragma once
// Small models built in code for solver tests.
#include "model/Model.hpp"

namespace hemoloop::test {

inline model::VesselSpec artery(const std::string& id, double L, double rIn, double rOut, double E, double h) {
  model::VesselSpec v;
  v.id = v.name = id;
  v.law = physics::TubeLaw::artery();
  v.lawName = "artery";
  v.length = L;
  v.radiusIn = rIn;
  v.radiusOut = rOut;
  v.youngModulus = E;
  v.wallThickness = h;
  return v;
}

inline model::VesselSpec vein(const std::string& id, double L, double rIn, double rOut, double E, double h) {
  auto v = artery(id, L, rIn, rOut, E, h);
  v.law = physics::TubeLaw::vein();
  v.lawName = "vein";
  v.frictionSqrtArea = true;
  return v;
}

inline model::BoundarySpec boundary(model::BoundarySpec::Kind k, int vessel, model::End e,
                                    model::Waveform w = model::Waveform::constant(0.0), bool conservative = false) {
  model::BoundarySpec b;
  b.kind = k;
  b.at = {vessel, e};
  b.signal = std::move(w);
  b.conservative = conservative;
  return b;
}

}  // namespace hemoloop::test
