#include "depth_safety/calibration_check.h"

#include "cell_model/require_range.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace depth_safety
{
namespace
{

using cell_model::requireRange;

constexpr double kPi = 3.14159265358979323846;

void requireField(double value, double lo, double hi, const char* name) { requireRange(value, lo, hi, std::string("calibration/") + name); }

bool validDepth(float d) { return std::isfinite(d) && d > 0.0f; }

double median(std::vector<double> v)
{
  if (v.empty())
    return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The static model as the check reads it: points and normals (optical frame) at any pixel.
class Model
{
public:
  Model(const float* depth, const PinholeIntrinsics& k) : depth_(depth), k_(k) {}

  float at(int u, int v) const
  {
    if (u < 0 || v < 0 || u >= k_.width || v >= k_.height)
      return 0.0f;
    const float d = depth_[static_cast<std::size_t>(v) * k_.width + u];
    return validDepth(d) ? d : 0.0f;
  }

  Eigen::Vector3d point(int u, int v, double z) const { return { (u - k_.cx) * z / k_.fx, (v - k_.cy) * z / k_.fy, z }; }

  // The surface at a pixel: its point and its normal from the neighbours kNormalPx away, only
  // where the surface is smooth there (a depth edge has no normal to speak of).
  bool surface(int u, int v, Eigen::Vector3d& q, Eigen::Vector3d& n) const
  {
    const float z = at(u, v);
    const float l = at(u - kNormalPx, v), r = at(u + kNormalPx, v), t = at(u, v - kNormalPx), b = at(u, v + kNormalPx);
    if (z <= 0.0f || l <= 0.0f || r <= 0.0f || t <= 0.0f || b <= 0.0f)
      return false;
    // Planar within a few mm per metre of depth: the centre lies on the line of its neighbours.
    const float tolerance = 0.01f * z;
    if (std::abs(2.0f * z - l - r) > tolerance || std::abs(2.0f * z - t - b) > tolerance)
      return false;
    q = point(u, v, z);
    const Eigen::Vector3d du = point(u + kNormalPx, v, r) - point(u - kNormalPx, v, l);
    const Eigen::Vector3d dv = point(u, v + kNormalPx, b) - point(u, v - kNormalPx, t);
    n = du.cross(dv);
    const double norm = n.norm();
    if (!(norm > 1e-12))
      return false;
    n /= norm;
    if (n.dot(q) > 0.0)
      n = -n;  // towards the camera
    // Grazing surfaces have unreliable normals and depth noise: keep those seen at up to ~80 deg.
    return -n.dot(q) / q.norm() > 0.17;
  }

  bool project(const Eigen::Vector3d& p, int& u, int& v) const
  {
    if (!(p.z() > 0.0))
      return false;
    u = static_cast<int>(std::lround(k_.fx * p.x() / p.z() + k_.cx));
    v = static_cast<int>(std::lround(k_.fy * p.y() / p.z() + k_.cy));
    return u >= 0 && v >= 0 && u < k_.width && v < k_.height;
  }

private:
  static constexpr int kNormalPx = 2;
  const float* depth_;
  PinholeIntrinsics k_;
};

struct Pair
{
  double residual;
  Eigen::Vector3d p, q, n;
};

// Point-to-plane pairs of the live points moved by T, by projection into the model.
void associate(const Model& model, const std::vector<Eigen::Vector3d>& live, const Eigen::Isometry3d& T, double gate,
               std::vector<Pair>& pairs)
{
  pairs.clear();
  for (const Eigen::Vector3d& p0 : live)
  {
    const Eigen::Vector3d p = T * p0;
    int u = 0, v = 0;
    Eigen::Vector3d q, n;
    if (!model.project(p, u, v) || !model.surface(u, v, q, n))
      continue;
    const double r = n.dot(p - q);
    if (std::abs(r) < gate && (p - q).norm() < 2.0 * gate)
      pairs.push_back({ r, p, q, n });
  }
}

double medianAbsResidual(const std::vector<Pair>& pairs)
{
  std::vector<double> r;
  r.reserve(pairs.size());
  for (const Pair& p : pairs)
    r.push_back(std::abs(p.residual));
  return median(r);
}

}  // namespace

void CalibrationConfig::validate() const
{
  requireField(period_s, 0.01, 600.0, "period_s");
  requireField(pixel_step, 1, 64, "pixel_step");
  requireField(max_range_m, 0.3, 20.0, "max_range_m");
  requireField(foreground_m, 0.01, 2.0, "foreground_m");
  requireField(robot_margin_m, 0.0, 1.0, "robot_margin_m");
  requireField(association_m, 0.01, 1.0, "association_m");
  requireField(final_association_m, 0.005, association_m, "final_association_m");
  requireField(iterations, 1, 100, "iterations");
  requireField(static_cast<double>(min_points), 10, 1e6, "min_points");
  requireField(max_translation_mm, 0.5, 1000.0, "max_translation_mm");
  requireField(max_rotation_deg, 0.01, 90.0, "max_rotation_deg");
  requireField(max_residual_mm, 0.5, 1000.0, "max_residual_mm");
  requireField(confirm_checks, 1, 100, "confirm_checks");
}

CalibrationResult checkCalibration(const float* live_m, std::size_t live_step, const float* model_m, const float* robot_m,
                                   const PinholeIntrinsics& k, const CalibrationConfig& config)
{
  CalibrationResult result;
  const Model model(model_m, k);
  // The live static-scene points: where the model shows the static cell, the robot is not in
  // front of (or just behind) it, and the live depth is not in front of it by foreground_m.
  std::vector<Eigen::Vector3d> live;
  const int step = config.pixel_step;
  for (int v = step / 2; v < k.height; v += step)
  {
    const float* row = reinterpret_cast<const float*>(reinterpret_cast<const std::uint8_t*>(live_m) + v * live_step);
    for (int u = step / 2; u < k.width; u += step)
    {
      const float m = model.at(u, v);
      if (m <= 0.0f || m > config.max_range_m)
        continue;
      if (robot_m)
      {
        const float r = robot_m[static_cast<std::size_t>(v) * k.width + u];
        if (validDepth(r) && r < m + config.robot_margin_m)
          continue;
      }
      ++result.candidates;
      const float d = row[u];
      if (!validDepth(d) || d < m - config.foreground_m || d > config.max_range_m + config.association_m)
        continue;
      live.push_back(model.point(u, v, d));
    }
  }

  std::vector<Pair> pairs;
  associate(model, live, Eigen::Isometry3d::Identity(), config.association_m, pairs);
  result.residual_mm = 1000.0 * medianAbsResidual(pairs);
  if (pairs.size() < config.min_points)
  {
    result.points = pairs.size();
    result.reason = "undecided: " + std::to_string(pairs.size()) + " static-scene points seen (" +
                    std::to_string(config.min_points) + " needed)";
    return result;
  }

  // Gauss-Newton on the pose, Tukey weights, the gate shrinking pass by pass.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int it = 0; it < config.iterations; ++it)
  {
    const double f = config.iterations > 1 ? static_cast<double>(it) / (config.iterations - 1) : 1.0;
    const double gate = config.association_m * std::pow(config.final_association_m / config.association_m, f);
    associate(model, live, T, gate, pairs);
    if (pairs.size() < config.min_points)
      break;
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (const Pair& pr : pairs)
    {
      const double x = pr.residual / gate;
      const double w = (1.0 - x * x) * (1.0 - x * x);
      Eigen::Matrix<double, 6, 1> J;
      J.head<3>() = pr.p.cross(pr.n);
      J.tail<3>() = pr.n;
      H.noalias() += w * J * J.transpose();
      g.noalias() += w * J * pr.residual;
    }
    // Damping keeps a direction the view does not constrain (a camera seeing one plane) at zero.
    H += 1e-6 * H.trace() * Eigen::Matrix<double, 6, 6>::Identity();
    const Eigen::Matrix<double, 6, 1> delta = -H.ldlt().solve(g);
    if (!delta.allFinite())
      break;
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    const double angle = delta.head<3>().norm();
    if (angle > 1e-12)
      D.linear() = Eigen::AngleAxisd(angle, delta.head<3>() / angle).toRotationMatrix();
    D.translation() = delta.tail<3>();
    T = D * T;
    if (delta.tail<3>().norm() < 1e-5 && angle < 1e-6)
      break;
  }
  associate(model, live, T, config.final_association_m, pairs);
  result.points = pairs.size();
  result.decided = pairs.size() >= config.min_points;
  if (!result.decided)
  {
    result.reason = "undecided: " + std::to_string(pairs.size()) + " static-scene points after alignment (" +
                    std::to_string(config.min_points) + " needed)";
    return result;
  }
  result.aligned_residual_mm = 1000.0 * medianAbsResidual(pairs);
  result.correction = T;
  result.translation_mm = 1000.0 * T.translation().norm();
  result.rotation_deg = Eigen::AngleAxisd(T.linear()).angle() * 180.0 / kPi;
  std::vector<std::string> over;
  if (result.translation_mm > config.max_translation_mm)
    over.push_back("moved " + std::to_string(static_cast<int>(std::lround(result.translation_mm))) + " mm (limit " +
                   std::to_string(static_cast<int>(std::lround(config.max_translation_mm))) + ")");
  if (result.rotation_deg > config.max_rotation_deg)
  {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "turned %.2f deg (limit %.2f)", result.rotation_deg, config.max_rotation_deg);
    over.push_back(buf);
  }
  if (result.residual_mm > config.max_residual_mm)
    over.push_back("static scene residual " + std::to_string(static_cast<int>(std::lround(result.residual_mm))) + " mm (limit " +
                   std::to_string(static_cast<int>(std::lround(config.max_residual_mm))) + ")");
  result.ok = over.empty();
  for (std::size_t i = 0; i < over.size(); ++i)
    result.reason += (i ? ", " : "") + over[i];
  return result;
}

std::string describe(const CalibrationResult& r)
{
  char buf[192];
  if (!r.decided)
    return r.reason;
  std::snprintf(buf, sizeof(buf), "camera off by %.1f mm, %.2f deg (static scene residual %.1f mm, %.1f mm aligned, over %zu points)",
                r.translation_mm, r.rotation_deg, r.residual_mm, r.aligned_residual_mm, r.points);
  return buf;
}

CalibrationMonitor::CalibrationMonitor(const CalibrationConfig& config) : config_(config) { config_.validate(); }

bool calibrationDue(const CalibrationConfig& config, double last_s, double stamp_s)
{
  return config.enabled && (stamp_s < last_s - 1.0 || stamp_s >= last_s + config.period_s);
}

bool CalibrationMonitor::due(double stamp_s) const { return calibrationDue(config_, last_check_s_, stamp_s); }

void CalibrationMonitor::onResult(double stamp_s, const CalibrationResult& result)
{
  last_check_s_ = stamp_s;
  ++checks_;
  has_result_ = true;
  last_ = result;
  if (!result.decided)
    return;
  if (result.ok)
    failing_ = 0;
  else
  {
    ++failing_;
    last_failing_ = result;
  }
}

std::string CalibrationMonitor::reason() const
{
  if (!faulted())
    return "";
  return "calibration check: " + last_failing_.reason + "; " + describe(last_failing_);
}

}  // namespace depth_safety
