// Robot filtering of a real depth image with the virtual depth image of the robot (paper eq. 5):
// a pixel that shows the robot, or lies behind it, is set to the maximum depth, so that only
// what is in front of the robot (or beside it) remains as an obstacle. The same rule against the
// virtual image of the static cell (the background) removes the floor, walls, table and parked
// tools, which belong in the cell and must not read as obstacles next to the robot.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cell_model/depth_traits.h"

namespace depth_safety
{

struct RobotFilterConfig
{
  /// A real pixel counts as the robot (or behind it) when it is deeper than the virtual robot
  /// minus this margin (m): the measurement noise and the calibration error of the pixel.
  float margin_m = 0.03f;
  /// The same for the background: a real pixel within this of the (nearest nearby) background
  /// surface, or behind it, is the background (m).
  float background_margin_m = 0.05f;
  /// Silhouettes in a real depth image jitter sideways (about 1.6 px sigma for a Kinect v2):
  /// the virtual robot and background are compared through their nearest surface within this
  /// many pixels (nearestWithin), so that a jittered edge pixel is not taken for an obstacle.
  int lateral_margin_px = 4;
  /// What filtered pixels are set to (m): the camera's maximum range.
  float max_depth_m = 4.5f;
};

struct RobotFilterStats
{
  std::size_t robot_pixels = 0;     ///< pixels where the virtual robot is
  std::size_t filtered_pixels = 0;  ///< pixels set to the maximum depth (robot or background)
  std::size_t background_pixels = 0;  ///< of those, set because of the background
};

/// real: width*height pixels in the camera's encoding (row-major, `real_step` bytes per row);
/// virtual_m: the robot's depth in metres (0 or NaN where there is no robot, same size);
/// background_m: the static cell's depth in metres (0 or NaN where none), or nullptr;
/// out: the filtered image in the real image's encoding (`out_step` bytes per row).
/// Pixels without robot are copied unchanged (invalid ones stay invalid) unless the background
/// removes them.
template <typename T>
RobotFilterStats filterRobot(const T* real, std::size_t real_step, const float* virtual_m, std::size_t virtual_step,
                             int width, int height, const RobotFilterConfig& config, T* out, std::size_t out_step,
                             const float* background_m = nullptr, std::size_t background_step = 0)
{
  using Traits = cell_model::DepthTraits<T>;
  RobotFilterStats stats;
  const T max_value = Traits::fromMetres(config.max_depth_m);
  for (int v = 0; v < height; ++v)
  {
    const T* r = reinterpret_cast<const T*>(reinterpret_cast<const std::uint8_t*>(real) + v * real_step);
    const float* s = reinterpret_cast<const float*>(reinterpret_cast<const std::uint8_t*>(virtual_m) + v * virtual_step);
    T* o = reinterpret_cast<T*>(reinterpret_cast<std::uint8_t*>(out) + v * out_step);
    const float* b =
        background_m ? reinterpret_cast<const float*>(reinterpret_cast<const std::uint8_t*>(background_m) + v * background_step)
                     : nullptr;
    for (int u = 0; u < width; ++u)
    {
      const float robot = s[u];
      const bool on_robot = robot > 0.0f;  // not 0, not NaN
      const bool valid = Traits::valid(r[u]);
      const float depth = valid ? Traits::toMetres(r[u]) : 0.0f;
      if (on_robot)
        ++stats.robot_pixels;
      // eq. 5: keep only what is clearly in front of the robot; an invalid pixel on the robot is
      // the robot's too (never an obstacle, never "nothing").
      if (on_robot && !(valid && depth < robot - config.margin_m))
      {
        o[u] = max_value;
        ++stats.filtered_pixels;
      }
      // The same against the static cell, wherever it is (also in front of the robot).
      else if (b && valid && b[u] > 0.0f && !(depth < b[u] - config.background_margin_m))
      {
        o[u] = max_value;
        ++stats.filtered_pixels;
        ++stats.background_pixels;
      }
      else
        o[u] = r[u];
    }
  }
  return stats;
}

}  // namespace depth_safety
