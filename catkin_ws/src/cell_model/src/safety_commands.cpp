#include "cell_model/safety_commands.h"

#include <array>

namespace cell_model
{

namespace
{
struct CommandNames
{
  const char* name;  ///< for people
  const char* key;   ///< for configuration files
};
constexpr std::array<CommandNames, kCommands> kCommandNames{ {
    { "activate communication", "activate_communication" },
    { "deactivate communication", "deactivate_communication" },
    { "start motion", "start_motion" },
    { "stop motion", "stop_motion" },
    { "speed limitation on", "speed_limit_on" },
    { "speed limitation off", "speed_limit_off" },
    { "request to enter", "request_enter" },
} };
}  // namespace

const char* commandName(Command command)
{
  const auto i = static_cast<std::size_t>(command);
  return i < kCommands ? kCommandNames[i].name : "unknown";
}

const char* commandKey(Command command)
{
  const auto i = static_cast<std::size_t>(command);
  return i < kCommands ? kCommandNames[i].key : "unknown";
}

}  // namespace cell_model
