#pragma once
// One cardiac cycle of everything, sampled every output interval: the convergence node set of
// docs/numerics.md §7 (inlet, midpoint and outlet of every vessel; every bed compartment; every heart
// chamber) plus the model's probes. Plain data: filled by the Simulation, read by analysis and I/O.

#include <array>
#include <string>
#include <vector>

#include "analysis/CycleChange.hpp"

namespace hemoloop::coupling {

struct CycleRecord {
  using Series = std::vector<double>;
  std::vector<double> t;  ///< [s] from the cycle's start

  // Vessels: [vessel][site: 0 inlet, 1 midpoint, 2 outlet][sample], SI.
  std::vector<std::array<Series, 3>> P, Q, A;
  // Beds: [bed][compartment: 0 al, 1 cp, 2 vn][sample].
  std::vector<std::array<Series, 3>> bedP, bedQ;
  // Heart (empty without one): [chamber ra, rv, la, lv][sample]; valves tricuspid, pulmonary,
  // mitral, aortic; pulmonary compartments [k][sample].
  std::array<Series, 4> chamberP, chamberV, valveQ;
  std::vector<Series> pulmonaryP;
  bool hasHeart = false;
  // The model's probes: [probe][sample].
  std::vector<Series> probeP, probeQ, probeA;

  void clear();
  std::size_t samples() const { return t.size(); }

  /// The node set of eq. 26: vessel sites, bed compartments (P_c, Q_c), chambers (P, outflow
  /// valve Q).
  analysis::CycleSignals convergenceSignals() const;
};

}  // namespace hemoloop::coupling
