#!/usr/bin/env bash
# Fuzzing campaigns with cargo-afl (AFL++ on the stable toolchain): one reader at a time.
#
#   scripts/fuzz.sh [TARGETS|all] [SECONDS]    # default: all targets, 600 s each
#   EXECS=N scripts/fuzz.sh [TARGETS|all]       # each target until about N executions
#
# TARGETS is one of obj ply stl gltf glb scene, or several with commas (`stl,ply`), run one
# after the other (see fuzz/src/harness.rs for the input layouts). BUILD=0 skips the build.
# Builds the instrumented targets (`cargo afl build --release` in fuzz/), then runs afl-fuzz at
# nice 19 for SECONDS per target. The seeds are fuzz/corpus/TARGET, fuzz/regressions/TARGET and
# the real meshes in ../shared/data/real-meshes (read in place, never copied into the
# repository; only files up to REAL_MAX_BYTES, default 131072). A second run of a target
# resumes its campaign in fuzz/out/TARGET (afl keeps the queue and the counts); FRESH=1 starts
# over. Limits: afl's -m MEM_MB (default 2048) and -t TIMEOUT_MS (default 1000), and inside the
# targets an allocator that aborts on one allocation over 256 MiB or over 1 GiB live (a crash).
# After each run, one line with the execs, crashes and hangs (afl's fuzzer_stats) is printed
# and appended to fuzz/out/summary.tsv. Install once: `cargo install cargo-afl`.
set -euo pipefail
cd "$(dirname "$0")/.."

TARGETS=(obj ply stl gltf glb scene)
target=${1:-all}
seconds=${2:-600}
mem=${MEM_MB:-2048}
timeout=${TIMEOUT_MS:-1000}
real_max=${REAL_MAX_BYTES:-131072}
real=${REAL_MESHES:-../shared/data/real-meshes}
out=fuzz/out

if [ "$target" = all ]; then
    set -- "${TARGETS[@]}"
else
    IFS=, read -r -a chosen <<<"$target"
    for t in "${chosen[@]}"; do
        case " ${TARGETS[*]} " in
            *" $t "*) ;;
            *) echo "fuzz.sh: unknown target \`$t\` (one of: ${TARGETS[*]}, all)" >&2; exit 2 ;;
        esac
    done
    set -- "${chosen[@]}"
fi

if ! command -v cargo >/dev/null && [ -f "$HOME/.cargo/env" ]; then . "$HOME/.cargo/env"; fi
cargo afl --version >/dev/null 2>&1 || {
    echo "fuzz.sh: cargo-afl is missing: cargo install cargo-afl" >&2
    exit 1
}
if [ "${BUILD:-1}" != 0 ]; then
    nice -n 19 cargo afl build --release --manifest-path fuzz/Cargo.toml
    # The commit the targets were built from, for the summary (a later checkout may differ).
    { git rev-parse --short HEAD; git diff --quiet HEAD -- crates fuzz/src || echo "+changes"; } |
        paste -sd' ' >fuzz/target/built-from
fi
built=$(cat fuzz/target/built-from 2>/dev/null || echo "unknown")
mkdir -p "$out"
[ -f "$out/summary.tsv" ] ||
    printf 'target\tbuilt_from\tended_utc\trun_s\texecs\texecs_per_s\tcrashes\thangs\tcorpus\tcoverage\n' >"$out/summary.tsv"

# The real meshes of a target, as inputs in the harness's layout (OBJ + NUL + its MTL).
real_seeds() {
    local t=$1 dir=$2 f
    [ -d "$real" ] || return 0
    case $t in
        obj)
            for f in "$real"/obj/*/*.obj; do
                [ -f "$f" ] || continue
                local mtl
                mtl=$(sed -n 's/^mtllib[[:space:]]*//p' "$f" | head -n1 | tr -d '\r')
                mtl="$(dirname "$f")/${mtl#./}"
                if [ -f "$mtl" ]; then
                    { cat "$f"; printf '\0'; cat "$mtl"; } >"$dir/real-$(basename "$f")"
                else
                    cp "$f" "$dir/real-$(basename "$f")"
                fi
            done ;;
        ply | stl | gltf | glb)
            for f in "$real/$t"/* "$real"/derived/*."$t"; do
                [ -f "$f" ] && cp "$f" "$dir/real-$(basename "$f")"
            done ;;
        scene) ;;
    esac
    # afl works best on small files: drop the big ones.
    find "$dir" -name 'real-*' -size +"${real_max}"c -delete
}

for t in "$@"; do
    dir="$out/$t"
    if [ "${FRESH:-0}" = 1 ]; then rm -rf "$dir"; fi
    if [ -f "$dir/default/fuzzer_stats" ]; then
        input=-   # resume
    else
        mkdir -p "$dir/seeds"
        rm -f "$dir/seeds"/*
        cp fuzz/corpus/"$t"/* "$dir/seeds/"
        if [ -d fuzz/regressions/"$t" ]; then cp fuzz/regressions/"$t"/* "$dir/seeds/" 2>/dev/null || true; fi
        real_seeds "$t" "$dir/seeds"
        input="$dir/seeds"
    fi
    dict=()
    [ -f fuzz/dict/"$t".dict ] && dict=(-x fuzz/dict/"$t".dict)
    # A campaign ends after SECONDS, or with EXECS after about that many executions (afl's -E),
    # whatever its share of a busy machine.
    limit=(-V "$seconds")
    [ -n "${EXECS:-}" ] && limit=(-E "$EXECS")
    echo "fuzz.sh: $t for ${limit[*]} (log: $dir/afl.log)"
    AFL_NO_UI=1 AFL_SKIP_CPUFREQ=1 AFL_NO_AFFINITY=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 \
        AFL_SKIP_CRASHES=1 \
        nice -n 19 cargo afl fuzz -i "$input" -o "$dir" -m "$mem" -t "$timeout" "${limit[@]}" \
        "${dict[@]}" -- fuzz/target/release/"$t" >"$dir/afl.log" 2>&1 || {
        echo "fuzz.sh: afl-fuzz failed on $t; the end of $dir/afl.log:" >&2
        tail -n 20 "$dir/afl.log" >&2
        exit 1
    }
    stats="$dir/default/fuzzer_stats"
    get() { sed -n "s/^$1 *: *//p" "$stats" | head -n1; }
    execs=$(get execs_done)
    run=$(get run_time)
    crashes=$(get saved_crashes)
    hangs=$(get saved_hangs)
    rate=$(( run > 0 ? execs / run : 0 ))
    line=$(printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s' "$t" "$built" \
        "$(date -u +%FT%TZ)" "$run" "$execs" "$rate" "$crashes" "$hangs" \
        "$(get corpus_count)" "$(get bitmap_cvg)")
    echo "$line" >>"$out/summary.tsv"
    echo "fuzz.sh: $t: $execs execs in ${run}s ($rate/s), $crashes crashes, $hangs hangs (totals of the campaign in $dir)"
    if [ "$crashes" != 0 ] || [ "$hangs" != 0 ]; then
        echo "fuzz.sh: inputs in $dir/default/crashes and $dir/default/hangs; minimise with" \
            "cargo afl tmin -i FILE -o fuzz/regressions/$t/NAME -- fuzz/target/release/$t" >&2
    fi
done
