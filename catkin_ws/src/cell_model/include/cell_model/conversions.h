// Pose conversions used wherever descriptions, kinematics and configuration files meet.
#pragma once

#include <Eigen/Geometry>
#include <kdl/frames.hpp>

namespace cell_model
{

Eigen::Isometry3d fromKdl(const KDL::Frame& frame);
KDL::Frame toKdl(const Eigen::Isometry3d& pose);
/// URDF convention: translation xyz (m), then fixed-axis roll, pitch, yaw (rad): R = Rz(y) Ry(p) Rx(r).
Eigen::Isometry3d fromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

}  // namespace cell_model
