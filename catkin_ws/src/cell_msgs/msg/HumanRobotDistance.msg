# True minimum human-robot distance (simulator ground truth; never read by the pipeline).
Header header                     # stamp of the simulated instant; frame_id: cell
float64 min_distance_m            # over all people; +inf when nobody is in the world
string closest_person
PersonDistance[] people
