// CameraPipeline: one inner camera's whole depth pipeline in one nodelet (issue 19 item 2: the
// hand-offs between the three nodelets per camera, measured). The same three parts as
// RobotRender, RobotFilter and Distance (robot_render_node.h, robot_filter_node.h,
// distance_node.h), with the same parameters, inputs, outputs, checks and diagnostics; but a
// frame goes from the render to the filter and to the distance in the one callback that
// rendered it, instead of through three queues and three synchronisers. What it publishes is
// what the three publish (each output zero-copy, published before it is handed on, read only
// after), so rviz, the fusion, the latency probe and the recordings see no difference. One
// joint-state subscription serves the render and the distance (the render passes each on).
// launch/include/robot_filter.launch combined:=true loads it in place of the three.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "distance_node.h"
#include "robot_filter_node.h"
#include "robot_render_node.h"

namespace depth_safety
{

class CameraPipelineNodelet : public nodelet::Nodelet
{
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string hash, camera, optical_frame;
    const DepthSafetyConfig config =
        readDepthNodeletConfig(pnh, getName(), hash, [&](cell_model::ConfigReader& r) { readCameraKeys(r, camera, optical_frame); });
    // Built downstream first: each part hands its output to the next.
    distance_ = std::make_unique<DistanceNode>(nh, ros::NodeHandle(pnh, "distance"), getName() + "/distance", config, hash, camera,
                                               optical_frame, false, false);
    filter_ = std::make_unique<RobotFilterNode>(nh, ros::NodeHandle(pnh, "filter"), getName() + "/filter", config, hash, camera,
                                                optical_frame, false, [this](const sensor_msgs::ImageConstPtr& filtered) {
                                                  distance_->onFrame(filtered, current_.robot, current_.labels, current_.render_info);
                                                });
    render_ = std::make_unique<RobotRenderNode>(nh, ros::NodeHandle(pnh, "render"), getName() + "/render", config, hash, camera,
                                                optical_frame, [this](const RenderOutputs& out) {
                                                  if (out.exact)
                                                    filter_->onCalibrationFrame(out.image, out.nearest, out.exact, out.render_info);
                                                  current_ = out;  // for the filter's sink, in this same call
                                                  filter_->onPair(out.image, out.nearest, out.background);
                                                  current_ = RenderOutputs();
                                                },
                                                [this](const sensor_msgs::JointStateConstPtr& joints) { distance_->onJointState(joints); });
  }

  // Destroyed upstream first: nothing is handed to a part that is gone.
  std::unique_ptr<DistanceNode> distance_;
  std::unique_ptr<RobotFilterNode> filter_;
  std::unique_ptr<RobotRenderNode> render_;
  RenderOutputs current_;  // the frame being handed on (the render's callback only)
};

}  // namespace depth_safety

PLUGINLIB_EXPORT_CLASS(depth_safety::CameraPipelineNodelet, nodelet::Nodelet)
