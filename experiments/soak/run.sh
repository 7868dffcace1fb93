#!/usr/bin/env bash
# Long-run soak (issue 17): one campaign run twice, concurrently, at nice 19
# with one thread each: once uninterrupted, once SIGKILLed every KILL_EVERY_S
# seconds and resumed until it finishes. Then the deterministic outputs are
# compared byte for byte, and memory is logged: VmRSS/VmHWM of the
# uninterrupted run every 30 s (straight.mem), VmHWM of each killed segment
# just before its kill (killed.mem).
#   [SOAK_CAMPAIGN=FILE] [SOAK_NICE=19] experiments/soak/run.sh OUT_DIR KILL_EVERY_S [--set key=value ...]   (default configs/campaigns/quick.toml)
# e.g. experiments/soak/run.sh runs/soak 240 --set optimizer.method=ga --set budget.generations=60
set -uo pipefail
cd "$(dirname "$0")/../.."
out=$1 every=$2
shift 2
cli=${FLCTUNE_CLI:-build/bin/flctune}  # a copy, when the build tree is rebuilt meanwhile
args=(tune "${SOAK_CAMPAIGN:-configs/campaigns/quick.toml}" --threads 1 --progress=plain "$@")
rm -rf "$out"
mkdir -p "$out"
mem() { awk '/VmRSS|VmHWM/ {printf "%s %s kB  ", $1, $2}' "/proc/$1/status" 2>/dev/null; }

t0=$SECONDS
nice -n "${SOAK_NICE:-19}" "$cli" "${args[@]}" --out "$out/straight" >"$out/straight.out" 2>"$out/straight.err" &
straight=$!
(
  while kill -0 "$straight" 2>/dev/null; do
    echo "$((SECONDS - t0)) s  $(mem "$straight")" >>"$out/straight.mem"
    sleep 30
  done
) &
sampler=$!

segment=0 resume=()
while :; do
  nice -n "${SOAK_NICE:-19}" "$cli" "${args[@]}" --out "$out/killed" "${resume[@]}" >>"$out/killed.out" 2>>"$out/killed.err" &
  pid=$!
  waited=0 last=""
  while kill -0 "$pid" 2>/dev/null && [[ $waited -lt $every ]]; do
    sleep 5
    waited=$((waited + 5))
    m=$(mem "$pid")
    [[ -n "$m" ]] && last=$m
  done
  if kill -0 "$pid" 2>/dev/null; then
    gen=$(grep -c . "$out/killed/log.csv" 2>/dev/null)
    echo "segment $segment: SIGKILL at $((SECONDS - t0)) s (log.csv lines $gen)  $last" >>"$out/killed.mem"
    kill -KILL "$pid"
    wait "$pid" 2>/dev/null
  else
    wait "$pid"
    rc=$?
    echo "segment $segment: exit $rc at $((SECONDS - t0)) s  $last" >>"$out/killed.mem"
    break
  fi
  segment=$((segment + 1))
  resume=(--resume)
done
wait "$straight"
echo "straight: exit $? at $((SECONDS - t0)) s" >>"$out/straight.mem"
wait "$sampler" 2>/dev/null
for f in best_genome.json best.fll best.fis best.fcl best.json best_controller.toml comparison.json comparison.md log.csv history.jsonl; do
  if [[ "$f" == log.csv ]]; then  # elapsed_s (the last column) is wall clock
    if cmp -s <(cut -d, -f1-6 "$out/straight/$f") <(cut -d, -f1-6 "$out/killed/$f"); then r=same; else r=DIFFERS; fi
  elif [[ "$f" == history.jsonl ]]; then  # elapsed_s of log records (8th field) and generation records (last) is wall clock
    clockless='s/^(\["log"(,[^,]*){6}),[^,]*/\1/; s/^(\["generation".*),[^,]*\]$/\1]/'
    if cmp -s <(sed -E "$clockless" "$out/straight/$f") <(sed -E "$clockless" "$out/killed/$f"); then r=same; else r=DIFFERS; fi
  elif cmp -s "$out/straight/$f" "$out/killed/$f"; then r=same; else r=DIFFERS; fi
  echo "$f: $r"
done | tee "$out/compare.txt"
echo "segments: $((segment + 1)); wall $((SECONDS - t0)) s" | tee -a "$out/compare.txt"
! grep -q DIFFERS "$out/compare.txt"
