# Health of one sensor (paper section 6.3), as the safety manager consumes it.
Header header                     # stamp of the newest data judged; frame_id: the sensor's frame
string sensor                     # e.g. kinect_inner_left
bool ok                           # false: do not trust this sensor
string[] reasons                  # why not, one line each
float64 rate_hz                   # frame rate F measured from the data stamps
float64 invalid_fraction          # invalid ("black") pixels n_B / pixels of the newest frame
float64 age_s                     # steady seconds since the newest frame
int32 repeats                     # identical frames in a row
