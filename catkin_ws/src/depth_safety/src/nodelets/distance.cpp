// The Distance nodelet: DistanceNode (distance_node.h) with the nodelet's parameters.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "distance_node.h"

namespace depth_safety
{

class Distance : public nodelet::Nodelet
{
  void onInit() override
  {
    std::string hash, camera, optical_frame;
    const DepthSafetyConfig config = readDepthNodeletConfig(getPrivateNodeHandle(), getName(), hash, [&](cell_model::ConfigReader& r) {
      readCameraKeys(r, camera, optical_frame);
    });
    node_ = std::make_unique<DistanceNode>(getNodeHandle(), getPrivateNodeHandle(), getName(), config, hash, camera, optical_frame, true);
  }

  std::unique_ptr<DistanceNode> node_;
};

}  // namespace depth_safety

PLUGINLIB_EXPORT_CLASS(depth_safety::Distance, nodelet::Nodelet)
