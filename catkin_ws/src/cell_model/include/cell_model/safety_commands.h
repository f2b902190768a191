// The contactless commands of the cell (the gestures of paper section 7.1) as the safety manager
// takes them: shared by the gesture pipeline that sends them and the safety manager that decides.
#pragma once

#include <cstddef>

namespace cell_model
{

/// Contactless commands (the gestures of section 7.1). The numbers are cell_msgs/SafetyCommand's.
enum class Command
{
  ActivateCommunication = 0,
  DeactivateCommunication = 1,
  StartMotion = 2,
  StopMotion = 3,
  SpeedLimitOn = 4,
  SpeedLimitOff = 5,
  RequestEnter = 6,
};
constexpr std::size_t kCommands = 7;
/// For people: "activate communication", ... ("unknown" out of range).
const char* commandName(Command command);
/// For configuration files: "activate_communication", ... ("unknown" out of range).
const char* commandKey(Command command);

}  // namespace cell_model
