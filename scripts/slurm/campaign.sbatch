#!/usr/bin/env bash
# A sac-sim Monte Carlo campaign on a Slurm cluster: one shard per array task, then a merge job.
#
# Submit it from a login node (it submits itself, twice):
#
#   SAC_SCENARIO=crates/sim/scenarios/faults.toml SAC_RUNS=100000 SAC_SEED=1 SAC_SHARDS=64 \
#   SAC_OUT=/scratch/$USER/faults-campaign scripts/slurm/campaign.sbatch
#
# 1. an array job of SAC_SHARDS tasks; task K runs
#      sac-sim campaign --scenario SAC_SCENARIO --runs SAC_RUNS --seed SAC_SEED \
#        --shard K/SAC_SHARDS --jobs <its CPUs> --out SAC_OUT/shards/shard-K
#    (runs i with i mod SAC_SHARDS = K: the shards partition the campaign);
# 2. a merge job, after every task has ended (`--dependency=afterany`), that runs
#      sac-sim campaign-merge SAC_OUT/shards/shard-* --out SAC_OUT/campaign
#    and so writes campaign.json, runs.csv and campaign-errors.png/.svg — byte for byte those of
#    the same campaign run unsharded on one machine. If a task failed (or its shard is
#    incomplete), the merge refuses, naming the missing shards, and writes nothing: it never
#    merges fewer runs.
# It prints the two job ids (array, merge), one per line. Slurm's logs go to SAC_OUT/logs/.
#
# Settings (environment variables; required unless a default is given):
#   SAC_SCENARIO   the scenario file (with a [campaign] section); made absolute before submitting
#   SAC_RUNS       runs of the whole campaign
#   SAC_SEED       the campaign seed
#   SAC_SHARDS     array tasks, one shard each (default 4)
#   SAC_OUT        a directory every node can write (a shared file system); created if missing
#   SAC_PARTITION  the partition to run on (default: the cluster's default partition)
#   SAC_CPUS       CPUs per array task, its --jobs (default 1)
#   SAC_PARALLEL   most array tasks running at once (default: no limit)
#   SAC_SIM        the sac-sim binary (default: `sac-sim` on PATH, else target/release/sac-sim of
#                  the workspace this script is in; `cargo build --release -p sac-sim` builds it)
#   SAC_SBATCH     extra sbatch options for both jobs, e.g. "--account=proj --time=02:00:00"
set -euo pipefail

fail() {
    echo "campaign.sbatch: $*" >&2
    exit 2
}

stage="${1:-submit}"
case "$stage" in
shard)
    # An array task: its shard of the campaign.
    : "${SLURM_ARRAY_TASK_ID:?shard runs as a Slurm array task}"
    k="$SLURM_ARRAY_TASK_ID"
    n="${SLURM_ARRAY_TASK_COUNT:-$SAC_SHARDS}"
    exec "$SAC_SIM" campaign --scenario "$SAC_SCENARIO" --runs "$SAC_RUNS" --seed "$SAC_SEED" \
        --shard "$k/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$SAC_OUT/shards/shard-$k"
    ;;
merge)
    # After every task: the shards that were written (a failed task leaves none); the merge
    # refuses, naming the missing ones, unless they are all there.
    shopt -s nullglob
    shards=()
    for d in "$SAC_OUT"/shards/shard-*/; do
        files=("$d"shard-*-of-*.jsonl)
        [ ${#files[@]} -gt 0 ] && shards+=("$d")
    done
    [ ${#shards[@]} -gt 0 ] || fail "no shard was written in $SAC_OUT/shards: every array task failed (see $SAC_OUT/logs/)"
    exec "$SAC_SIM" campaign-merge "${shards[@]}" --out "$SAC_OUT/campaign"
    ;;
submit) ;;
*) fail "unknown stage '$stage' (run it without arguments to submit a campaign)" ;;
esac

# Submitting: check the settings here, not after a queue wait.
for v in SAC_SCENARIO SAC_RUNS SAC_SEED SAC_OUT; do
    [ -n "${!v:-}" ] || fail "$v is not set (the settings are at the top of $0)"
done
SAC_SHARDS="${SAC_SHARDS:-4}"
SAC_CPUS="${SAC_CPUS:-1}"
for v in SAC_RUNS SAC_SEED SAC_SHARDS SAC_CPUS; do
    [[ "${!v}" =~ ^[0-9]+$ ]] || fail "$v=${!v} is not a whole number"
done
[ "$SAC_SHARDS" -ge 1 ] || fail "SAC_SHARDS must be at least 1"
[ "$SAC_SHARDS" -le "$SAC_RUNS" ] || fail "SAC_SHARDS=$SAC_SHARDS is more than SAC_RUNS=$SAC_RUNS: some shards would be empty"
[ -f "$SAC_SCENARIO" ] || fail "SAC_SCENARIO=$SAC_SCENARIO is not a file"
command -v sbatch >/dev/null || fail "sbatch is not on PATH: submit from a node of a Slurm cluster"
if [ -z "${SAC_SIM:-}" ]; then
    if command -v sac-sim >/dev/null; then
        SAC_SIM="$(command -v sac-sim)"
    else
        SAC_SIM="$(cd "$(dirname "$0")/../.." && pwd)/target/release/sac-sim"
    fi
fi
[ -x "$SAC_SIM" ] || fail "SAC_SIM=$SAC_SIM is not an executable (cargo build --release -p sac-sim)"
SAC_SCENARIO="$(cd "$(dirname "$SAC_SCENARIO")" && pwd)/$(basename "$SAC_SCENARIO")"
mkdir -p "$SAC_OUT/logs" "$SAC_OUT/shards"
SAC_OUT="$(cd "$SAC_OUT" && pwd)"
export SAC_SCENARIO SAC_RUNS SAC_SEED SAC_SHARDS SAC_OUT SAC_SIM

common=(--parsable --export=ALL --chdir="$SAC_OUT")
[ -n "${SAC_PARTITION:-}" ] && common+=(--partition="$SAC_PARTITION")
# shellcheck disable=SC2206 # SAC_SBATCH is a list of options, split on purpose
[ -n "${SAC_SBATCH:-}" ] && common+=($SAC_SBATCH)
throttle=""
[ -n "${SAC_PARALLEL:-}" ] && throttle="%$SAC_PARALLEL"

array=$(sbatch "${common[@]}" --job-name=sac-shard --cpus-per-task="$SAC_CPUS" \
    --array="0-$((SAC_SHARDS - 1))$throttle" --output="$SAC_OUT/logs/shard-%a.out" \
    "$0" shard)
array="${array%%;*}"
merge=$(sbatch "${common[@]}" --job-name=sac-merge --dependency="afterany:$array" \
    --output="$SAC_OUT/logs/merge.out" "$0" merge)
merge="${merge%%;*}"
echo "$array"
echo "$merge"
