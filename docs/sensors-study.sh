#!/usr/bin/env bash
# The board study of docs/sensors.md: DSAC, fuzzy and DMSAC on the paper's arm (60 s) and on the
# Panda (40 s) with encoders of 14 and 10 bits, 1 and 3 samples of sensor delay, the velocity
# estimated from the encoder and 100 Hz motor drives, against the ideal board; then the runs
# that check the page's explanation. Prints Markdown tables built from each run's metrics.json.
#
#   docs/sensors-study.sh           # the study and the checks (about 20 s on two cores)
#   docs/sensors-study.sh --grid    # DSAC's phase budget: exact angles, 20 s, 60 boards
#   docs/sensors-study.sh --campaign  # board.toml's campaign (16 runs), and without its torque
#                                     # limit; each run's draws
#   CUTOFF_HZ=80 docs/sensors-study.sh
#
# Needs target/release/sac-sim (cargo build --release -p sac-sim --bin sac-sim; or set SAC_SIM)
# and python3. Runs one scenario at a time, each in its own process. The variants are the
# shipped scenario files with [sensor] and [actuator] appended, their robot paths made absolute,
# written to a temporary directory that is removed at the end (KEEP=1 keeps it).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
bin=${SAC_SIM:-$root/target/release/sac-sim}
scenarios=$root/crates/sim/scenarios
robots=$root/crates/sim/robots
cutoff=${CUTOFF_HZ:-50}
mode=${1:-study}
[[ -x $bin ]] || { echo "no $bin: cargo build --release -p sac-sim --bin sac-sim" >&2; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/sac-sensors.XXXXXX")
if [[ ${KEEP:-0} == 1 ]]; then
    echo "runs kept in $work" >&2
else
    trap 'rm -rf "$work"' EXIT
fi

# `[v, v, …]`, n times.
per_joint() {
    local n=$1 v=$2 out="" i
    for ((i = 0; i < n; i++)); do out+="${out:+, }$v"; done
    echo "[$out]"
}

# Runs $work/ID.toml into $work/ID/ (the controllers of $only, or all): exit code 0, or 3 (a
# controller diverged, its outputs written); anything else stops the study.
only=()
run() {
    local id=$1 rc=0 args=()
    for c in "${only[@]}"; do args+=(--controller "$c"); done
    "$bin" --scenario "$work/$id.toml" --out "$work/$id" "${args[@]}" >"$work/$id.log" 2>&1 || rc=$?
    if [[ $rc != 0 && $rc != 3 ]]; then
        cat "$work/$id.log" >&2
        exit 1
    fi
}

# The shipped file of ROBOT (paper | panda) as $work/ID.toml, its robot path made absolute.
shipped() {
    sed "s#\"../robots/#\"$robots/#" "$scenarios/$2.toml" >"$work/$1.toml"
}

# variant ID ROBOT COUNTS DELAY VELOCITY CUTOFF BANDWIDTH [EXTRA] [EDIT]
#   "-" leaves a key out: COUNTS "-", exact angles; CUTOFF "-" with "estimated", the unfiltered
#   difference; BANDWIDTH "-", no drive. EXTRA: TOML appended after [sensor] and [actuator];
#   EDIT: a sed expression applied to the shipped file first.
variant() {
    local id=$1 robot=$2 counts=$3 delay=$4 velocity=$5 cut=$6 bandwidth=$7
    local extra=${8:-} edit=${9:-} n=2
    [[ $robot == panda ]] && n=7
    local file=$work/$id.toml
    shipped "$id" "$robot"
    [[ -n $edit ]] && sed -i "$edit" "$file"
    {
        echo
        echo "[sensor]"
        [[ $counts != - ]] && echo "counts_per_rev = $(per_joint $n "$counts")"
        echo "velocity = \"$velocity\""
        [[ $cut != - ]] && echo "velocity_cutoff_hz = $(per_joint $n "$cut.0")"
        echo "delay_steps = $delay"
        if [[ $bandwidth != - ]]; then
            echo
            echo "[actuator]"
            echo "bandwidth_hz = $(per_joint $n "$bandwidth.0")"
        fi
        [[ -n $extra ]] && printf '\n%s\n' "$extra"
    } >>"$file"
    run "$id"
}

model=$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1)
echo "commit $(git -C "$root" rev-parse --short HEAD), ${model:-unknown CPU}, $(nproc) cores, $(date -u +%F); velocity cut-off $cutoff Hz"
echo

if [[ $mode == --campaign ]]; then
    # The campaign of the shipped board.toml: its summary; the same campaign without the drives'
    # torque limit (board.toml with its [faults] section left out: the same draws, the same
    # board); then each run's draws and errors, with and without the limit.
    "$bin" campaign --scenario "$scenarios/board.toml" --runs 16 --seed 1 --jobs 1 \
        --out "$work/board-campaign" | sed -n '/^|/p'
    awk '/^\[faults\]/ { skip = 1; next } skip && (/^\[/ || /^# ---/) { skip = 0 } !skip' \
        "$scenarios/board.toml" >"$work/board-no-limit.toml"
    if grep -q '^torque_limit' "$work/board-no-limit.toml"; then
        echo "board.toml's torque limit is not in its [faults] section" >&2
        exit 1
    fi
    echo
    echo "Without the torque limit (board.toml without its [faults] section):"
    echo
    "$bin" campaign --scenario "$work/board-no-limit.toml" --runs 16 --seed 1 --jobs 1 \
        --out "$work/board-campaign-no-limit" | sed -n '/^|/p'
    echo
    python3 - "$work/board-campaign/runs.csv" "$work/board-campaign-no-limit/runs.csv" <<'EOF'
import csv, math, sys

def read(path):
    runs = {}
    for r in csv.DictReader(open(path)):
        runs.setdefault(int(r["run"]), {})[r["controller"]] = r
    return runs
runs, free = read(sys.argv[1]), read(sys.argv[2])
board = ("sensor_delay_steps", "jitter_s", "bandwidth_scale", "counts_per_rev")
for i, c in runs.items():
    # The same seed draws the same board with and without the limit.
    assert all(c["dsac"][k] == free[i]["dsac"][k] for k in board + ("seed",)), i
print("Each run, by encoder: RMS / max error [mm] (✗: not bounded, diverged at t), with the torque limit and without it:\n")
print("| run | counts_per_rev (bits) | delay [samples] | jitter [µs] | bandwidth [Hz] | DSAC | fuzzy | DMSAC | DSAC, no limit | DMSAC, no limit |")
print("|---|---|---|---|---|---|---|---|---|---|")
def cell(r):
    if r["bounded"] != "true":
        return f"✗ {float(r['diverged_at_s']):.2f} s" if r["diverged_at_s"] else "✗"
    return f"{float(r['rms_error_m']) * 1e3:.3g} / {float(r['max_error_m']) * 1e3:.3g}"
for i, c in sorted(runs.items(), key=lambda kv: float(kv[1]["dsac"]["counts_per_rev"])):
    d = c["dsac"]
    counts = int(float(d["counts_per_rev"]))
    print(f"| {i} | {counts} ({math.log2(counts):.1f}) | {d['sensor_delay_steps']} | "
          # board.toml's bandwidth_hz, 250 Hz on both joints, times the drawn factor.
          f"{float(d['jitter_s']) * 1e6:.0f} | {250 * float(d['bandwidth_scale']):.0f} | "
          + " | ".join(cell(c[k]) for k in ("dsac", "fuzzy", "dmsac")) + " | "
          + " | ".join(cell(free[i][k]) for k in ("dsac", "dmsac")) + " |")
EOF
    exit 0
fi

if [[ $mode == --grid ]]; then
    # DSAC on the paper's arm for 20 s (to just past the first corner) with exact angles: the
    # delay, the velocity estimate and the drive, each with the phase lag it adds at 50 Hz.
    only=(dsac)
    grid=()
    for velocity in exact raw 20 50 150; do
        for bandwidth in - 100 300; do
            for delay in 0 1 2 3; do
                id=g-$velocity-${bandwidth/#-/none}-$delay
                case $velocity in
                    exact) v=exact c=- ;;
                    raw) v=estimated c=- ;;
                    *) v=estimated c=$velocity ;;
                esac
                variant "$id" paper - "$delay" "$v" "$c" "$bandwidth" "" \
                    's/^duration = 60.0 .*/duration = 20.0/'
                grid+=("$id")
            done
        done
    done
    python3 - "$work" "${grid[@]}" <<'EOF'
import csv, json, math, sys

work, ids = sys.argv[1], sys.argv[2:]
f = 50.0  # Hz: where DSAC's loop oscillates as it loses its margin
def lag(velocity, bandwidth, delay):
    deg = 360 * f * 1e-3 * delay          # the sensor delay
    deg += 180 * f * 1e-3                 # the torque held over the period (zero-order hold)
    if velocity != "exact":
        deg += 180 * f * 1e-3             # the backward difference: half a sample
        if velocity != "raw":
            deg += math.degrees(math.atan(f / float(velocity)))
    if bandwidth != "none":
        deg += math.degrees(math.atan(f / float(bandwidth)))
    return deg
name = {"exact": "exact", "raw": "est., unfiltered"}
print("DSAC on the paper's arm, exact angles, 20 s: the phase lag at 50 Hz of the torque's hold and the board [°]; ✓ bounded, ✗ diverged at t [s]:\n")
print("| q̇ | drive | delay 0 | delay 1 | delay 2 | delay 3 |")
print("|---|---|---|---|---|---|")
rows = {}
for i in ids:
    _, velocity, bandwidth, delay = i.split("-")
    r = json.load(open(f"{work}/{i}/metrics.json"))["dsac"]
    div = r["diverged_at_s"]
    ok = div is None and r["max_error_m"] <= 1.0
    cell = f"{lag(velocity, bandwidth, int(delay)):.0f}° " + ("✓" if ok else f"✗ {div:.2f}" if div is not None else "✗")
    rows.setdefault((velocity, bandwidth), []).append(cell)
periods = []
for i in ids:
    r = json.load(open(f"{work}/{i}/metrics.json"))["dsac"]
    div = r["diverged_at_s"]
    if div is None or div < 10:
        continue
    # The period of the torque's oscillation over the 0.15 s before the divergence: upward zero
    # crossings of tau1 minus its centred 21-sample mean.
    with open(f"{work}/{i}/dsac.csv") as f:
        rows_csv = [(float(r["t"]), float(r["tau1"])) for r in csv.DictReader(f)]
    t = [a for a, _ in rows_csv]
    tau = [b for _, b in rows_csv]
    hp = []
    for k, tk in enumerate(t):
        if div - 0.15 <= tk <= div - 0.01 and k >= 10 and k + 11 <= len(tau):
            w = tau[k - 10:k + 11]
            hp.append((tk, tau[k] - sum(w) / len(w)))
    up = [a[0] for a, b in zip(hp, hp[1:]) if a[1] < 0 <= b[1]]
    periods += [(b - a) * 1e3 for a, b in zip(up, up[1:])]
for (velocity, bandwidth), cells in rows.items():
    v = name.get(velocity, f"est., {velocity} Hz")
    b = "none" if bandwidth == "none" else f"{bandwidth} Hz"
    print(f"| {v} | {b} | " + " | ".join(cells) + " |")
periods.sort()
if periods:
    print(f"\nThe runs that diverged after the first corner: the torque oscillates with a period of {periods[len(periods) // 2]:.0f} ms (median of {len(periods)} periods, {periods[len(periods) // 10]:.0f}–{periods[-1 - len(periods) // 10]:.0f} ms from the 10th to the 90th percentile) over the 0.15 s before it diverges.")
EOF
    exit 0
fi

study=()
for robot in paper panda; do
    shipped "$robot-ideal" "$robot"
    run "$robot-ideal"
    study+=("$robot-ideal|$robot|ideal")
    for bits in 14 10; do
        counts=$((1 << bits))
        for delay in 1 3; do
            id=$robot-$bits-$delay
            variant "$id" "$robot" "$counts" "$delay" estimated "$cutoff" 100
            study+=("$id|$robot|$bits-bit, delay $delay, q̇ est. $cutoff Hz, 100 Hz drive")
        done
    done
    id=$robot-14-1-exact
    variant "$id" "$robot" 16384 1 exact - 100
    study+=("$id|$robot|14-bit, delay 1, q̇ exact, 100 Hz drive")
done

# The checks of the finding: which part of the board costs each controller its margin.
checks=()
check() {
    local id=$1 robot=$2 label=$3
    shift 3
    variant "$id" "$robot" "$@"
    checks+=("$id|$robot|$label")
}
limit=$'[faults]\ntorque_limit = [1500.0, 400.0]'
check c-noise paper "14-bit, delay 0, q̇ est. $cutoff Hz, no drive" 16384 0 estimated "$cutoff" -
check c-lag paper "exact angles, delay 1, q̇ est. $cutoff Hz, 100 Hz drive" - 1 estimated "$cutoff" 100
check c-lag-150 paper "exact angles, delay 1, q̇ est. 150 Hz, 100 Hz drive" - 1 estimated 150 100
check c-14-150 paper "14-bit, delay 1, q̇ est. 150 Hz, 100 Hz drive" 16384 1 estimated 150 100
check c-14-20 paper "14-bit, delay 1, q̇ est. 20 Hz, 100 Hz drive" 16384 1 estimated 20 100
check c-20-1 paper "20-bit, delay 1, q̇ est. 100 Hz, 250 Hz drive" 1048576 1 estimated 100 250
check c-20-2 paper "20-bit, delay 2, q̇ est. 100 Hz, 250 Hz drive" 1048576 2 estimated 100 250
check c-20-2-limit paper "20-bit, delay 2, q̇ est. 100 Hz, 250 Hz drive, τ limit 1500 / 400 N·m" \
    1048576 2 estimated 100 250 "$limit"
check c-14-1-limit paper "14-bit, delay 1, q̇ est. $cutoff Hz, 100 Hz drive, τ limit 1500 / 400 N·m" \
    16384 1 estimated "$cutoff" 100 "$limit"
check c-20-1-slew paper "20-bit, delay 1, q̇ est. 100 Hz, 250 Hz drive, slew 50 000 / 20 000 N·m/s" \
    1048576 1 estimated 100 250 'slew_rate = [50000.0, 20000.0]'
check c-20-1-jitter paper "20-bit, delay 1, q̇ est. 100 Hz, 250 Hz drive, jitter 100 µs" \
    1048576 1 estimated 100 250 "" 's/^duration = 60.0 .*/duration = 60.0\njitter_s = 1e-4/'
check c-burst paper "20-bit, delay 0, q̇ est. 100 Hz, no drive, NaN burst 5.00–5.05 s" \
    1048576 0 estimated 100 - $'[faults]\nnan_bursts = [[5.0, 5.05]]'
check c-burst-exact paper "20-bit, delay 0, q̇ exact, no drive, NaN burst 5.00–5.05 s" \
    1048576 0 exact - - $'[faults]\nnan_bursts = [[5.0, 5.05]]'
for delay in 5 10 20 40; do
    check "c-delay-$delay" paper "14-bit, delay $delay, q̇ est. $cutoff Hz, 100 Hz drive" \
        16384 "$delay" estimated "$cutoff" 100
done
check c-panda-ns panda "14-bit, delay 3, q̇ est. $cutoff Hz, 100 Hz drive, nullspace_damping 0.5" \
    16384 3 estimated "$cutoff" 100 "" 's/^nullspace_damping = 2.0/nullspace_damping = 0.5/'

python3 - "$work" "${study[@]}" -- "${checks[@]}" <<'EOF'
import csv, json, math, sys

work, rows = sys.argv[1], sys.argv[2:]
split = rows.index("--")
tables = [("Study", rows[:split]), ("Checks", rows[split + 1:])]
names = [("dsac", "DSAC"), ("fuzzy", "fuzzy"), ("dmsac", "DMSAC")]
robot_name = {"paper": "paper arm", "panda": "Panda"}

def mm(v):
    if v is None or not math.isfinite(v):
        return "—"
    v *= 1e3
    return f"{v:.3g}" if v < 1e4 else f"{v:.2e}"

def sig(v, digits=3):
    if v is None or not math.isfinite(v):
        return "—"
    return f"{v:.{digits}g}" if abs(v) < 1e5 else f"{v:.2e}"

def torque(rid, key, limits):
    """From the CSV's commanded torques: the largest |Δτ| / dt over the joints [N·m/s] while the
    run stayed below 10 × its peak on the ideal board, and the steps at a limit, if any."""
    rate, at_limit, last = 0.0, 0, None
    with open(f"{work}/{rid}/{key}.csv") as f:
        reader = csv.DictReader(f)
        cols = [c for c in reader.fieldnames if c.startswith("tau") and c[3:].isdigit()]
        for r in reader:
            tau = [float(r[c]) for c in cols]
            if limits:
                at_limit += any(abs(v) >= 0.999999 * l for v, l in zip(tau, limits))
            if not all(math.isfinite(v) and abs(v) < 1e4 for v in tau):
                break
            if last is not None:
                rate = max(rate, max(abs(a - b) for a, b in zip(tau, last)) / 1e-3)
            last = tau
    return rate, at_limit

for title, entries in tables:
    print(f"**{title}.** RMS / max error [mm] of the end-effector; ✓ bounded (diverged_at_s null and max error ≤ 1 m), ✗ not (diverged at t):\n")
    print("| robot | board | " + " | ".join(n for _, n in names) + " |")
    print("|---|---|" + "---|" * len(names))
    detail = []
    for entry in entries:
        rid, robot, label = entry.split("|", 2)
        m = json.load(open(f"{work}/{rid}/metrics.json"))
        limits = [1500.0, 400.0] if "τ limit" in label else None
        cells, extra = [], []
        for key, name in names:
            r = m[key]
            div = r["diverged_at_s"]
            bounded = div is None and r["max_error_m"] <= 1.0
            mark = "✓" if bounded else (f"✗ (diverged at {div:.2f} s)" if div is not None else "✗")
            cells.append(f"{mm(r['rms_error_m'])} / {mm(r['max_error_m'])} {mark}")
            ve = r.get("rms_velocity_error")
            rate, at_limit = torque(rid, key, limits)
            text = f"{sig(max(r['peak_torque_nm']))}; {sig(rate, 2)}; " + (sig(max(ve), 2) if ve else "—")
            if limits:
                text += f"; {at_limit} at the limit"
            extra.append(text)
        print(f"| {robot_name[robot]} | {label} | " + " | ".join(cells) + " |")
        detail.append(f"| {robot_name[robot]} | {label} | " + " | ".join(extra) + " |")
    print(f"\n**{title}, the signals.** Peak |τ| over the joints [N·m]; the largest commanded |Δτ| / dt [N·m/s] while |τ| < 10⁴ N·m; the largest joint's RMS velocity-estimation error [rad/s] (— with the exact velocity); with a torque limit, the steps at it:\n")
    print("| robot | board | " + " | ".join(n for _, n in names) + " |")
    print("|---|---|" + "---|" * len(names))
    print("\n".join(detail))
    print()
EOF
