#pragma once
// Writing a JSON document atomically (temporary file, then rename), so that a reader never sees
// a half-written file and a failed write leaves the previous one intact.

#include <string>

#include <nlohmann/json.hpp>

namespace hemoloop::io {

/// Writes `bytes` to path + ".tmp", then renames it over `path`. Throws io::OutputError (see
/// ProbeCsvWriter.hpp) on any failure, leaving the previous file intact.
void writeFileAtomically(const std::string& path, const std::string& bytes);

/// writeFileAtomically of the document, indented.
void writeJsonAtomically(const std::string& path, const nlohmann::json& doc);

/// Creates `dir` (and parents) and checks that a file can be written there; throws OutputError
/// naming the directory and the reason otherwise. Called before a run starts.
void prepareOutputDirectory(const std::string& dir);

}  // namespace hemoloop::io
