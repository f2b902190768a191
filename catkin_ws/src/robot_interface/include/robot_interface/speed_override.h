// From the safety manager's speed command to the robot controller's speed override (ABB: the
// panel's speed ratio, 0-100 %), and the watch on the safety PLC's safe I/O image. ROS-free.
//
// WHAT THIS IS NOT: the override is a convenience channel over the plant network (RWS). It is not
// a safety function and never stops the robot on its own account. Every stop, and the collaborative
// speed cap, is the safety PLC's: the safety manager's decision reaches SafeMove through the safe
// I/O (Safe Tool Zone / Safe Operating Stop, Safe Stand Still, the safe speed limit), which stops
// the robot whatever the network does. The adapter lowers the override with a stop (to 0) only so
// that the program does not jerk forward at full speed when the stop is lifted, and it checks that
// the safe I/O image shows every stop and cap the safety manager commanded: a stop commanded and
// not shown there within stop_confirm_s is a fault it reports, since then only the network would be
// slowing the robot.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace robot_interface
{

/// The safety manager's speed command (cell_msgs/SpeedCommand), as the adapter uses it.
struct SpeedCommand
{
  enum class Mode
  {
    Run,
    ProtectiveStop,
    EmergencyStop
  };
  Mode mode = Mode::ProtectiveStop;
  double scaling = 0.0;  ///< 0..1 of the programmed speed (eq. 10)
  bool speed_limit_active = false;
  double speed_limit_mm_s = 0.0;
};

/// The safety PLC's safe I/O image (cell_msgs/SafeIO): what the safety functions are doing.
struct SafeIOImage
{
  bool protective_stop = false;  ///< SafeMove Safe Tool Zone / Safe Operating Stop asserted
  bool emergency_stop = false;   ///< Safe Stand Still asserted
  bool speed_limit_active = false;
  double speed_limit_mm_s = 0.0;
};

struct OverrideConfig
{
  int max_ratio_percent = 100;      ///< the override at scaling 1
  int min_step_percent = 1;         ///< smaller changes are not sent
  double refresh_s = 1.0;           ///< the same ratio is sent again this often (a controller restarted, a pendant change)
  double command_max_age_s = 0.15;  ///< steady seconds a speed command stays in force
  double safe_io_max_age_s = 0.2;   ///< steady seconds a safe I/O image stays in force
  double stop_confirm_s = 0.1;      ///< a commanded stop or cap must show in the safe I/O within this
  /// > 0: the programmed TCP speed (mm/s) the ratio is also capped by for a commanded speed limit
  /// (ratio <= limit / programmed): the cap then holds on the network side as well. 0: SafeMove's alone.
  double programmed_speed_mm_s = 0.0;
  void validate() const;  ///< throws std::invalid_argument naming the field
};

struct OverrideDecision
{
  int ratio_percent = 0;            ///< the override the controller should have
  bool send = false;                ///< send it now (changed, or due for a refresh)
  std::vector<std::string> faults;  ///< why the override is 0, or what the safe I/O does not confirm
  bool ok() const { return faults.empty(); }
};

/// Keeps the newest command and safe I/O image and says what to send. Times: steady seconds.
class OverrideAdapter
{
public:
  explicit OverrideAdapter(const OverrideConfig& config);  ///< validates
  void onCommand(const SpeedCommand& command, double steady_s);
  void onSafeIO(const SafeIOImage& image, double steady_s);
  /// Pure: the same inputs give the same decision.
  OverrideDecision decide(double steady_s) const;
  /// The controller took `ratio` (true) or refused / could not be reached (false).
  void onSent(int ratio_percent, bool accepted, double steady_s);
  const OverrideConfig& config() const { return config_; }

  /// The ratio for a command in force (no staleness considered): floor(scaling x max), 0 for a stop.
  int ratioFor(const SpeedCommand& command) const;

private:
  OverrideConfig config_;
  bool has_command_ = false, has_io_ = false;
  SpeedCommand command_;
  SafeIOImage io_;
  double command_s_ = 0.0, io_s_ = 0.0;
  double stop_since_s_ = -1.0, cap_since_s_ = -1.0;  // when the command asked for a stop / a cap
  bool has_sent_ = false;
  int sent_ratio_ = -1;
  double sent_s_ = -std::numeric_limits<double>::infinity();
};

}  // namespace robot_interface
