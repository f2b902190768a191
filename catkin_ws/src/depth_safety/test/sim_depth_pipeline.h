// Test and benchmark helper: one camera's depth pipeline (depth_safety::CameraPipeline, what the
// nodelets wrap) run on the simulator's frames in one thread.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cell_sim/cell_simulator.h"
#include "cell_sim/shipped_cell.h"
#include "depth_safety/camera_pipeline.h"
#include "depth_safety/depth_distance.h"
#include "depth_safety/robot_depth_model.h"
#include "depth_safety/robot_filter.h"

namespace depth_safety
{
namespace testing
{

inline const std::string& cellPackage() { return cell_sim::shippedCellPath(); }
inline const cell_model::CellModel& cellModel() { return cell_sim::shippedCellModel(); }
inline const std::vector<std::string>& toolLinks() { return cell_sim::shippedTools(); }

/// These runs have no safety manager: the robot follows its program without speed commands.
inline cell_sim::CellSimulatorOptions withoutSafetyManager()
{
  cell_sim::CellSimulatorOptions options;
  options.robot_without_safety = true;
  return options;
}

inline cell_model::JointPositions simAxes(const cell_sim::CellSimulator& sim)
{
  cell_model::JointPositions q;
  for (std::size_t i = 0; i < cell_sim::robotAxisNames().size(); ++i)
    q[cell_sim::robotAxisNames()[i]] = sim.controller().state().path.axes[i];
  return q;
}

/// The joint positions a frame of this step was taken at: every joint as the step's joint states
/// last said (the doors), the robot's axes exactly at the step's instant.
inline void updateJoints(cell_model::JointPositions& q, const cell_sim::StepOutputs& step, const cell_sim::CellSimulator& sim)
{
  for (const auto& js : step.joint_states)
    for (std::size_t i = 0; i < js.names.size(); ++i)
      q[js.names[i]] = js.positions[i];
  for (const auto& [joint, position] : simAxes(sim))
    q[joint] = position;
}

inline PinholeIntrinsics intrinsicsOf(const cell_sim::CameraConfig& c) { return cell_model::withIntrinsics<PinholeIntrinsics>(c.intrinsics); }

/// The depth pipeline's defaults with the shipped cell's tools.
inline DepthSafetyConfig shippedDepthConfig()
{
  DepthSafetyConfig config;
  config.tools = toolLinks();
  return config;
}

/// One camera's depth_safety::CameraPipeline on the simulator's frames, each rendered at the
/// exact joint positions of its instant (the simulator knows them), with its results kept.
class SimCameraPipeline
{
public:
  SimCameraPipeline(const cell_sim::CameraConfig& camera, const Eigen::Isometry3d& calibrated_pose,
                    const DepthSafetyConfig& config = shippedDepthConfig())
    : intrinsics(intrinsicsOf(camera)), pose(calibrated_pose), filter(config.filter), obstacle_config(config.obstacles),
      pipeline(cellModel(), config, camera.intrinsics.width, camera.intrinsics.height), model(pipeline.render().model())
  {
    pinhole = cell_model::withIntrinsics<depth_render::PinholeCamera>(camera.intrinsics);
  }

  /// The frame's obstacles and the robot points at `q` (the pose the frame was taken at).
  void process(const cell_sim::DepthFrame& frame, const cell_model::JointPositions& q, const std::string& tool)
  {
    RenderInputs inputs;
    inputs.stamp_s = frame.stamp_s;
    inputs.camera = intrinsics;
    inputs.pose.root_T_optical = inputs.pose.fixed_T_optical = pose;
    inputs.q = q;
    inputs.tool = tool;
    CameraPipeline::FrameOutputs out = pipeline.onFrame(depthViewOf(frame.image), inputs);
    robot_depth = out.rendered.robot;
    robot_labels = out.rendered.labels;
    robot_nearest = out.rendered.nearest;
    background = out.rendered.background;
    filtered = out.filtered;
    stats = out.filter_stats;
    distance = out.distance;
    obstacles = pipeline.distance().obstacles();
    obstacle_stats = pipeline.distance().obstacleStats();
    robot = pipeline.distance().framePoints();
  }

  PinholeIntrinsics intrinsics;
  Eigen::Isometry3d pose;
  depth_render::PinholeCamera pinhole;
  RobotFilterConfig filter;
  ObstacleConfig obstacle_config;
  CameraPipeline pipeline;
  RobotDepthModel& model;
  ObstacleStats obstacle_stats;
  cv::Mat robot_depth, robot_labels, robot_nearest, background, filtered;
  RobotFilterStats stats;
  CameraDistanceOutcome distance;
  ObstacleImage obstacles;
  std::vector<RobotPoint> robot;
};

}  // namespace testing
}  // namespace depth_safety
