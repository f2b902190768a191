// Recent joint states, and the joint positions at any instant between them: what the depth
// pipeline uses to know where the robot was when a frame was taken.
#pragma once

#include <deque>
#include <string>
#include <vector>

#include "cell_model/cell_model.h"

namespace depth_safety
{

struct JointSample
{
  double stamp_s = 0.0;  ///< the instant the positions belong to (data time, seconds)
  std::vector<std::string> names;
  std::vector<double> positions;  ///< rad or m, same order as names
};

class JointHistory
{
public:
  /// Keeps `keep_s` seconds of samples (at least two).
  explicit JointHistory(double keep_s = 2.0) : keep_s_(keep_s) {}

  /// Throws std::invalid_argument when names and positions differ in number. A sample older than
  /// the newest (time going backwards, e.g. a looping bag) clears the history first.
  void add(JointSample sample);

  /// Linear interpolation between the two samples around `stamp_s`, or the newest sample when
  /// `stamp_s` is at most `max_extrapolation_s` newer than it. Throws std::runtime_error saying
  /// why otherwise (empty, too new, older than every sample).
  cell_model::JointPositions at(double stamp_s, double max_extrapolation_s) const;

  /// The positions of the newest sample at or before `stamp_s`, when it is at most `max_hold_s`
  /// older. Samples after `stamp_s` are not looked at, so that the answer does not depend on
  /// whether they have arrived yet: once settledAt(stamp_s), it is final. Throws
  /// std::runtime_error saying why otherwise (empty, too old, older than every sample).
  cell_model::JointPositions heldAt(double stamp_s, double max_hold_s) const;

  /// Whether heldAt(stamp_s) can no longer change with samples still to come (in order): a
  /// sample at or after `stamp_s` is in, or the next sample is due (newest + the last interval
  /// between samples) after `stamp_s`.
  bool settledAt(double stamp_s) const;

  bool empty() const { return samples_.empty(); }
  double newestStamp() const { return samples_.empty() ? 0.0 : samples_.back().stamp_s; }
  /// The newest sample; only when !empty().
  const JointSample& newest() const { return samples_.back(); }
  void clear() { samples_.clear(); }

  /// The positions of one sample as a map.
  static cell_model::JointPositions positions(const JointSample& sample);

private:
  double keep_s_;
  double interval_s_ = 0.0;  // between the last two samples
  std::deque<JointSample> samples_;
};

}  // namespace depth_safety
