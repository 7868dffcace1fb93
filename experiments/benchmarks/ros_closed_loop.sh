#!/usr/bin/env bash
# The closed loop over ROS against the same episodes in process (issue 13).
#   experiments/benchmarks/ros_closed_loop.sh [BUILD_DIR] [REPEATS]
# Runs roslaunch flctune_ros sim.launch (a master, flctune_ros_sim with
# /clock, flctune_ros_controller) on 5 rooms without noise, REPEATS times,
# and `flctune eval --threads 1` on the same episodes as the reference.
# Prints each run's real-time factor (simulated s / wall s) and the medians.
set -euo pipefail
build=${1:-build}
repeats=${2:-5}
root=$(cd "$(dirname "$0")/../.." && pwd)
controller=$root/configs/controllers/paper_handmade.fll
scenarios="room:count=5,seed=25"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export ROS_PACKAGE_PATH=$build/ros ROS_HOME=$work/home

median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

ros=() eval_rtf=()
for r in $(seq "$repeats"); do
  port=$((20000 + RANDOM % 20000))
  line=$(roslaunch -p "$port" flctune_ros sim.launch controller:="$controller" scenarios:="$scenarios" count:=5 \
           no_noise:=true result:="$work/ros.json" 2>&1 | grep -a 'flctune_ros_sim: ' | tail -1)
  rtf=$(sed -E 's/.*wall: ([0-9.]+)x real time.*/\1/' <<<"$line")
  start=$(date +%s.%N)
  "$build/bin/flctune" eval "$controller" --scenarios "$scenarios" --no-noise --threads 1 --json "$work/eval.json" --quiet >/dev/null
  end=$(date +%s.%N)
  simulated=$(python3 -c "import json,sys; print(sum(e['time_s'] for e in json.load(open(sys.argv[1]))['episodes']))" "$work/eval.json")
  in_process=$(python3 -c "print(f'{$simulated / ($end - $start):.1f}')")
  same=$(python3 -c "import json,sys; a,b=(json.load(open(f))['episodes'] for f in sys.argv[1:]); print(all(x['outcome']==y['outcome'] and x['time_s']==y['time_s'] for x,y in zip(a,b)))" "$work/ros.json" "$work/eval.json")
  echo "run $r: over ROS ${rtf}x real time; in process ${in_process}x; identical outcomes and times: $same"
  ros+=("$rtf") eval_rtf+=("$in_process")
done
echo "median over ROS: $(printf '%s\n' "${ros[@]}" | median)x real time; median in process: $(printf '%s\n' "${eval_rtf[@]}" | median)x; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
