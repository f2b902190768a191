# The laser scanners' channel (paper section 4.2), for the scanner_zones/ScannerZones nodelet.
# Coordinates: the `cell` frame (x along the track, y towards the operator side, metres). The
# scanners' layout and poses are in config/sensors.yaml; the reference (what belongs in the
# cell) is the cell description cut at their scan plane, following the joint states.
scanners: [scanner_1, scanner_2]
reference:
  band_m: 0.05          # half-thickness of the cut around the scan plane
  tolerance_m: 0.05     # a scan point this close to the reference belongs to it
  resolution_m: 0.01
  min_xy: [-4.0, -3.5]  # the reference covers this box; beyond it nothing is reference
  max_xy: [4.0, 3.5]
detection:
  cluster_gap_m: 0.15        # points closer than this are one cluster (the two sides of a leg seen by the two scanners)
  min_width_m: 0.07          # detection capability (SZ-V32N: 70 mm)
  min_points: 3
  leg_pair_distance_m: 0.6   # two clusters this close are one person's legs
tracking:
  gate_m: 0.5           # a person found this close to a track's last position is that track
  hold_s: 1.0           # a person not seen (hidden) is held where last seen this long ...
  exit_margin_m: 0.4    # ... unless last seen this close to the cabin's border (leaving)
health:
  min_rate_hz: 25.0     # the scanners send a scan about every 30 ms
  max_invalid_fraction: 0.5
  max_age_s: 0.15       # steady seconds without a scan (5 periods) before the scanner is silent
  max_repeats: 3        # identical scans in a row before "frozen"
max_scan_skew_s: 0.1    # the two scanners' newest scans must be this close (data time): 3 scan
                        # periods; a scan or two queued behind the other's on a busy host is not a
                        # lagging scanner (seen at 0.079 s on 2 cores), a silent one is max_age_s's
max_joint_age_s: 0.2    # steady seconds without joint states before the reference is stale
cabin: [[-2.5, -1.8], [2.5, -1.8], [2.5, 1.8], [-2.5, 1.8]]
# Zone banks, the first that applies is active. phases: the working phases it is for (SO, QA,
# AF, FP, MF; none listed: any, also while the phase is unknown); doors: any, closed or open.
banks:
  # Automatic finishing and fluid-jet polishing (section 3.1): nobody may be in the cabin.
  - name: automatic
    phases: [AF, FP]
    protective: cabin
  # Collaborative phases: the track corridor is protective; the robot's half of the cabin and
  # the table's robot side warn.
  - name: collaborative
    protective: [[-2.5, -1.8], [2.5, -1.8], [2.5, -0.45], [-2.5, -0.45]]
    warnings:
      - {name: robot_side, polygon: [[-2.5, -1.8], [2.5, -1.8], [2.5, 0.1], [-2.5, 0.1]]}
      - {name: cabin, polygon: cabin}
