# Paper fig. 18: cameras working, the robot polishes at 50 mm/s; a person approaches until the
# distance falls below d_max = 0.25 m (slow down to 20 mm/s) and d_min = 0.05 m (Safe Tool Zone
# stop), then leaves (automatic resume). The safety manager drives the speed; the controller
# emulation stops by itself if its speed commands stop coming.
name: fig18_slowdown_stop
description: approach, slow down, protective stop and resume with working cameras
duration_s: 16
seed: 18
robot:
  tool: spindle
  loop: true
  require_speed_command: true
  program:
    - {axes: [-0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0]}
    - {axes: [0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0], speed_mm_s: 50}
cell:
  doors: {sliding_door_left: open}
people:
  - name: operator
    sex: male
    percentile: 50
    start: {xy: [-2.2, 0.6], heading_deg: 0}
    actions:
      - {at: 0.5, walk: {to: [[-0.95, 0.45]], speed_mps: 0.6}}
      - {at: 3.5, reach: {target: [-0.25, 0.5, 1.08], hand: right, duration_s: 5}}
      - {at: 9.0, walk: {to: [[-2.2, 0.6]], speed_mps: 1.0}}
