# Paper section 7.1: an operator outside the left sliding door talks to the cell with gestures,
# a passer-by walks through the view. Hand states per raised hand; hold times as in cell_facts.
name: gestures
description: activate, start, stop, speed limit on and off, request to enter; a passer-by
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
      # activate communication: both hands raised, left open, right open, then both closed
      - {at: 2.0, raise_hands: {left: open, right: open, duration_s: 2.0}}
      - {at: 5.0, raise_hands: {left: closed, right: closed, duration_s: 2.0}}
      # speed limitation on (right open, left closed, held about 5 s), then off (mirrored)
      - {at: 9.0, raise_hands: {left: closed, right: open, duration_s: 5.5}}
      - {at: 17.0, raise_hands: {left: open, right: closed, duration_s: 5.5}}
      # request to enter: the right hand raised alone, open
      - {at: 25.0, raise_hands: {right: open, duration_s: 3.0}}
      - {at: 30.0, sit: {seat_height_m: 0.45, duration_s: 6}}
  - name: passer_by
    sex: female
    percentile: 5
    start: {xy: [-4.0, -2.5], heading_deg: 90}
    actions:
      - {at: 1.0, walk: {to: [[-4.0, 3.5]], speed_mps: 1.1}}
      - {at: 20.0, walk: {to: [[-6.0, -2.5]], speed_mps: 1.5}}
