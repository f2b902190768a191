// A frame's RenderInputs as the nodelets send them (cell_msgs/RenderInfo), and back, checked.
// ROS-free templates over the message's fields by name, as input_checks.h: RobotRender writes
// what it rendered from, the filter and the distance read it instead of rebuilding it.
#pragma once

#include <cmath>
#include <string>

#include "cell_model/joint_states.h"
#include "depth_safety/camera_pipeline.h"

namespace depth_safety
{
namespace render_info_detail
{

template <class Transform>
void toTransform(const Eigen::Isometry3d& pose, Transform& t)
{
  const Eigen::Quaterniond r(pose.linear());
  t.translation.x = pose.translation().x();
  t.translation.y = pose.translation().y();
  t.translation.z = pose.translation().z();
  t.rotation.x = r.x();
  t.rotation.y = r.y();
  t.rotation.z = r.z();
  t.rotation.w = r.w();
}

template <class Transform>
Eigen::Isometry3d fromTransform(const Transform& t)
{
  // As tf2::transformToEigen makes it: a pose sent as TF gave it reads as TF gives it.
  return Eigen::Isometry3d(Eigen::Translation3d(t.translation.x, t.translation.y, t.translation.z) *
                           Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z));
}

template <class Transform>
bool usable(const Transform& t)
{
  const double v[7] = { t.translation.x, t.translation.y, t.translation.z, t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w };
  for (double x : v)
    if (!std::isfinite(x))
      return false;
  const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  return std::abs(norm - 1.0) < 1e-3;
}

}  // namespace render_info_detail

/// The message's fields from `in` (the header is the caller's: the frame's).
template <class Info>
void toRenderInfo(const RenderInputs& in, Info& m)
{
  m.width = static_cast<std::uint32_t>(in.camera.width);
  m.height = static_cast<std::uint32_t>(in.camera.height);
  m.fx = in.camera.fx;
  m.fy = in.camera.fy;
  m.cx = in.camera.cx;
  m.cy = in.camera.cy;
  render_info_detail::toTransform(in.pose.root_T_optical, m.root_T_optical);
  render_info_detail::toTransform(in.pose.fixed_T_optical, m.fixed_T_optical);
  m.joint_names.clear();
  m.joint_positions.clear();
  for (const auto& [name, position] : in.q)
  {
    m.joint_names.push_back(name);
    m.joint_positions.push_back(position);
  }
  m.tool = in.tool;
}

/// "" when `m` can be used: a camera model of 1..max_side pixels a side with focal lengths > 0
/// and finite numbers, poses with finite numbers and unit quaternions, as many positions as joint
/// names, names set and unique, positions finite.
template <class Info>
std::string checkRenderInfo(const Info& m, std::uint32_t max_side)
{
  if (m.width == 0 || m.height == 0 || m.width > max_side || m.height > max_side)
    return "render info: a camera of " + std::to_string(m.width) + "x" + std::to_string(m.height) + " pixels";
  for (double v : { m.fx, m.fy, m.cx, m.cy })
    if (!std::isfinite(v))
      return "render info: the camera model is not finite";
  if (!(m.fx > 0.0) || !(m.fy > 0.0))
    return "render info: the focal lengths are not > 0";
  if (!render_info_detail::usable(m.root_T_optical) || !render_info_detail::usable(m.fixed_T_optical))
    return "render info: a camera pose is not finite or its rotation not a unit quaternion";
  const std::string joints = cell_model::jointStateProblem(m.joint_names, m.joint_positions);
  return joints.empty() ? "" : "render info: joint positions: " + joints;
}

/// The RenderInputs of a message checkRenderInfo() accepted; `stamp_s` is its header's.
template <class Info>
RenderInputs fromRenderInfo(const Info& m, double stamp_s)
{
  RenderInputs in;
  in.stamp_s = stamp_s;
  in.camera.width = static_cast<int>(m.width);
  in.camera.height = static_cast<int>(m.height);
  in.camera.fx = m.fx;
  in.camera.fy = m.fy;
  in.camera.cx = m.cx;
  in.camera.cy = m.cy;
  in.pose.root_T_optical = render_info_detail::fromTransform(m.root_T_optical);
  in.pose.fixed_T_optical = render_info_detail::fromTransform(m.fixed_T_optical);
  for (std::size_t i = 0; i < m.joint_names.size(); ++i)
    in.q[m.joint_names[i]] = m.joint_positions[i];
  in.tool = m.tool;
  return in;
}

}  // namespace depth_safety
