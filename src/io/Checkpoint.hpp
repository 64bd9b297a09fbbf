#pragma once
// Checkpoints of a periodic run: DIR/checkpoint.bin (the state, binary, exact doubles) and
// DIR/checkpoint.json (what produced it: model file, options, cycle), both written atomically
// (temporary file, then rename), so a run killed at any moment leaves the previous checkpoint
// intact.
#include <string>

#include <nlohmann/json.hpp>

#include "coupling/Simulation.hpp"

namespace hemoloop::io {

void writeCheckpoint(const std::string& dir, const coupling::Simulation::PeriodicState& s, const nlohmann::json& info);
/// Throws io::OutputError if missing or corrupt; `info` receives checkpoint.json.
coupling::Simulation::PeriodicState readCheckpoint(const std::string& dir, nlohmann::json& info);

}  // namespace hemoloop::io
