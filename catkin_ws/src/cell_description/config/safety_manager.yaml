# The safety manager (safety_manager/SafetyManager): the cell's Safety PLC and SafeMove rules.
# Loaded into the nodelet's private namespace by launch/include/safety_manager.launch.
d_min_m: 0.05                 # at or below: Safe Tool Zone (paper section 6.4)
d_max_m: 0.25                 # above: full speed; in between: reduced
hysteresis_m: 0.03            # back up a level only above the threshold plus this ...
resume_dwell_s: 0.5           # ... for this long (data time: the distance's stamps, s)
continuous_scaling: false     # false: the constant v_slow of the experiments; true: eq. 10's alpha
v_slow_mm_s: 20.0
collaborative_cap_mm_s: 250.0 # ISO 10218-1: open doors, speed limitation on, cameras failed with the cell empty
motion_at_start: true         # permission to move at start, without a start gesture (gestures:=true: stop and start by gesture)
fault_clear_s: 1.0            # a camera-side or scanner fault counts until gone this long (steady s): no flapping
start_settle_s: 1.0           # STARTING until the scanners, cell I/O and joint states are good this long (steady s)
min_stop_s: 0.5               # every stop (and a speed reduction) lasts at least this long (steady s), whatever its cause does
max_future_stamp_s: 0.05      # a distance stamped further ahead of the ROS clock is invalid (it would skip the resume dwell)
max_stamp_step_back_s: 0.2    # a distance stamped further back than the newest one is invalid (the fused stamp is its oldest sample's: a frame's result may follow newer joint states' by up to the distance's max_frame_age_s)
required_joints: [track_joint, joint_1, joint_2, joint_3, joint_4, joint_5, joint_6,  # merged per name: each must keep coming (inputs/joint_states)
                  sliding_door_left_joint, sliding_door_right_joint, hinged_door_left_joint, hinged_door_right_joint]
initial_phase: MF             # SO, QA, AF, FP, MF (changed by a SET_PHASE request on safety/request_telegram)
# The black channel (safety_channel): who may send what, by nodelet name (the identity inside each
# signed telegram, not the callerid a publisher writes itself). The key comes from ~key_file; the
# event log and the state file from ~event_log_file and ~state_file (cell.launch: the data folder).
controller: /simulator        # the robot controller: receiver of safety/speed_telegram and robot/request_telegram
phase_receiver: /scanner_zones  # receiver of safety/phase_telegram (the scanners' zone bank follows the phase)
distance_senders: [/distance_fusion]
scanner_senders: [/scanner_zones]
command_senders: [/gesture_commander]
request_senders: [/safety_request, /session_executor, /cell_hmi]  # resets, starts, stops and phases: `rosrun safety_manager safety_request reset`; the polishing session executor (phases, stops); the HMI (an operator's start and reset, which the rules still decide)
rate_hz: 100.0                # speed commands at least this often (steady timer)
inputs:                       # each must keep coming at least this often (steady s); set for the
                              # simulated cell on 2 cores, where the manager's threads stall up to
                              # ~0.1 s under load (a stall must not read as a fault; on a real-time
                              # host lower them)
  distance: {max_age_s: 0.15}   # published at >= 50 Hz
  scanners: {max_age_s: 0.15}   # with every scan (33 Hz) and a watchdog
  cell_io: {max_age_s: 0.3}     # 20 Hz
  joint_states:                 # each required joint (merged per name: the robot driver and the door PLC may publish apart)
    max_age_s: 0.1              # the robot driver: 200 Hz
    per_joint_max_age_s:        # the door PLC: 10 Hz on a real cell (hardware layout), 200 Hz in the simulator's default
      sliding_door_left_joint: 0.3
      sliding_door_right_joint: 0.3
      hinged_door_left_joint: 0.3
      hinged_door_right_joint: 0.3
