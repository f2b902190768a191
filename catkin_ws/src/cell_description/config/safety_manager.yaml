# The safety manager (safety_manager/SafetyManager): the cell's Safety PLC and SafeMove rules.
# Loaded into the nodelet's private namespace by launch/include/safety_manager.launch.
d_min_m: 0.05                 # at or below: Safe Tool Zone (paper section 6.4)
d_max_m: 0.25                 # above: full speed; in between: reduced
hysteresis_m: 0.03            # back up a level only above the threshold plus this ...
resume_dwell_s: 0.5           # ... for this long (steady s)
continuous_scaling: false     # false: the constant v_slow of the experiments; true: eq. 10's alpha
v_slow_mm_s: 20.0
collaborative_cap_mm_s: 250.0 # ISO 10218-1: open doors, speed limitation on, cameras failed with the cell empty
motion_at_start: true         # permission to move at start, without a start gesture (gestures:=true: stop and start by gesture)
fault_clear_s: 1.0            # a camera-side or scanner fault counts until gone this long (steady s): no flapping
start_settle_s: 1.0           # STARTING until the scanners, cell I/O and joint states are good this long (steady s)
initial_phase: MF             # SO, QA, AF, FP, MF (changed on safety/set_phase)
command_publishers: []        # node names whose safety/command and safety/set_phase count (cell.launch gestures:=true adds /cell_manager: the gesture commander)
event_log_file: ""            # also append the events here
rate_hz: 100.0                # speed commands at least this often (steady timer)
inputs:                       # each must keep coming at least this often (steady s); set for the
                              # simulated cell on 2 cores, where the manager's threads stall up to
                              # ~0.1 s under load (a stall must not read as a fault; on a real-time
                              # host lower them)
  distance: {max_age_s: 0.15}   # published at >= 50 Hz
  scanners: {max_age_s: 0.15}   # with every scan (33 Hz) and a watchdog
  cell_io: {max_age_s: 0.3}     # 20 Hz
  joint_states: {max_age_s: 0.1}  # 200 Hz
