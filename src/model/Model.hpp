#pragma once
// The model description: everything a run needs, in SI units, validated, and nothing about how
// it is solved. Built by ModelLoader from a JSON file (units converted there, once).

#include <array>
#include <map>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "physics/GlucoseInsulin.hpp"

#include "model/Waveform.hpp"
#include "physics/TubeLaw.hpp"

namespace hemoloop::model {

struct Blood {
  double density = 1050.0;    ///< ρ [kg/m³]
  double viscosity = 0.0045;  ///< μ [Pa·s]
};

enum class End { Inlet, Outlet };  ///< inlet is x = 0
inline const char* endName(End e) { return e == End::Inlet ? "inlet" : "outlet"; }

struct EndRef {
  int vessel = -1;  ///< index into Model::vessels
  End end = End::Inlet;
  bool operator==(const EndRef&) const = default;
};

struct VesselSpec {
  std::string id;
  std::string name;
  physics::TubeLaw law;
  std::string lawName;   ///< as written: artery, vein or portal
  double length = 0;     ///< [m]
  double radiusIn = 0;   ///< reference radius at x = 0 [m]
  double radiusOut = 0;  ///< reference radius at x = L [m] (linear taper)
  // Stiffness: exactly one of (waveSpeed) or (youngModulus, wallThickness).
  std::optional<double> waveSpeed;      ///< c0 = c(A0) [m/s]; K = ρc0²/(α−β), uniform along x
  std::optional<double> youngModulus;   ///< E [Pa]
  std::optional<double> wallThickness;  ///< h [m]; K(x) from eq. 4 with A0(x)
  double zeta = 2.0;                    ///< velocity profile order (friction 2(ζ+2)πμ)
  bool frictionSqrtArea = false;        ///< paper's √(A/A0) factor (default on for veins)
  double P0 = 0;                        ///< reference pressure at A0 [Pa]
  double initialFlow = 0;               ///< Q at t = 0 [m³/s] (paper: 0)
};

/// A condition closing one vessel end on its own (no other vessel involved).
struct BoundarySpec {
  enum class Kind { Flow, Pressure, NonReflecting, Windkessel3 };
  Kind kind = Kind::Flow;
  EndRef at;
  Waveform signal;            ///< Q(t) [m³/s] for Flow, P(t) [Pa] for Pressure
  bool conservative = false;  ///< Flow only: end area from the half-cell mass balance
  // Windkessel3: R1 in series with (R2 ∥ C), outflow pressure Pout.
  double R1 = 0, R2 = 0, C = 0, Pout = 0, Pc0 = 0;  ///< [Pa·s/m³, Pa·s/m³, m³/Pa, Pa, Pa]
  std::optional<double> initialCapacitorPressure;
};

struct JunctionSpec {
  std::string id;
  std::vector<EndRef> ends;  ///< 2 to 4 vessel ends meeting
};

/// Three-compartment RLC microvasculature joining an artery outlet to a vein inlet (§5).
struct BedSpec {
  std::string id, name;
  int artery = -1;  ///< vessel whose outlet feeds the bed
  int vein = -1;    ///< vessel whose inlet receives it (several beds may share one)
  double Rin = 0;   ///< series resistance before C_al [Pa·s/m³]
  struct Compartment {
    double R = 0, L = 0, C = 0, Pinit = 0;  ///< [Pa·s/m³, Pa·s²/m³, m³/Pa, Pa]
    double V0 = 0;  ///< unstressed volume [m³]: blood held at P = 0 (V = V0 + C·P); no effect on P or Q
  };
  std::array<Compartment, 3> c;  ///< arterioles, capillaries, venules
};

/// Four-chamber elastance heart with valves and the pulmonary circulation (docs/numerics.md §6).
struct HeartSpec {
  int aorta = -1;               ///< vessel whose inlet the aortic valve feeds
  std::vector<int> venaeCavae;  ///< vessels whose outlets drain into the right atrium
  // Activation (eq. 16–17) [s].
  double tAc = 0, tauAcp = 0, tAr = 0, tauArp = 0, tauVcp = 0, tauVrp = 0;
  struct Chamber {
    double EA = 0, EB = 0, V0 = 0, Sv = 0, Vinit = 0;  ///< [Pa/m³, Pa/m³, m³, Pa·s/m³, m³]
  };
  std::array<Chamber, 4> chambers;  ///< ra, rv, la, lv
  struct Valve {
    double R = 0, B = 0, L = 0;  ///< [Pa·s/m³, Pa·s²/m⁶, Pa·s²/m³]
  };
  std::array<Valve, 4> valves;  ///< tricuspid, pulmonary, mitral, aortic
  struct Compartment {
    std::string id;
    double C = 0, Pinit = 0;  ///< [m³/Pa, Pa]
    double V0 = 0;            ///< unstressed volume [m³] (V = V0 + C·P); no effect on P or Q
  };
  struct Link {
    int from = -1, to = -1;  ///< compartment indices; to = −1 means the left atrium
    double R = 0, L = 0;
  };
  std::vector<Compartment> compartments;  ///< the pulmonary valve feeds compartments[0]
  std::vector<Link> links;
};

/// A stenosis (Young & Tsai 1973, as used by Stergiopulos et al. 1992): a lumped pressure drop
/// joining the outlet of one vessel segment to the inlet of the next (physics/Stenosis.hpp). The
/// model file declares it on one vessel at a position; the loader splits that vessel there into
/// the segment before (the vessel, shortened, keeping its id) and the segment after (a new vessel).
struct StenosisSpec {
  std::string id;
  int upstream = -1;         ///< vessel whose outlet enters the stenosis
  int downstream = -1;       ///< vessel whose inlet leaves it
  double position = 0.5;     ///< where, as a fraction of the declared vessel's length
  double length = 0;         ///< L_s [m]
  double areaReduction = 0;  ///< 1 − A_s/A0 (0.75: a 75 % stenosis by area)
};

struct ProbeSpec {
  std::string name;
  int vessel = -1;
  double x = 0;  ///< [m] from the inlet
};

/// Where a clinician's measurement is read in this model (model-format.md "clinical_sites"):
/// a vessel and one of its recorded sites (0 inlet, 1 midpoint, 2 outlet).
struct ClinicalSite {
  int vessel = -1;
  int site = 1;
};

/// The sites the summary's clinical measures use, by their names in the file (brachial,
/// radial, carotid, femoral, supraceliac_aorta, infrarenal_aorta, portal_vein, hepatic_vein).
using ClinicalSites = std::map<std::string, ClinicalSite>;

struct Numerics {
  double dx = 1e-3;  ///< requested grid spacing [m] (actual ≤ requested, ≥ 10 cells)
  int minCells = 10;
  double cfl = 0.9;                ///< Courant number of the automatic step
  double couplingDt = 5e-4;        ///< Δt_c: sampling / coupling step [s]
  std::optional<double> timeStep;  ///< forced step [s]; refused if above the stable limit
  physics::InvariantMode invariant = physics::InvariantMode::Exact;
  /// Junction condition: equal total pressure P + ρu²/2 (docs/numerics.md §4, default), equal static
  /// pressure P, or openBF's mix (static at bifurcations of 3+ ends, total at 2-vessel joints),
  /// for reproducing openBF's results.
  enum class JunctionPressure { Total, Static, OpenBF };
  JunctionPressure junctionPressure = JunctionPressure::Total;
  /// Global: every vessel and 0D element takes the network's smallest stable step. Local: each
  /// vessel its own stable step within Δt_c, ends coupled to other elements only at multiples of
  /// Δt_c (coupling/Network.hpp says what that costs in accuracy).
  enum class TimeStepping { Global, Local };
  TimeStepping timeStepping = TimeStepping::Global;
};

struct RunSpec {
  double duration = 1.0;         ///< [s] for a fixed-length run (when cycles is not given)
  std::optional<double> period;  ///< cardiac period τ [s], for periodic runs
  std::optional<int> cycles;     ///< maximum number of cycles of a periodic run
  double tolerance = 0.05;       ///< stop when J_k < tolerance (periodic runs)
  double outputInterval = 5e-4;  ///< sampling of results.h5 and of J [s]
  /// Sampling of the CSVs (probes.csv, beds.csv, heart.csv) [s]: a whole multiple of
  /// outputInterval; 0: outputInterval. results.h5 keeps every outputInterval sample.
  double csvInterval = 0;
  double transportDuration = 0;  ///< solutes: long-time transport after the periodic state [s] (0: none)
};

// Solute transport (model/Solutes.hpp reads them; docs/model-format.md, "Solutes").
/// A place where blood is well mixed: a point of a vessel, a bed compartment, a heart chamber or
/// a pulmonary compartment.
struct SoluteSite {
  enum class Kind { Vessel, Bed, Chamber, Pulmonary };
  Kind kind = Kind::Vessel;
  std::string id;         ///< vessel, bed or pulmonary compartment id; chamber: ra, rv, la, lv
  int compartment = 0;    ///< bed: 0 arterioles, 1 capillaries, 2 venules
  double position = 0.5;  ///< vessel: fraction of its length from the inlet
  std::string describe() const;
};

struct SoluteSpec {
  std::string id, unit;
  double volumeUnit = 1e-3;     ///< the unit's volume in m³ (L: 1e-3, dL: 1e-4, mL: 1e-6)
  std::string amountUnit;       ///< "mg" of "mg/L"; the unit itself when it has no volume
  double initial = 0;           ///< uniform initial concentration
  double diffusivity = 0;       ///< D [m²/s]
  double volumetricSource = 0;  ///< σ: concentration units per second in every control volume (blood age: 1)
  /// The blood's fraction in which the solute lives (plasma: 1 − Hct): the transport carries
  /// c · plasmaFraction per volume of blood, outputs report c (metabolism's insulin).
  double plasmaFraction = 1;
  struct Source {
    SoluteSite site;
    double rate = 0;                                                       ///< [amount/s]
    double start = 0, duration = std::numeric_limits<double>::infinity();  ///< [s]
    /// Or a rate table: piecewise linear through (tableTime[k], tableRate[k]) [s, amount/s],
    /// zero outside the table's span (rate, start and duration unused).
    std::vector<double> tableTime, tableRate;
  };
  struct Clearance {
    SoluteSite site;
    double k = 0;  ///< first-order rate [1/s]
    /// Or an extraction fraction E ∈ [0, 1) of the site's through-flow (well-stirred: CL = Q E / (1 − E)).
    std::optional<double> extraction;
  };
  struct Fixed {
    SoluteSite site;
    double c = 0;
  };
  std::vector<Source> sources;
  std::vector<Clearance> clearances;
  std::vector<Fixed> fixed;
};

/// Dalla Man 2007's glucose–insulin model on the beds (model/Metabolism.hpp reads it).
struct MetabolismSpec {
  std::string id = "glucose_insulin";
  physics::Subject subject = physics::Subject::Normal;
  physics::DallaManParameters parameters{};
  double bodyWeight = 78;  ///< [kg]
  double hematocrit = 0.45;
  double liverUptakeFraction = 0.999;  ///< of the insulin reaching the liver, taken into its pool
  double exchangeTime = 60;            ///< blood ↔ interstitium [s]
  double basalPhase = 1800;            ///< [s] of the long-time phase before t = 0 of the test
  double duration = 14400;             ///< [s] of the test after t = 0
  double transportDx = 0.05;           ///< [m] the transport's cells unless --transport-dx is given
  /// Bed indices per organ role.
  std::vector<int> gut, pancreas, portal, liverArterial, liverPortal, brain, kidneys, insulinDependent;
  struct Meal {
    double t = 0;   ///< [s] from t = 0 of the test
    double mg = 0;  ///< carbohydrate
  };
  std::vector<Meal> meals;
  int glucose = -1, insulin = -1;  ///< their indices in Model::solutes
};

/// A problem found in a model file: an error, or a warning (a plausibility check).
struct ModelIssue {
  std::string path;     ///< JSON pointer, e.g. /vessels/3/length
  std::string message;  ///< what is wrong, with the value and the accepted range
};

struct Model {
  std::string name;
  std::string file;  ///< where it was loaded from (for messages)
  std::string description;
  Blood blood;
  Numerics numerics;
  RunSpec run;
  std::vector<VesselSpec> vessels;
  std::vector<BoundarySpec> boundaries;
  std::vector<JunctionSpec> junctions;
  std::vector<BedSpec> beds;
  std::optional<HeartSpec> heart;
  std::vector<StenosisSpec> stenoses;
  std::vector<SoluteSpec> solutes;
  std::optional<MetabolismSpec> metabolism;
  std::vector<ProbeSpec> probes;
  ClinicalSites clinicalSites;
  nlohmann::json layout;    ///< schematic 2D coordinates for drawing (not used by the solver)
  nlohmann::json metadata;  ///< free-form (sources, notes), carried into the summary
  /// Values outside their plausible range (model/Plausibility.hpp): the model runs, the user is told.
  std::vector<ModelIssue> warnings;

  int vesselIndex(const std::string& id) const {
    for (std::size_t i = 0; i < vessels.size(); ++i)
      if (vessels[i].id == id) return static_cast<int>(i);
    return -1;
  }
};

}  // namespace hemoloop::model
