// config/safety_manager.yaml (and the launch file's additions) through the strict reader: every
// key with its type, the rules' ranges and couplings (SafetyConfig::validate), the black channel's
// allow-lists. Where things are kept (~event_log_file, ~state_file, ~key_file) is read by the
// nodelet and not part of the configuration's hash: it does not change a decision. ROS-free.
#pragma once

#include <string>
#include <vector>

#include "cell_model/config_reader.h"
#include "safety_manager/safety_logic.h"

namespace safety_manager
{

struct SafetyManagerConfig
{
  SafetyConfig rules;
  std::string initial_phase;             ///< "" or one of SO, QA, AF, FP, MF
  double rate_hz = 100.0;                ///< speed commands at least this often
  std::string controller = "/simulator";  ///< receiver of the speed and robot-request telegrams
  std::string phase_receiver = "/scanner_zones";
  std::vector<std::string> distance_senders{ "/distance_fusion" }, scanner_senders{ "/scanner_zones" },
      command_senders{ "/gesture_commander" }, request_senders{ "/safety_request" };
};

/// Reads every key but the three file paths (allowed); throws cell_model::ConfigError naming the
/// key. The caller reads the paths and finishes `r`.
SafetyManagerConfig readSafetyManagerConfig(cell_model::ConfigReader& r);

}  // namespace safety_manager
