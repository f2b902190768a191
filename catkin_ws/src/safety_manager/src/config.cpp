#include "safety_manager/config.h"

#include <stdexcept>
#include <utility>

namespace safety_manager
{

SafetyManagerConfig readSafetyManagerConfig(cell_model::ConfigReader& r)
{
  SafetyManagerConfig m;
  SafetyConfig& c = m.rules;
  r.get("d_min_m", c.d_min_m);
  r.get("d_max_m", c.d_max_m);
  r.get("hysteresis_m", c.hysteresis_m);
  r.get("resume_dwell_s", c.resume_dwell_s);
  r.get("continuous_scaling", c.continuous_scaling);
  r.get("v_slow_mm_s", c.v_slow_mm_s);
  r.get("collaborative_cap_mm_s", c.collaborative_cap_mm_s);
  r.get("motion_at_start", c.motion_at_start);
  r.get("start_settle_s", c.start_settle_s);
  r.get("fault_clear_s", c.fault_clear_s);
  r.get("min_stop_s", c.min_stop_s);
  r.get("max_future_stamp_s", c.max_future_stamp_s);
  r.get("max_stamp_step_back_s", c.max_stamp_step_back_s);
  r.get("required_joints", c.required_joints);
  r.get("inputs/distance/max_age_s", c.distance.max_age_s);
  r.get("inputs/scanners/max_age_s", c.scanners.max_age_s);
  r.get("inputs/cell_io/max_age_s", c.cell_io.max_age_s);
  r.get("inputs/joint_states/max_age_s", c.joint_states.max_age_s);
  for (const std::string& joint : r.keys("inputs/joint_states/per_joint_max_age_s"))
    r.get("inputs/joint_states/per_joint_max_age_s/" + joint, c.joint_max_age_s[joint]);
  try
  {
    c.validate();
  }
  catch (const std::invalid_argument& e)
  {
    r.check(false, std::string("parameter ~") + e.what());
  }
  r.get("initial_phase", m.initial_phase);
  r.check(m.initial_phase.empty() || parsePhase(m.initial_phase) != Phase::Unknown,
          "parameter ~initial_phase: '" + m.initial_phase + "' is not one of SO, QA, AF, FP, MF");
  r.get("rate_hz", m.rate_hz, cell_model::Range::closed(10.0, 1000.0));  // the controller stops without valid telegrams
  r.getNonEmpty("controller", m.controller);
  r.getNonEmpty("phase_receiver", m.phase_receiver);
  for (const auto& [name, list] : { std::pair<const char*, std::vector<std::string>*>{ "distance_senders", &m.distance_senders },
                                    { "scanner_senders", &m.scanner_senders },
                                    { "command_senders", &m.command_senders },
                                    { "request_senders", &m.request_senders } })
  {
    r.get(name, *list);
    r.check(!list->empty(), std::string("parameter ~") + name + " must name at least one sender");
  }
  r.allow("event_log_file");
  r.allow("state_file");
  r.allow("key_file");
  return m;
}

}  // namespace safety_manager
