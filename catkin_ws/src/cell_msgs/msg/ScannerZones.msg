# The laser scanners' verdict on the cell, one per evaluation (paper section 4.2: the diverse,
# independent second channel). ok = false means: do not trust it, whatever else it says.
Header header                     # stamp: the newest scan used; frame_id: cell
bool ok                           # every scanner healthy, the reference and the zone bank known
string[] reasons                  # why not, one line each
string bank                       # the active zone bank ("" when none applies)
bool protective_intruded          # a person in the active bank's protective zone
string[] warning_zones            # the active bank's warning zones ...
bool[] warning_intruded           # ... and whether a person is in each
uint32 persons_in_cabin
float64 min_robot_distance_m      # d_0 of the nearest person to the robot's footprint (fig. 17); -1 with nobody seen
ScannerPerson[] persons
SensorHealth[] scanners           # the health of each scanner

string config_hash                # of the scanners' effective configuration (config/scanner_zones.yaml and the nodelet's parameters)
