# The safety manager (safety_manager/SafetyManager): the cell's Safety PLC and SafeMove rules.
# Loaded into the nodelet's private namespace by launch/include/safety_manager.launch.
d_min_m: 0.05                 # at or below: Safe Tool Zone (paper section 6.4)
d_max_m: 0.25                 # above: full speed; in between: reduced
hysteresis_m: 0.03            # back up a level only above the threshold plus this ...
resume_dwell_s: 0.5           # ... for this long (steady s)
continuous_scaling: false     # false: the constant v_slow of the experiments; true: eq. 10's alpha
v_slow_mm_s: 20.0
collaborative_cap_mm_s: 250.0 # ISO 10218-1: open doors, speed limitation on, cameras failed with the cell empty
motion_at_start: true         # no start gesture needed (the gesture tracking is not there yet)
initial_phase: MF             # SO, QA, AF, FP, MF (changed on safety/set_phase)
command_publishers: []        # node names whose safety/command and safety/set_phase count
event_log_file: ""            # also append the events here
rate_hz: 100.0                # speed commands at least this often (steady timer)
inputs:                       # each must keep coming at least this often (steady s)
  distance: {max_age_s: 0.1}
  scanners: {max_age_s: 0.1}
  cell_io: {max_age_s: 0.2}
  joint_states: {max_age_s: 0.05}
