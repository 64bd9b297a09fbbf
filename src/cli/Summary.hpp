#pragma once
// summary.json of a periodic run: what ran, how it converged, and the last cycle's hemodynamics
// in clinical units (mmHg, ml, ml/s, L/min), computed from the CycleRecord.
#include <nlohmann/json.hpp>

#include "coupling/Simulation.hpp"
#include "model/Model.hpp"

namespace hemoloop::cli {

/// Mean over one periodic cycle sampled at t_0 … t_n (t_n = t_0 + T): trapezoid rule.
double cycleMean(const std::vector<double>& y);

nlohmann::json periodicSummary(const model::Model& m, const coupling::Simulation::PeriodicReport& rep);

}  // namespace hemoloop::cli
