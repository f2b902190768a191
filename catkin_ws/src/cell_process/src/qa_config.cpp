// The QA model's data: qa_model.yaml (surface, sensor, process models) and thresholds.yaml (parts,
// zones, bands), every key validated; the verdicts against the bands; a QA step's parameters.
#include "cell_process/qa_model.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace cell_process
{
namespace
{

std::string num(double v)
{
  std::ostringstream s;
  s << v;
  return s.str();
}

/// A YAML node with its key path ("af.grades.400") and the file it came from, for messages.
class Field
{
public:
  Field(YAML::Node node, std::string path, const std::string& source)
    : node_(std::move(node)), path_(std::move(path)), source_(source)
  {
  }

  [[noreturn]] void fail(const std::string& problem) const
  {
    throw std::invalid_argument(source_ + ": " + (path_.empty() ? std::string() : path_ + ": ") + problem);
  }

  const std::string& path() const { return path_; }

  /// A map with exactly these keys (each at most once); unknown or missing keys refused by name.
  void expectKeys(const std::vector<std::string>& keys) const
  {
    expectMap();
    std::set<std::string> seen;
    for (auto it = node_.begin(); it != node_.end(); ++it)
    {
      const std::string key = it->first.Scalar();
      if (std::find(keys.begin(), keys.end(), key) == keys.end())
        Field(it->second, join(key), source_).fail("unknown key (allowed here: " + list(keys) + ")");
      if (!seen.insert(key).second)
        Field(it->second, join(key), source_).fail("key given twice");
    }
    for (const auto& k : keys)
      if (!seen.count(k))
        Field(YAML::Node(), join(k), source_).fail("missing");
  }

  void expectMap() const
  {
    if (!node_.IsMap())
      fail("must be a map");
  }

  Field operator[](const std::string& key) const { return Field(node_[key], join(key), source_); }

  /// The entries of a map, as (key, field) in file order; duplicate keys refused.
  std::vector<std::pair<std::string, Field>> entries() const
  {
    expectMap();
    std::vector<std::pair<std::string, Field>> out;
    std::set<std::string> seen;
    for (auto it = node_.begin(); it != node_.end(); ++it)
    {
      const std::string key = it->first.Scalar();
      if (!seen.insert(key).second)
        Field(it->second, join(key), source_).fail("key given twice");
      out.emplace_back(key, Field(it->second, join(key), source_));
    }
    return out;
  }

  /// The items of a sequence.
  std::vector<Field> items() const
  {
    if (!node_.IsSequence())
      fail("must be a list");
    std::vector<Field> out;
    for (std::size_t i = 0; i < node_.size(); ++i)
      out.emplace_back(node_[i], path_ + "[" + std::to_string(i) + "]", source_);
    return out;
  }

  double number() const
  {
    if (!node_.IsScalar())
      fail("must be a number");
    double v = 0.0;
    try
    {
      v = node_.as<double>();
    }
    catch (const YAML::Exception&)
    {
      fail("must be a number, got '" + node_.Scalar() + "'");
    }
    if (!std::isfinite(v))
      fail("must be finite");
    return v;
  }

  /// A number within [lo, hi] (open at lo when lo_open).
  double number(double lo, double hi, bool lo_open = false) const
  {
    const double v = number();
    if ((lo_open ? v <= lo : v < lo) || v > hi)
      fail("must be in " + std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + "], got " + num(v));
    return v;
  }

  int integer(int lo, int hi) const
  {
    const double v = number();
    if (v != std::floor(v))
      fail("must be a whole number, got " + num(v));
    if (v < lo || v > hi)
      fail("must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + num(v));
    return static_cast<int>(v);
  }

  std::string text() const
  {
    if (!node_.IsScalar() || node_.Scalar().empty())
      fail("must be a non-empty string");
    return node_.Scalar();
  }

  /// A list of exactly n numbers.
  std::vector<double> numbers(std::size_t n) const
  {
    const auto list = items();
    if (list.size() != n)
      fail("must be a list of " + std::to_string(n) + " numbers, has " + std::to_string(list.size()));
    std::vector<double> out;
    for (const auto& f : list)
      out.push_back(f.number());
    return out;
  }

  ParameterRange range() const
  {
    const auto v = numbers(2);
    if (v[0] > v[1])
      fail("[min, max] with min <= max needed, got [" + num(v[0]) + ", " + num(v[1]) + "]");
    return ParameterRange{v[0], v[1]};
  }

private:
  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  static std::string list(const std::vector<std::string>& keys)
  {
    std::string s;
    for (const auto& k : keys)
      s += (s.empty() ? "" : ", ") + k;
    return s;
  }

  YAML::Node node_;
  std::string path_;
  const std::string& source_;
};

YAML::Node parseYaml(const std::string& text, const std::string& source)
{
  try
  {
    return YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    throw std::invalid_argument(source + ": not valid YAML: " + e.what());
  }
}

std::string readFile(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw std::invalid_argument(path + ": cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs a validate* function, putting the file's name before its message.
template <typename F>
void withSource(const std::string& source, F&& f)
{
  try
  {
    f();
  }
  catch (const std::invalid_argument& e)
  {
    throw std::invalid_argument(source + ": " + e.what());
  }
}

/// "" if the bands are well formed, else "<key>: <problem>".
std::string bandsProblem(const ZoneBands& b)
{
  const std::pair<const char*, double> values[] = {
      {"target_sa_um", b.target_sa_um}, {"warn_sa_um", b.warn_sa_um}, {"fail_sa_um", b.fail_sa_um}};
  for (const auto& [key, v] : values)
    if (!std::isfinite(v) || v <= 0.0 || v > 100.0)
      return std::string(key) + ": must be in (0, 100], got " + num(v);
  if (b.warn_sa_um < b.target_sa_um)
    return "warn_sa_um: must be >= target_sa_um (" + num(b.target_sa_um) + "), got " + num(b.warn_sa_um);
  if (b.fail_sa_um < b.warn_sa_um)
    return "fail_sa_um: must be >= warn_sa_um (" + num(b.warn_sa_um) + "), got " + num(b.fail_sa_um);
  return "";
}

int verdictRank(Verdict v)
{
  switch (v)
  {
    case Verdict::Go:
      return 0;
    case Verdict::Warn:
      return 1;
    case Verdict::NoGo:
      return 2;
  }
  return 2;
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// qa_model.yaml
// ------------------------------------------------------------------------------------------------

QaModelConfig parseQaModelConfig(const std::string& yaml_text, const std::string& source)
{
  const Field root(parseYaml(yaml_text, source), "", source);
  root.expectKeys({"surface", "sensor", "af", "fp"});
  QaModelConfig c;

  const Field surface = root["surface"];
  surface.expectKeys(
      {"initial_sa_um", "variation_rel", "variation_length_mm", "cell_size_mm", "autocorrelation_length_um"});
  c.surface.initial_sa_um = surface["initial_sa_um"].number();
  c.surface.variation_rel = surface["variation_rel"].number();
  c.surface.variation_length_mm = surface["variation_length_mm"].number();
  c.surface.cell_size_mm = surface["cell_size_mm"].number();
  c.surface.autocorrelation_length_um = surface["autocorrelation_length_um"].number();
  withSource(source, [&] { validateSurfaceConfig(c.surface); });

  const Field sensor = root["sensor"];
  sensor.expectKeys(
      {"sampling_interval_um", "points_per_side", "noise_sigma_nm", "repeatability_rel", "tilt_sigma_mrad"});
  c.sensor.sampling_interval_um = sensor["sampling_interval_um"].number();
  c.sensor.points_per_side = sensor["points_per_side"].integer(8, 4096);
  c.sensor.noise_sigma_nm = sensor["noise_sigma_nm"].number();
  c.sensor.repeatability_rel = sensor["repeatability_rel"].number();
  c.sensor.tilt_sigma_mrad = sensor["tilt_sigma_mrad"].number();
  withSource(source, [&] { validateSensorConfig(c.sensor); });

  const Field af = root["af"];
  af.expectKeys({"footprint_radius_mm", "sliding_radius_mm", "limits", "grades"});
  AfConfig& a = c.process.af;
  a.footprint_radius_mm = af["footprint_radius_mm"].number();
  a.sliding_radius_mm = af["sliding_radius_mm"].number();
  const Field af_limits = af["limits"];
  af_limits.expectKeys({"spindle_speed_rpm", "feed_mm_s", "contact_force_n", "passes"});
  a.spindle_speed_rpm = af_limits["spindle_speed_rpm"].range();
  a.feed_mm_s = af_limits["feed_mm_s"].range();
  a.contact_force_n = af_limits["contact_force_n"].range();
  a.passes = af_limits["passes"].range();
  a.grades.clear();
  for (const auto& [key, g] : af["grades"].entries())
  {
    int grade = 0;
    try
    {
      std::size_t used = 0;
      grade = std::stoi(key, &used);
      if (used != key.size())
        throw std::invalid_argument(key);
    }
    catch (const std::exception&)
    {
      g.fail("a grade is a FEPA P-grade number (e.g. 400), got '" + key + "'");
    }
    g.expectKeys({"preston_k_m2_per_n", "floor_sa_um", "decay_depth_um"});
    AbrasiveGrade& ag = a.grades[grade];
    ag.preston_k_m2_per_n = g["preston_k_m2_per_n"].number();
    ag.floor_sa_um = g["floor_sa_um"].number();
    ag.decay_depth_um = g["decay_depth_um"].number();
  }

  const Field fp = root["fp"];
  fp.expectKeys({"footprint_radius_mm", "coherent_length_mm", "standoff_decay_mm", "slurry", "limits", "slurries"});
  FpConfig& f = c.process.fp;
  f.footprint_radius_mm = fp["footprint_radius_mm"].number();
  f.coherent_length_mm = fp["coherent_length_mm"].number();
  f.standoff_decay_mm = fp["standoff_decay_mm"].number();
  f.slurry = fp["slurry"].text();
  const Field fp_limits = fp["limits"];
  fp_limits.expectKeys({"pressure_bar", "standoff_mm", "dwell_s", "passes"});
  f.pressure_bar = fp_limits["pressure_bar"].range();
  f.standoff_mm = fp_limits["standoff_mm"].range();
  f.dwell_s = fp_limits["dwell_s"].range();
  f.passes = fp_limits["passes"].range();
  f.slurries.clear();
  for (const auto& [name, s] : fp["slurries"].entries())
  {
    s.expectKeys({"removal_rate_um_per_s_bar", "floor_sa_um", "decay_depth_um"});
    Slurry& sl = f.slurries[name];
    sl.removal_rate_um_per_s_bar = s["removal_rate_um_per_s_bar"].number();
    sl.floor_sa_um = s["floor_sa_um"].number();
    sl.decay_depth_um = s["decay_depth_um"].number();
  }
  withSource(source, [&] { validateProcessModelConfig(c.process); });

  const double smallest_radius = std::min(a.footprint_radius_mm, f.footprint_radius_mm);
  if (c.surface.cell_size_mm > 0.5 * smallest_radius)
    surface["cell_size_mm"].fail("must be at most half the smaller footprint radius (" + num(0.5 * smallest_radius) +
                                 " mm), got " + num(c.surface.cell_size_mm));
  return c;
}

QaModelConfig loadQaModelConfig(const std::string& path)
{
  return parseQaModelConfig(readFile(path), path);
}

// ------------------------------------------------------------------------------------------------
// thresholds.yaml
// ------------------------------------------------------------------------------------------------

void validateZoneBands(const ZoneBands& bands, const std::string& zone)
{
  const std::string problem = bandsProblem(bands);
  if (!problem.empty())
    throw std::invalid_argument("zone '" + zone + "': " + problem);
}

Thresholds parseThresholds(const std::string& yaml_text, const std::string& source)
{
  const Field root(parseYaml(yaml_text, source), "", source);
  root.expectKeys({"parts"});
  Thresholds t;
  const auto parts = root["parts"].entries();
  if (parts.empty())
    root["parts"].fail("at least one part needed");
  for (const auto& [name, part] : parts)
  {
    part.expectKeys({"material", "size_m", "grid", "zones"});
    PartThresholds spec;
    PartGeometry& g = spec.geometry;
    g.name = name;
    g.material = part["material"].text();
    const auto size = part["size_m"].numbers(2);
    g.size_x_m = size[0];
    g.size_y_m = size[1];
    const Field grid = part["grid"];
    grid.expectKeys({"rows", "cols"});
    g.grid_rows = grid["rows"].integer(1, 1000);
    g.grid_cols = grid["cols"].integer(1, 1000);
    for (const Field& zone : part["zones"].items())
    {
      zone.expectKeys({"name", "rect_m", "target_sa_um", "warn_sa_um", "fail_sa_um"});
      ZoneRect rect;
      rect.name = zone["name"].text();
      const auto r = zone["rect_m"].numbers(4);
      rect.x0_m = r[0];
      rect.y0_m = r[1];
      rect.x1_m = r[2];
      rect.y1_m = r[3];
      ZoneBands b;
      b.target_sa_um = zone["target_sa_um"].number();
      b.warn_sa_um = zone["warn_sa_um"].number();
      b.fail_sa_um = zone["fail_sa_um"].number();
      const std::string problem = bandsProblem(b);
      if (!problem.empty())
        throw std::invalid_argument(source + ": parts." + name + ".zones." + rect.name + "." + problem);
      if (spec.bands.count(rect.name))
        throw std::invalid_argument(source + ": parts." + name + ".zones." + rect.name + ": zone defined twice");
      spec.bands[rect.name] = b;
      g.zones.push_back(rect);
    }
    withSource(source, [&] { validatePartGeometry(g); });
    t.parts[name] = spec;
  }
  return t;
}

Thresholds loadThresholds(const std::string& path)
{
  return parseThresholds(readFile(path), path);
}

const PartThresholds& Thresholds::part(const std::string& name) const
{
  const auto it = parts.find(name);
  if (it == parts.end())
  {
    std::string known;
    for (const auto& p : parts)
      known += (known.empty() ? "" : ", ") + p.first;
    throw std::invalid_argument("part '" + name + "': not in the thresholds (" + known + ")");
  }
  return it->second;
}

// ------------------------------------------------------------------------------------------------
// Verdicts
// ------------------------------------------------------------------------------------------------

std::vector<Verdict> judgePatches(const QaMeasurement& measurement, const PartThresholds& part)
{
  std::vector<Verdict> verdicts;
  verdicts.reserve(measurement.patches.size());
  for (const auto& p : measurement.patches)
  {
    const auto z = part.bands.find(p.zone);
    verdicts.push_back(z == part.bands.end() ? Verdict::NoGo : judge(p.sa_um, z->second.target_sa_um, z->second.warn_sa_um));
  }
  return verdicts;
}

Verdict judge(double value_um, double go_max_um, double warn_max_um)
{
  if (value_um <= go_max_um)
    return Verdict::Go;
  if (value_um <= warn_max_um)
    return Verdict::Warn;
  return Verdict::NoGo;  // above, or NaN
}

Verdict worse(Verdict a, Verdict b)
{
  return verdictRank(a) >= verdictRank(b) ? a : b;
}

Verdict judgeZone(double mean_sa_um, double max_sa_um, const ZoneBands& bands)
{
  return worse(judge(mean_sa_um, bands.target_sa_um, bands.warn_sa_um),
               judge(max_sa_um, bands.warn_sa_um, bands.fail_sa_um));
}

std::vector<ZoneVerdict> judgeMeasurement(const QaMeasurement& measurement, const PartThresholds& part)
{
  struct Acc
  {
    double sum = 0.0, max = -std::numeric_limits<double>::infinity();
    int n = 0;
  };
  std::map<std::string, Acc> acc;
  for (const auto& z : part.geometry.zones)
  {
    if (!part.bands.count(z.name))
      throw std::invalid_argument("part '" + part.geometry.name + "': zone '" + z.name + "' has no bands");
    acc[z.name];
  }
  for (const QaPatchResult& p : measurement.patches)
  {
    const std::string at = "patch (" + std::to_string(p.row) + ", " + std::to_string(p.col) + ")";
    if (p.zone.empty())
      throw std::invalid_argument(at + " at (" + num(p.x_m) + ", " + num(p.y_m) + ") m is in no zone of part '" +
                                  part.geometry.name + "'");
    const auto it = acc.find(p.zone);
    if (it == acc.end())
      throw std::invalid_argument(at + ": zone '" + p.zone + "' is not a zone of part '" + part.geometry.name + "'");
    if (!std::isfinite(p.sa_um))
      throw std::invalid_argument(at + ": Sa is not finite");
    it->second.sum += p.sa_um;
    it->second.max = std::max(it->second.max, p.sa_um);
    ++it->second.n;
  }
  std::vector<ZoneVerdict> out;
  for (const auto& z : part.geometry.zones)
  {
    const Acc& a = acc.at(z.name);
    ZoneVerdict v;
    v.zone = z.name;
    v.patches = a.n;
    if (a.n == 0)
    {
      v.mean_sa_um = v.max_sa_um = std::numeric_limits<double>::quiet_NaN();
      v.verdict = Verdict::NoGo;
    }
    else
    {
      v.mean_sa_um = a.sum / a.n;
      v.max_sa_um = a.max;
      v.verdict = judgeZone(v.mean_sa_um, v.max_sa_um, part.bands.at(z.name));
    }
    out.push_back(v);
  }
  return out;
}

std::vector<ZoneVerdict> judgeMeasurement(const QaMeasurement& measurement, const Thresholds& thresholds,
                                          const std::string& part)
{
  return judgeMeasurement(measurement, thresholds.part(part));
}

Verdict overallVerdict(const std::vector<ZoneVerdict>& zones)
{
  if (zones.empty())
    return Verdict::NoGo;
  Verdict v = Verdict::Go;
  for (const auto& z : zones)
    v = worse(v, z.verdict);
  return v;
}

PartThresholds withTarget(const PartThresholds& part, double target_sa_um)
{
  if (!std::isfinite(target_sa_um) || target_sa_um <= 0.0 || target_sa_um > 100.0)
    throw std::invalid_argument("target_sa_um: must be in (0, 100], got " + num(target_sa_um));
  PartThresholds out = part;
  for (auto& [zone, b] : out.bands)
  {
    validateZoneBands(b, zone);
    const double ratio = target_sa_um / b.target_sa_um;
    b.target_sa_um = target_sa_um;
    b.warn_sa_um *= ratio;
    b.fail_sa_um *= ratio;
    validateZoneBands(b, zone);
  }
  return out;
}

QaStepSettings parseQaParameters(const ParameterValues& params, const PartGeometry& geometry)
{
  QaStepSettings s;
  s.rows = geometry.grid_rows;
  s.cols = geometry.grid_cols;
  for (const auto& [key, v] : params)
  {
    if (key == "grid_rows" || key == "grid_cols")
    {
      if (!std::isfinite(v) || v != std::floor(v) || v < 1 || v > 1000)
        throw std::invalid_argument("QA parameter '" + key + "' = " + num(v) + ": must be a whole number in 1..1000");
      (key == "grid_rows" ? s.rows : s.cols) = static_cast<int>(v);
    }
    else if (key == "target_sa_um")
    {
      if (!std::isfinite(v) || v <= 0.0 || v > 100.0)
        throw std::invalid_argument("QA parameter 'target_sa_um' = " + num(v) + ": must be in (0, 100] um");
      s.target_sa_um = v;
    }
    else
      throw std::invalid_argument("QA parameter '" + key + "': unknown (grid_rows, grid_cols, target_sa_um)");
  }
  return s;
}

}  // namespace cell_process
