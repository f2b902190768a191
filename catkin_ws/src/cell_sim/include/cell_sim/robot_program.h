// A robot task program as a fixed geometric path through waypoints, parameterised by the TCP's
// arc length, so that any speed profile (override, limits, stops) keeps the same path.
#pragma once

#include <Eigen/Geometry>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cell_model/cell_model.h"

namespace cell_sim
{

/// The robot's axes as the controller drives them, in this order (m for the track, rad otherwise).
const std::vector<std::string>& robotAxisNames();

struct ProgramWaypoint
{
  enum class Motion
  {
    Joint,   ///< straight line in joint space (MoveAbsJ / MoveJ)
    Linear,  ///< straight TCP line with interpolated orientation (MoveL); needs inverse kinematics
  };
  Motion motion = Motion::Joint;
  /// Either the 7 axis positions (robotAxisNames order) ...
  std::vector<double> axes;
  /// ... or, when `axes` is empty, a TCP pose in the cell frame with the track position.
  Eigen::Isometry3d tcp_in_cell = Eigen::Isometry3d::Identity();
  double track_m = 0.0;
  /// Nominal TCP speed of the move that ends at this waypoint, mm/s (ignored for the first one).
  double tcp_speed_mm_s = 100.0;
  /// The RAPID zone of the move that ends here, m. Unset: the path runs through the waypoint at
  /// speed (scenario programs). 0 (fine): a stop point, the TCP comes to rest on it. > 0: a
  /// corner between two straight TCP lines is blended within this radius (at most half of either
  /// line); elsewhere (a joint move) the path runs through the waypoint. The last waypoint of a
  /// program with a zone is always a stop.
  std::optional<double> zone_m;
};

/// A point on the program's path.
struct PathPoint
{
  std::size_t segment = 0;  ///< segment i runs from waypoint i to waypoint i+1 (wrapping when looping)
  double fraction = 0.0;    ///< 0..1 of the segment's arc length
  std::vector<double> axes; ///< robotAxisNames order
  Eigen::Vector3d tcp = Eigen::Vector3d::Zero();  ///< TCP position in `cell`, m
  double distance_m = 0.0;  ///< arc length from the program start (this loop), m
};

/// Thrown when a program cannot be built: the message names the waypoint and the reason.
class ProgramError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

class RobotProgram
{
public:
  /// `mount_link` is the frame tools attach to (tool_mount); `mount_T_tcp` places the TCP of the
  /// mounted tool in it (identity without a tool). Waypoints' joint values are checked against
  /// the URDF limits; segment speeds are capped so that no axis exceeds its URDF speed limit.
  RobotProgram(const cell_model::CellModel& model, const std::string& mount_link,
               const Eigen::Isometry3d& mount_T_tcp, std::vector<ProgramWaypoint> waypoints, bool loop);

  bool loops() const { return loop_; }
  std::size_t segmentCount() const { return segments_.size(); }
  /// TCP arc length of a segment, m (at least kMinSegmentLength so that pure reorientations take time).
  double segmentLength(std::size_t segment) const { return segments_.at(segment).length_m; }
  /// Nominal TCP speed of a segment after capping to the axis speed limits, mm/s.
  double segmentSpeed(std::size_t segment) const { return segments_.at(segment).speed_mm_s; }
  /// The 7 axis positions of each waypoint of the path (after inverse kinematics for Cartesian
  /// ones); a blended corner is two: where its blend starts and where it ends.
  const std::vector<std::vector<double>>& waypointAxes() const { return waypoint_axes_; }
  /// Whether segment `segment` ends in a stop point (a fine waypoint, or the end of a program
  /// with zones).
  bool stopsAtEnd(std::size_t segment) const { return stop_at_end_.at(segment); }
  /// Whether a segment is a blended corner.
  bool isBlend(std::size_t segment) const { return segments_.at(segment).blend; }
  /// Path length from `from` to the next stop point ahead, m (one `from` stands on counts as
  /// passed); +inf when none lies ahead.
  double distanceToStop(const PathPoint& from) const;

  PathPoint at(std::size_t segment, double fraction) const;
  PathPoint start() const { return at(0, 0.0); }
  /// Moves `distance_m` (>= 0) further along the path. At the end of a non-looping program the
  /// point stays at the last waypoint and `*ended` is set.
  PathPoint advance(const PathPoint& from, double distance_m, bool* ended = nullptr) const;
  /// TCP position (cell frame) at the given axes.
  Eigen::Vector3d tcpPosition(const std::vector<double>& axes) const;

  static constexpr double kMinSegmentLength = 0.010;  ///< m
  static constexpr int kSamplesPerSegment = 256;
  static constexpr double kMinBlendRadius = 1e-4;  ///< m: a smaller zone passes through its corner
  static constexpr double kStopReached_m = 1e-7;   ///< a stop this close counts as reached

private:
  struct Segment
  {
    std::vector<std::vector<double>> axes;  ///< samples along the segment (kSamplesPerSegment + 1)
    std::vector<double> arc;                ///< cumulative TCP arc length of each sample, m
    double length_m = 0.0;
    double speed_mm_s = 0.0;
    double start_distance_m = 0.0;
    bool blend = false;
  };

  Eigen::Isometry3d tcpPose(const std::vector<double>& axes) const;
  std::vector<double> inverseKinematics(const Eigen::Isometry3d& tcp_in_cell, double track_m,
                                        const std::vector<double>& seed, const std::string& what) const;
  void checkLimits(const std::vector<double>& axes, const std::string& what) const;

  cell_model::CellModel model_;
  KDL::Chain cell_to_mount_;
  KDL::Chain base_to_mount_;
  std::string mount_link_;
  Eigen::Isometry3d mount_T_tcp_;
  bool loop_;
  std::vector<std::vector<double>> waypoint_axes_;
  std::vector<Segment> segments_;
  std::vector<bool> stop_at_end_;
  std::vector<double> lower_, upper_, max_speed_;
};

}  // namespace cell_sim
