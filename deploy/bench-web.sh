#!/usr/bin/env bash
# tentacle-web's cost with browsers watching (docs/web.md, "Threads and cost"): runs the sim-rig
# grasp (domain 72) with N dashboard pages open in Debian's headless chromium
# (tests/integration/dashboard_check.cjs, each its own browser) for the grasp's 40 s, samples
# tentacle-web's CPU from /proc over the pages' window, and prints one JSON line per run:
#   {"pages":N,"run":R,"web_cpu_percent_of_a_core":…,"window_s":…,"frames_per_s":[…],
#    "redraws_per_s":[…],"page_ms_per_redraw":[…],"deadline_misses_steady_state":…,"samples_lost":…,
#    "contact_detected":…}
# The rig's own figures come from its summary (steady-state misses and losses of every stream).
#   bash deploy/bench-web.sh [--pages "0 2"] [--runs 1] [--seconds 25] [--out DIR]
# Needs a build and the npm packages (bash deploy/npm-install.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${TENTACLE_BUILD_DIR:-build}
pages_list="0 2"
runs=1
seconds=25
out=$build_dir/bench-web
while [ $# -gt 0 ]; do
  case "$1" in
    --pages) pages_list=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "bench-web.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$build_dir/bin/tentacle-launch" ] || { echo "bench-web.sh: build first (bash deploy/build.sh)" >&2; exit 2; }
modules=$(cd "$build_dir" && pwd)/npm/node_modules
[ -d "$modules/playwright-core" ] || { echo "bench-web.sh: run bash deploy/npm-install.sh first" >&2; exit 2; }
mkdir -p "$out"
tick=$(getconf CLK_TCK)

cpu_ticks() {  # utime + stime of a pid, in clock ticks
  awk '{ sub(/^.*\) /, ""); print $12 + $13 }' "/proc/$1/stat"
}

for pages in $pages_list; do
  for run in $(seq 1 "$runs"); do
    dir=$out/pages$pages-run$run
    rm -rf "$dir"; mkdir -p "$dir"
    WEB_PORT=0 RECORDINGS_DIR=$dir "$build_dir/bin/tentacle-launch" deploy/sim-rig/manifest.txtpb \
      --domain 72 --run-dir "$dir" --summary-json "$dir/summary.json" >"$dir/launch.log" 2>&1 &
    launch=$!
    url=
    for _ in $(seq 1 300); do
      url=$(grep -o 'tentacle-web: http://127\.0\.0\.1:[0-9]*/' "$dir/launch.log" | head -1 | cut -d' ' -f2 || true)
      [ -n "$url" ] && break
      sleep 0.1
    done
    [ -n "$url" ] || { echo "bench-web.sh: no URL from the rig (see $dir/launch.log)" >&2; kill "$launch"; exit 1; }
    web=$(pgrep -P "$launch" -x tentacle-web | head -1)
    checks=()
    for p in $(seq 1 "$pages"); do
      NODE_PATH=$modules timeout $((seconds + 60)) node tests/integration/dashboard_check.cjs \
        --url "$url" --seconds "$seconds" --min-rate 0 --min-redraws 0 >"$dir/page$p.json" 2>&1 &
      checks+=($!)
    done
    sleep 3  # the pages connect and the rig starts streaming
    c0=$(cpu_ticks "$web"); t0=$(date +%s.%N)
    sleep "$((seconds - 4))"
    c1=$(cpu_ticks "$web"); t1=$(date +%s.%N)
    for c in "${checks[@]}"; do wait "$c" || true; done
    wait "$launch" || true
    python3 - "$dir" "$pages" "$run" "$c0" "$c1" "$t0" "$t1" "$tick" <<'PY'
import json, sys, glob
d, pages, run, c0, c1, t0, t1, tick = sys.argv[1:]
s = json.load(open(d + "/summary.json"))
window = float(t1) - float(t0)
rates, frames, costs = [], [], []
for f in sorted(glob.glob(d + "/page*.json")):
    try:
        r = json.loads(open(f).read().strip().splitlines()[-1])
        rates.append(round(r.get("updates_per_s", 0), 1))
        frames.append(round(r.get("frames_per_s", 0), 1))
        costs.append(round(r.get("page_ms_per_frame", 0), 1))
    except Exception as e:
        rates.append(str(e))
print(json.dumps({
    "pages": int(pages), "run": int(run),
    "web_cpu_percent_of_a_core": round(100.0 * (float(c1) - float(c0)) / float(tick) / window, 1),
    "window_s": round(window, 1), "frames_per_s": frames, "redraws_per_s": rates,
    "page_ms_per_redraw": costs,
    "deadline_misses_steady_state": s.get("deadline_misses_steady_state"),
    "samples_lost": s.get("samples_lost"), "contact_detected": s.get("contact_detected")}))
PY
  done
done
