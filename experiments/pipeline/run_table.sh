#!/usr/bin/env bash
# The issue-10 table: the hand-made rules with each navigation pipeline, on
# fresh test seeds used nowhere else in the repository (82711-82715), and on
# BARN worlds 0-99 and start/goal pairs sampled on the two shared maps.
#   experiments/pipeline/run_table.sh [OUT_DIR]   (from the repository root)
# Writes OUT_DIR/<controller>__<family>.json (flctune eval --json) and prints
# the table (experiments/pipeline/table.py).
set -euo pipefail
out=${1:-runs/pipeline_table}
mkdir -p "$out"
flctune=${FLCTUNE:-build/bin/flctune}
data=../shared/data
declare -A sets=(
  [rooms]="room:count=500,seed=82711,obstacle_count=20"
  [dynamic]="dynamic:count=200,seed=82713"
  [corridors]="corridor:count=100,seed=82712,timeout_s=90"
  [barn]="configs/scenarios/barn.toml"
  [playground]="map:$data/maps/playground.yaml,count=60,seed=82714"
  [maze]="map:$data/maps/maze.yaml,count=60,seed=82715"
)
for c in ${CONTROLLERS:-paper_handmade.fll handmade_memory.toml handmade_map.toml handmade_online.toml}; do
  for f in rooms dynamic corridors barn playground maze; do
    if [[ $f == barn || $f == playground || $f == maze ]] && [[ ! -d $data ]]; then continue; fi
    if $flctune eval "configs/controllers/$c" --scenarios "${sets[$f]}" --threads 2 --quiet \
         --json "$out/${c%.*}__$f.json" > /dev/null 2> "$out/${c%.*}__$f.err"; then
      rm -f "$out/${c%.*}__$f.err"
    fi
  done
done
python3 experiments/pipeline/table.py "$out"
