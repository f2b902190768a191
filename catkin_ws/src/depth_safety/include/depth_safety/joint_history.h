// Recent joint states, and the joint positions at any instant between them: what the depth
// pipeline uses to know where the robot was when a frame was taken. Merged per joint name (as
// cell_model::JointStateMerger, with history): the robot driver and the door PLC publish
// separately and at their own rates, so each joint keeps its own series of stamps. A joint that is
// missing or too old at the instant asked for is named, never read as zero or closed.
#pragma once

#include <deque>
#include <map>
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
  /// Keeps `keep_s` seconds of samples per joint (at least two).
  explicit JointHistory(double keep_s = 2.0) : keep_s_(keep_s) {}

  /// Joints that may be held longer than the caller's extrapolation limit (a joint published
  /// slowly, such as a door by the PLC at 10 Hz): joint -> seconds.
  void setMaxHold(std::map<std::string, double> per_joint) { max_hold_ = std::move(per_joint); }

  /// Adds each joint of the sample to its own series. Throws std::invalid_argument when names and
  /// positions differ in number. A joint's sample older than that joint's newest (time going
  /// backwards, e.g. a looping bag) restarts that joint's series; other joints keep theirs.
  void add(JointSample sample);

  /// Every joint seen, each interpolated between its two samples around `stamp_s`, or its newest
  /// held when `stamp_s` is at most `max_extrapolation_s` (or the joint's own setMaxHold) newer.
  /// Throws std::runtime_error naming every joint that cannot be given (none yet, too old, older
  /// than every sample).
  cell_model::JointPositions at(double stamp_s, double max_extrapolation_s) const;

  /// Every joint seen, each at its newest sample at or before `stamp_s`, when that is at most
  /// `max_hold_s` (or the joint's own) older. Samples after `stamp_s` are not looked at, so that
  /// the answer does not depend on whether they have arrived yet: once settledAt(stamp_s), it is
  /// final. Throws std::runtime_error naming the joints otherwise.
  cell_model::JointPositions heldAt(double stamp_s, double max_hold_s) const;

  /// Whether heldAt(stamp_s) can no longer change with samples still to come (in order): for
  /// every joint, a sample at or after `stamp_s` is in, or its next sample is due (its newest +
  /// its last interval) after `stamp_s`.
  bool settledAt(double stamp_s) const;

  /// "" when every one of `joints` has been seen; otherwise "joint states: no a, b yet".
  std::string missing(const std::vector<std::string>& joints) const;

  bool empty() const { return series_.empty(); }
  /// The newest stamp of any joint (0 when empty).
  double newestStamp() const;
  /// Every joint at its newest sample.
  cell_model::JointPositions newest() const;
  void clear() { series_.clear(); }

private:
  struct Point
  {
    double stamp_s, position;
  };
  struct Series
  {
    std::deque<Point> points;
    double interval_s = 0.0;  // between the last two points
  };
  double holdOf(const std::string& joint, double fallback) const;

  double keep_s_;
  std::map<std::string, double> max_hold_;
  std::map<std::string, Series> series_;
};

}  // namespace depth_safety
