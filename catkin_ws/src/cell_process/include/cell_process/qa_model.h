// The QA model of the polishing cell (paper section 3: quality assessment, abrasive finishing and
// fluid-jet polishing): the part's surface as a grid of small cells with a "true" areal roughness,
// the contactless QA head that measures it patch by patch (a synthetic height map at the sensor's
// resolution, measurement noise, ISO 25178-2 Sa), the AF and FP process models that lower the
// roughness where their toolpath passes, and the go/no-go thresholds per part and zone. No ROS.
//
// Conventions
//   * Part frame: origin at a corner of the part, x along size_x_m, y along size_y_m, metres.
//     A QA grid of rows x cols patches: row along y, col along x, patch (row, col) spans
//     [col, col+1] * size_x/cols by [row, row+1] * size_y/rows; results are row-major.
//   * Heights in metres inside height maps; roughness figures in micrometres (um).
//   * Every configuration comes from YAML (cell_description/config/process/qa_model.yaml and
//     thresholds.yaml), every key validated: an unknown key, a missing key or a value out of its
//     range throws std::invalid_argument naming the file and the key path ("af.grades.400.floor_sa_um").
//   * Everything random is seeded: the same seeds give the same numbers (on one platform and
//     standard library; the generator is this library's own, only libm's last bits may differ).
#pragma once

#include "cell_process/process_types.h"

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cell_process
{

// ------------------------------------------------------------------------------------------------
// Height maps and areal parameters (ISO 25178-2)
// ------------------------------------------------------------------------------------------------

/// A measured or synthesized topography on a square grid.
struct HeightMap
{
  int nx = 0;                 ///< points along x
  int ny = 0;                 ///< points along y
  double dx_m = 0.0;          ///< sampling interval, the same along x and y, m
  std::vector<double> z_m;    ///< nx * ny heights, row-major: z_m[iy * nx + ix], m

  double& at(int ix, int iy) { return z_m[static_cast<std::size_t>(iy) * nx + ix]; }
  double at(int ix, int iy) const { return z_m[static_cast<std::size_t>(iy) * nx + ix]; }
};

/// Throws std::invalid_argument unless nx, ny >= 2, dx_m > 0 and finite, z_m.size() == nx * ny
/// and every height finite.
void validateHeightMap(const HeightMap& map);

/// The F-operator of ISO 25178-3 (form removal) of first order: the map minus its least-squares
/// plane z = a + b x + c y. The residual has zero mean and no tilt.
HeightMap removeLeastSquaresPlane(const HeightMap& map);

/// The scale-limited surface's height parameters (ISO 25178-2:2012, 4.1.7 and 4.1.6), computed on
/// the residual after removeLeastSquaresPlane (no S- or L-filter: the evaluation areas here are
/// small against the part's form), as the discrete means over the sampled points:
///   Sa = (1/N) sum |z_i|        (arithmetic mean height)
///   Sq = sqrt((1/N) sum z_i^2)  (root mean square height)
/// Both in micrometres.
struct ArealParameters
{
  double sa_um = 0.0;
  double sq_um = 0.0;
};
ArealParameters arealParameters(const HeightMap& map);
double arealSa_um(const HeightMap& map);
double arealSq_um(const HeightMap& map);

/// A Gaussian random surface of n x n points at dx_m with the given Sa: white Gaussian noise
/// filtered by a Gaussian kernel exp(-r^2 / (2 s^2)), whose autocorrelation is exp(-r^2 / (4 s^2)),
/// with s chosen so that the autocorrelation falls to 0.2 at sal_um (ISO 25178-2 Sal with the
/// default s = 0.2: s = Sal / (2 sqrt(ln 5))); then least-squares plane removed and scaled so its Sa
/// is exactly sa_um (sa_um = 0 gives a flat map). Deterministic in seed. sal_um <= 0 gives white
/// noise.
HeightMap synthesizeSurface(int n, double dx_m, double sa_um, double sal_um, std::uint64_t seed);

// ------------------------------------------------------------------------------------------------
// The part: geometry, zones and its surface state
// ------------------------------------------------------------------------------------------------

/// A threshold zone of a part: a rectangle in the part frame (closed: points on its edges belong).
struct ZoneRect
{
  std::string name;
  double x0_m = 0.0, y0_m = 0.0, x1_m = 0.0, y1_m = 0.0;
  bool contains(double x_m, double y_m) const { return x_m >= x0_m && x_m <= x1_m && y_m >= y0_m && y_m <= y1_m; }
};

/// A part as thresholds.yaml defines it.
struct PartGeometry
{
  std::string name;
  std::string material;
  double size_x_m = 0.0, size_y_m = 0.0;
  int grid_rows = 0, grid_cols = 0;  ///< the default QA grid
  /// In order of precedence: a point belongs to the first zone whose rectangle contains it.
  std::vector<ZoneRect> zones;

  /// The zone of a point (first containing rectangle), "" if none.
  std::string zoneAt(double x_m, double y_m) const;
  /// Centre of patch (row, col) of a rows x cols grid.
  Eigen::Vector2d patchCentre(int rows, int cols, int row, int col) const;
};

/// Sizes in (0, 10] m, grid 1..1000 each way, at least one zone, names unique and non-empty,
/// rectangles non-empty inside the part, and every patch centre of the default grid in a zone
/// (otherwise "missing zone", naming the patch). Throws std::invalid_argument.
void validatePartGeometry(const PartGeometry& geometry);

/// The surface model (qa_model.yaml, key `surface`).
struct SurfaceConfig
{
  double initial_sa_um = 1.1;                ///< the ground surface before any finishing
  double variation_rel = 0.15;               ///< cells start within initial * [1 - v, 1 + v] ...
  double variation_length_mm = 50.0;         ///< ... varying smoothly over this length (0: cell by cell)
  double cell_size_mm = 0.5;                 ///< side of the state cells (nominal; see PartSurface)
  double autocorrelation_length_um = 40.0;   ///< Sal of the synthesized texture (s = 0.2)
};
/// initial_sa_um in [0, 50], variation_rel in [0, 0.9], variation_length_mm in [0, 10000],
/// cell_size_mm in [0.05, 50], autocorrelation_length_um in [0, 10000]. Throws naming
/// "surface.<key>".
void validateSurfaceConfig(const SurfaceConfig& config);

/// The part's surface state: a grid of small square-ish cells over the part, each with its "true"
/// Sa (the value a perfect instrument would read over that cell). The process models change cells;
/// a QA patch's true Sa is the area-weighted mean of the cells it overlaps (Sa is a mean of |z|
/// over the area, so it adds up over sub-areas sharing a reference plane).
/// Cell counts: round(size / cell_size) each way (at least 1), so cells are size_x/cols by
/// size_y/rows, within half a cell of the nominal size.
class PartSurface
{
public:
  /// Starting state: every cell initial_sa_um * (1 + variation_rel * u(x, y)) at its centre, u
  /// bilinear between values drawn uniformly in [-1, 1] (from seed) on nodes variation_length_mm
  /// apart from the part's corner (so |u| <= 1 and u is smooth over that length); with
  /// variation_length_mm = 0, u is drawn for every cell. Validates the geometry and the config.
  PartSurface(const PartGeometry& geometry, const SurfaceConfig& config, std::uint64_t seed);

  const PartGeometry& geometry() const { return geometry_; }
  const SurfaceConfig& config() const { return config_; }
  std::uint64_t seed() const { return seed_; }

  int cellRows() const { return cell_rows_; }  ///< along y
  int cellCols() const { return cell_cols_; }  ///< along x
  double cellSizeX_m() const { return geometry_.size_x_m / cell_cols_; }
  double cellSizeY_m() const { return geometry_.size_y_m / cell_rows_; }
  Eigen::Vector2d cellCentre(int cell_row, int cell_col) const;
  /// The cell holding a point of the part (clamped to the part's edges).
  std::pair<int, int> cellAt(double x_m, double y_m) const;

  double trueSa(int cell_row, int cell_col) const;          ///< um; throws std::out_of_range
  void setTrueSa(int cell_row, int cell_col, double sa_um);  ///< sa_um finite, >= 0
  void setAllTrueSa(double sa_um);

  /// Area-weighted mean true Sa over a rectangle of the part (clipped to the part), um.
  double meanTrueSa(double x0_m, double y0_m, double x1_m, double y1_m) const;
  /// True Sa of patch (row, col) of a rows x cols grid.
  double patchTrueSa(int rows, int cols, int row, int col) const;

private:
  PartGeometry geometry_;
  SurfaceConfig config_;
  std::uint64_t seed_;
  int cell_rows_ = 0, cell_cols_ = 0;
  std::vector<double> sa_um_;  // row-major
};

// ------------------------------------------------------------------------------------------------
// The QA head and the measurement
// ------------------------------------------------------------------------------------------------

/// The contactless QA head (qa_model.yaml, key `sensor`): e.g. a chromatic-confocal point sensor
/// scanning an evaluation area at each patch centre.
struct SensorConfig
{
  double sampling_interval_um = 10.0;  ///< lateral sampling (and resolution) of the map
  int points_per_side = 128;           ///< the evaluation area is points * interval square
  double noise_sigma_nm = 3.0;         ///< white height noise per point (standard deviation)
  double repeatability_rel = 0.01;     ///< per measurement of a patch, the height gain is 1 + this * N(0, 1)
  double tilt_sigma_mrad = 0.5;        ///< per measurement of a patch, a random tilt about x and y (removed by the F-operator)
};
/// sampling_interval_um in [0.1, 1000], points_per_side in [8, 4096], noise_sigma_nm in [0, 1000],
/// repeatability_rel in [0, 0.5], tilt_sigma_mrad in [0, 100]. Throws naming "sensor.<key>".
void validateSensorConfig(const SensorConfig& config);

/// The topography of patch (row, col) of a rows x cols grid as the sensor samples it, without
/// noise: synthesizeSurface with the patch's true Sa, the surface's Sal, seeded by
/// (part seed, grid, patch) (the same texture each time; a process changes only its Sa).
HeightMap patchTopography(const PartSurface& surface, const SensorConfig& sensor, int rows, int cols, int row, int col);

/// One measured height map of a patch: gain * topography + tilt plane + white noise, with gain,
/// tilt and noise drawn from (measurement_seed, grid, patch). Its arealSa_um is what the head
/// reports. Throws if the evaluation area is larger than the patch.
HeightMap measuredHeightMap(const PartSurface& surface, const SensorConfig& sensor, std::uint64_t measurement_seed,
                            int rows, int cols, int row, int col);

/// One patch measured: centre, zone (geometry().zoneAt of the centre, "" if none) and Sa.
QaPatchResult measurePatch(const PartSurface& surface, const SensorConfig& sensor, std::uint64_t measurement_seed,
                           int rows, int cols, int row, int col);

/// QA of the whole part on a rows x cols grid (1..1000 each), row-major. patch_size_m is the
/// patch's side along x (size_x / cols; patches are square for the shipped part's default grid).
QaMeasurement measure(const PartSurface& surface, const SensorConfig& sensor, std::uint64_t measurement_seed, int rows,
                      int cols);
/// QA on the part's default grid.
QaMeasurement measure(const PartSurface& surface, const SensorConfig& sensor, std::uint64_t measurement_seed);

// ------------------------------------------------------------------------------------------------
// Process models: abrasive finishing (AF) and fluid-jet polishing (FP)
// ------------------------------------------------------------------------------------------------
//
// Both work on the state cells whose centre the tool's footprint (a disc of radius r, a uniform
// tool influence function) passes over, and give each such cell a dwell t (s per pass):
//   AF: the disc follows the toolpath (a polyline of TCP points in the part frame) in contact at
//       the feed f; a point at lateral distance d < r from a straight segment stays under it for
//       the chord 2 sqrt(r^2 - d^2) (clipped to the segment's ends) / f, summed over all segments.
//   FP: point to point, as the dwell-time strategies of fluid-jet polishing: the jet stops for
//       dwell_s at every toolpath point; t = dwell_s * (number of points within r of the cell).
//       The moves between points are taken as removing nothing.
// Both then remove a depth h proportional to the dwell, and the roughness approaches the floor of
// the abrasive exponentially in h:
//
//     Sa_after = Sa_floor + (Sa_before - Sa_floor) * exp(-h / h_c)           (h_c: decay depth)
//
// so Sa never crosses the floor (a coarser abrasive on a finer surface roughens it up towards its
// floor), and n passes equal one pass n times. Cells not under the footprint are not touched.
//
// AF (Preston 1927: removal rate dh/dt = k_p * p * v):
//     p = contact_force_n / (pi r^2)                   mean contact pressure, Pa
//     v = 2 pi * spindle_speed_rpm / 60 * r_s          sliding speed at the pad's mean radius r_s, m/s
//     h = k_p(grade) * p * v * t * passes              t at f = feed_mm_s
//   with k_p, Sa_floor and h_c per abrasive grade (FEPA P-grade) from qa_model.yaml.
// FP (removal proportional to the jet's pressure and the dwell, falling once the jet has lost its
// coherence; after Faehnle et al. 1998 and Booij 2003):
//     rate = R(slurry) * pressure_bar * g(standoff_mm),
//            g = 1 up to coherent_length_mm, exp(-(standoff - coherent_length) / standoff_decay_mm) beyond
//     h = rate * t * passes
//   with R, Sa_floor and h_c per slurry from qa_model.yaml.

/// A closed range of a parameter, [min, max].
struct ParameterRange
{
  double min = 0.0, max = 0.0;
};

/// One abrasive grade of the AF model.
struct AbrasiveGrade
{
  double preston_k_m2_per_n = 0.0;  ///< Preston coefficient k_p, m^2/N (= 1/Pa)
  double floor_sa_um = 0.0;         ///< the Sa this grade levels off at
  double decay_depth_um = 0.0;      ///< h_c: removed depth that closes 1 - 1/e of the gap to the floor
};

struct AfConfig
{
  double footprint_radius_mm = 12.5;  ///< contact disc radius r
  double sliding_radius_mm = 8.3;     ///< r_s, mean sliding radius of the rotating pad (2/3 r for a uniform disc)
  std::map<int, AbrasiveGrade> grades;  ///< by FEPA P-grade number (240, 400, 800, 1200)
  ParameterRange spindle_speed_rpm{500.0, 12000.0};
  ParameterRange feed_mm_s{1.0, 200.0};
  ParameterRange contact_force_n{1.0, 60.0};
  ParameterRange passes{1.0, 20.0};
};

/// One slurry of the FP model.
struct Slurry
{
  double removal_rate_um_per_s_bar = 0.0;  ///< R: removal rate per bar on the jet's axis, um/s/bar
  double floor_sa_um = 0.0;
  double decay_depth_um = 0.0;
};

struct FpConfig
{
  double footprint_radius_mm = 2.0;   ///< radius of the jet's removal footprint r
  double coherent_length_mm = 20.0;   ///< up to this standoff the removal does not depend on it
  double standoff_decay_mm = 15.0;    ///< beyond it, the removal falls by 1/e per this much standoff
  std::string slurry;                 ///< the slurry in the tank (a key of slurries)
  std::map<std::string, Slurry> slurries;
  ParameterRange pressure_bar{1.0, 25.0};
  ParameterRange standoff_mm{2.0, 60.0};
  ParameterRange dwell_s{0.0, 60.0};     ///< per toolpath point
  ParameterRange passes{1.0, 20.0};
};

struct ProcessModelConfig
{
  AfConfig af;
  FpConfig fp;
};
/// Every number finite within its documented range (see qa_model.yaml), ranges with min <= max, at
/// least one grade and slurry, fp.slurry one of them. Throws naming "af.<key>" or "fp.<key>".
void validateProcessModelConfig(const ProcessModelConfig& config);

/// All of qa_model.yaml.
struct QaModelConfig
{
  SurfaceConfig surface;
  SensorConfig sensor;
  ProcessModelConfig process;
};
/// Reads and validates qa_model.yaml (keys surface, sensor, af, fp; all required). Also refuses a
/// surface.cell_size_mm larger than half the smaller footprint radius (the footprint would not be
/// resolved). Throws std::invalid_argument "<file>: <key path>: <problem>".
QaModelConfig loadQaModelConfig(const std::string& path);
QaModelConfig parseQaModelConfig(const std::string& yaml_text, const std::string& source = "qa_model.yaml");

/// The validated values of one step (parameter names as the rest of the system uses them).
struct AfParameters
{
  double spindle_speed_rpm = 0.0, feed_mm_s = 0.0, contact_force_n = 0.0;
  int abrasive_grade = 0;
  int passes = 0;
};
struct FpParameters
{
  double pressure_bar = 0.0, standoff_mm = 0.0, dwell_s = 0.0;
  int passes = 0;
};
/// Exactly the keys spindle_speed_rpm, feed_mm_s, contact_force_n, abrasive_grade, passes: a
/// missing or unknown key, a value outside af's range, a grade not in af.grades or a non-integral
/// grade or passes throws std::invalid_argument naming the parameter.
AfParameters parseAfParameters(const ParameterValues& params, const AfConfig& config);
/// Exactly pressure_bar, standoff_mm, dwell_s, passes (as parseAfParameters).
FpParameters parseFpParameters(const ParameterValues& params, const FpConfig& config);

/// A toolpath: TCP points in the part frame, m, followed in contact from first to last.
using Toolpath = std::vector<Eigen::Vector2d>;

/// What a process step did.
struct ProcessOutcome
{
  int cells_covered = 0;        ///< cells whose centre the footprint passed over
  double covered_area_m2 = 0.0; ///< their area
  double max_removal_um = 0.0;  ///< largest removed depth h over the cells
  double duration_s = 0.0;      ///< time at work: AF path length / feed * passes, FP points * dwell * passes
};

/// Dwell time (s) of every cell centre (row-major, cellRows x cellCols) under a disc of radius_m
/// moving along the strokes at speed_m_s; the tool is lifted between strokes. Each stroke needs at
/// least 2 points, all finite; radius and speed > 0.
std::vector<double> footprintDwell_s(const PartSurface& surface, const std::vector<Toolpath>& strokes, double radius_m,
                                     double speed_m_s);
/// Dwell time (s) of every cell centre under a disc of radius_m that stops dwell_s at each point
/// (at least 1 point, all finite; radius > 0, dwell >= 0).
std::vector<double> pointDwell_s(const PartSurface& surface, const std::vector<Toolpath>& strokes, double radius_m,
                                 double dwell_s);

/// The common roughness law: floor + (before - floor) * exp(-removed / decay).
double roughnessAfterRemoval(double sa_before_um, double floor_sa_um, double decay_depth_um, double removed_um);

/// AF along a path (one stroke) or several strokes (tool lifted between them).
ProcessOutcome applyAF(PartSurface& surface, const Toolpath& path_in_part_m, const ParameterValues& params,
                       const ProcessModelConfig& config);
ProcessOutcome applyAF(PartSurface& surface, const std::vector<Toolpath>& strokes_in_part_m,
                       const ParameterValues& params, const ProcessModelConfig& config);
/// FP at the path's points (strokes: the same, their points all count); slurry "" means the
/// tank's (config.fp.slurry).
ProcessOutcome applyFP(PartSurface& surface, const Toolpath& path_in_part_m, const ParameterValues& params,
                       const ProcessModelConfig& config, const std::string& slurry = "");
ProcessOutcome applyFP(PartSurface& surface, const std::vector<Toolpath>& strokes_in_part_m,
                       const ParameterValues& params, const ProcessModelConfig& config,
                       const std::string& slurry = "");

/// Where the jet was and how long: e.g. a simulated lance's TCP sampled every controller step (the
/// step's period as dwell_s). Feeding applyFP with such samples instead would count every sample
/// as a stop of the program's dwell_s, making the removal depend on the sampling rate.
struct JetSample
{
  Eigen::Vector2d p_m = Eigen::Vector2d::Zero();  ///< in the part frame
  double dwell_s = 0.0;                           ///< >= 0
};
/// FP from the jet's actual dwell: a cell's t is the sum of the dwell_s of the samples within r of
/// it; otherwise as applyFP (the parameters validated the same way, dwell_s among them though the
/// samples' own dwell is used; h = rate * t * passes, so pass passes = 1 when the samples already
/// hold every pass). At least one sample, all finite.
ProcessOutcome applyFPSamples(PartSurface& surface, const std::vector<JetSample>& samples,
                              const ParameterValues& params, const ProcessModelConfig& config,
                              const std::string& slurry = "");

// ------------------------------------------------------------------------------------------------
// Thresholds: go / no-go per part and zone (thresholds.yaml)
// ------------------------------------------------------------------------------------------------

/// A zone's bands, um, 0 < target <= warn <= fail:
///   the zone's mean Sa:        Go if <= target, Warn if <= warn, NoGo above warn;
///   the zone's worst patch Sa: Go if <= warn,   Warn if <= fail, NoGo above fail;
/// the zone's verdict is the worse of the two.
struct ZoneBands
{
  double target_sa_um = 0.0;
  double warn_sa_um = 0.0;
  double fail_sa_um = 0.0;
};

struct PartThresholds
{
  PartGeometry geometry;
  std::map<std::string, ZoneBands> bands;  ///< one per zone of geometry
};

struct Thresholds
{
  std::map<std::string, PartThresholds> parts;
  /// Throws std::invalid_argument naming the part (and the known ones) if absent.
  const PartThresholds& part(const std::string& name) const;
};

/// Reads and validates thresholds.yaml: parts: {<name>: {material, size_m: [x, y],
/// grid: {rows, cols}, zones: [{name, rect_m: [x0, y0, x1, y1], target_sa_um, warn_sa_um,
/// fail_sa_um}, ...]}}. Throws std::invalid_argument "<file>: <key path>: <problem>".
Thresholds loadThresholds(const std::string& path);
Thresholds parseThresholds(const std::string& yaml_text, const std::string& source = "thresholds.yaml");
/// 0 < target <= warn <= fail <= 100 um, all finite. Throws naming the zone.
void validateZoneBands(const ZoneBands& bands, const std::string& zone);

/// Go if value <= go_max, Warn if value <= warn_max, NoGo otherwise (NaN: NoGo).
Verdict judge(double value_um, double go_max_um, double warn_max_um);
/// A zone's verdict from its mean and worst patch (see ZoneBands).
Verdict judgeZone(double mean_sa_um, double max_sa_um, const ZoneBands& bands);
/// The worse of two verdicts (NoGo > Warn > Go).
Verdict worse(Verdict a, Verdict b);

struct ZoneVerdict
{
  std::string zone;
  double mean_sa_um = 0.0;  ///< NaN when the zone has no patch in the measurement
  double max_sa_um = 0.0;   ///< NaN likewise
  Verdict verdict = Verdict::NoGo;
  int patches = 0;
};

/// One verdict per zone of the part, in the part's zone order. A zone without any measured patch
/// is NoGo (not measured cannot pass). A patch whose zone is "" or not one of the part's throws
/// std::invalid_argument naming it; so does a non-finite Sa.
std::vector<ZoneVerdict> judgeMeasurement(const QaMeasurement& measurement, const Thresholds& thresholds,
                                          const std::string& part);
std::vector<ZoneVerdict> judgeMeasurement(const QaMeasurement& measurement, const PartThresholds& part);
/// The verdict per patch (same order): go at or below its zone's target, warn up to the zone's warn
/// limit, no-go above, and no-go for a patch of no zone of the part.
std::vector<Verdict> judgePatches(const QaMeasurement& measurement, const PartThresholds& part);
/// The worst zone verdict (NoGo for an empty list).
Verdict overallVerdict(const std::vector<ZoneVerdict>& zones);

/// A QA step's target: every zone's target becomes target_sa_um and its warn and fail limits keep
/// their ratio to the zone's own target (e.g. an intermediate QA after AF at 0.3 um).
PartThresholds withTarget(const PartThresholds& part, double target_sa_um);

/// A QA step's parameters: grid_rows, grid_cols (default: the part's grid) and target_sa_um
/// (default: the zones' own targets), all optional; unknown keys refused; grid 1..1000 and whole,
/// target in (0, 100] um.
struct QaStepSettings
{
  int rows = 0, cols = 0;
  std::optional<double> target_sa_um;
};
QaStepSettings parseQaParameters(const ParameterValues& params, const PartGeometry& geometry);

}  // namespace cell_process
