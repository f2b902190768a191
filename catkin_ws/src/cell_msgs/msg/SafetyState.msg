# The safety manager's state: what it commands and why (paper sections 2, 3.1, 4, 6.3).
Header header                     # stamp: when it was decided (ROS clock: /clock in simulation)
string state                      # STARTING, STOPPED, FULL_SPEED, REDUCED_SPEED, COLLABORATIVE_CAP, PROTECTIVE_STOP, EMERGENCY_STOP
uint8 mode                        # as cell_msgs/SpeedCommand: MODE_RUN, MODE_PROTECTIVE_STOP, MODE_EMERGENCY_STOP
string rule                       # the rule that decided
string[] reasons                  # the inputs behind it, one line each
float64 scaling
bool speed_limit_active
float64 speed_limit_mm_s
bool spindle_allowed
bool reset_needed
string phase                      # SO, QA, AF, FP, MF or unknown
bool communication_active
bool enter_requested
bool event_log_ok                 # the event log's last write and fsync succeeded
string event_log_error            # else what failed (a fault: the events are not being kept)
bool state_file_ok                # the emergency-stop latch was saved
string state_file_error

float64 d_min_m                   # the thresholds in force (the configured ones, d_min raised to S_p when in use)
float64 d_max_m
string config_hash                # of the safety manager's effective configuration (config/safety_manager.yaml)
string distance_config_hash       # of the depth pipeline's, as in the last fused distance ("" before one)
string scanner_config_hash        # of the scanners', as in the last scanner state ("" before one)
