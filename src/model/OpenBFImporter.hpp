#pragma once
// openBF (INSIGNEO/openBF, Julia) YAML model → hemoloop JSON model document (docs/model-format.md).
//
// What maps to what (SI throughout; the document's units block is m / Pa):
//   blood.rho, blood.mu            → blood.density_kg_m3, blood.viscosity_Pa_s
//   network[i].label               → vessel id (and name); probes <label>_0, _0.25, _0.5, _0.75, _1
//   L, E, Rp/Rd (or R0), h0        → length, young_modulus, radius_in/radius_out (radius), wall_thickness
//   h0 absent                      → openBF's h(R) = R (0.2802 e^(−505.3 R) + 0.1324 e^(−11.14 R)) at Rp
//   Pext                           → P0 (openBF: P = Pext + β(√(A/A0) − 1); radii are given at Pext)
//   gamma_profile (default 2)      → zeta (friction 2(ζ+2)πμ, the same term openBF uses)
//   sn / tn                        → a node shared by ≥ 2 vessels is a junction; node 1 is the inlet
//   inlet_file (default <project_name>_inlet.dat, next to the YAML): flow [m³/s] at the inlet of
//                                    the vessel whose sn is 1, periodic, period = the table's span
//   outlet: wk3, R1, R2, Cc, Pout  → windkessel3 R1, R2, C, P_out (openBF's Pout, default 0)
//   solver.Ccfl, cycles, jump      → numerics.cfl, run.cycles, run.output_interval_s ≈ period/jump
//   (openbfV2: see OpenBFImportOptions)
//   M                              → numerics.dx = median of L/M (openBF meshes each vessel with M
//                                    cells; hemoloop has one Δx), numerics.min_cells = 5 (openBF's)
// Anything else (reflection outlets Rt, visco-elasticity, inlet impedance matching, initial pressure,
// unknown or misspelt keys, wk3 without R2) is refused: a ModelError naming the file, the vessel and
// the key. Nothing is silently ignored except output-only keys (write_results, to_save,
// output_directory, convergence_tolerance: hemoloop's own J tolerance applies), which are listed in
// the document's metadata.

#include <string>

#include <nlohmann/json.hpp>

namespace hemoloop::model {

struct OpenBFImportOptions {
  /// false: the model as openBF documents it (config.md): linear taper Rp → Rd, Windkessel
  /// capacitors starting at P0 = Pext (hemoloop's default).
  /// true: the model openBF v2 actually ran, to reproduce its results (e.g. the ADAN56 regression
  /// output). Its vessel constructor computes R0[i] = Rp + (Rd − Rp)/(M − 1)·(i − 1)·Δx, i.e. the
  /// taper is scaled by Δx and R0 stays ≈ Rp along the vessel (its ADAN56 output shows A(x = L) ≈
  /// A(x = 0)): radius_out becomes Rp + (Rd − Rp)·L/M. And it starts every Windkessel capacitor
  /// at Pc = 0 (P_c_init = 0), which matters for a run that stops before it is periodic.
  bool openbfV2 = false;
};

/// Reads an openBF YAML model (and its inlet table) and returns a hemoloop model document that
/// loadModel accepts (it is checked with loadModel before being returned). Throws ModelError
/// (file = yamlPath) listing every problem found.
nlohmann::json importOpenBF(const std::string& yamlPath, const OpenBFImportOptions& options = {});

/// openBF's default wall thickness for a lumen radius R [m] (h0 absent).
double openBFWallThickness(double R);

}  // namespace hemoloop::model
