# Paper section 7.1: an operator outside the left sliding door commands the cell with gestures to
# the outer camera above that door (config/gesture_tracking.yaml has the poses and hold times):
# activate communication, stop and start the robot, speed limitation on and off, request to
# enter, then, seated, stop again and deactivate. A passer-by walks behind them, twice. The
# simulator only performs the poses; the gesture tracker and the safety manager decide. Run with
# gestures:=true (test/gestures_in_the_graph.test checks the commands).
name: gestures
description: the paper's gesture commands, standing and seated, with a passer-by
duration_s: 34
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
      - {at: 1.0, raise_hands: {right: open, duration_s: 2.3}}                  # activate communication
      - {at: 4.3, raise_hands: {left: closed, right: closed, duration_s: 1.3}}  # stop motion
      - {at: 6.6, raise_hands: {left: open, right: open, duration_s: 1.8}}      # start motion
      - {at: 9.4, raise_hands: {left: closed, right: open, duration_s: 5.8}}    # speed limitation on (held ~5 s)
      - {at: 16.2, raise_hands: {left: open, right: closed, duration_s: 5.8}}   # speed limitation off
      - {at: 23.0, raise_hands: {left: open, duration_s: 2.3}}                  # request to enter
      - {at: 26.3, sit: {seat_height_m: 0.45, duration_s: 8}}
      - {at: 27.5, raise_hands: {left: closed, right: closed, duration_s: 1.3}} # stop motion, seated
      - {at: 29.8, raise_hands: {right: closed, duration_s: 2.3}}               # deactivate communication, seated
  - name: passer_by
    sex: female
    percentile: 5
    start: {xy: [-6.2, -2.5], heading_deg: 90}
    actions:
      - {at: 1.0, walk: {to: [[-6.2, 3.2]], speed_mps: 1.1}}
      - {at: 18.0, walk: {to: [[-6.2, -2.5]], speed_mps: 1.5}}
