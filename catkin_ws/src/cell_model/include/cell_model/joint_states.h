// Joint states merged per joint name: on a real cell the robot driver and the door PLC publish
// joint states separately and at their own rates, so no one message is the complete state. Each
// joint keeps its own latest position, stamp and arrival; a joint that is missing or stale is
// named, never read as zero or closed. The one place every consumer merges joint states (the depth
// pipeline's history, the scanners' reference, the safety manager's watchdog). ROS-free.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "cell_model/cell_model.h"

namespace cell_model
{

/// How long each joint may stay silent (arrival time, steady seconds): `default_s`, or longer for a
/// joint with its own (a door PLC at 10 Hz beside a robot driver at 200 Hz); never shorter, so
/// that widening the default (a replay) widens every joint's.
struct JointAges
{
  double default_s = 0.1;
  std::map<std::string, double> per_joint;
  double of(const std::string& joint) const;
  void validate() const;  ///< every age in (0, 10) s; throws std::invalid_argument naming it
};

/// Why a joint state cannot be used at all ("": it can): names and positions of different sizes,
/// an empty name, a name twice, a position not finite.
std::string jointStateProblem(const std::vector<std::string>& names, const std::vector<double>& positions);

class JointStateMerger
{
public:
  struct Joint
  {
    double position = 0.0;
    double stamp_s = 0.0;    ///< data time of the message it came in
    double arrival_s = 0.0;  ///< steady time it arrived
  };

  /// Merges one message per name ("" when taken; otherwise why not, and nothing is taken).
  std::string add(const std::vector<std::string>& names, const std::vector<double>& positions, double stamp_s,
                  double arrival_s);

  /// "" when every one of `joints` came within its age at `now_s`; otherwise one line naming the
  /// joints, grouped by what is wrong ("joint_1, joint_2: none for 0.31 s (max 0.1 s); door_a: none
  /// yet").
  std::string stale(const std::vector<std::string>& joints, double now_s, const JointAges& ages) const;

  /// The latest position of every joint seen.
  JointPositions positions() const;
  const std::map<std::string, Joint>& joints() const { return joints_; }
  bool has(const std::string& joint) const { return joints_.count(joint) > 0; }
  void clear() { joints_.clear(); }

private:
  std::map<std::string, Joint> joints_;
};

}  // namespace cell_model
