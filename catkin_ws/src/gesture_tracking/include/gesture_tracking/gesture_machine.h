// The paper's gesture set (section 7.1) as a state machine over the tracked people of the outer
// cameras: a pose held long enough becomes a command for the safety manager. ROS-free.
//
// Poses (the person's own left and right; "raised": hand above the shoulder, forearm up):
//   activate communication    right hand raised alone, open        (ours: the paper shows it only in fig. 22a)
//   deactivate communication  right hand raised alone, closed      (ours, fig. 22b)
//   request to enter          left hand raised alone, open         (ours: opens the doors)
//   start motion              both raised, both open
//   stop motion               both raised, both closed
//   speed limitation on       both raised, right open, left closed (held about 5 s)
//   speed limitation off      both raised, left open, right closed (held about 5 s)
// Nothing but "activate" counts while communication is off, so that people walking by trigger
// nothing; once it is on, only the person who activated it (the engaged one) commands, until
// they deactivate it, leave the view (lost_s) or give no command for idle_timeout_s.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gesture_tracking/skeleton_estimator.h"
#include "cell_model/safety_commands.h"

namespace gesture_tracking
{

/// The safety manager's commands (cell_msgs/SafetyCommand's numbers).
using cell_model::Command;
using cell_model::commandKey;
using cell_model::commandName;
using cell_model::kCommands;

struct HandObservation
{
  bool raised = false;
  HandState state = HandState::Unknown;
  double confidence = 0.0;
};

struct PersonObservation
{
  int id = 0;  ///< the tracker's id (per camera)
  HandObservation left, right;
};

/// The command a pose asks for, if any (uncertain hand states ask for none).
bool poseCommand(const PersonObservation& person, double min_confidence, Command& command);

struct GestureConfig
{
  /// How long each pose must be held (s of data time), by Command.
  std::array<double, kCommands> hold_s{ { 1.5, 1.5, 1.0, 0.5, 5.0, 5.0, 1.5 } };
  double max_gap_s = 0.3;          ///< frames without the pose (or with unsure hands) tolerated within a hold
  double min_confidence = 0.5;     ///< a hand state counts from this confidence
  double lost_s = 2.0;             ///< the engaged person not seen this long: communication off
  double idle_timeout_s = 120.0;   ///< no command for this long: communication off
  void validate() const;           ///< throws std::invalid_argument naming the key
};

struct CommandEvent
{
  Command command;
  double stamp_s = 0.0;  ///< of the frame that completed the gesture
  std::string camera;
  int person = 0;
  std::string reason;  ///< "gesture", "engaged person lost", "idle", "camera lost"
};

class GestureMachine
{
public:
  explicit GestureMachine(const GestureConfig& config);

  /// One frame of one camera: every person it shows (by the tracker's id). Returns the commands
  /// this frame completes.
  std::vector<CommandEvent> update(const std::string& camera, double stamp_s,
                                   const std::vector<PersonObservation>& people);
  /// The camera's data stopped or went bad: its people are gone (communication off if one of
  /// them was engaged).
  std::vector<CommandEvent> cameraLost(const std::string& camera, double stamp_s);

  bool communicationActive() const { return engaged_.has_value(); }
  /// "camera/id" of the engaged person, or "" when communication is off.
  std::string engagedPerson() const;

private:
  struct Key
  {
    std::string camera;
    int id = 0;
    bool operator<(const Key& o) const { return camera != o.camera ? camera < o.camera : id < o.id; }
    bool operator==(const Key& o) const { return camera == o.camera && id == o.id; }
  };
  struct Hold
  {
    bool holding = false;
    Command pose = Command::StopMotion;
    double since_s = 0.0, last_pose_s = 0.0, last_seen_s = 0.0;
    bool fired = false;
  };
  CommandEvent deactivate(double stamp_s, const std::string& reason);

  GestureConfig config_;
  std::map<Key, Hold> holds_;
  std::optional<Key> engaged_;
  double last_command_s_ = 0.0;
};

}  // namespace gesture_tracking
