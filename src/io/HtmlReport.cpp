#include "io/HtmlReport.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <strings.h>
#include <ctime>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <regex>
#include <sstream>

#include "io/OutputDir.hpp"
#include "io/ProbeCsvWriter.hpp"  // OutputError
#include "io/ReportPage.hpp"

#ifndef HEMOLOOP_PLOTTING_JS
#define HEMOLOOP_PLOTTING_JS ""
#endif

namespace hemoloop::io {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Figure {
  const char* id;
  const char* title;
  const char* paper;
  const char* body;
  const char* caption;
};

// The page's figures, in order. Each body holds the containers the script fills.
const Figure kFigures[] = {
    {"convergence", "Convergence to a periodic state", "paper Fig. 4",
     R"(<div id="plot-convergence" class="plot"></div>)",
     "J<sub>k</sub> (eq. 26) measures how much cycle k changed from cycle k&minus;1 over the pressures and flows at "
     "the "
     "inlet, midpoint and outlet of every vessel, every bed compartment and every heart chamber, on a log scale "
     "against the "
     "cycle number k. The run stops at the first J<sub>k</sub> below the tolerance (dashed line)."},
    {"bodymap", "The network as a body map, over one cycle", "paper Figs. 5, 15",
     R"(<div class="bodymap"><div class="mapbox" id="bodymap-box"></div><div class="side">
<h3>Legend</h3><div class="legend"><span><span class="sw" style="background:#c62828"></span>artery</span>
<span><span class="sw" style="background:#1e56a0"></span>vein</span><span><span class="sw" style="background:#7b3fa0"></span>portal vein</span>
<span><span class="dot" style="background:#8d99a6"></span>microvascular bed</span><span><span class="dot" style="background:#b71c1c"></span>heart</span></div>
<div id="bodymap-controls"><h3>Time in the cycle</h3>
<div class="timebar"><button id="bodymap-play" type="button">&#9654; Play</button>
<input id="bodymap-slider" type="range" min="0" max="0" step="1" value="0" aria-label="time in the cycle">
<span class="tlabel" id="bodymap-time"></span></div>
<div class="controls"><label for="bodymap-mode">line width</label><select id="bodymap-mode">
<option value="relative">|Q| relative to each vessel's peak</option><option value="absolute">&radic;|Q| (absolute, all vessels on one scale)</option></select>
<label for="bodymap-speed">speed</label><select id="bodymap-speed"><option value="0.1">0.1&times;</option>
<option value="0.25" selected>0.25&times;</option><option value="0.5">0.5&times;</option><option value="1">1&times;</option></select></div></div>
<div id="plot-bodymap-trace" class="plot map"></div></div></div>)",
     "The model's vessels drawn from the 2D coordinates of its <code>layout</code> block (a frontal view, the "
     "patient's right on "
     "the viewer's left): arteries red, veins blue, portal veins purple; grey discs are the microvascular beds (area "
     "follows "
     "their capillary flow) and the heart marker swells with the volume of the ventricles. Line width follows the flow "
     "at each "
     "vessel's midpoint at the time on the slider; dashed lines carry flow against the vessel's direction (outlet to "
     "inlet). "
     "Hover over a vessel for its values; click it to plot its flow beside the map and in the vessel figure below."},
    {"heart", "The four chambers over one cycle", "paper Fig. 6",
     R"(<div class="heartgrid"><div id="plot-heart" class="plot"></div><div id="plot-heart-PV" class="plot"></div></div>)",
     "Pressure and volume of the right and left atria (RA, LA) and ventricles (RV, LV) over the last cycle, and the "
     "pressure&ndash;volume loops of the left (solid) and right (dotted) ventricles."},
    {"aorta", "Along the aorta, heart to iliacs", "paper Fig. 7", R"(<div id="plot-aorta" class="plot wide"></div>)",
     "Flow and pressure at the midpoint of each segment of the aorta over the last cycle, from the ascending aorta to "
     "the "
     "common iliac arteries (vessels 1, 2, 4, 8, 35, 37, 101, 103, 38/39 of the whole-body model), coloured from dark "
     "red at the heart through gold to dark green at the iliacs. Drag to zoom, double-click to reset; click a legend "
     "entry to hide it."},
    {"portal", "Along the portal system", "paper Fig. 8", R"(<div id="plot-portal" class="plot wide"></div>)",
     "Flow and pressure at the midpoints of the portal system over the last cycle: the mesenteric (59), splenic (60) "
     "and "
     "gastric (62) portal veins, the hepatic portal vein (61, 63) and the hepatic veins (64, 65) of the whole-body "
     "model."},
    {"vessel", "Any vessel", "",
     R"(<div class="controls"><label for="vessel-select" id="vessel-select-label">vessel</label><select id="vessel-select"></select><span class="vinfo" id="vessel-info"></span></div>
<div id="plot-vessel" class="plot"></div>)",
     "Pressure and flow at the inlet, midpoint and outlet of the chosen vessel over the last cycle (choose it in the "
     "list, or "
     "click it on the body map). Flow is positive from inlet to outlet; a vein's inlet is its distal end."},
    {"meanflow", "Mean flows against the literature", "paper Fig. 9",
     R"(<div class="controls"><label><input type="checkbox" id="meanflow-log"> logarithmic flow axis</label></div>
<div id="plot-meanflow" class="plot tall"></div><div id="meanflow-table"></div>)",
     "Cycle-mean flow at the midpoint of the vessels of the paper's Fig. 9 (bars coloured by vessel law), beside "
     "resting-adult "
     "values from the literature (gold; whiskers: &plusmn; SD, or the range given). VERIFIED: the number was read in "
     "the "
     "cited abstract; TEXTBOOK: a standard textbook value, an order of magnitude; NOT_FOUND: no number was obtained, "
     "so no "
     "gold bar."},
    {"solutes", "Solutes: concentration over the run, and on the body map", "issue 15",
     R"(<div class="controls"><label for="solute-select">solute</label><select id="solute-select"></select>
<label for="solute-add">add a site</label><select id="solute-add"></select>
<label><input type="checkbox" id="solute-log"> logarithmic axis</label></div>
<div id="plot-solute-curves" class="plot tall"></div>
<div class="bodymap"><div class="mapbox" id="solutemap-box"></div><div class="side">
<h3>Concentration</h3><div class="cscale"><div class="cbar" id="solutemap-bar"></div><div class="cticks" id="solutemap-ticks"></div></div>
<div id="solutemap-controls"><h3>Time in the run</h3>
<div class="timebar"><button id="solutemap-play" type="button">&#9654; Play</button>
<input id="solutemap-slider" type="range" min="0" max="0" step="1" value="0" aria-label="time in the run">
<span class="tlabel" id="solutemap-time"></span></div>
<div class="controls"><label for="solutemap-scale">colour scale</label><select id="solutemap-scale">
<option value="linear">linear, smallest value to the 99th percentile</option><option value="log">logarithmic, three decades below the 99th percentile</option></select>
<label for="solutemap-speed">speed</label><select id="solutemap-speed"></select></div></div>
<div class="vinfo" id="solutemap-info"></div></div></div>)",
     "Above: the concentration of the chosen solute against the time of the whole run at the aortic root (the aorta's "
     "inlet), the pulmonary artery, a radial and a femoral artery, the internal jugular vein and every site where the "
     "solute enters (dotted, on the right-hand axis; add any vessel's midpoint, bed or chamber from the list, or click "
     "it "
     "on the map); the shaded part is the long-time replay of the last cycle's flow. Below: the body map coloured by "
     "the concentration at each vessel's "
     "midpoint and each bed's capillaries (discs) at the time on the slider, the heart by its left ventricle. From "
     "results.h5's <code>solutes/</code>, decimated for the page; solutes.csv holds the full series."},
    {"metabolism", "Glucose and insulin", "issue 16", R"(<div id="plot-metabolism" class="plot tall"></div>)",
     "The glucose&ndash;insulin model (docs/metabolism.md) over its basal phase and test, from metabolism.csv: glucose "
     "and plasma insulin in the arterial blood (the aortic root), the portal vein (the portal liver bed's inflow), the "
     "hepatic vein (its outflow) and a peripheral artery; the portal-to-arterial insulin ratio (the pancreas secretes "
     "into the portal vein, the liver takes up most of it on its first pass); and where glucose comes from and goes "
     "(endogenous production, absorption, uptake by the brain and by the insulin-dependent tissues, renal "
     "excretion), per kg of body weight. t = 0 is the start of the test (the meal)."},
    {"scaling", "Parallel scaling", "paper Figs. 10, 13, 14", R"(<div id="plot-scaling" class="plot square"></div>)",
     "Speed-up S = T<sub>1</sub>/T<sub>p</sub>, efficiency E = S/p, and the load-balance measures C<sub>Loss</sub> "
     "(the share "
     "of the p workers' time left idle) and C<sub>Var</sub> (the coefficient of variation of the workers' busy times) "
     "against "
     "the number of cores p, one line per scheduler; dotted: ideal."},
    {"periodic", "Time to the periodic state", "issue 19", R"(<div id="plot-periodic" class="plot"></div>)",
     "Wall time to the periodic state (within the closeness given below of the monolithic periodic state) against the "
     "number of cores p, both axes logarithmic: the paper's cycle iteration (its iterations to that closeness times "
     "one iteration's time, plus its coarse start) and the monolithic time marcher (its cycles times one cycle's "
     "time), from the model's start and from the same coarse start. Solid, filled markers: measured; dashed, open: "
     "simulated (the iteration's task times and the marcher's per-vessel and per-coupler costs replayed by the "
     "schedule simulator, with the marcher's measured fork&ndash;join cost per parallel phase)."},
    {"replay", "Parallel scaling replayed from a cost profile", "paper Figs. 10, 13, 14",
     R"(<div id="plot-replay" class="plot square"></div>)",
     "The same measures as the scaling figure, but nothing measured: the schedule simulator replays a cost profile "
     "(task "
     "kinds, counts and seconds per task, e.g. the paper's Table 4) for the paper's M1 &hellip; M16 (shortest job "
     "first, "
     "junction tasks cut into k parts), lpt and steal. S and E are against the profile's serial time T<sub>1</sub>."},
};

/// Whether figure `id` is on a page with (or without) the optional figures.
bool shown(const Figure& f, bool withScaling, bool withReplay, bool withSolutes, bool withMetabolism,
           bool withPeriodic) {
  const std::string id = f.id;
  return (id != "scaling" || withScaling) && (id != "periodic" || withPeriodic) && (id != "replay" || withReplay) &&
         (id != "solutes" || withSolutes) && (id != "metabolism" || withMetabolism);
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

/// Text that may sit inside <script>: no "</script" can end it early.
std::string scriptSafe(const std::string& js) {
  std::string o;
  o.reserve(js.size());
  for (std::size_t i = 0; i < js.size(); ++i) {
    if (js[i] == '<' && i + 1 < js.size() && js[i + 1] == '/' && i + 8 <= js.size() &&
        strncasecmp(js.c_str() + i + 2, "script", 6) == 0) {
      o += "<\\/";
      ++i;
      continue;
    }
    if (js[i] == '<' && js.compare(i, 4, "<!--") == 0) {
      o += "<\\!--";
      i += 3;
      continue;
    }
    o += js[i];
  }
  return o;
}

std::string utcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

}  // namespace

std::string defaultPlottingLibraryPath() {
  if (const char* env = std::getenv("HEMOLOOP_PLOTTING_JS"); env && *env) return env;
  return HEMOLOOP_PLOTTING_JS;
}

std::vector<std::string> reportFigureIds(bool withScaling, bool withReplay, bool withSolutes, bool withMetabolism,
                                         bool withPeriodic) {
  std::vector<std::string> ids;
  for (const auto& f : kFigures)
    if (shown(f, withScaling, withReplay, withSolutes, withMetabolism, withPeriodic)) ids.push_back(f.id);
  return ids;
}

std::string renderHtmlReport(const json& dataIn, const std::string& plottingJs) {
  json data = dataIn;
  if (!data.contains("generated")) data["generated"] = utcNow();
  const bool withScaling = data.contains("scaling") && !data["scaling"].is_null();
  const bool withReplay = data.contains("scaling_replay") && !data["scaling_replay"].is_null();
  // `hemoloop scaling --time-to-periodic`: the iteration against the monolithic marcher.
  const bool withPeriodic = withScaling && data["scaling"].contains("time_to_periodic");
  // A run whose model has solutes: the figure, drawn or saying why not (no results.h5).
  const bool withSolutes = (data.contains("solutes") && !data["solutes"].is_null()) ||
                           (data.contains("summary") && data["summary"].contains("transport"));
  const bool withMetabolism = (data.contains("metabolism") && !data["metabolism"].is_null()) ||
                              (data.contains("summary") && data["summary"].contains("metabolism"));
  const std::string model = data.contains("summary") ? data["summary"].value("model", std::string("model")) : "model";

  // Every '<' of the JSON is inside a string, where \u003c is the same character: the data can
  // never close its <script> element.
  std::string js = data.dump(-1, ' ', false, json::error_handler_t::replace);
  std::string safe;
  safe.reserve(js.size());
  for (char c : js) safe += c == '<' ? std::string("\\u003c") : std::string(1, c);

  std::smatch m;
  const std::string head = plottingJs.substr(0, 400);
  const std::string libVersion =
      std::regex_search(head, m, std::regex(R"(plotly\.js[^\n]*?v(\d+\.\d+\.\d+))")) ? m[1].str() : "";

  std::string html;
  html.reserve(plottingJs.size() + safe.size() + 64 * 1024);
  html +=
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<meta name=\"generator\" content=\"hemoloop\">\n";
  html += "<title>hemoloop report: " + htmlEscape(model) + "</title>\n<style>" + std::string(report_page::kStyle) +
          "</style>\n</head>\n<body>\n";
  html +=
      "<header class=\"top\"><div class=\"wrap\" id=\"summary\"><div class=\"eyebrow\">hemoloop run report</div><h1>" +
      htmlEscape(model) +
      "</h1><noscript>This report draws its figures with JavaScript; allow scripts for this "
      "file.</noscript></div></header>\n";
  html += "<nav class=\"toc\"><div class=\"wrap\">";
  int n = 0;
  for (const auto& f : kFigures) {
    if (!shown(f, withScaling, withReplay, withSolutes, withMetabolism, withPeriodic)) continue;
    html += fmt::format("<a href=\"#fig-{}\">{}. {}</a>", f.id, ++n, f.title);
  }
  html += "</div></nav>\n<main class=\"wrap\">\n";
  n = 0;
  for (const auto& f : kFigures) {
    if (!shown(f, withScaling, withReplay, withSolutes, withMetabolism, withPeriodic)) continue;
    html += fmt::format(
        "<section class=\"figure\" id=\"fig-{0}\" data-figure=\"{0}\" data-state=\"pending\">\n"
        "<h2><span class=\"figno\">Figure {1}.</span> {2}{3}</h2>\n<div class=\"figbody\">{4}</div>\n"
        "<p class=\"caption\">{5}</p>\n</section>\n",
        f.id, ++n, f.title, *f.paper ? std::string("<span class=\"paper\">") + f.paper + "</span>" : std::string(),
        f.body, f.caption);
  }
  std::vector<std::string> used;
  if (!data.value("scaling_only", false)) used.push_back("summary.json");
  if (data.contains("cycle") && !data["cycle"].is_null())
    used.push_back(data.contains("solutes") && !data["solutes"].is_null() ? "results.h5 (with its solutes)"
                                                                          : "results.h5");
  if (data.contains("probes") && !data["probes"].is_null()) used.push_back("probes.csv");
  if (data.contains("metabolism") && !data["metabolism"].is_null()) used.push_back("metabolism.csv");
  if (data.contains("layout") && !data["layout"].is_null()) used.push_back("the model file's layout");
  if (withScaling) used.push_back("scaling.json");
  if (withReplay) used.push_back(data["scaling_replay"].value("file", std::string("a replay's scaling.json")));
  if (data.contains("reference") && data["reference"].value("available", false))
    used.push_back("the literature mean flows");
  std::string sources;
  for (std::size_t i = 0; i < used.size(); ++i) sources += (i ? ", " : "") + used[i];
  html += "</main>\n<footer class=\"wrap\">Written by hemoloop from " + htmlEscape(data.value("dir", std::string())) +
          " (" + htmlEscape(sources) + "). Plots drawn with plotly.js" +
          (libVersion.empty() ? std::string() : " " + libVersion) +
          " (MIT licence), inlined in this file: it needs no network.</footer>\n";
  html += "<script type=\"application/json\" id=\"report-data\">" + safe + "</script>\n";
  html += "<script>" + scriptSafe(plottingJs) + "\n</script>\n";
  html += "<script>" + std::string(report_page::kScript) + "</script>\n</body>\n</html>\n";
  return html;
}

HtmlReportResult writeHtmlReport(const std::string& dir, const HtmlReportOptions& opt) {
  return writeHtmlReport(OutputDir::open(dir, false), opt);
}

HtmlReportResult writeHtmlReport(const OutputDir& dir, const HtmlReportOptions& opt) {
  const std::string libPath = opt.plottingLibrary.empty() ? defaultPlottingLibraryPath() : opt.plottingLibrary;
  if (libPath.empty())
    throw OutputError("report: no plotting library configured (set HEMOLOOP_PLOTTING_JS, or rebuild after `npm ci`)");
  const std::string lib = readFile(libPath);
  if (lib.empty())
    throw OutputError("report: cannot read the plotting library " + libPath +
                      " (run `npm ci` in the source directory, or set HEMOLOOP_PLOTTING_JS)");
  const json data = collectReportData(dir.path(), opt.data);
  const std::string html = renderHtmlReport(data, lib);

  HtmlReportResult res;
  res.path = dir.pathOf("report.html");
  dir.write("report.html", html);
  res.bytes = html.size();
  return res;
}

}  // namespace hemoloop::io
