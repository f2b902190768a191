#!/usr/bin/env bash
# Opens an rviz config under Xvfb on the running demo cell (launch/cell.launch) and saves a
# screenshot of the whole screen. Usage (inside the ROS environment, e.g. via ./cell screenshot):
#   scripts/rviz_screenshot.sh [RVIZ_CONFIG] [OUT_PNG] [SETTLE_SECONDS]
# Defaults: rviz/cell.rviz, cell.png, 10 s after the rviz window appears.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
config="$(realpath "${1:-$ROOT/rviz/cell.rviz}")"
out="$(realpath -m "${2:-cell.png}")"
settle="${3:-10}"
display_num=$((90 + RANDOM % 60))
export DISPLAY=":$display_num"
export LIBGL_ALWAYS_SOFTWARE=1

pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT

Xvfb "$DISPLAY" -screen 0 1280x800x24 -nolisten tcp >/dev/null 2>&1 &
pids+=($!)
for _ in $(seq 50); do xdpyinfo >/dev/null 2>&1 && break; sleep 0.1; done
xdpyinfo >/dev/null 2>&1 || { echo "rviz_screenshot: Xvfb did not start on $DISPLAY" >&2; exit 1; }

# A private master, so that a cell already running on this machine is not disturbed.
export ROS_MASTER_URI="http://localhost:$((12000 + RANDOM % 2000))"
log="$(mktemp /tmp/rviz_screenshot.XXXX.log)"
roslaunch -p "${ROS_MASTER_URI##*:}" cell_description cell.launch rviz:=true rviz_config:="$config" >"$log" 2>&1 &
pids+=($!)
for _ in $(seq 120); do
  xwininfo -root -tree 2>/dev/null | grep -qi "rviz" && break
  sleep 0.5
done
if ! xwininfo -root -tree 2>/dev/null | grep -qi "rviz"; then
  tail -n 30 "$log" >&2
  echo "rviz_screenshot: no rviz window within 60 s" >&2
  exit 1
fi
sleep "$settle"
import -window root "$out"
echo "rviz_screenshot: $config -> $out"
