# The polishing session of `./cell run process:=true`: the part mould_insert_A on the table, the
# tools in the depot, nobody inside. The session executor runs the strategy (its programs and
# tool changes go to the robot controller); when the operator intervenes and the left sliding
# door opens for them, the operator walks in to the part, works at it and leaves.
# Keys: README.md, "Scenario files".
name: process_session
description: a polishing session (QA, AF, QA, FP, QA) with the operator's manual intervention
duration_s: 900
seed: 3
robot:
  tool: ""
  loop: false
  program:
    # At rest above the table: the first program or tool change starts here.
    - {axes: [0.0, 0.0, 0.35, 0.25, 0.0, 0.9, 0.0]}
    - {axes: [0.0, 0.0, 0.35, 0.25, 0.0, 0.9, 0.01], speed_mm_s: 100}
cell:
  doors: {sliding_door_left: closed, sliding_door_right: closed, hinged_door_left: closed, hinged_door_right: closed}
part:
  name: mould_insert_A
  origin: [-0.2, 0.35, 0.86]   # the corner of its top face (RAPID wobj_table: uframe + oframe)
  seed: 7
# The operator of the intervention: they wait at the left sliding door until it is fully open,
# walk in to the part (crossing the left inner camera's view of the robot: the occlusion rule at
# work, no camera fault), work at it by hand, and walk out; the session's confirm is accepted only
# once the scanners see the cabin empty again.
people:
  - name: operator
    sex: female
    percentile: 50
    start: {xy: [-3.4, 0.45], heading_deg: 0}
    start_when_open: sliding_door_left
    actions:
      - {at: 0.5, walk: {to: [[-2.2, 0.45], [-1.5, 1.45], [-0.3, 1.4]], speed_mps: 1.2}}
      - {at: 4.5, stand: {heading_deg: -90}}
      - {at: 5.0, reach: {target: [-0.2, 0.8, 0.9], hand: right, duration_s: 5}}
      - {at: 11, walk: {to: [[-1.5, 1.45], [-2.2, 0.45], [-3.6, 0.45]], speed_mps: 1.2}}
