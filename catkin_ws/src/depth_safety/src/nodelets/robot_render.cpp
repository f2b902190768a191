// The RobotRender nodelet: RobotRenderNode (robot_render_node.h) with the nodelet's parameters.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "robot_render_node.h"

namespace depth_safety
{

class RobotRender : public nodelet::Nodelet
{
  void onInit() override
  {
    std::string hash, camera, optical_frame;
    const DepthSafetyConfig config = readDepthNodeletConfig(getPrivateNodeHandle(), getName(), hash, [&](cell_model::ConfigReader& r) {
      readCameraKeys(r, camera, optical_frame);
    });
    node_ = std::make_unique<RobotRenderNode>(getNodeHandle(), getPrivateNodeHandle(), getName(), config, hash, camera, optical_frame);
  }

  std::unique_ptr<RobotRenderNode> node_;
};

}  // namespace depth_safety

PLUGINLIB_EXPORT_CLASS(depth_safety::RobotRender, nodelet::Nodelet)
