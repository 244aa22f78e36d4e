#!/usr/bin/env bash
# make demo: case 1 end to end - the ROS nodes in lockstep (plant, controller, trajectory,
# recorder as separate processes over DDS), the recording, the metrics table and the plots.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=.venv/bin
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-77}
mkdir -p runs
$BIN/auv-afhsmc bringup --case case1 --lockstep --duration 120 --output runs/case1.mcap
$BIN/auv-afhsmc report runs/case1.mcap --out runs/case1_plots
if [ -f ../shared/tools/mcap_metrics.py ]; then
  echo "independent check (shared/tools/mcap_metrics.py):"
  $BIN/python ../shared/tools/mcap_metrics.py runs/case1.mcap
else
  echo "independent check skipped: ../shared/tools/mcap_metrics.py is not beside this checkout"
fi
