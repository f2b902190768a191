// Test and benchmark helper: the inner-camera depth pipeline of the nodelets (robot and
// background render, eq. 5 filter, obstacles, robot points) run on the simulator's frames in one
// thread, with the same core functions the nodelets call.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cell_sim/cell_simulator.h"
#include "cell_sim/shipped_cell.h"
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

inline DepthIntrinsics intrinsicsOf(const cell_sim::CameraConfig& c)
{
  DepthIntrinsics k;
  k.width = c.intrinsics.width;
  k.height = c.intrinsics.height;
  k.fx = c.intrinsics.fx;
  k.fy = c.intrinsics.fy;
  k.cx = c.intrinsics.cx;
  k.cy = c.intrinsics.cy;
  return k;
}

class SimCameraPipeline
{
public:
  SimCameraPipeline(const cell_sim::CameraConfig& camera, const Eigen::Isometry3d& calibrated_pose)
    : intrinsics(intrinsicsOf(camera)), pose(calibrated_pose),
      model(cellModel(), cellModel().subtreeLinks("track_carriage"), toolLinks(), "tool_mount", PaddingConfig(),
            camera.intrinsics.width, camera.intrinsics.height)
  {
    pinhole = { camera.intrinsics.width, camera.intrinsics.height, camera.intrinsics.fx, camera.intrinsics.fy,
                camera.intrinsics.cx, camera.intrinsics.cy, 0.2, 12.0 };
  }

  /// The frame's obstacles and the robot points at `q` (the pose the frame was taken at).
  void process(const cell_sim::DepthFrame& frame, const cell_model::JointPositions& q, const std::string& tool)
  {
    model.render(pinhole, pose, q, tool, robot_depth, &robot_labels);
    if (background.empty() || tool != background_tool)  // static: the doors do not move in these scenarios
    {
      cv::Mat exact;
      model.renderBackground(pinhole, pose, q, tool, exact);
      nearestWithin(exact, filter.lateral_margin_px, background);
      background_tool = tool;
    }
    nearestWithin(robot_depth, filter.lateral_margin_px, robot_nearest);
    filtered.create(frame.image.size(), frame.image.type());
    stats = filterRobot<std::uint16_t>(frame.image.ptr<std::uint16_t>(), frame.image.step, robot_nearest.ptr<float>(),
                                       robot_nearest.step, frame.image.cols, frame.image.rows, filter, filtered.ptr<std::uint16_t>(),
                                       filtered.step, background.ptr<float>(), background.step);
    obstacles = obstaclesFromFiltered<std::uint16_t>(filtered.ptr<std::uint16_t>(), filtered.step, filtered.cols, filtered.rows,
                                                     obstacle_config, &obstacle_stats);
    robot = robotPointsFromImage(robot_depth, robot_labels);
  }

  DepthIntrinsics intrinsics;
  Eigen::Isometry3d pose;
  depth_render::PinholeCamera pinhole;
  RobotDepthModel model;
  RobotFilterConfig filter;
  ObstacleConfig obstacle_config;
  ObstacleStats obstacle_stats;
  cv::Mat robot_depth, robot_labels, robot_nearest, background, filtered;
  std::string background_tool;
  RobotFilterStats stats;
  ObstacleImage obstacles;
  std::vector<RobotPoint> robot;
};

}  // namespace testing
}  // namespace depth_safety
