#pragma once
// Writing a JSON document atomically (temporary file, then rename), so that a reader never sees
// a half-written file and a failed write leaves the previous one intact.

#include <string>

#include <nlohmann/json.hpp>

namespace hemoloop::io {

/// Throws io::OutputError (see ProbeCsvWriter.hpp) on any failure.
void writeJsonAtomically(const std::string& path, const nlohmann::json& doc);

/// Creates `dir` (and parents) and checks that a file can be written there; throws OutputError
/// naming the directory and the reason otherwise. Called before a run starts.
void prepareOutputDirectory(const std::string& dir);

}  // namespace hemoloop::io
