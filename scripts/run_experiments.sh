#!/usr/bin/env bash
# The paper's three experiments on the simulator, each recorded with cell.launch record:= and
# turned into PNG figures by scripts/plot_run.py (inside the ROS environment: ./cell experiments).
#   scripts/run_experiments.sh [OUTDIR] [BAGDIR]
# Defaults: docs/images and /tmp. Writes <OUTDIR>/fig16_distance.png, fig18_safety.png, ... and
# keeps the bags (<BAGDIR>/fig16.bag, ...) for replays.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$(realpath -m "${1:-$ROOT/docs/images}")"
bags="$(realpath -m "${2:-/tmp}")"
mkdir -p "$out" "$bags"
declare -A scenarios=([fig16]=fig16_approach [fig18]=fig18_slowdown_stop [fig19]=fig19_camera_failure)
declare -A titles=([fig16]="fig. 16: approach, working cameras" [fig18]="fig. 18: slow down and Safe Tool Zone"
                   [fig19]="fig. 19: cameras failed, scanners, Safe Stand Still")
for fig in fig16 fig18 fig19; do
  port=$((14000 + RANDOM % 2000))
  bag="$bags/$fig.bag"
  echo "run_experiments: $fig (${scenarios[$fig]}) -> $bag"
  # A private master: a cell already running on this machine is not disturbed.
  ROS_MASTER_URI="http://localhost:$port" roslaunch -p "$port" cell_description cell.launch \
    scenario:="$ROOT/config/scenarios/${scenarios[$fig]}.yaml" record:="$bag" status:=false \
    >"$bags/$fig.launch.log" 2>&1
  /usr/bin/python3 "$ROOT/scripts/plot_run.py" "$bag" "$out" --name "$fig" --title "${titles[$fig]}"
done
