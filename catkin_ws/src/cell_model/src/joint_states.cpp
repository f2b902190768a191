#include "cell_model/joint_states.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace cell_model
{

double JointAges::of(const std::string& joint) const
{
  const auto it = per_joint.find(joint);
  return it == per_joint.end() ? default_s : std::max(default_s, it->second);
}

void JointAges::validate() const
{
  auto check = [](double s, const std::string& what) {
    if (!(s > 0.0 && s < 10.0))
      throw std::invalid_argument(what + " must be in (0, 10) s");
  };
  check(default_s, "max_age_s");
  for (const auto& [joint, s] : per_joint)
    check(s, "max_age_s of joint '" + joint + "'");
}

std::string jointStateProblem(const std::vector<std::string>& names, const std::vector<double>& positions)
{
  if (names.size() != positions.size())
    return std::to_string(names.size()) + " names but " + std::to_string(positions.size()) + " positions";
  std::set<std::string> seen;
  for (std::size_t i = 0; i < names.size(); ++i)
  {
    if (names[i].empty())
      return "an empty joint name";
    if (!seen.insert(names[i]).second)
      return "joint '" + names[i] + "' twice";
    if (!std::isfinite(positions[i]))
      return "joint '" + names[i] + "' position not finite";
  }
  return "";
}

std::string JointStateMerger::add(const std::vector<std::string>& names, const std::vector<double>& positions, double stamp_s,
                                  double arrival_s)
{
  const std::string problem = jointStateProblem(names, positions);
  if (!problem.empty())
    return problem;
  for (std::size_t i = 0; i < names.size(); ++i)
    joints_[names[i]] = { positions[i], stamp_s, arrival_s };
  return "";
}

std::string JointStateMerger::stale(const std::vector<std::string>& joints, double now_s, const JointAges& ages) const
{
  std::vector<std::string> never;
  std::map<double, std::vector<std::string>> late;  // by max age: one group per age
  std::map<double, double> longest;  // max age -> the longest silence among its late joints
  for (const std::string& j : joints)
  {
    const auto it = joints_.find(j);
    if (it == joints_.end())
    {
      never.push_back(j);
      continue;
    }
    const double silent = now_s - it->second.arrival_s, max = ages.of(j);
    if (silent > max)
    {
      late[max].push_back(j);
      longest[max] = std::max(longest[max], silent);
    }
  }
  std::ostringstream s;
  auto list = [&](const std::vector<std::string>& names) {
    for (std::size_t i = 0; i < names.size(); ++i)
      s << (i ? ", " : "") << names[i];
  };
  for (const auto& [max, names] : late)
  {
    if (s.tellp() > 0)
      s << "; ";
    list(names);
    s << ": none for " << longest[max] << " s (max " << max << " s)";
  }
  if (!never.empty())
  {
    if (s.tellp() > 0)
      s << "; ";
    list(never);
    s << ": none yet";
  }
  return s.str();
}

JointPositions JointStateMerger::positions() const
{
  JointPositions q;
  for (const auto& [name, j] : joints_)
    q[name] = j.position;
  return q;
}

}  // namespace cell_model
