#pragma once
// Results a physiologist would reject at a glance, found in a computed cycle: pressures outside
// about −50 … 400 mmHg, an area more than 10 times or less than 1/100 of its reference, a vessel
// whose mean inflow and outflow over a periodic cycle differ (mass is not conserved over a cycle
// only if the state is not periodic yet, or the run is wrong). The run goes on; the user is told,
// with the vessel, the site, the time and the value.

#include <array>
#include <string>
#include <vector>

#include "physics/Units.hpp"

namespace hemoloop::analysis {

struct StateLimits {
  double pMinPa = -50 * physics::kPaPerMmHg, pMaxPa = 400 * physics::kPaPerMmHg;
  double areaRatioMax = 10.0, areaRatioMin = 0.01;
  /// |mean Q_in − mean Q_out| over max(|mean Q_in|, |mean Q_out|, floor): more is a finding.
  double massImbalance = 0.01;
};

/// One vessel's recorded cycle: [site: inlet, midpoint, outlet][sample], SI, and its reference
/// areas at the three sites.
struct VesselCycleView {
  const std::string& id;
  const std::array<std::vector<double>, 3>& P;
  const std::array<std::vector<double>, 3>& Q;
  const std::array<std::vector<double>, 3>& A;
  std::array<double, 3> A0;
};

struct StateFinding {
  std::string vessel, site;  ///< site: inlet, midpoint, outlet
  double t = 0;              ///< [s] in the cycle (the worst sample)
  std::string message;       ///< with the value in clinical units
};

/// Findings over one cycle sampled at `t`, at most one per vessel and kind (the worst sample).
/// `flowFloor` [m³/s] keeps a vessel with almost no flow from reporting round-off as imbalance.
std::vector<StateFinding> implausibleStates(const std::vector<double>& t, const std::vector<VesselCycleView>& vessels,
                                            double flowFloor, const StateLimits& limits = {});

}  // namespace hemoloop::analysis
