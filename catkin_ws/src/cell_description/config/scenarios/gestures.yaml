# Paper section 7.1: an operator outside the left sliding door shows the gesture poses to the
# outer camera above that door; a passer-by walks through the view. The simulator only performs
# the poses; what they mean is the gesture tracker's and the safety manager's business.
name: gestures
description: gesture poses with every hand-state combination, standing and sitting; a passer-by
duration_s: 40
seed: 7
robot:
  tool: qa_head
  loop: true
  program:
    - {axes: [0.0, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0]}
    - {axes: [0.4, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0], speed_mm_s: 100}
people:
  - name: operator
    sex: male
    percentile: 50
    start: {xy: [-5.0, 0.6], heading_deg: 0}
    actions:
      # both hands raised and open (start motion), then both closed (stop motion)
      - {at: 2.0, raise_hands: {left: open, right: open, duration_s: 2.0}}
      - {at: 5.0, raise_hands: {left: closed, right: closed, duration_s: 2.0}}
      # right open and left closed, held about 5 s (speed limitation on), then mirrored (off)
      - {at: 9.0, raise_hands: {left: closed, right: open, duration_s: 5.5}}
      - {at: 17.0, raise_hands: {left: open, right: closed, duration_s: 5.5}}
      # one hand raised alone, open; then sitting (the tracker must follow a seated person)
      - {at: 25.0, raise_hands: {right: open, duration_s: 3.0}}
      - {at: 30.0, sit: {seat_height_m: 0.45, duration_s: 6}}
  - name: passer_by
    sex: female
    percentile: 5
    start: {xy: [-4.0, -2.5], heading_deg: 90}
    actions:
      - {at: 1.0, walk: {to: [[-4.0, 3.5]], speed_mps: 1.1}}
      - {at: 20.0, walk: {to: [[-6.0, -2.5]], speed_mps: 1.5}}
