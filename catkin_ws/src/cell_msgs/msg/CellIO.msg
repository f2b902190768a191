# The cell's inputs and outputs as the Safety PLC sees them.
Header header

string[] door_names               # sliding_door_left, sliding_door_right, hinged_door_left, hinged_door_right
float64[] door_positions          # m (sliding) or rad (hinged), 0 = closed
bool[] door_closed                # the door's closed switch (magnetic switch)

string[] tool_names               # spindle, fluidjet_lance, qa_head
bool[] tool_parked                # the tool's parking pad in the depot is pressed
string mounted_tool               # tool on the flange ("" = none)

bool spindle_running              # spindle motion sensor
bool emergency_stop_pressed       # the cell's emergency-stop button
