# The safety PLC's safe I/O image as the cell sees it (paper section 3.1: the Safety PLC and
# SafeMove): what the safety functions are doing, read back from their safe signals. Published by
# the PLC's driver on a real cell, by the simulator here, on cell/safe_io. The robot interface
# (robot_interface/rws_speed_adapter) watches it: the stops and the speed cap are these signals',
# never the network speed override's.
Header header
bool protective_stop       # SafeMove Safe Tool Zone / Safe Operating Stop asserted (speed 0, motors on)
bool emergency_stop        # Safe Stand Still asserted (brakes on, motors off)
bool speed_limit_active    # SafeMove supervises a safe TCP speed limit
float64 speed_limit_mm_s   # that limit, mm/s (0 when none)
bool reset_needed          # a latched stop waits for its reset
