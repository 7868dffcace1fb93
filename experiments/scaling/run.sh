#!/usr/bin/env bash
# Generation throughput of flctune tune over MPI ranks on this machine
# (Open MPI over shared memory): 1 rank vs 2 ranks, island model and
# master–worker, plus the plain process with 1 and 2 OpenMP threads for
# context. Results: experiments/scaling/RESULTS.md.
#
#   experiments/scaling/run.sh [REPEATS]          # from the repository root, after `make`
#
# Throughput = training evaluations per second of wall time between the end
# of generation 0 and the end of the last generation (log.csv: evaluations
# and elapsed_s; the template validation before generation 0 and the final
# test comparison are outside this window, the per-generation validation of
# the incumbent is inside it). An island run's log.csv sums the islands'
# evaluations, so 2 islands doing twice the work in the same time count 2x.
set -euo pipefail
repeats=${1:-3}
flctune=${FLCTUNE:-build/bin/flctune}
campaign=${CAMPAIGN:-configs/campaigns/quick.toml}
generations=${GENERATIONS:-8}
mpirun=(mpirun --oversubscribe --allow-run-as-root)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
common=(--set "budget.generations=$generations" --set optimizer.method=ga --set report.trajectories=0)

# evaluations per second over generations 0..last of a run directory
rate() {
  awk -F, 'NR == 2 { e0 = $2; t0 = $7 } NR > 2 { e = $2; t = $7 } END { printf "%.3f", (e - e0) / (t - t0) }' "$1/log.csv"
}
# a number field of summary.json's "parallel" object (0 when absent)
field() { awk -v k="\"$2\":" '$1 == k { gsub(",", "", $2); print $2; found = 1 } END { if (!found) print 0 }' "$1/summary.json"; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

declare -A runs=(
  [threads1]="$flctune tune $campaign --threads 1"
  [threads2]="$flctune tune $campaign --threads 2"
  [islands1]="${mpirun[*]} -np 1 $flctune tune $campaign --islands"
  [islands2]="${mpirun[*]} -np 2 $flctune tune $campaign --islands"
  [mw1]="${mpirun[*]} -np 1 $flctune tune $campaign --master-worker"
  [mw2]="${mpirun[*]} -np 2 $flctune tune $campaign --master-worker"
)
order=(threads1 threads2 islands1 islands2 mw1 mw2)
declare -A rates shares
for ((k = 0; k < repeats; ++k)); do
  for name in "${order[@]}"; do
    dir="$work/$name-$k"
    ${runs[$name]} --out "$dir" "${common[@]}" > "$dir.log" 2>&1
    rates[$name]+="$(rate "$dir") "
    # share of rank 0's search time spent inside collectives (incl. waiting for the slowest rank)
    shares[$name]+="$(awk -v a="$(field "$dir" rank0_in_collectives_s)" -v b="$(field "$dir" search_s)" \
                       'BEGIN { printf "%.4f", (b > 0 ? a / b : 0) }') "
    echo "round $k $name: $(rate "$dir") evaluations/s" >&2
  done
done
echo "| run | evaluations/s (rounds) | median | rank 0 in collectives / search (median) |"
echo "|---|---|---|---|"
for name in "${order[@]}"; do
  echo "| $name | ${rates[$name]}| $(echo ${rates[$name]} | tr ' ' '\n' | median) | $(echo ${shares[$name]} | tr ' ' '\n' | median) |"
done
for pair in "islands2 islands1" "mw2 mw1" "threads2 threads1"; do
  set -- $pair
  a=$(echo ${rates[$1]} | tr ' ' '\n' | median)
  b=$(echo ${rates[$2]} | tr ' ' '\n' | median)
  awk -v a="$a" -v b="$b" -v n="$1/$2" 'BEGIN { printf "%s: %.2fx\n", n, a / b }'
done
