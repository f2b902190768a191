// Robot filtering of a real depth image with the virtual depth image of the robot (paper eq. 5):
// a pixel that shows the robot, or lies behind it, is set to the maximum depth, so that only
// what is in front of the robot (or beside it) remains as an obstacle.
#pragma once

#include <cstddef>
#include <cstdint>

#include "depth_safety/depth_traits.h"

namespace depth_safety
{

struct RobotFilterConfig
{
  /// A real pixel counts as the robot (or behind it) when it is deeper than the virtual robot
  /// minus this margin (m): the measurement noise and the calibration error of the pixel.
  float margin_m = 0.03f;
  /// What filtered pixels are set to (m): the camera's maximum range.
  float max_depth_m = 4.5f;
};

struct RobotFilterStats
{
  std::size_t robot_pixels = 0;     ///< pixels where the virtual robot is
  std::size_t filtered_pixels = 0;  ///< pixels set to the maximum depth
};

/// real: width*height pixels in the camera's encoding (row-major, `real_step` bytes per row);
/// virtual_m: the robot's depth in metres (0 or NaN where there is no robot, same size);
/// out: the filtered image in the real image's encoding (`out_step` bytes per row).
/// Pixels without robot are copied unchanged (invalid ones stay invalid).
template <typename T>
RobotFilterStats filterRobot(const T* real, std::size_t real_step, const float* virtual_m, std::size_t virtual_step,
                             int width, int height, const RobotFilterConfig& config, T* out, std::size_t out_step)
{
  using Traits = DepthTraits<T>;
  RobotFilterStats stats;
  const T max_value = Traits::fromMetres(config.max_depth_m);
  for (int v = 0; v < height; ++v)
  {
    const T* r = reinterpret_cast<const T*>(reinterpret_cast<const std::uint8_t*>(real) + v * real_step);
    const float* s = reinterpret_cast<const float*>(reinterpret_cast<const std::uint8_t*>(virtual_m) + v * virtual_step);
    T* o = reinterpret_cast<T*>(reinterpret_cast<std::uint8_t*>(out) + v * out_step);
    for (int u = 0; u < width; ++u)
    {
      const float robot = s[u];
      if (!(robot > 0.0f))  // no robot here (0 or NaN)
      {
        o[u] = r[u];
        continue;
      }
      ++stats.robot_pixels;
      // eq. 5: keep only what is clearly in front of the robot; an invalid pixel on the robot is
      // the robot's too (never an obstacle, never "nothing").
      if (Traits::valid(r[u]) && Traits::toMetres(r[u]) < robot - config.margin_m)
        o[u] = r[u];
      else
      {
        o[u] = max_value;
        ++stats.filtered_pixels;
      }
    }
  }
  return stats;
}

}  // namespace depth_safety
