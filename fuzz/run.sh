#!/usr/bin/env bash
# A fuzzing campaign over crepuscular's cargo-fuzz targets (see fuzz/README.md).
#
#   fuzz/run.sh [-t SECONDS | -n RUNS] [-o SUMMARY] [-k RESTARTS] [-f] [TARGET...]
#
#   -t SECONDS  fuzz each target for this long (libFuzzer -max_total_time; default 60)
#   -n RUNS     fuzz each target for this many executions instead (libFuzzer -runs)
#   -o SUMMARY  where to write the per-target summary (default fuzz/artifacts/summary.tsv)
#   -k RESTARTS after a crash, restart the target on what is left of its budget at most this
#               many times (default 3; 0: stop the target at its first crash)
#   -f          fork mode instead: one libFuzzer parent runs the budget in child jobs, one at
#               a time (-fork=1), and goes on past crashes, timeouts and OOMs
#               (-ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1); for a target that
#               crashes at once on a known bug. Its executions and cov come from the parent's
#               last status line
#   TARGET...   the targets to run (default: all of scene_toml obj gltf inscatter_line
#               render_tiny)
#
# Environment: FUZZ_TOOLCHAIN (default nightly), FUZZ_SANITIZER (address, the default, or
# none for about twice the speed), FUZZ_ARGS (more libFuzzer flags, e.g. "-dict=...").
#
# The targets are built once (cargo fuzz build) and their binaries run directly. For each
# target: seeds/<target>/ is copied into corpus/<target>/ (the corpus is kept between
# campaigns), the target runs in one libFuzzer process (one core; RAYON_NUM_THREADS=1) with
# -timeout=10 -rss_limit_mb=4096 -max_len=65536, its log goes to artifacts/logs/<target>.log,
# its final statistics (executions, exec/s, cov, ft, corpus) to the summary, and every
# crash-*, timeout-* and oom-* artifact libFuzzer wrote to artifacts/<target>/ is copied into
# regressions/<target>/, which the stable test replays (cargo test -p crepuscular-fuzz-targets).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
caller=$(pwd)

seconds=60
runs=""
summary="$here/artifacts/summary.tsv"
restarts=3
fork=""
usage() { sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"; }
while getopts "t:n:o:k:fh" opt; do
    case $opt in
        t) seconds=$OPTARG; runs="" ;;
        n) runs=$OPTARG ;;
        o) case $OPTARG in /*) summary=$OPTARG ;; *) summary="$caller/$OPTARG" ;; esac ;;
        k) restarts=$OPTARG ;;
        f) fork=1 ;;
        h) usage; exit 0 ;;
        *) usage >&2; exit 2 ;;
    esac
done
shift $((OPTIND - 1))
cd "$here"
all_targets=(scene_toml obj gltf inscatter_line render_tiny)
if [ $# -gt 0 ]; then targets=("$@"); else targets=("${all_targets[@]}"); fi
for t in "${targets[@]}"; do
    if [ ! -f "fuzz_targets/$t.rs" ]; then
        echo "run.sh: unknown target '$t' (targets: ${all_targets[*]})" >&2
        exit 2
    fi
done

toolchain=${FUZZ_TOOLCHAIN:-nightly}
sanitizer=${FUZZ_SANITIZER:-address}
read -r -a extra <<<"${FUZZ_ARGS:-}"
if [ -n "$fork" ]; then
    extra=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 "${extra[@]}")
fi
export RAYON_NUM_THREADS=1

# Build once, then run the binaries themselves: `cargo fuzz run` would rebuild whenever a
# source file changed during the campaign, on the target's time.
cargo "+$toolchain" fuzz build -s "$sanitizer"
triple=$(rustc "+$toolchain" -vV | sed -n 's/^host: //p')
bin_dir="$here/target/$triple/release"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_odr_violation=0}
export RUST_BACKTRACE=${RUST_BACKTRACE:-1}

# copy_new FROM TO [GLOB...]: copies the plain files of FROM (those matching a GLOB, if given)
# into TO, keeping any file TO already has.
copy_new() {
    local from=$1 to=$2 f
    shift 2
    [ $# -gt 0 ] || set -- '*'
    for glob in "$@"; do
        for f in "$from"/$glob; do
            if [ -f "$f" ] && [ ! -e "$to/${f##*/}" ]; then cp "$f" "$to/"; fi
        done
    done
}

mkdir -p artifacts/logs "$(dirname "$summary")"
printf 'target\texecs\texec_per_s\tcov\tft\tcorp\tcrashes\tseconds\tlimit\n' >"$summary"

for t in "${targets[@]}"; do
    mkdir -p "corpus/$t" "artifacts/$t" "regressions/$t"
    copy_new "seeds/$t" "corpus/$t"
    log="artifacts/logs/$t.log"
    : >"$log"
    execs=0 cov="" ft="" corp="" crashes=0 used=0 attempt=0
    while :; do
        if [ -n "$runs" ]; then
            left=$((runs - execs))
            limit=(-runs="$left")
        else
            left=$((seconds - used))
            limit=(-max_total_time="$left")
        fi
        [ "$left" -gt 0 ] || break
        before=$(find "artifacts/$t" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
        start=$SECONDS
        rc=0
        "$bin_dir/$t" -artifact_prefix="artifacts/$t/" \
            -timeout=10 -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 \
            "${limit[@]}" "${extra[@]}" "corpus/$t" >"artifacts/logs/$t.part" 2>&1 || rc=$?
        used=$((used + SECONDS - start))
        cat "artifacts/logs/$t.part" >>"$log"
        n=$(grep -o 'stat::number_of_executed_units: [0-9]*' "artifacts/logs/$t.part" | tail -1 | grep -o '[0-9]*$' || true)
        if [ -z "$n" ]; then
            n=$(grep -E '^#[0-9]+' "artifacts/logs/$t.part" | tail -1 | sed -E 's/^#([0-9]+).*/\1/' || true)
        fi
        execs=$((execs + ${n:-0}))
        status=$(grep -E '^#[0-9]+.*cov: ' "artifacts/logs/$t.part" | tail -1 || true)
        if [ -n "$status" ]; then
            cov=$(sed -E 's/.*cov: ([0-9]+).*/\1/' <<<"$status")
            ft=$(sed -E 's/.*ft: ([0-9]+).*/\1/' <<<"$status")
            corp=$(sed -E 's/.*corp: ([0-9]+).*/\1/' <<<"$status")
        fi
        [ "$rc" -eq 0 ] && [ -z "$fork" ] && break
        after=$(find "artifacts/$t" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
        if [ -n "$fork" ]; then
            crashes=$((crashes + after - before))
            break
        fi
        if [ "$after" -le "$before" ]; then
            echo "run.sh: $t exited with status $rc and wrote no artifact; see $log" >&2
            break
        fi
        crashes=$((crashes + after - before))
        grep -E '^(thread .* panicked|==[0-9]+==ERROR|SUMMARY:|artifact_prefix|Test unit written|.*out-of-memory|.*timeout after)' \
            "artifacts/logs/$t.part" | head -8 >&2 || true
        attempt=$((attempt + 1))
        [ "$attempt" -le "$restarts" ] || break
    done
    rm -f "artifacts/logs/$t.part"
    copy_new "artifacts/$t" "regressions/$t" 'crash-*' 'timeout-*' 'oom-*'
    rate=$(awk -v e="$execs" -v s="$used" 'BEGIN { printf "%.0f", (s > 0 ? e / s : 0) }')
    if [ -n "$runs" ]; then what="runs=$runs"; else what="seconds=$seconds"; fi
    [ -z "$fork" ] || what="$what,fork"
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "$execs" "$rate" "${cov:--}" "${ft:--}" \
        "${corp:--}" "$crashes" "$used" "$what" >>"$summary"
    echo "run.sh: $t: $execs execs in ${used}s ($rate/s), cov ${cov:--} ft ${ft:--} corp ${corp:--}, $crashes new artifact(s)"
done

echo "run.sh: summary in $summary"
column -t -s $'\t' "$summary" 2>/dev/null || cat "$summary"
