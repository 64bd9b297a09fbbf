#include "io/JsonFile.hpp"

#include <filesystem>

namespace hemoloop::io {

namespace {
std::string text(const nlohmann::json& doc) { return doc.dump(2) + "\n"; }
}  // namespace

void writeFileAtomically(const std::string& path, const std::string& bytes) {
  OutputDir::parentOf(path).write(std::filesystem::path(path).filename().string(), bytes);
}

void writeJsonAtomically(const std::string& path, const nlohmann::json& doc) { writeFileAtomically(path, text(doc)); }

void writeJsonAtomically(const OutputDir& dir, const std::string& name, const nlohmann::json& doc) {
  dir.write(name, text(doc));
}

}  // namespace hemoloop::io
