// A joint-space path through waypoints, timed so that no joint exceeds its speed limit.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace cell_sim
{

struct JointWaypoint
{
  std::vector<double> positions;  ///< one per joint: rad (revolute) or m (prismatic)
  double dwell_s = 0.0;           ///< time to stay at the waypoint after reaching it
};

/// Piecewise path from waypoint to waypoint with a smoothstep profile per segment (zero velocity
/// at every waypoint), looping back to the first waypoint at the end. Each segment lasts long
/// enough that every joint stays within speed_fraction of its limit.
class JointPath
{
public:
  /// Throws std::invalid_argument naming the offending waypoint or joint when sizes differ, a
  /// value is not finite, a limit is not positive or speed_fraction is outside (0, 1].
  JointPath(std::vector<std::string> joint_names, std::vector<double> max_velocities,
            std::vector<JointWaypoint> waypoints, double speed_fraction);

  const std::vector<std::string>& jointNames() const { return names_; }
  /// Duration of one loop, seconds.
  double loopDuration() const { return loop_duration_; }
  /// Positions at time t (seconds since the start; the path repeats every loopDuration()).
  std::vector<double> positionsAt(double t) const;

  /// The peak speed of the smoothstep profile relative to the mean speed of a segment.
  static constexpr double kPeakToMeanSpeed = 1.5;

private:
  std::vector<std::string> names_;
  std::vector<JointWaypoint> waypoints_;
  std::vector<double> move_durations_;  ///< segment i: waypoint i -> i+1 (wrapping)
  double loop_duration_ = 0.0;
};

}  // namespace cell_sim
