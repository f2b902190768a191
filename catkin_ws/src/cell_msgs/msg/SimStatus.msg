# The simulator's own state, once per second and when a scenario ends.
Header header
string scenario
float64 sim_time_s                # since the scenario start
float64 duration_s                # scenario length
float64 real_time_factor          # simulated seconds per wall second over the last second
bool lockstep
bool finished                     # the scenario has run to its end
string[] active_faults
