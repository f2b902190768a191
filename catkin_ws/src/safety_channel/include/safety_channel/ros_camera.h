// The camera model of a camera_info at the ROS boundary, for every node that projects through a
// depth camera: checked (cell_model::checkCameraInfo: a size, K = [fx 0 cx; 0 fy cy; 0 0 1], P
// finite, no distortion, since the pipeline needs the rectified image) and read by image_geometry's
// PinholeCameraModel into the cell's one camera model, cell_model::PinholeIntrinsics.
#pragma once

#include <image_geometry/pinhole_camera_model.h>
#include <sensor_msgs/CameraInfo.h>

#include <algorithm>
#include <exception>
#include <string>

#include "cell_model/input_checks.h"
#include "cell_model/pinhole.h"

namespace safety_channel
{

/// "" with `out` the pinhole of `m` (P's focal lengths and centre, the rectified image's
/// projection, as image_geometry reads them; for a camera_info with K only, P all zero as a
/// monocular camera may send it, K's), or why the camera_info cannot be used (out unchanged).
/// Binning and a region of interest are refused: the pipeline takes whole images.
inline std::string cameraModelOf(const sensor_msgs::CameraInfo& m, cell_model::PinholeIntrinsics& out)
{
  std::string problem = cell_model::checkCameraInfo(cell_model::cameraInfoFields(m));
  if (!problem.empty())
    return problem;
  if (m.binning_x > 1 || m.binning_y > 1)
    return "camera_info with binning " + std::to_string(m.binning_x) + "x" + std::to_string(m.binning_y) +
           ": the pipeline takes whole images";
  const bool roi = m.roi.x_offset != 0 || m.roi.y_offset != 0 || (m.roi.width != 0 && m.roi.width != m.width) ||
                   (m.roi.height != 0 && m.roi.height != m.height);
  if (roi)
    return "camera_info with a region of interest (" + std::to_string(m.roi.width) + "x" + std::to_string(m.roi.height) +
           " at " + std::to_string(m.roi.x_offset) + "," + std::to_string(m.roi.y_offset) +
           "): the pipeline takes whole images";
  sensor_msgs::CameraInfo info = m;
  if (std::all_of(info.P.begin(), info.P.end(), [](double v) { return v == 0.0; }))
    info.P = { m.K[0], m.K[1], m.K[2], 0.0, m.K[3], m.K[4], m.K[5], 0.0, m.K[6], m.K[7], m.K[8], 0.0 };
  image_geometry::PinholeCameraModel model;
  try
  {
    model.fromCameraInfo(info);
  }
  catch (const std::exception& e)
  {
    return std::string("camera_info: ") + e.what();
  }
  const cv::Size size = model.fullResolution();
  out.width = size.width;
  out.height = size.height;
  out.fx = model.fx();
  out.fy = model.fy();
  out.cx = model.cx();
  out.cy = model.cy();
  return "";
}

}  // namespace safety_channel
