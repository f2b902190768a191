# Open or close a door. The sliding doors are automatic; hinged doors move only by hand
# (a person's action in the simulator), so a command to them is refused.
Header header
string door                       # name as in CellIO.door_names
bool open
