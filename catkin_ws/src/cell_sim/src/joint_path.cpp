#include "cell_sim/joint_path.h"

#include <algorithm>
#include <cmath>

namespace cell_sim
{

JointPath::JointPath(std::vector<std::string> joint_names, std::vector<double> max_velocities,
                     std::vector<JointWaypoint> waypoints, double speed_fraction)
  : names_(std::move(joint_names)), waypoints_(std::move(waypoints))
{
  if (!(speed_fraction > 0.0 && speed_fraction <= 1.0))
    throw std::invalid_argument("speed_fraction must be in (0, 1], got " + std::to_string(speed_fraction));
  if (max_velocities.size() != names_.size())
    throw std::invalid_argument("one maximum velocity per joint is needed");
  for (std::size_t j = 0; j < names_.size(); ++j)
    if (!(max_velocities[j] > 0.0) || !std::isfinite(max_velocities[j]))
      throw std::invalid_argument("joint '" + names_[j] + "' has no positive speed limit");
  if (waypoints_.empty())
    throw std::invalid_argument("the path needs at least one waypoint");
  for (std::size_t w = 0; w < waypoints_.size(); ++w)
  {
    const auto& wp = waypoints_[w];
    if (wp.positions.size() != names_.size())
      throw std::invalid_argument("waypoint " + std::to_string(w) + " has " + std::to_string(wp.positions.size()) +
                                  " positions for " + std::to_string(names_.size()) + " joints");
    for (double q : wp.positions)
      if (!std::isfinite(q))
        throw std::invalid_argument("waypoint " + std::to_string(w) + " has a non-finite position");
    if (!(wp.dwell_s >= 0.0) || !std::isfinite(wp.dwell_s))
      throw std::invalid_argument("waypoint " + std::to_string(w) + " has a negative dwell");
  }
  for (std::size_t w = 0; w < waypoints_.size(); ++w)
  {
    const auto& a = waypoints_[w].positions;
    const auto& b = waypoints_[(w + 1) % waypoints_.size()].positions;
    double duration = 0.0;
    for (std::size_t j = 0; j < names_.size(); ++j)
      duration = std::max(duration, kPeakToMeanSpeed * std::abs(b[j] - a[j]) / (max_velocities[j] * speed_fraction));
    move_durations_.push_back(duration);
    loop_duration_ += waypoints_[w].dwell_s + duration;
  }
}

std::vector<double> JointPath::positionsAt(double t) const
{
  if (loop_duration_ <= 0.0)
    return waypoints_.front().positions;
  t = std::fmod(std::max(0.0, t), loop_duration_);
  for (std::size_t w = 0; w < waypoints_.size(); ++w)
  {
    const auto& a = waypoints_[w].positions;
    if (t < waypoints_[w].dwell_s)
      return a;
    t -= waypoints_[w].dwell_s;
    if (t < move_durations_[w])
    {
      const auto& b = waypoints_[(w + 1) % waypoints_.size()].positions;
      const double u = t / move_durations_[w];
      const double s = u * u * (3.0 - 2.0 * u);  // smoothstep: zero speed at both ends
      std::vector<double> q(a.size());
      for (std::size_t j = 0; j < a.size(); ++j)
        q[j] = a[j] + s * (b[j] - a[j]);
      return q;
    }
    t -= move_durations_[w];
  }
  return waypoints_.front().positions;
}

}  // namespace cell_sim
