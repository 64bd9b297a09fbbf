#pragma once
// `hemoloop report DIR`: (re)build DIR/report.html from a run's output directory; and the same
// step at the end of `hemoloop run`.

#include <string>

#include "io/OutputDir.hpp"

namespace hemoloop::cli {

/// Builds DIR/report.html; with replayDir, the replay in replayDir/scaling.json (`hemoloop scaling
/// --costs`) gets a figure beside DIR's scaling figure. Exit codes: 0 written; 2 DIR is not a
/// run's output directory (no summary.json, nor the scaling.json of a scaling run), or replayDir
/// has no scaling.json; 4 the report could not be built or written (the reason is printed).
int reportCommand(const std::string& dir, bool quiet, const std::string& replayDir = {});

/// The last step of `hemoloop run`: writes DIR/report.html and returns true, or prints a clear
/// error (the run's other results stay as they are) and returns false.
bool writeRunReport(const io::OutputDir& dir, bool quiet);

}  // namespace hemoloop::cli
