#pragma once
// The output folder of one `hemoloop run` or `hemoloop scaling`: opened once, locked for the
// run's lifetime, and never a mixture of two runs. DIR/status.json is written first ("running",
// with the pid) and last ("completed", "failed" or "interrupted"); summary.json and the report
// repeat the final status.

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "io/OutputDir.hpp"

namespace hemoloop::cli {

class RunFolder {
 public:
  /// Claims `path` (created if missing) for a new run: refuses (io::OutputError naming what is
  /// there) a folder that holds another run's files, unless `overwrite`, which removes them
  /// first. `resuming` keeps the files: they are the run's own, continued.
  RunFolder(const std::string& path, bool overwrite, bool resuming);

  const io::OutputDir& dir() const { return dir_; }
  /// Writes status.json: {"status": status, "pid": ...} plus `extra`.
  void setStatus(const std::string& status, const nlohmann::json& extra = nlohmann::json::object());
  /// A note for the user found while claiming (a previous run that died while running), or "".
  const std::string& note() const { return note_; }

 private:
  io::OutputDir dir_;
  io::RunLock lock_;
  std::string note_;
};

}  // namespace hemoloop::cli
