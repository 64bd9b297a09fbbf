#include "io/JsonFile.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>

#include "io/ProbeCsvWriter.hpp"

namespace hemoloop::io {

void writeJsonAtomically(const std::string& path, const nlohmann::json& doc) {
  writeFileAtomically(path, doc.dump(2) + "\n");
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw OutputError(fmt::format("cannot write {}: {}", tmp, std::strerror(errno)));
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  const int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    std::remove(tmp.c_str());
    throw OutputError(fmt::format("writing {} failed: {}", path, std::strerror(err)));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw OutputError(fmt::format("cannot move {} into place: {}", path, std::strerror(errno)));
}

void prepareOutputDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw OutputError(fmt::format("cannot create output directory {}: {}", dir, ec.message()));
  const std::string probe = (std::filesystem::path(dir) / ".hemoloop-write-test").string();
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (!f) throw OutputError(fmt::format("output directory {} is not writable: {}", dir, std::strerror(errno)));
  std::fclose(f);
  std::remove(probe.c_str());
}

}  // namespace hemoloop::io
