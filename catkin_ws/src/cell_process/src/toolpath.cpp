#include "cell_process/toolpath.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cell_process
{

namespace
{

double sagitta(const Eigen::Vector3d& a, const Eigen::Vector3d& via, const Eigen::Vector3d& b)
{
  // The circle through a, via and b: its largest distance from the two chords a-via, via-b.
  const Eigen::Vector3d u = via - a, v = b - a;
  const Eigen::Vector3d w = u.cross(v);
  if (w.squaredNorm() < 1e-18)
    return 0.0;  // collinear: the "arc" is the line
  const Eigen::Vector3d centre = a + (v.squaredNorm() * w.cross(u) + u.squaredNorm() * v.cross(w)) / (2.0 * w.squaredNorm());
  const double r = (a - centre).norm();
  auto chordSagitta = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    const double half = 0.5 * (q - p).norm();
    return r - std::sqrt(std::max(0.0, r * r - half * half));
  };
  return std::max(chordSagitta(a, via), chordSagitta(via, b));
}

}  // namespace

ConvertedProgram programFromMoves(const std::vector<rapid::CellMove>& moves, double start_track_m)
{
  ConvertedProgram out;
  double track = start_track_m;
  std::optional<Eigen::Vector3d> previous;
  for (const rapid::CellMove& m : moves)
  {
    if (m.track_m)
      track = *m.track_m;
    ProgramPoint p;
    p.line = m.line;
    p.track_m = track;
    p.zone_m = m.fine ? 0.0 : m.zone_radius_m;
    p.tcp_speed_mm_s = m.tcp_speed_mm_s;
    if (m.type == rapid::MoveType::MoveAbsJ)
    {
      p.axes.push_back(track);
      for (double q : m.joints_rad)
        p.axes.push_back(q);
    }
    else
    {
      p.linear = m.type != rapid::MoveType::MoveJ;
      p.tcp_in_cell = m.tcp_in_world;
    }
    if (m.time_s && previous && p.axes.empty())
    {
      if (!(*m.time_s > 0.0))
        throw std::invalid_argument("line " + std::to_string(m.line) + ": \\T must be positive");
      p.tcp_speed_mm_s = 1000.0 * (p.tcp_in_cell.translation() - *previous).norm() / *m.time_s;
    }
    if (!(p.tcp_speed_mm_s > 0.0) || !std::isfinite(p.tcp_speed_mm_s))
      throw std::invalid_argument("line " + std::to_string(m.line) + ": the speed must be positive");
    if (m.type == rapid::MoveType::MoveC && m.via_in_world)
    {
      ProgramPoint via = p;
      via.tcp_in_cell = *m.via_in_world;
      // The circle point is passed, never stopped at: its corner is blended within the sagitta
      // (towards the arc), or 1 mm when there is no line before it.
      via.zone_m = 0.001;
      if (previous)
      {
        const double s = sagitta(*previous, m.via_in_world->translation(), m.tcp_in_world.translation());
        via.zone_m = std::max(via.zone_m, s);
        out.notes.push_back("line " + std::to_string(m.line) + ": MoveC as two lines through its circle point (" +
                            std::to_string(s * 1000.0).substr(0, 5) + " mm from the arc at most)");
      }
      out.points.push_back(via);
    }
    if (p.axes.empty())
      previous = p.tcp_in_cell.translation();
    else
      previous.reset();
    out.points.push_back(p);
  }
  return out;
}

Eigen::Isometry3d PartPlacement::cellToPart() const
{
  const Eigen::Isometry3d cell_T_part = Eigen::Translation3d(origin_in_cell) * Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ());
  return cell_T_part.inverse();
}

StrokeRecorder::StrokeRecorder(const PartPlacement& placement, double size_x_m, double size_y_m, double contact_min_m,
                               double contact_max_m)
  : part_T_cell_(placement.cellToPart()), size_x_m_(size_x_m), size_y_m_(size_y_m), contact_min_m_(contact_min_m),
    contact_max_m_(contact_max_m)
{
}

void StrokeRecorder::add(const Eigen::Vector3d& tcp_in_cell)
{
  ++samples_;
  const Eigen::Vector3d p = part_T_cell_ * tcp_in_cell;
  const bool contact = p.x() >= 0.0 && p.x() <= size_x_m_ && p.y() >= 0.0 && p.y() <= size_y_m_ && p.z() >= contact_min_m_ &&
                       p.z() <= contact_max_m_;
  if (contact)
  {
    if (!in_contact_)
      strokes_.emplace_back();
    const Eigen::Vector2d xy(p.x(), p.y());
    if (strokes_.back().empty() || (strokes_.back().back() - xy).norm() > 1e-6)
      strokes_.back().push_back(xy);
  }
  in_contact_ = contact;
}

std::vector<std::vector<Eigen::Vector2d>> StrokeRecorder::take()
{
  std::vector<std::vector<Eigen::Vector2d>> out;
  for (auto& s : strokes_)
    if (s.size() >= 2)
      out.push_back(std::move(s));
  strokes_.clear();
  in_contact_ = false;
  return out;
}

}  // namespace cell_process
