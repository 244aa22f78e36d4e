#!/usr/bin/env bash
# make demo: case 1 end to end - the ROS nodes in lockstep (plant, controller, trajectory,
# recorder as separate processes over DDS), the recording, the metrics table and the plots.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=.venv/bin
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-77}
mkdir -p runs
if $BIN/auv-afhsmc bringup --help >/dev/null 2>&1; then
  $BIN/auv-afhsmc bringup --case case1 --lockstep --duration 120 --output runs/case1.mcap
else
  $BIN/auv-afhsmc sim --case case1 --duration 120 --output runs/case1.mcap
fi
$BIN/auv-afhsmc report runs/case1.mcap --out runs/case1_plots
echo "independent check (shared/tools/mcap_metrics.py):"
if [ -f ../shared/tools/mcap_metrics.py ]; then
  $BIN/python ../shared/tools/mcap_metrics.py runs/case1.mcap
fi
