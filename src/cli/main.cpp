// hemoloop command line. Each subcommand's --help says what it does and what it writes.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <iostream>
#include <limits>

#include "cli/CompareCommand.hpp"
#include "cli/ReportCommand.hpp"
#include "cli/RunCommand.hpp"
#include "cli/ScalingCommand.hpp"
#include "cli/ValidateCommand.hpp"
#include "model/ModelLoader.hpp"
#include "model/OpenBFImporter.hpp"
#include "model/Overrides.hpp"

namespace {

/// A number in [lo, hi] ((lo, hi] when `open`), its refusal printed with {:g}: CLI11's own range
/// checks print doubles in full (309 digits for 1.8e308).
CLI::Validator within(double lo, double hi, bool open = false) {
  const std::string range = fmt::format("{}{:g}, {:g}]", open ? "(" : "[", lo, hi);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0') return fmt::format("'{}' is not a number", text);
        if (std::isnan(x) || x > hi || x < lo || (open && x == lo)) return fmt::format("{:g} is outside {}", x, range);
        return {};
      },
      "in " + range);
}
constexpr double kInf = std::numeric_limits<double>::infinity();
CLI::Validator positive() { return within(0, kInf, true); }
CLI::Validator nonNegative() { return within(0, kInf); }

/// --set, --scale and --scenario on a subcommand (run, validate): a malformed override is a bad
/// command line (exit 2), found before any model is read.
struct OverrideOptions {
  std::vector<std::string> set, scale, scenarios;
  CLI::Option *setOpt = nullptr, *scaleOpt = nullptr;
};
void addOverrideOptions(CLI::App* app, OverrideOptions& o) {
  using hemoloop::model::OverrideOp;
  auto syntax = [](OverrideOp::Kind kind) {
    return CLI::Validator(
        [kind](std::string& text) -> std::string {
          try {
            hemoloop::model::parseOverride(kind, text);
          } catch (const hemoloop::model::OverrideSyntaxError& e) {
            return e.what();
          }
          return {};
        },
        "");
  };
  o.setOpt =
      app->add_option("--set", o.set,
                      "Change one value or many before the run, PATH=VALUE[UNIT] (repeatable, applied in order): "
                      "vessels/34/radius_in=0.35cm,\nbeds/M1/*/R=20, vessels/*[law=artery]/wave_speed=6m/s. PATH "
                      "names elements by id (README: 'Changing the body').")
          ->check(syntax(OverrideOp::Kind::Set))
          ->allow_extra_args(false);
  o.scaleOpt = app->add_option("--scale", o.scale,
                               "Multiply values by a factor, PATH=FACTOR (repeatable, applied in order with --set).")
                   ->check(syntax(OverrideOp::Kind::Scale))
                   ->allow_extra_args(false);
  app->add_option(
         "--scenario", o.scenarios,
         "Apply a scenario file's changes (models/scenarios/; several are applied in order, before --set and --scale).")
      ->check(CLI::ExistingFile)
      ->allow_extra_args(false);
}
/// The --set and --scale of `app` in the order they were given.
std::vector<hemoloop::model::OverrideOp> orderedOverrides(CLI::App* app, const OverrideOptions& o) {
  using hemoloop::model::OverrideOp;
  std::vector<OverrideOp> ops;
  std::size_t nSet = 0, nScale = 0;
  for (const CLI::Option* opt : app->parse_order()) {
    if (opt == o.setOpt && nSet < o.set.size())
      ops.push_back(hemoloop::model::parseOverride(OverrideOp::Kind::Set, o.set[nSet++]));
    if (opt == o.scaleOpt && nScale < o.scale.size())
      ops.push_back(hemoloop::model::parseOverride(OverrideOp::Kind::Scale, o.scale[nScale++]));
  }
  return ops;
}

}  // namespace

static int mainImpl(int argc, char** argv) {
  using hemoloop::cli::RunOptions;
  CLI::App app{
      "hemoloop: a closed-loop 1D-0D simulator of the human blood circulation\n"
      "(Liu & Suito's whole-body network: 1D vessels by two-step Lax-Wendroff, junctions by Riemann\n"
      "invariants, 0D microvasculature and a four-chamber heart).\n\n"
      "Model files are JSON (see README: 'Model files'); units are declared in the file.\n"
      "Examples:\n"
      "  hemoloop run                                   run the built-in model, results in out/\n"
      "  hemoloop run models/benchmarks/single_pulse.json --out results/pulse\n",
      "hemoloop"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hemoloop 0.1.0");

  RunOptions ro;
  auto* run = app.add_subcommand("run",
                                 "Run a model and write DIR/probes.csv and DIR/summary.json.\n"
                                 "probes.csv is long form: probe,t_s,P_Pa,Q_m3_s,A_m2 (SI units).");
  run->add_option(
         "model", ro.model,
         "Model file (.json, or an openBF .yaml/.yml, imported on the fly). Default: the built-in whole-body model.")
      ->check(CLI::ExistingFile);
  run->add_option("-o,--out", ro.out, "Output directory, created if missing.")->capture_default_str();
  run->add_option("-j,--threads", ro.threads,
                  fmt::format("Worker threads (0 = all cores, at most {}). Results do not depend on it.",
                              hemoloop::cli::kMaxThreads))
      ->check(within(0, hemoloop::cli::kMaxThreads))
      ->capture_default_str();
  run->add_option("--dx", ro.dx,
                  "Override the grid spacing [m] (actual spacing <= this, >= 10 cells per vessel; at least\n"
                  "1e-05 m: it sizes the grid).")
      ->check(within(1e-5, kInf));
  run->add_option("--cfl", ro.cfl, "Override the Courant number of the automatic step (0 < cfl <= 1).")
      ->check(within(1e-6, 1.0));
  run->add_option("--time-stepping", ro.timeStepping,
                  "Override numerics.time_stepping: global (every vessel the network's smallest stable step, coupled "
                  "every step) or local (each vessel its own stable step, coupled every coupling_dt_s; faster, first "
                  "order in coupling_dt_s at the couplings).")
      ->check(CLI::IsMember({"global", "local"}));
  run->add_option("--duration", ro.duration,
                  "Run for this simulated time [s] instead of cycles to convergence (fixed-length run).")
      ->check(positive());
  run->add_option("--cycles", ro.cycles,
                  "Periodic run: at most this many cycles (overrides the model's run.cycles; --coupling\n"
                  "iteration: iterations, default max(run.cycles, 300)).")
      ->check(positive());
  run->add_flag("-q,--quiet", ro.quiet, "No progress line on stderr.");
  run->add_option("--tol", ro.tolerance,
                  "Periodic run: stop when the cycle-to-cycle change J (the paper's eq. 26) is below this\n"
                  "(default: the model's run.tolerance; the paper and the built-in model use 0.05).")
      ->check(positive());
  run->add_flag("--strict", ro.strict,
                "Refuse the model if any value is outside its plausible range for the human circulation\n"
                "(without it those are warnings; a model widens a range in its \"plausibility\" block).");
  run->add_flag("--overwrite", ro.overwrite,
                "DIR may hold another run's results: remove them first (without it such a DIR is refused, so that it\n"
                "never holds pieces of two runs).");
  run->add_option(
         "--checkpoint-every", ro.checkpointEvery,
         "Periodic runs: write DIR/checkpoint.bin (+ .json) every N cycles, atomically (0: never). SIGINT and\n"
         "SIGTERM also leave a checkpoint of the last whole cycle.")
      ->check(nonNegative())
      ->capture_default_str();
  run->add_option("--resume", ro.resume,
                  "Continue the run whose checkpoint is in DIR, with its model and options (refused if the model file\n"
                  "changed; other options given must equal the checkpoint's), writing its results there; the result\n"
                  "is bit-identical to an uninterrupted run. A completed run's checkpoint: says so and does nothing.")
      ->check(CLI::ExistingDirectory);
  run->add_option(
         "--initial-state", ro.initialState,
         "Warm start: begin from another run's state (its DIR/checkpoint.bin, or DIR) at t = 0 instead of\n"
         "the model's initial state; the model may differ in its values, not in its elements or grid (else\n"
         "refused, exit 2). In a closed loop the bed pressures are shifted to keep this model's blood volume.\n"
         "A completed run's checkpoint holds the state one cycle before its end.")
      ->check(CLI::ExistingPath);
  run->add_option("--coupling", ro.coupling,
                  "Coupling in time: monolithic (one time march of everything) or iteration (the paper's eq. 25:\n"
                  "whole cycles of every vessel, bed, junction and the heart from the others' previous iteration).")
      ->check(CLI::IsMember({"monolithic", "iteration"}))
      ->capture_default_str();
  run->add_option("--scheduler", ro.scheduler, "--coupling iteration: task scheduler sjf, lpt or steal.")
      ->check(CLI::IsMember({"sjf", "lpt", "steal"}))
      ->capture_default_str();
  run->add_option("--relax", ro.relaxation,
                  "--coupling iteration: under-relax what the subsystems exchange, next = w*new + (1-w)*previous\n"
                  "(1 = eq. 25 as written; the periodic state is the same).")
      ->check(within(0.01, 1.0))
      ->capture_default_str();
  run->add_option(
         "--split", ro.split,
         fmt::format("--coupling iteration: cut each junction (R) task into this many sub-intervals (at most {}).",
                     hemoloop::cli::kMaxSplit))
      ->check(within(1, hemoloop::cli::kMaxSplit))
      ->capture_default_str();
  run->add_option(
         "--exchange", ro.exchange,
         "--coupling iteration: what the 1D-0D interfaces exchange: characteristic (Riemann invariants, as the\n"
         "junctions) or primitive (P and Q, Dirichlet-Neumann; diverges on the whole-body model).")
      ->check(CLI::IsMember({"characteristic", "primitive"}))
      ->capture_default_str();
  OverrideOptions runOverrides;
  addOverrideOptions(run, runOverrides);
  run->add_flag("!--no-volume-correction", ro.volumeCorrection,
                "--coupling iteration: do not restore the start blood volume after each iteration (a uniform bed\n"
                "pressure shift; it vanishes at the periodic state).");
  run->add_option("--acceleration", ro.acceleration,
                  "--coupling iteration: acceleration of the fixed-point map on the exchanged series and carried\n"
                  "states: none (eq. 25 as written), aitken (dynamic under-relaxation) or iqn-ils (interface\n"
                  "quasi-Newton, least squares over earlier iterations, as preCICE).")
      ->check(CLI::IsMember({"none", "aitken", "iqn-ils"}))
      ->capture_default_str();
  run->add_option("--initial-relaxation", ro.initialRelaxation,
                  "--acceleration aitken|iqn-ils: relaxation of the first update (aitken's first omega).")
      ->check(within(0.01, 1.0))
      ->capture_default_str();
  run->add_option("--reused-iterations", ro.reusedIterations,
                  "--acceleration iqn-ils: earlier iterations (least-squares columns) kept at most.")
      ->check(within(1, 200))
      ->capture_default_str();
  run->add_option("--filter", ro.filter, "--acceleration iqn-ils: QR filter of the least squares: none, qr1 or qr2.")
      ->check(CLI::IsMember({"none", "qr1", "qr2"}))
      ->capture_default_str();
  run->add_option("--filter-limit", ro.filterLimit, "--acceleration iqn-ils: the filter's limit epsilon.")
      ->check(within(0.0, 0.5))
      ->capture_default_str();
  run->add_option("--ordering", ro.ordering,
                  "--coupling iteration: order of the tasks in an iteration: jacobi (all read the previous\n"
                  "iteration, eq. 25), gauss-seidel (colour by colour outward from the heart, each reading what\n"
                  "the colours before it computed) or symmetric (gauss-seidel sweeps alternately outward and\n"
                  "inward). Same periodic state; gauss-seidel runs the colours one after the other.")
      ->check(CLI::IsMember({"jacobi", "gauss-seidel", "symmetric"}))
      ->capture_default_str();
  run->add_option("--coarse-start", ro.coarseStart,
                  "--coupling iteration: two-level start: first a monolithic run of the same model at this grid\n"
                  "spacing [m] (e.g. 0.007) to J < 1e-3 (cheap), its periodic state interpolated onto the run's grid\n"
                  "as the iteration's start. On the whole body (dx 2 mm) the iteration is then within 1 % of the\n"
                  "monolithic periodic state after ~8 iterations, against ~200 from the default start (the\n"
                  "monolithic run from the same start: 2 cycles). J is small at once: stop with --residual-tol 1e-3.\n"
                  "0: off.")
      ->check(within(0.0, 1.0))
      ->capture_default_str();
  run->add_option("--transport-duration", ro.transportDuration,
                  "A model with solutes: after the periodic state, keep replaying its last cycle's flow for this\n"
                  "many seconds and advance only the solutes (the long-time mode, docs/transport.md), sampled into\n"
                  "solutes.csv as before. 0: off (the solutes move only with the computed cycles). Default: the\n"
                  "model's run.transport_duration_s (0 when absent).")
      ->check(within(0.0, 1e6));
  run->add_option("--transport-dx", ro.transportDx,
                  "A model with solutes: the transport's cell size [m] (grid nodes grouped into cells of about\n"
                  "this length; its faces are the flow grid's, so volumes and mass stay exact). 0: the flow grid,\n"
                  "or with a long-time phase the requested spacing numerics.dx (short vessels' finer cells grouped).")
      ->check(within(0.0, 1.0))
      ->capture_default_str();
  run->add_option("--residual-tol", ro.residualTolerance,
                  "--coupling iteration: stop when the relative residual of the fixed-point map over the exchanged\n"
                  "series, |W_k - W_k-1| / |W_k|, is below this (J is still computed and reported); 0: stop on\n"
                  "J < run.tolerance as the paper (eq. 26). J < 0.05 does not promise closeness: unaccelerated, the\n"
                  "whole body stops 10 % away from its periodic state.")
      ->check(within(0.0, 1.0))
      ->capture_default_str();

  hemoloop::cli::ScalingOptions so;
  auto* scl = app.add_subcommand(
      "scaling",
      "Parallel scaling of the cycle iteration: for every scheduler, a few iterations on p = 1 ... cores\n"
      "workers (measured), then the measured task times replayed through the schedule simulator up to\n"
      "--p-max. Writes DIR/scaling.csv and DIR/scaling.json; prints the simulator's p = 2 prediction\n"
      "against the measured p = 2 makespan. With --costs, a cost profile is replayed instead.");
  auto* sclModel = scl->add_option("model", so.model, "Model file. Default: the built-in whole-body model.")
                       ->check(CLI::ExistingFile);
  scl->add_option("-o,--out", so.out, "Output directory, created if missing.")->capture_default_str();
  scl->add_option("--iterations", so.iterations, "Iterations per measurement (the last one is timed).")
      ->check(positive())
      ->capture_default_str();
  scl->add_option("--cores", so.cores,
                  fmt::format("Measure p = 1 ... this (0: all cores; at most {}).", hemoloop::cli::kMaxCores))
      ->check(within(0, hemoloop::cli::kMaxCores))
      ->capture_default_str();
  scl->add_option("--p-max", so.pMax,
                  fmt::format("Simulate up to this p (at most {}; with --costs: at least 24, the default there).",
                              hemoloop::cli::kMaxSimulatedP))
      ->check(within(1, hemoloop::cli::kMaxSimulatedP))
      ->capture_default_str();
  scl->add_option("--split", so.split,
                  fmt::format("Cut each junction (R) task into this many sub-intervals (the paper's Mk; at most {}).",
                              hemoloop::cli::kMaxSplit))
      ->check(within(1, hemoloop::cli::kMaxSplit))
      ->capture_default_str();
  scl->add_flag("--overwrite", so.overwrite, "DIR may hold another run's results: remove them first.");
  scl->add_option("--dx", so.dx, "Override the model's grid spacing [m] (as `run --dx`).")->check(within(1e-5, kInf));
  auto* sclTtp =
      scl->add_flag("--time-to-periodic", so.timeToPeriodic,
                    "Also the wall time to the periodic state on p cores: the cycle iteration (--coarse-start,\n"
                    "--acceleration, --ordering; the first --scheduler, else lpt) against the monolithic marcher,\n"
                    "both to within --closeness of the monolithic periodic state (every vessel's mean flow, the\n"
                    "aortic-root pressure, LV/RV P-V; measured against a monolithic run to J < 1e-4). Measured at\n"
                    "p = 1 ... cores; beyond, the iteration's task times and the marcher's per-vessel and\n"
                    "per-coupler costs per cycle plus a measured fork-join cost per round replayed by the schedule\n"
                    "simulator up to --p-max. Writes scaling.json's time_to_periodic and DIR/time_to_periodic.csv;\n"
                    "prints from which p the iteration is faster, if at any. On the whole body at --dx 0.002 it is\n"
                    "not faster on 1 or 2 cores (measured); simulated, at best a few percent from p ~ 30, within the\n"
                    "model's uncertainty (README, \"Scaling revisited\"). About a minute there.");
  scl->add_option("--coarse-start", so.coarseStart,
                  "With --time-to-periodic: the iteration's two-level start at this grid spacing [m] (as `run\n"
                  "--coarse-start`); 0: none. Default: 0.007 where the grid is finer, else none.")
      ->check(within(0.0, 1.0))
      ->needs(sclTtp);
  scl->add_option("--acceleration", so.acceleration, "With --time-to-periodic: the iteration's (as `run`).")
      ->check(CLI::IsMember({"none", "aitken", "iqn-ils"}))
      ->needs(sclTtp)
      ->capture_default_str();
  scl->add_option("--ordering", so.ordering, "With --time-to-periodic: the iteration's (as `run`).")
      ->check(CLI::IsMember({"jacobi", "gauss-seidel", "symmetric"}))
      ->needs(sclTtp)
      ->capture_default_str();
  scl->add_option("--closeness", so.closeness,
                  "With --time-to-periodic: the relative closeness to the monolithic periodic state both count to.")
      ->check(within(1e-6, 0.5))
      ->needs(sclTtp)
      ->capture_default_str();
  scl->add_option("--scheduler", so.schedulers, "Only these schedulers (default: sjf, lpt, steal).")
      ->check(CLI::IsMember({"sjf", "lpt", "steal"}));
  scl->add_flag("-q,--quiet", so.quiet, "No progress on stderr.");
  auto* sclCosts =
      scl->add_option("--costs", so.costs,
                      "Measure nothing: replay this cost profile (task kinds, counts, seconds per task; e.g.\n"
                      "bench/paper_table4.json, the paper's Table 4) for M1, M2, M4, M8, M16, lpt and steal at\n"
                      "p = 1 ... max(24, --p-max). The same scaling.csv and scaling.json, marked as a replay.")
          ->check(CLI::ExistingFile)
          ->excludes(sclModel);
  sclTtp->excludes(sclCosts);
  scl->add_option("--overhead", so.overhead,
                  "With --costs: seconds every task run costs on top (each part of a split task\n"
                  "is one run), in place of the file's overhead_s.")
      ->check(CLI::Range(0.0, 1e6))
      ->needs(sclCosts);

  std::string reportDir;
  bool reportQuiet = false;
  auto* rep = app.add_subcommand("report",
                                 "(Re)build DIR/report.html from a run's output directory (summary.json, results.h5,\n"
                                 "the model file's layout, scaling.json if present): one self-contained page with\n"
                                 "the run's summary and interactive figures. `hemoloop run` writes it too.");
  rep->add_option("dir", reportDir, "A run's output directory")->required()->check(CLI::ExistingDirectory);
  rep->add_flag("-q,--quiet", reportQuiet, "Print nothing but errors.");
  std::string reportReplay;
  rep->add_option("--replay", reportReplay,
                  "The output directory of `hemoloop scaling --costs FILE`: its replayed scaling\n"
                  "curves get a figure of their own, beside the run's scaling figure.")
      ->check(CLI::ExistingDirectory);

  hemoloop::cli::CompareOptions co;
  std::vector<std::string> validateFiles;
  auto* val = app.add_subcommand(
      "validate",
      "Check model files without running them: every error at once (file, JSON path, vessel or\n"
      "element, value, accepted range), then the grid and the stable time step. Exit 0 if all are valid.");
  val->add_option("models", validateFiles, "model files (.json, or openBF .yaml)")->required();
  bool validateStrict = false;
  val->add_flag("--strict", validateStrict,
                "A value outside its plausible range makes the file invalid (default: a warning).");
  OverrideOptions validateOverrides;
  addOverrideOptions(val, validateOverrides);

  auto* cmp = app.add_subcommand(
      "compare",
      "Error measures of one probe of a probes.csv against a reference CSV (Xiao et al. 2014 /\n"
      "Boileau et al. 2015): RMS, MAX, SYS, DIAS in %, pressure relative point by point,\n"
      "flow and radius change relative to the reference's max |value|. The reference has\n"
      "t_in_cycle_s (or t_s) and any of P_kPa, Q_ml_per_s, dr_mm; sim is interpolated at its times.");
  cmp->add_option("probes", co.probes, "probes.csv of a run (periodic runs hold the last cycle)")
      ->required()
      ->check(CLI::ExistingFile);
  cmp->add_option("reference", co.reference, "reference CSV")->required()->check(CLI::ExistingFile);
  cmp->add_option("-p,--probe", co.probe, "probe name in probes.csv")->required();
  cmp->add_option("--shift", co.shift, "compare sim(t) with ref(t + shift) [s] (e.g. 0.055 for the 3D carotid)");

  std::string bfYaml;
  bool bfV2 = false;
  auto* bf =
      app.add_subcommand("import-openbf",
                         "Convert an openBF YAML model (and its inlet table) to a hemoloop JSON model on stdout:\n"
                         "  hemoloop import-openbf model.yaml > model.json\n"
                         "Unsupported openBF features are refused with the file, vessel and key (exit 1).");
  bf->add_option("yaml", bfYaml, "openBF YAML model file")->required()->check(CLI::ExistingFile);
  bf->add_flag("--openbf-v2", bfV2,
               "The model as openBF v2 actually ran it (its taper scaled by dx, so almost none; "
               "Windkessels starting at 0), to reproduce its results. Default: as documented "
               "(Rp -> Rd linear taper).");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other parse error is a bad command line: 2 (README).
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (run->parsed()) {
    for (const auto* o : run->get_options())
      if (o->count() > 0) ro.given.push_back(o->get_name());
    ro.scenarios = runOverrides.scenarios;
    ro.overrides = orderedOverrides(run, runOverrides);
    return hemoloop::cli::runCommand(ro);
  }
  if (scl->parsed()) {
    if (!so.costs.empty() && scl->count("--p-max") == 0) so.pMax = 24;  // a replay's default: the paper's 24 cores
    return hemoloop::cli::scalingCommand(so);
  }
  if (cmp->parsed()) return hemoloop::cli::compareCommand(co);
  if (val->parsed())
    return hemoloop::cli::validateCommand(validateFiles, validateStrict, validateOverrides.scenarios,
                                          orderedOverrides(val, validateOverrides));
  if (rep->parsed()) return hemoloop::cli::reportCommand(reportDir, reportQuiet, reportReplay);
  if (bf->parsed()) {
    hemoloop::model::OpenBFImportOptions opt;
    opt.openbfV2 = bfV2;
    try {
      std::cout << hemoloop::model::importOpenBF(bfYaml, opt).dump(1) << "\n";
    } catch (const std::exception& e) {
      std::cerr << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}

// No input may crash the program: anything that escapes a command is reported, exit code 70.
int main(int argc, char** argv) {
  try {
    return mainImpl(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "hemoloop: internal error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "hemoloop: internal error (unknown exception)\n";
  }
  return 70;
}
