// Health of a depth camera (paper section 6.3), or of a laser scanner (scans and beams for frames
// and pixels): frame rate F against F_th, invalid ("black")
// pixels n_B against n_th, stale or out-of-order stamps, an image repeated unchanged, malformed
// frames. A camera is healthy only while every check passes; no frame at all is a fault.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace cell_model
{

struct HealthConfig
{
  double min_rate_hz = 20.0;           ///< F_th (the Kinect runs at 30 Hz)
  double max_invalid_fraction = 0.3;   ///< n_th / pixels
  double max_age_s = 0.2;              ///< steady time since the last frame before it is stale
  int max_repeats = 2;                 ///< identical frames in a row before "frozen"
  double rate_window_s = 1.0;          ///< F is measured over the stamps of this window
  std::string frame_name = "frame";    ///< what the reasons call one input ("scan" for a scanner)
  std::string element_name = "pixels"; ///< ... and its elements ("beams")
  void validate() const;               ///< throws std::invalid_argument naming the field
};

struct HealthReport
{
  bool ok = false;
  std::vector<std::string> reasons;  ///< empty when ok
  double rate_hz = 0.0;
  double invalid_fraction = 1.0;
  double age_s = 0.0;                ///< steady seconds since the last frame
  int repeats = 0;
};

/// Feeds on frames (data stamps and steady arrival times, both seconds) and says whether the
/// camera can be trusted. Not thread-safe.
class SensorHealthMonitor
{
public:
  explicit SensorHealthMonitor(const HealthConfig& config);

  /// A well-formed frame: its stamp, when it arrived (steady clock), its invalid pixel count,
  /// and a hash of its content (to see a frozen image).
  void onFrame(double stamp_s, double arrival_s, std::size_t invalid_pixels, std::size_t pixels, std::uint64_t content_hash);
  /// A frame that cannot be used (wrong size or encoding, no camera_info, no TF, no joint
  /// state...): the camera is at fault until the next good frame.
  void onMalformed(double arrival_s, const std::string& why);
  HealthReport evaluate(double now_s) const;

private:
  HealthConfig config_;
  std::deque<double> stamps_;
  bool any_ = false;
  double last_stamp_ = 0.0, last_arrival_ = 0.0;
  double invalid_fraction_ = 1.0;
  std::uint64_t last_hash_ = 0;
  int repeats_ = 0;
  bool backwards_ = false;
  std::string malformed_;
};

/// FNV-1a over the bytes, 8 at a time: cheap enough for every frame.
std::uint64_t contentHash(const std::uint8_t* data, std::size_t bytes);

}  // namespace cell_model
