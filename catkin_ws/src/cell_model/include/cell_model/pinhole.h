// The one camera model of the cell: a pinhole's size and intrinsics in pixels, REP 103 optical
// frame (z forward, x right, y down), OpenCV pixel convention: a point (X, Y, Z) in the optical
// frame projects to u = fx X / Z + cx, v = fy Y / Z + cy (in the paper's notation fx = f s_x,
// fy = f s_y). The renderer's camera, the gesture tracker's and the simulator's are built on it;
// a camera_info becomes one at the ROS boundary, through safety_channel::cameraModelOf()
// (image_geometry).
#pragma once

namespace cell_model
{

struct PinholeIntrinsics
{
  int width = 0, height = 0;              ///< pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;  ///< pixels
  void validate() const;                  ///< throws std::invalid_argument naming the field
};

inline bool operator==(const PinholeIntrinsics& a, const PinholeIntrinsics& b)
{
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy;
}
inline bool operator!=(const PinholeIntrinsics& a, const PinholeIntrinsics& b) { return !(a == b); }

/// `to` (a camera type built on PinholeIntrinsics) with the intrinsics `k`; the rest of `to`
/// (a renderer's clipping planes, a camera's pose) as given.
template <class To>
To withIntrinsics(const PinholeIntrinsics& k, To to = To())
{
  static_cast<PinholeIntrinsics&>(to) = k;
  return to;
}

}  // namespace cell_model
