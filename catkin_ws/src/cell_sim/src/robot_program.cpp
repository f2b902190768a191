#include "cell_sim/robot_program.h"

#include "cell_model/conversions.h"

#include <algorithm>
#include <cmath>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>

namespace cell_sim
{
namespace
{

std::string waypointName(std::size_t i) { return "waypoint " + std::to_string(i); }

}  // namespace

const std::vector<std::string>& robotAxisNames()
{
  static const std::vector<std::string> names{ "track_joint", "joint_1", "joint_2", "joint_3",
                                               "joint_4",     "joint_5", "joint_6" };
  return names;
}

RobotProgram::RobotProgram(const cell_model::CellModel& model, const std::string& mount_link,
                           const Eigen::Isometry3d& mount_T_tcp, std::vector<ProgramWaypoint> waypoints, bool loop)
  : model_(model), mount_link_(mount_link), mount_T_tcp_(mount_T_tcp), loop_(loop)
{
  cell_to_mount_ = model_.chain(model_.rootLink(), mount_link_);
  base_to_mount_ = model_.chain("base_link", mount_link_);
  if (cell_to_mount_.getNrOfJoints() != robotAxisNames().size())
    throw ProgramError("the chain from '" + model_.rootLink() + "' to '" + mount_link_ + "' has " +
                       std::to_string(cell_to_mount_.getNrOfJoints()) + " joints, expected the 7 robot axes");
  for (const auto& name : robotAxisNames())
  {
    const auto& joint = model_.joint(name);
    lower_.push_back(joint.lower);
    upper_.push_back(joint.upper);
    max_speed_.push_back(joint.max_velocity);
  }
  if (waypoints.size() < 2)
    throw ProgramError("a program needs at least two waypoints");

  std::vector<double> seed(robotAxisNames().size(), 0.0);
  std::vector<std::vector<double>> given_axes;
  std::vector<Eigen::Isometry3d> given_poses;
  for (std::size_t i = 0; i < waypoints.size(); ++i)
  {
    const auto& wp = waypoints[i];
    if (i > 0 && !(wp.tcp_speed_mm_s > 0.0 && std::isfinite(wp.tcp_speed_mm_s)))
      throw ProgramError(waypointName(i) + ": tcp_speed_mm_s must be positive");
    if (wp.zone_m && !(*wp.zone_m >= 0.0 && *wp.zone_m <= 1.0))
      throw ProgramError(waypointName(i) + ": zone_m must be in [0, 1] m");
    std::vector<double> axes = wp.axes;
    if (axes.empty())
      axes = inverseKinematics(wp.tcp_in_cell, wp.track_m, seed, waypointName(i));
    if (axes.size() != robotAxisNames().size())
      throw ProgramError(waypointName(i) + ": needs 7 axis values (track_joint, joint_1..joint_6)");
    checkLimits(axes, waypointName(i));
    given_axes.push_back(axes);
    given_poses.push_back(tcpPose(axes));
    seed = axes;
  }

  // Blended corners: a corner between two straight lines with a zone becomes the end of the
  // first line r before it, a blend (a quadratic Bezier curve with the corner as its control
  // point, tangent to both lines) and the second line from r after it; r is the zone, at most
  // half of either line, so that neighbouring blends never overlap.
  struct PathWaypoint
  {
    ProgramWaypoint wp;
    std::vector<double> axes;
    std::optional<Eigen::Vector3d> control;  // set: the segment ending here is a blend
    std::size_t source;
  };
  std::vector<PathWaypoint> path;
  for (std::size_t j = 0; j < waypoints.size(); ++j)
  {
    const ProgramWaypoint& wp = waypoints[j];
    double r = 0.0;
    if (j > 0 && j + 1 < waypoints.size() && wp.zone_m && *wp.zone_m > 0.0 && wp.motion == ProgramWaypoint::Motion::Linear &&
        waypoints[j + 1].motion == ProgramWaypoint::Motion::Linear)
    {
      const double la = (given_poses[j].translation() - given_poses[j - 1].translation()).norm();
      const double lb = (given_poses[j + 1].translation() - given_poses[j].translation()).norm();
      r = std::min({ *wp.zone_m, 0.5 * la, 0.5 * lb });
      if (r >= kMinBlendRadius)
      {
        auto along = [&](std::size_t from, std::size_t to, double f) {
          const Eigen::Quaterniond qa(given_poses[from].linear()), qb(given_poses[to].linear());
          Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
          pose.translation() = given_poses[from].translation() + f * (given_poses[to].translation() - given_poses[from].translation());
          pose.linear() = qa.slerp(f, qb).toRotationMatrix();
          const double track = given_axes[from][0] + f * (given_axes[to][0] - given_axes[from][0]);
          return inverseKinematics(pose, track, given_axes[from], "the blend at " + waypointName(j));
        };
        PathWaypoint in{ wp, along(j - 1, j, 1.0 - r / la), std::nullopt, j };
        in.wp.zone_m.reset();
        PathWaypoint out{ wp, along(j, j + 1, r / lb), given_poses[j].translation(), j };
        out.wp.zone_m.reset();
        out.wp.tcp_speed_mm_s = std::min(wp.tcp_speed_mm_s, waypoints[j + 1].tcp_speed_mm_s);
        checkLimits(in.axes, "the blend at " + waypointName(j));
        checkLimits(out.axes, "the blend at " + waypointName(j));
        path.push_back(std::move(in));
        path.push_back(std::move(out));
        continue;
      }
    }
    path.push_back({ wp, given_axes[j], std::nullopt, j });
  }
  for (const auto& p : path)
    waypoint_axes_.push_back(p.axes);

  const std::size_t count = loop_ ? path.size() : path.size() - 1;
  double distance = 0.0;
  for (std::size_t i = 0; i < count; ++i)
  {
    const std::size_t j = (i + 1) % path.size();
    const auto& a = waypoint_axes_[i];
    const auto& b = waypoint_axes_[j];
    const std::string what = "the move to " + waypointName(path[j].source);
    Segment seg;
    seg.start_distance_m = distance;
    seg.blend = path[j].control.has_value();
    const Eigen::Isometry3d pose_a = tcpPose(a), pose_b = tcpPose(b);
    const Eigen::Quaterniond qa(pose_a.linear()), qb(pose_b.linear());
    for (int k = 0; k <= kSamplesPerSegment; ++k)
    {
      const double s = static_cast<double>(k) / kSamplesPerSegment;
      std::vector<double> q(a.size());
      if (path[j].wp.motion == ProgramWaypoint::Motion::Joint || k == 0 || k == kSamplesPerSegment)
      {
        for (std::size_t n = 0; n < q.size(); ++n)
          q[n] = a[n] + s * (b[n] - a[n]);
      }
      else
      {
        Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
        if (seg.blend)
          target.translation() = (1.0 - s) * (1.0 - s) * pose_a.translation() + 2.0 * (1.0 - s) * s * *path[j].control +
                                 s * s * pose_b.translation();
        else
          target.translation() = pose_a.translation() + s * (pose_b.translation() - pose_a.translation());
        target.linear() = qa.slerp(s, qb).toRotationMatrix();
        q = inverseKinematics(target, a[0] + s * (b[0] - a[0]), seg.axes.back(), what);
        for (std::size_t n = 1; n < q.size(); ++n)
          if (std::abs(q[n] - seg.axes.back()[n]) > 0.2)
            throw ProgramError(what + ": the straight TCP line passes a singularity or a configuration change");
        checkLimits(q, what);
      }
      seg.axes.push_back(q);
    }
    // Arc length of the TCP along the samples.
    Eigen::Vector3d previous = tcpPosition(seg.axes.front());
    seg.arc.push_back(0.0);
    for (int k = 1; k <= kSamplesPerSegment; ++k)
    {
      const Eigen::Vector3d p = tcpPosition(seg.axes[k]);
      seg.arc.push_back(seg.arc.back() + (p - previous).norm());
      previous = p;
    }
    if (seg.arc.back() < kMinSegmentLength && !seg.blend)  // a reorientation: give it a nominal length
      for (int k = 0; k <= kSamplesPerSegment; ++k)
        seg.arc[k] = kMinSegmentLength * k / kSamplesPerSegment;
    seg.length_m = seg.arc.back();
    // Cap the speed so that no axis exceeds its limit anywhere along the segment.
    double speed_m_s = path[j].wp.tcp_speed_mm_s / 1000.0;
    for (int k = 1; k <= kSamplesPerSegment; ++k)
    {
      const double ds = seg.arc[k] - seg.arc[k - 1];
      for (std::size_t n = 0; n < a.size(); ++n)
      {
        const double dq = std::abs(seg.axes[k][n] - seg.axes[k - 1][n]);
        if (dq > 1e-12)
          speed_m_s = std::min(speed_m_s, max_speed_[n] * ds / dq);
      }
    }
    seg.speed_mm_s = speed_m_s * 1000.0;
    distance += seg.length_m;
    segments_.push_back(std::move(seg));
    // A fine waypoint is a stop point; so is the end of a program with zones.
    const auto& zone = path[j].wp.zone_m;
    stop_at_end_.push_back(zone && (*zone <= 0.0 || (!loop_ && j + 1 == path.size())));
  }
}

double RobotProgram::distanceToStop(const PathPoint& from) const
{
  std::size_t segment = std::min(from.segment, segments_.size() - 1);
  double remaining = (1.0 - std::clamp(from.fraction, 0.0, 1.0)) * segments_[segment].length_m;
  double ahead = 0.0;
  for (std::size_t k = 0; k <= segments_.size(); ++k)
  {
    if (stop_at_end_[segment] && !(k == 0 && remaining < kStopReached_m))
      return ahead + remaining;
    ahead += remaining;
    if (++segment == segments_.size())
    {
      if (!loop_)
        return std::numeric_limits<double>::infinity();
      segment = 0;
    }
    remaining = segments_[segment].length_m;
  }
  return std::numeric_limits<double>::infinity();
}

void RobotProgram::checkLimits(const std::vector<double>& axes, const std::string& what) const
{
  for (std::size_t n = 0; n < axes.size(); ++n)
    if (!std::isfinite(axes[n]) || axes[n] < lower_[n] - 1e-9 || axes[n] > upper_[n] + 1e-9)
      throw ProgramError(what + ": " + robotAxisNames()[n] + " = " + std::to_string(axes[n]) + " is outside [" +
                         std::to_string(lower_[n]) + ", " + std::to_string(upper_[n]) + "]");
}

Eigen::Isometry3d RobotProgram::tcpPose(const std::vector<double>& axes) const
{
  KDL::ChainFkSolverPos_recursive fk(cell_to_mount_);
  KDL::JntArray q(static_cast<unsigned int>(axes.size()));
  for (std::size_t n = 0; n < axes.size(); ++n)
    q(static_cast<unsigned int>(n)) = axes[n];
  KDL::Frame mount;
  fk.JntToCart(q, mount);
  return cell_model::fromKdl(mount) * mount_T_tcp_;
}

Eigen::Vector3d RobotProgram::tcpPosition(const std::vector<double>& axes) const
{
  return tcpPose(axes).translation();
}

std::vector<double> RobotProgram::inverseKinematics(const Eigen::Isometry3d& tcp_in_cell, double track_m,
                                                    const std::vector<double>& seed, const std::string& what) const
{
  // The base frame in the cell for this track position: the chain cell -> base_link with the
  // track at track_m (everything below base_link is at zero, it does not matter for that frame).
  KDL::Chain cell_to_base = model_.chain(model_.rootLink(), "base_link");
  KDL::ChainFkSolverPos_recursive fk(cell_to_base);
  KDL::JntArray qt(cell_to_base.getNrOfJoints());
  if (qt.rows() > 0)
    qt(0) = track_m;
  KDL::Frame cell_T_base;
  fk.JntToCart(qt, cell_T_base);
  const Eigen::Isometry3d base_T_mount = cell_model::fromKdl(cell_T_base).inverse() * tcp_in_cell * mount_T_tcp_.inverse();

  KDL::ChainIkSolverPos_LMA ik(base_to_mount_, 1e-9, 500);
  // The solver converges to the solution nearest its start, which from a far seed may be an
  // elbow-down or wrapped one outside the limits: try the seed, then the seed turned towards the
  // target, then an elbow-up posture facing it, and keep the first solution within the limits
  // (each revolute angle taken modulo 2 pi nearest the seed).
  std::vector<double> seed6(6, 0.0);
  for (unsigned int n = 0; n < 6; ++n)
    seed6[n] = seed.size() == 7 ? seed[n + 1] : 0.0;
  const double facing = std::atan2(base_T_mount.translation().y(), base_T_mount.translation().x());
  std::vector<std::vector<double>> starts{ seed6 };
  starts.push_back(seed6);
  starts.back()[0] = facing;
  starts.push_back({ facing, 0.3, 0.0, 0.0, 0.8, 0.0 });
  starts.push_back({ facing, 0.6, -0.3, 0.0, 1.2, 0.0 });
  std::string last_problem = "inverse kinematics did not converge";
  for (const auto& start : starts)
  {
    KDL::JntArray init(6), out(6);
    for (unsigned int n = 0; n < 6; ++n)
      init(n) = start[n];
    const int rc = ik.CartToJnt(init, cell_model::toKdl(base_T_mount), out);
    std::vector<double> axes{ track_m };
    bool inside_all = true;
    for (unsigned int n = 0; n < 6; ++n)
    {
      const double q = out(n);
      const std::size_t a = n + 1;
      double best = q;
      bool best_inside = false;
      for (int k = -2; k <= 2; ++k)
      {
        const double c = q + 2.0 * M_PI * k;
        const bool inside = c >= lower_[a] - 1e-9 && c <= upper_[a] + 1e-9;
        if ((inside && !best_inside) || (inside == best_inside && std::abs(c - seed6[n]) < std::abs(best - seed6[n])))
        {
          best = c;
          best_inside = inside;
        }
      }
      inside_all = inside_all && best_inside;
      axes.push_back(best);
    }
    const Eigen::Isometry3d reached = tcpPose(axes);
    if (rc < 0 || (reached.translation() - tcp_in_cell.translation()).norm() > 1e-4)
      continue;
    if (!inside_all)
    {
      last_problem = "every solution found is outside the joint limits";
      continue;
    }
    return axes;
  }
  throw ProgramError(what + ": the TCP pose cannot be reached (" + last_problem + ")");
}

PathPoint RobotProgram::at(std::size_t segment, double fraction) const
{
  const Segment& seg = segments_.at(segment);
  fraction = std::clamp(fraction, 0.0, 1.0);
  const double s = fraction * seg.length_m;
  const auto it = std::upper_bound(seg.arc.begin(), seg.arc.end(), s);
  const std::size_t k = std::clamp<std::size_t>(static_cast<std::size_t>(it - seg.arc.begin()), 1, seg.arc.size() - 1);
  const double span = seg.arc[k] - seg.arc[k - 1];
  const double w = span > 0.0 ? (s - seg.arc[k - 1]) / span : 0.0;
  PathPoint p;
  p.segment = segment;
  p.fraction = fraction;
  p.axes.resize(seg.axes[k].size());
  for (std::size_t n = 0; n < p.axes.size(); ++n)
    p.axes[n] = seg.axes[k - 1][n] + w * (seg.axes[k][n] - seg.axes[k - 1][n]);
  p.tcp = tcpPosition(p.axes);
  p.distance_m = seg.start_distance_m + s;
  return p;
}

PathPoint RobotProgram::advance(const PathPoint& from, double distance_m, bool* ended) const
{
  if (ended)
    *ended = false;
  std::size_t segment = from.segment;
  double fraction = from.fraction;
  double left = std::max(0.0, distance_m);
  while (true)
  {
    const double length = segments_[segment].length_m;
    const double remaining = (1.0 - fraction) * length;
    if (left < remaining)
      return at(segment, fraction + left / length);
    left -= remaining;
    if (segment + 1 < segments_.size())
    {
      ++segment;
      fraction = 0.0;
    }
    else if (loop_)
    {
      segment = 0;
      fraction = 0.0;
    }
    else
    {
      if (ended)
        *ended = true;
      return at(segment, 1.0);
    }
  }
}

}  // namespace cell_sim
