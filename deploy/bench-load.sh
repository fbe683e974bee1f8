#!/usr/bin/env bash
# The loop on a busy lab computer (docs/realtime.md, docs/benchmarks.md): runs the sim-rig grasp
# of the paper's 200 g cylinder N times with K CPU hogs beside it (`sh -c 'while :; do :; done'`
# at normal priority, bounded by `timeout`), for each K, and prints one JSON line per K:
#   {"hogs":K,"runs":N,"contacts_detected":…,"false_contacts":…,
#    "contact_delay_ms":{"p50":…,"max":…},"emg_to_bus_ms":{"p50":…,"p99":…},
#    "deadline_misses_steady_state":{"max":…},"samples_lost":{"max":…},"motors_stopped":…,
#    "machine_stall_ms":{"max":…},"runs_with_misses":[{"run":…,"misses":…,"machine_stall_ms":…}]}
# contacts_detected counts runs whose contact came within 100 ms; emg_to_bus_ms is the median of
# the runs' p50 and the worst run's p99; motors_stopped counts the runs whose motor log never
# went past the coiling stop (612 deg) and ended with a zero goal. machine_stall_ms is how late,
# at worst, a SCHED_FIFO 90 thread (tentacle-bench-wakeup, 5 ms period, above every thread of the
# rig) woke during a run: a stall of the whole machine, which no priority inside it can avoid
# (docs/realtime.md, "The kernel's preemption model"); runs_with_misses gives it for each run
# that missed a deadline, so a miss of the rig can be told from a stall of the machine.
# "recorder" is the main job's tentacle-record (docs/recording.md): its CPU over each run (its
# own getrusage at exit, "% of a core"), the samples it recorded per second and the most it lost
# (gaps in the headers' sequence numbers) or dropped in any run.
#   bash deploy/bench-load.sh [--runs N] [--hogs "0 1 2"] [--out DIR]
# Defaults: 10 runs, K = 0 (idle, for comparison in the same run), 1 and 2. Needs a build.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${TENTACLE_BUILD_DIR:-build}
runs=10
hog_counts="0 1 2"
out=$build_dir/bench-load
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs=$2; shift 2 ;;
    --hogs) hog_counts=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "bench-load.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$runs" in ''|*[!0-9]*|0) echo "bench-load.sh: --runs must be a positive integer" >&2; exit 2 ;; esac
for k in $hog_counts; do
  case "$k" in ''|*[!0-9]*) echo "bench-load.sh: --hogs takes integers, got '$k'" >&2; exit 2 ;; esac
done
[ -x "$build_dir/bin/tentacle-launch" ] || { echo "bench-load.sh: build first (bash deploy/build.sh)" >&2; exit 2; }
mkdir -p "$out"

hogs=()
stop_hogs() {
  for pid in "${hogs[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${hogs[@]}"; do wait "$pid" 2>/dev/null || true; done
  hogs=()
}
trap stop_hogs EXIT

for k in $hog_counts; do
  for run in $(seq 1 "$runs"); do
    for _ in $(seq 1 "$k"); do
      timeout 300 sh -c 'while :; do :; done' &
      hogs+=($!)
    done
    summary=$out/k$k-run$run.json
    rm -f "$summary"
    rm -rf "$out/k$k-run$run"
    "$build_dir/bin/tentacle-bench-wakeup" --rate-hz 200 --duration-s 3600 --fifo-priority 90 \
      > "$out/k$k-run$run.stall.json" 2> /dev/null &
    witness=$!
    SEED=$run "$build_dir/bin/tentacle-launch" deploy/sim-rig/manifest.txtpb \
      --domain "${TENTACLE_DOMAIN:-72}" --summary-json "$summary" --run-dir "$out/k$k-run$run" \
      > "$out/k$k-run$run.log" 2>&1 || true
    kill -INT "$witness" 2>/dev/null || true
    wait "$witness" 2>/dev/null || true
    stop_hogs
  done
  python3 - "$k" "$runs" "$out" <<'EOF'
import glob, json, math, re, sys
k, runs, out = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]

def quantile(values, q):
    if not values:
        return None
    v = sorted(values)
    return v[min(len(v) - 1, max(0, math.ceil(q * len(v)) - 1))]

def stopped_safely(motor_csv):
    # The session's log of the coiling servo: never past the coiling stop, a zero goal at the end.
    try:
        rows = [l.split(",") for l in open(motor_csv) if l[:1].isdigit()]
    except OSError:
        return False
    if not rows:
        return False
    return float(rows[-1][2]) == 0.0 and max(float(r[3]) for r in rows) <= 612.0

RECORDED = re.compile(r"recorded (\d+) message\(s\) to .* \((\d+) lost before reception, (\d+) "
                      r"dropped\); CPU ([0-9.]+) s in ([0-9.]+) s")

def recorder_of(log):
    # The recorder's closing line in the launch log: (messages, lost, dropped, cpu_s, wall_s).
    try:
        for line in open(log, errors="replace"):
            m = RECORDED.search(line)
            if m:
                return tuple(float(g) for g in m.groups())
    except OSError:
        pass
    return None

detected = false_contacts = stopped = 0
rec_cpu, rec_rate, rec_lost, rec_dropped, rec_missing = [], [], [], [], 0
delays, bus_p50, bus_p99 = [], [], []
misses, lost, stalls, with_misses = [], [], [], []
for run in range(1, runs + 1):
    stall = None
    try:
        stall = json.load(open(f"{out}/k{k}-run{run}.stall.json"))["max_us"] / 1000.0
        stalls.append(stall)
    except (OSError, ValueError, KeyError):
        pass
    r = recorder_of(f"{out}/k{k}-run{run}.log")
    if r is None:
        rec_missing += 1
    else:
        rec_cpu.append(100.0 * r[3] / r[4])
        rec_rate.append(r[0] / r[4])
        rec_lost.append(int(r[1]))
        rec_dropped.append(int(r[2]))
    try:
        s = json.load(open(f"{out}/k{k}-run{run}.json"))
    except (OSError, ValueError):
        misses.append(None)
        lost.append(None)
        continue
    if s.get("contact_detected") and s.get("contact_detection_delay_ms") is not None:
        d = s["contact_detection_delay_ms"]
        if 0.0 <= d <= 100.0:
            detected += 1
        delays.append(d)
    false_contacts += int(s.get("false_contacts") or 0)
    misses.append(s.get("deadline_misses_steady_state"))
    if s.get("deadline_misses_steady_state"):
        with_misses.append({"run": run, "misses": s["deadline_misses_steady_state"],
                            "machine_stall_ms": stall})
    lost.append(s.get("samples_lost"))
    b = s.get("emg_to_bus_latency_ms") or {}
    if b.get("samples"):
        bus_p50.append(b["p50"])
        bus_p99.append(b["p99"])
    if stopped_safely(f"{out}/k{k}-run{run}/motor.csv"):
        stopped += 1

def worst(values):
    return None if any(v is None for v in values) else max(values)

print(json.dumps({
    "hogs": k, "runs": runs, "contacts_detected": detected, "false_contacts": false_contacts,
    "contact_delay_ms": {"p50": quantile(delays, 0.5), "max": max(delays) if delays else None},
    "emg_to_bus_ms": {"p50": quantile(bus_p50, 0.5), "p99": max(bus_p99) if bus_p99 else None},
    "deadline_misses_steady_state": {"max": worst(misses)},
    "samples_lost": {"max": worst(lost)},
    "motors_stopped": stopped,
    "machine_stall_ms": {"max": max(stalls) if stalls else None},
    "runs_with_misses": with_misses,
    "recorder": {
        "cpu_percent_of_a_core": {"p50": quantile(rec_cpu, 0.5),
                                  "max": max(rec_cpu) if rec_cpu else None},
        "samples_per_s": {"p50": quantile(rec_rate, 0.5)},
        "lost": {"max": max(rec_lost) if rec_lost else None},
        "dropped": {"max": max(rec_dropped) if rec_dropped else None},
        "runs_without_recorder": rec_missing,
    },
}))
EOF
done
