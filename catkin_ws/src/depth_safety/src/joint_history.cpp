#include "depth_safety/joint_history.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace depth_safety
{

namespace
{

// "a, b: why" per distinct why, joined by "; ".
std::string named(const std::map<std::string, std::vector<std::string>>& by_why)
{
  std::ostringstream s;
  for (const auto& [why, joints] : by_why)
  {
    if (s.tellp() > 0)
      s << "; ";
    for (std::size_t i = 0; i < joints.size(); ++i)
      s << (i ? ", " : "") << joints[i];
    s << ": " << why;
  }
  return s.str();
}

std::string seconds(double s)
{
  std::ostringstream o;
  o << s << " s";
  return o.str();
}

}  // namespace

void JointHistory::add(JointSample sample)
{
  if (sample.names.size() != sample.positions.size())
    throw std::invalid_argument("a joint state has " + std::to_string(sample.names.size()) + " names and " +
                                std::to_string(sample.positions.size()) + " positions");
  for (std::size_t i = 0; i < sample.names.size(); ++i)
  {
    Series& s = series_[sample.names[i]];
    if (!s.points.empty() && sample.stamp_s < s.points.back().stamp_s)
      s.points.clear();  // this joint's time went backwards: it starts afresh
    s.interval_s = s.points.empty() ? 0.0 : sample.stamp_s - s.points.back().stamp_s;
    s.points.push_back({ sample.stamp_s, sample.positions[i] });
    while (s.points.size() > 2 && s.points.back().stamp_s - s.points.front().stamp_s > keep_s_)
      s.points.pop_front();
  }
}

double JointHistory::holdOf(const std::string& joint, double fallback) const
{
  const auto it = max_hold_.find(joint);
  return it == max_hold_.end() ? fallback : std::max(fallback, it->second);
}

cell_model::JointPositions JointHistory::at(double stamp_s, double max_extrapolation_s) const
{
  if (series_.empty())
    throw std::runtime_error("no joint states yet");
  cell_model::JointPositions q;
  std::map<std::string, std::vector<std::string>> problems;
  for (const auto& [joint, s] : series_)
  {
    const Point& newest = s.points.back();
    if (stamp_s >= newest.stamp_s)
    {
      const double old = stamp_s - newest.stamp_s, limit = holdOf(joint, max_extrapolation_s);
      if (old > limit)
        problems["the newest state is older than the instant by more than " + seconds(limit)].push_back(joint);
      else
        q[joint] = newest.position;
      continue;
    }
    if (stamp_s < s.points.front().stamp_s)
    {
      problems["the instant is older than every buffered state"].push_back(joint);
      continue;
    }
    for (std::size_t i = 1; i < s.points.size(); ++i)
      if (s.points[i].stamp_s >= stamp_s)
      {
        const Point& a = s.points[i - 1];
        const Point& b = s.points[i];
        const double span = b.stamp_s - a.stamp_s;
        const double w = span > 0.0 ? (stamp_s - a.stamp_s) / span : 0.0;
        q[joint] = a.position + w * (b.position - a.position);
        break;
      }
  }
  if (!problems.empty())
    throw std::runtime_error("joint states: " + named(problems));
  return q;
}

cell_model::JointPositions JointHistory::heldAt(double stamp_s, double max_hold_s) const
{
  if (series_.empty())
    throw std::runtime_error("no joint states yet");
  cell_model::JointPositions q;
  std::map<std::string, std::vector<std::string>> problems;
  for (const auto& [joint, s] : series_)
  {
    const auto it = std::find_if(s.points.rbegin(), s.points.rend(), [&](const Point& p) { return p.stamp_s <= stamp_s; });
    if (it == s.points.rend())
    {
      problems["the instant is older than every buffered state"].push_back(joint);
      continue;
    }
    const double limit = holdOf(joint, max_hold_s);
    if (stamp_s - it->stamp_s > limit)
      problems["the newest state before the instant is older than it by more than " + seconds(limit)].push_back(joint);
    else
      q[joint] = it->position;
  }
  if (!problems.empty())
    throw std::runtime_error("joint states: " + named(problems));
  return q;
}

bool JointHistory::settledAt(double stamp_s) const
{
  if (series_.empty())
    return false;
  for (const auto& [joint, s] : series_)
  {
    const double newest = s.points.back().stamp_s;
    if (!(newest >= stamp_s || (s.interval_s > 0.0 && newest + s.interval_s > stamp_s)))
      return false;
  }
  return true;
}

std::string JointHistory::missing(const std::vector<std::string>& joints) const
{
  std::vector<std::string> absent;
  for (const auto& j : joints)
    if (series_.count(j) == 0)
      absent.push_back(j);
  if (absent.empty())
    return "";
  std::string s = "joint states: no ";
  for (std::size_t i = 0; i < absent.size(); ++i)
    s += (i ? ", " : "") + absent[i];
  return s + " yet";
}

double JointHistory::newestStamp() const
{
  double t = 0.0;
  for (const auto& [joint, s] : series_)
    t = std::max(t, s.points.back().stamp_s);
  return t;
}

cell_model::JointPositions JointHistory::newest() const
{
  cell_model::JointPositions q;
  for (const auto& [joint, s] : series_)
    q[joint] = s.points.back().position;
  return q;
}

}  // namespace depth_safety
