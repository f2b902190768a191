#include "cell_model/conversions.h"

namespace cell_model
{

Eigen::Isometry3d fromKdl(const KDL::Frame& frame)
{
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
  {
    t.translation()[r] = frame.p[r];
    for (int c = 0; c < 3; ++c)
      t.linear()(r, c) = frame.M(r, c);
  }
  return t;
}

KDL::Frame toKdl(const Eigen::Isometry3d& pose)
{
  KDL::Frame f;
  for (int r = 0; r < 3; ++r)
  {
    f.p[r] = pose.translation()[r];
    for (int c = 0; c < 3; ++c)
      f.M(r, c) = pose.linear()(r, c);
  }
  return f;
}

Eigen::Isometry3d fromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy)
{
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = xyz;
  t.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

}  // namespace cell_model
