#include "cell_model/robot_parts.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace cell_model
{

std::vector<std::string> jointsMoving(const CellModel& model, const std::vector<std::string>& links)
{
  std::set<std::string> needed;
  for (const auto& link : links)
  {
    std::string child = link;
    for (bool moved = true; moved;)
    {
      moved = false;
      for (const auto& j : model.joints())
        if (j.child_link == child)
        {
          if (j.movable())
            needed.insert(j.name);
          child = j.parent_link;
          moved = true;
          break;
        }
    }
  }
  return std::vector<std::string>(needed.begin(), needed.end());
}

RobotParts::RobotParts(const CellModel& model, const std::vector<std::string>& robot_links,
                       const std::vector<std::string>& tool_links, const std::string& mount_link)
  : model_(model), links_(robot_links), robot_link_count_(robot_links.size()), mount_link_(mount_link)
{
  links_.insert(links_.end(), tool_links.begin(), tool_links.end());
  for (const auto& link : links_)
    if (!model_.hasLink(link))
      throw ModelError("the description has no link '" + link + "'");
  if (!tool_links.empty() && !model_.hasLink(mount_link_))
    throw ModelError("the description has no tool mount link '" + mount_link_ + "'");
  required_joints_ = jointsMoving(model_, robot_links);
}

void RobotParts::checkJoints(const JointPositions& q) const
{
  for (const auto& joint : required_joints_)
  {
    const auto it = q.find(joint);
    if (it == q.end())
      throw ModelError("no position for robot joint '" + joint + "'");
    if (!std::isfinite(it->second))
      throw ModelError("position of robot joint '" + joint + "' is not finite");
  }
}

std::vector<Eigen::Isometry3d> RobotParts::poses(const JointPositions& q, const std::string& mounted_tool) const
{
  if (!mounted_tool.empty() && std::find(links_.begin() + robot_link_count_, links_.end(), mounted_tool) == links_.end())
    throw ModelError("unknown mounted tool '" + mounted_tool + "'");
  // Joints that move no robot link (doors) do not matter here.
  const LinkPoses all = model_.linkPoses(q, true);
  std::vector<Eigen::Isometry3d> out;
  out.reserve(links_.size());
  for (std::size_t i = 0; i < links_.size(); ++i)
    out.push_back(isTool(i) && links_[i] == mounted_tool ? all.at(mount_link_) : all.at(links_[i]));
  return out;
}

std::vector<Eigen::Isometry3f> RobotParts::motionInCamera(const std::vector<Eigen::Isometry3d>& old_poses,
                                                          const std::vector<Eigen::Isometry3d>& new_poses,
                                                          const Eigen::Isometry3d& cell_T_optical)
{
  if (old_poses.size() != new_poses.size())
    throw std::invalid_argument("motionInCamera: pose lists of different sizes");
  const Eigen::Isometry3d optical_T_cell = cell_T_optical.inverse();
  std::vector<Eigen::Isometry3f> out;
  out.reserve(old_poses.size());
  for (std::size_t i = 0; i < old_poses.size(); ++i)
    out.push_back((optical_T_cell * new_poses[i] * old_poses[i].inverse() * cell_T_optical).cast<float>());
  return out;
}

}  // namespace cell_model
