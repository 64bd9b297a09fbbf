#pragma once
// DIR/report.html: the paper's figures from one run, as one self-contained page (the plotting
// library, the page's script and style and the data are inlined; it needs no network). The
// data come from collectReportData (ReportData.hpp); the plotting library is Plotly's basic
// distribution from the npm registry (package.json), found at configure time
// (HEMOLOOP_PLOTTING_JS) or at run time through the environment variable of the same name.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/OutputDir.hpp"
#include "io/ReportData.hpp"

namespace hemoloop::io {

struct HtmlReportOptions {
  ReportDataOptions data;
  /// The plotting library's dist file; empty: defaultPlottingLibraryPath().
  std::string plottingLibrary;
};

/// $HEMOLOOP_PLOTTING_JS if set, else the file CMake found at configure time.
std::string defaultPlottingLibraryPath();

/// The ids of the page's figure sections (each is an element id "fig-" + id): those every report
/// has, plus "scaling" when the run directory holds scaling.json, "replay" when a replay's
/// scaling.json is shown beside it (ReportDataOptions::replayDir) and "solutes" for a run with
/// solutes; "periodic" when that scaling.json holds "time_to_periodic" (`scaling --time-to-periodic`).
std::vector<std::string> reportFigureIds(bool withScaling, bool withReplay = false, bool withSolutes = false,
                                         bool withMetabolism = false, bool withPeriodic = false);

/// The page for `data` (from collectReportData) with `plottingJs` inlined.
std::string renderHtmlReport(const nlohmann::json& data, const std::string& plottingJs);

struct HtmlReportResult {
  std::string path;
  std::uintmax_t bytes = 0;
};

/// Builds DIR/report.html (written to a temporary file, then renamed). Throws OutputError
/// with the reason (no summary.json, unreadable results, no plotting library, write failure).
HtmlReportResult writeHtmlReport(const std::string& dir, const HtmlReportOptions& opt = {});
/// The same into a folder already open (a run's).
HtmlReportResult writeHtmlReport(const OutputDir& dir, const HtmlReportOptions& opt = {});

}  // namespace hemoloop::io
