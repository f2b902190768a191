// What every nodelet checks of its inputs before it makes anything of them (issue "Safety
// integrity": no input can crash or fool a nodelet): the layout of a depth image against its
// data, the intrinsics of a camera_info, a joint state's names and positions, data stamps (set,
// not in the future, not going back), and the count of what was rejected per input, for the
// diagnostics. A rejected input is a fault with its reason, never "nothing there".
//
// ROS-free: the checks read the fields the ROS messages have by name (imageLayout(m) and the
// templates below work with sensor_msgs/Image, CameraInfo and JointState without including
// them). Each check returns "" when the input may be used, else why not. Header-only; not
// thread-safe (the owner locks).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cell_model/joint_states.h"

namespace cell_model
{

/// No camera of the cell has a side this long; a larger one is a corrupted header (and would
/// make the nodelets allocate what the data never held).
constexpr std::uint32_t kMaxImageSide = 8192;

/// The fields of a sensor_msgs/Image that say how its data is to be read.
struct ImageLayout
{
  std::string encoding;
  std::uint32_t width = 0, height = 0, step = 0;
  bool big_endian = false;
  std::size_t data_bytes = 0;
};

template <class Image>
ImageLayout imageLayout(const Image& m)
{
  return ImageLayout{ m.encoding, m.width, m.height, m.step, m.is_bigendian != 0, m.data.size() };
}

/// Bytes per pixel of the encodings the pipeline reads (16UC1: depth mm or labels; 32FC1: depth
/// m), 0 for any other.
inline std::size_t bytesPerPixel(const std::string& encoding)
{
  return encoding == "16UC1" ? 2 : encoding == "32FC1" ? 4 : 0;
}

/// A 16UC1 or 32FC1 image (only `encoding` when it is given) that can be read as width x height
/// pixels, row v at v * step: little-endian, 1..kMaxImageSide pixels a side, step a whole number
/// of pixels (rows are read as arrays of the pixel type) and at least one row, and exactly
/// step * height bytes of data.
inline std::string checkImage(const ImageLayout& image, const std::string& encoding = "")
{
  const std::size_t bytes = bytesPerPixel(image.encoding);
  if (!encoding.empty() && image.encoding != encoding)
    return "encoding '" + image.encoding + "', expected " + encoding;
  if (bytes == 0)
    return "encoding '" + image.encoding + "' is not 16UC1 or 32FC1 (REP 118)";
  if (image.big_endian)
    return "big-endian images are not supported";
  std::ostringstream why;
  if (image.width == 0 || image.height == 0 || image.width > kMaxImageSide || image.height > kMaxImageSide)
    why << "image of " << image.width << "x" << image.height << " pixels (1 to " << kMaxImageSide << " a side)";
  else if (image.step < static_cast<std::size_t>(image.width) * bytes || image.step % bytes != 0)
    why << "step " << image.step << " does not hold a row of " << image.width << " " << image.encoding << " pixels";
  else if (image.data_bytes != static_cast<std::size_t>(image.step) * image.height)
    why << "data of " << image.data_bytes << " bytes for " << image.height << " rows of " << image.step << " bytes";
  return why.str();
}

/// Numbers as "[a b c]" for a reason.
inline std::string formatList(const std::vector<double>& values)
{
  std::ostringstream out;
  out << "[";
  for (std::size_t i = 0; i < values.size(); ++i)
    out << (i ? " " : "") << values[i];
  out << "]";
  return out.str();
}

/// The fields of a sensor_msgs/CameraInfo the pipeline uses (K) and those that must at least be
/// numbers (P, D).
struct CameraInfoFields
{
  std::uint32_t width = 0, height = 0;
  std::array<double, 9> K{};
  std::array<double, 12> P{};
  std::vector<double> D;
};

template <class Info>
CameraInfoFields cameraInfoFields(const Info& m)
{
  CameraInfoFields f;
  f.width = m.width;
  f.height = m.height;
  std::copy(m.K.begin(), m.K.end(), f.K.begin());
  std::copy(m.P.begin(), m.P.end(), f.P.begin());
  f.D.assign(m.D.begin(), m.D.end());
  return f;
}

/// A pinhole camera the pipeline can project with: a size, K = [fx 0 cx; 0 fy cy; 0 0 1] with
/// finite entries and focal lengths > 0, P finite (all zero: not given; else its focal lengths
/// > 0), D finite.
inline std::string checkCameraInfo(const CameraInfoFields& info)
{
  std::ostringstream why;
  auto finite = [](const auto& values) {
    return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
  };
  if (info.width == 0 || info.height == 0 || info.width > kMaxImageSide || info.height > kMaxImageSide)
    why << "camera_info of " << info.width << "x" << info.height << " pixels";
  else if (!finite(info.K))
    why << "camera_info K is not finite";
  else if (!(info.K[0] > 0.0 && info.K[4] > 0.0))
    why << "camera_info has no focal lengths (K fx " << info.K[0] << ", fy " << info.K[4] << ")";
  else if (info.K[1] != 0.0 || info.K[3] != 0.0 || info.K[6] != 0.0 || info.K[7] != 0.0 || info.K[8] != 1.0)
    why << "camera_info K is not [fx 0 cx; 0 fy cy; 0 0 1]";
  else if (!finite(info.P))
    why << "camera_info P is not finite";
  else if (std::any_of(info.P.begin(), info.P.end(), [](double v) { return v != 0.0; }) && !(info.P[0] > 0.0 && info.P[5] > 0.0))
    why << "camera_info P has no focal lengths (fx " << info.P[0] << ", fy " << info.P[5] << ")";
  else if (!finite(info.D))
    why << "camera_info D is not finite";
  else if (std::any_of(info.D.begin(), info.D.end(), [](double v) { return v != 0.0; }))
    why << "camera_info has a non-zero distortion (D " << formatList(info.D)
        << "): the pipeline projects through a pinhole and needs a rectified image (a driver's raw image? "
           "launch/hardware.launch's depth input takes the rectified topic, e.g. kinect2_bridge's sd/image_depth_rect)";
  return why.str();
}

/// What the depth input adapter (launch/hardware.launch) makes of a driver's camera_info, into
/// `out`; "" when the frame may be passed on, else why not. A driver may send with its rectified
/// image the raw camera's camera_info (kinect2_bridge's sd/camera_info serves sd/image_depth and
/// sd/image_depth_rect alike, with the IR lens' D): on an input the driver has rectified
/// (`rectified`), the image follows P (R the identity), so the pipeline gets K from P and D zero.
/// A non-zero D on an input not declared rectified is a distorted image: refused.
inline std::string adaptDriverCameraInfo(const CameraInfoFields& in, bool rectified, CameraInfoFields& out)
{
  out = in;
  const bool distorted = std::any_of(in.D.begin(), in.D.end(), [](double v) { return v != 0.0; });
  if (!distorted)
    return checkCameraInfo(in);
  if (!rectified)
    return "a distorted image (camera_info D " + formatList(in.D) +
           ") on an input that must be rectified: take the driver's rectified topic (kinect2_bridge: sd/image_depth_rect) "
           "and declare it rectified";
  const bool p_given = std::any_of(in.P.begin(), in.P.end(), [](double v) { return v != 0.0; });
  if (!p_given)
    return "camera_info of a rectified image gives no P (the rectified image's projection)";
  if (in.P[1] != 0.0 || in.P[3] != 0.0 || in.P[4] != 0.0 || in.P[7] != 0.0 || in.P[8] != 0.0 || in.P[9] != 0.0 ||
      in.P[10] != 1.0 || in.P[11] != 0.0)
    return "camera_info P is not [fx 0 cx 0; 0 fy cy 0; 0 0 1 0] (a stereo pair's second camera?)";
  out.K = { in.P[0], 0.0, in.P[2], 0.0, in.P[5], in.P[6], 0.0, 0.0, 1.0 };
  out.D.assign(in.D.size(), 0.0);
  return checkCameraInfo(out);
}

/// A joint state: as many positions as names (velocities and efforts: none or as many), names
/// set and unique, every number finite.
template <class JointState>
std::string checkJointState(const JointState& m)
{
  std::ostringstream why;
  if (m.name.size() != m.position.size())
    why << "a joint state has " << m.name.size() << " names and " << m.position.size() << " positions";
  else if (!m.velocity.empty() && m.velocity.size() != m.name.size())
    why << "a joint state has " << m.name.size() << " names and " << m.velocity.size() << " velocities";
  else if (!m.effort.empty() && m.effort.size() != m.name.size())
    why << "a joint state has " << m.name.size() << " names and " << m.effort.size() << " efforts";
  if (!why.str().empty())
    return why.str();
  const std::string positions = jointStateProblem(m.name, m.position);  // names and positions: as the merger takes them
  if (!positions.empty())
    return "a joint state: " + positions;
  for (std::size_t i = 0; i < m.name.size(); ++i)
    if ((!m.velocity.empty() && !std::isfinite(m.velocity[i])) || (!m.effort.empty() && !std::isfinite(m.effort[i])))
      return "a joint state has a velocity or effort of '" + m.name[i] + "' that is not finite";
  return "";
}

/// The cell's I/O (cell_msgs/CellIO): one position and one switch per door name, finite
/// positions, one parking pad per tool name, and the mounted tool "" (none) or one of `tools`
/// (empty: any name).
template <class CellIO>
std::string checkCellIO(const CellIO& m, const std::vector<std::string>& tools)
{
  std::ostringstream why;
  if (m.door_positions.size() != m.door_names.size() || m.door_closed.size() != m.door_names.size())
    why << "cell/io has " << m.door_names.size() << " doors, " << m.door_positions.size() << " positions and "
        << m.door_closed.size() << " switches";
  else if (m.tool_parked.size() != m.tool_names.size())
    why << "cell/io has " << m.tool_names.size() << " tools and " << m.tool_parked.size() << " parking pads";
  else if (!std::all_of(m.door_positions.begin(), m.door_positions.end(), [](double v) { return std::isfinite(v); }))
    why << "cell/io has a door position that is not finite";
  else if (!m.mounted_tool.empty() && !tools.empty() && std::find(tools.begin(), tools.end(), m.mounted_tool) == tools.end())
    why << "cell/io names the mounted tool '" << m.mounted_tool << "', which is not one of the configured tools";
  return why.str();
}

/// `actual` is the frame an input must be in.
inline std::string checkFrame(const std::string& actual, const std::string& expected)
{
  return actual == expected ? "" : "frame_id '" + actual + "', expected '" + expected + "'";
}

/// The data stamps of one input: set (not 0), not in the future (more than max_future_s ahead of
/// the receiver's clock), not going back (more than max_back_s behind the newest accepted one;
/// infinity: not checked, e.g. where the health monitor judges it).
class StampCheck
{
public:
  /// `allow_unset`: a stamp of 0 passes (a state whose stamp nothing uses, e.g. the cell's I/O,
  /// which tools and tests publish latched without one); it is not taken as the newest.
  explicit StampCheck(double max_future_s = 0.1, double max_back_s = std::numeric_limits<double>::infinity(),
                      bool allow_unset = false)
    : max_future_s_(max_future_s), max_back_s_(max_back_s), allow_unset_(allow_unset)
  {
  }

  /// "" when the stamp may be used. `now_s` <= 0: the clock does not run yet (simulated time
  /// before the first /clock), so the future is not judged. A stamp that went back is a fault
  /// once and then the newest: after a looping bag or a restarted player the input starts
  /// afresh (its consumers see a fault, not an input dead for good).
  std::string check(double stamp_s, double now_s)
  {
    std::ostringstream why;
    if (allow_unset_ && stamp_s == 0.0)
      return "";
    if (!(std::isfinite(stamp_s) && stamp_s > 0.0))
      return "no stamp";
    if (now_s > 0.0 && stamp_s - now_s > max_future_s_)
    {
      why << "stamp " << stamp_s - now_s << " s in the future (max " << max_future_s_ << " s)";
      return why.str();
    }
    const bool back = has_newest_ && newest_s_ - stamp_s > max_back_s_;
    if (back)
      why << "stamp went back " << newest_s_ - stamp_s << " s (max " << max_back_s_ << " s)";
    if (back || !has_newest_ || stamp_s > newest_s_)
      newest_s_ = stamp_s;
    has_newest_ = true;
    return why.str();
  }

  double maxFutureS() const { return max_future_s_; }

private:
  double max_future_s_, max_back_s_;
  bool allow_unset_;
  bool has_newest_ = false;
  double newest_s_ = 0.0;
};

/// The inputs a nodelet rejected, per input (its topic), for the diagnostics: how many, the last
/// reason and when (steady seconds).
class InputFaults
{
public:
  struct Entry
  {
    std::uint64_t accepted = 0, rejected = 0;
    std::string last_reason;
    double last_rejected_s = -1.0;
  };

  /// Inputs are listed from the start (0 rejected), so that the diagnostics show every one.
  explicit InputFaults(const std::vector<std::string>& inputs = {})
  {
    for (const auto& input : inputs)
      entries_[input];
  }

  void accept(const std::string& input) { ++entries_[input].accepted; }
  void reject(const std::string& input, const std::string& why, double steady_s)
  {
    Entry& e = entries_[input];
    ++e.rejected;
    e.last_reason = why;
    e.last_rejected_s = steady_s;
  }

  std::uint64_t rejected() const
  {
    std::uint64_t n = 0;
    for (const auto& e : entries_)
      n += e.second.rejected;
    return n;
  }
  /// "input: last reason" of each input rejected within `window_s` before `now_s`.
  std::vector<std::string> recent(double now_s, double window_s) const
  {
    std::vector<std::string> out;
    for (const auto& e : entries_)
      if (e.second.rejected > 0 && now_s - e.second.last_rejected_s <= window_s)
        out.push_back(e.first + ": " + e.second.last_reason);
    return out;
  }
  /// "inputs rejected: a: why; b: why" of recent(), or "" when none (a diagnostics summary).
  std::string recentSummary(double now_s, double window_s) const
  {
    std::string summary;
    for (const auto& r : recent(now_s, window_s))
      summary += (summary.empty() ? "inputs rejected: " : "; ") + r;
    return summary;
  }
  const std::map<std::string, Entry>& entries() const { return entries_; }

private:
  std::map<std::string, Entry> entries_;
};

/// The counts as key-value pairs of a diagnostic status (anything with add(key, value), e.g.
/// diagnostic_updater::DiagnosticStatusWrapper): "<input> rejected" and "<input> last rejection".
template <class Status>
void addInputFaults(Status& status, const InputFaults& faults)
{
  for (const auto& entry : faults.entries())
  {
    status.add(entry.first + " rejected", std::to_string(entry.second.rejected));
    if (!entry.second.last_reason.empty())
      status.add(entry.first + " last rejection", entry.second.last_reason);
  }
}

}  // namespace cell_model
