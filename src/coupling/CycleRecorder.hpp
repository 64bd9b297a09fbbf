#pragma once
// Filling a CycleRecord: the one place that says what a sample of a vessel, a probe, a bed or
// the heart is, for both time marchers (Simulation records the whole network at a sample; the
// cycle iteration's tasks each record their own subsystem).

#include <cstddef>

#include "coupling/CycleRecord.hpp"
#include "solvers/Heart.hpp"
#include "solvers/RlcBed.hpp"
#include "solvers/Vessel.hpp"

namespace hemoloop::coupling::recorder {

/// Sizes r for the model's element counts, once (clear() keeps the sizes).
void size(CycleRecord& r, std::size_t vessels, std::size_t beds, std::size_t probes, const solvers::Heart* heart);
/// Vessel v's inlet, midpoint (interpolated when the cell count is odd) and outlet.
void vessel(CycleRecord& r, std::size_t v, const solvers::Vessel& ve);
/// The same in two halves, for a marcher that keeps samples of many vessels side by side and
/// appends them in blocks: the kVesselValues values of one sample (P, Q, A at the inlet, the
/// midpoint, the outlet), and n such samples, `stride` values apart, appended to vessel v's series.
inline constexpr std::size_t kVesselValues = 9;
void vesselSample(const solvers::Vessel& ve, double* out);
void appendVessel(CycleRecord& r, std::size_t v, const double* rows, std::size_t n, std::size_t stride);
/// Probe p at x [m] along its vessel.
void probe(CycleRecord& r, std::size_t p, const solvers::Vessel& ve, double x);
/// The site (0 inlet, 1 midpoint, 2 outlet) whose recorded sample a probe at x [m] reproduces
/// bit for bit (Vessel::sampleAt at x weighs that node by exactly 1 and its neighbour by 0, or
/// is the very call `vessel` makes), or −1. A probe at a site is then recorded once, as the site.
int probeSite(const solvers::Vessel& ve, double x);
/// Bed b's compartment pressures and branch flows.
void bed(CycleRecord& r, std::size_t b, const solvers::RlcBed& bed);
/// Chamber pressures and volumes, valve flows, pulmonary compartment pressures.
void heart(CycleRecord& r, const solvers::Heart& h);

}  // namespace hemoloop::coupling::recorder
