// The cell this project ships (package cell_description): its folder, its description and the
// tools on its robot, for the tests and benchmarks that run the simulator's core.
#pragma once

#include <string>
#include <vector>

#include "cell_model/cell_model.h"
#include "cell_model/resource_path.h"

namespace cell_sim
{

/// The cell_description package's folder (found through ROS_PACKAGE_PATH).
inline const std::string& shippedCellPath()
{
  static const std::string dir = cell_model::findPackagePath("cell_description");
  return dir;
}

/// urdf/cell.urdf, loaded once.
inline const cell_model::CellModel& shippedCellModel()
{
  static const cell_model::CellModel model = cell_model::CellModel::fromFile(shippedCellPath() + "/urdf/cell.urdf");
  return model;
}

/// The tools that can be on the robot's flange (the robot is the subtree of track_carriage).
inline const std::vector<std::string>& shippedTools()
{
  static const std::vector<std::string> tools{ "spindle", "fluidjet_lance", "qa_head" };
  return tools;
}

}  // namespace cell_sim
