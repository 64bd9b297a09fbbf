#pragma once
// Writing a JSON document atomically (see OutputDir.hpp: a random temporary name, then rename),
// so that a reader never sees a half-written file and a failed write leaves the previous one intact.

#include <string>

#include <nlohmann/json.hpp>

#include "io/OutputDir.hpp"

namespace hemoloop::io {

/// Writes `bytes` as `path` through OutputDir::write of its folder. Throws io::OutputError (see
/// ProbeCsvWriter.hpp) on any failure, leaving the previous file intact.
void writeFileAtomically(const std::string& path, const std::string& bytes);

/// writeFileAtomically of the document, indented.
void writeJsonAtomically(const std::string& path, const nlohmann::json& doc);
void writeJsonAtomically(const OutputDir& dir, const std::string& name, const nlohmann::json& doc);

}  // namespace hemoloop::io
