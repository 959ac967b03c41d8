#!/usr/bin/env bash
# The MPI tests (docs/mpi.md): `dem2d-mpi` under mpirun on 1, 2, 3 and 4 ranks (3 and 4
# oversubscribed on a 2-core machine) must print the state hash of the same steps run serially
# (`--serial`), bit for bit, on the paper's collapse cut to 1 s, the settling bed of 1e5 discs
# and the cascade (an inlet inserting discs: sources) cut to 2 s, the chute (periodic along x)
# cut to 0.025 s, the Lees–Edwards shear benchmark of 1e4 discs for 3000 steps (81 builds),
# the bed pressed by a servo lid cut to 0.2 s and the plane shear cell's rough servo plate (a
# lid driving discs) cut to 0.02 s (both on 2 and 3 ranks), the collapse on 2D grids of
# ranks (2 × 2 on 4, 3 × 2 on 6 ranks); and the collapse checkpointed
# on 3 ranks and resumed on 2 must end as the straight run. With DEM2D (`dem2d` built with
# --features mpi): `mpirun -np 2` and `-np 3 dem2d run … --out DIR` write the serial run's
# folder byte for byte (the collapse, also on 4 ranks with `mpi.grid = [2, 2]`; the chute and a Lees–Edwards shear, pairs across seams),
# and a SIGTERM to one rank stops every rank at one step with a checkpoint that resumes on 3
# ranks to the same folder; `dem2d bench --ranks 2`, `3` and `4 --grid 2x2` give the serial
# bench's hash.
#
#   bash scripts/mpi_test.sh [BIN [DEM2D]]   (BIN: a dem2d-mpi built with --features mpi;
#                                             default target/release/dem2d-mpi)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/dem2d-mpi}
dem2d=${2:-}
[ -x "$bin" ] || { echo "$bin not found: cargo build --release -p dem2d-mpi --features mpi" >&2; exit 1; }
command -v mpirun >/dev/null || { echo "mpirun not found: apt-get install openmpi-bin libopenmpi-dev" >&2; exit 1; }
mpirun=(mpirun --oversubscribe)
[ "$(id -u)" = 0 ] && mpirun+=(--allow-run-as-root)
failed=0
check() {
    local name=$1; shift
    local ref got np
    ref=$("$bin" "$@" --serial | grep '^state-hash:')
    echo "$name: serial $ref"
    for np in ${NPS:-1 2 3 4}; do
        got=$("${mpirun[@]}" -np "$np" "$bin" "$@" | grep '^state-hash:' || true)
        if [ "$got" = "$ref" ]; then
            echo "$name: -np $np $got"
        else
            echo "$name: -np $np gave '${got:-no hash}', serial '$ref'" >&2
            failed=1
        fi
    done
}
check "collapse to 1 s" run scenarios/collapse.toml --set time.end=1
check "settling bed 1e5" bench --case settling --particles 100000
check "cascade to 2 s" run scenarios/cascade.toml --set time.end=2
check "chute (periodic x) to 0.025 s" run scenarios/chute.toml --set time.end=0.025
check "Lees-Edwards shear 1e4, 3000 steps" bench --case shear --particles 10000 --steps 3000
# The lid meets the bed at 0.16 s; on 2 and 3 ranks only (25 000 steps: -np 4 takes long here).
NPS="2 3" check "servo lid to 0.2 s" run scenarios/press.toml --set time.end=0.2
# A rough servo plate (40 discs driven by the lid; 1000 N/m, so that it meets the bed within
# 2.5 ms): the force on its discs summed over the ranks in the serial order.
NPS="2 3" check "rough servo plate to 0.02 s" run scenarios/plane_shear.toml --set time.end=0.02 \
    --set 'walls[0].motion.servo.pressure=1000'
# 2D grids of ranks ("auto" cuts the tall tower into slabs and the settling bed on 4 ranks
# into 2 × 2): the tower on 2 × 2 and on a staggered 3 × 2 (6 ranks, each slab's columns cut
# for its own discs).
NPS=4 check "collapse to 1 s on a 2x2 grid" run scenarios/collapse.toml --set time.end=1 --grid 2x2
NPS=6 check "collapse to 0.5 s on a 3x2 grid" run scenarios/collapse.toml --set time.end=0.5 --grid 3x2
# Checkpointed on 3 ranks at 0.5 s, resumed from the file on 2 ranks to 1 s: the straight run.
ckpt=$(mktemp -d)
"${mpirun[@]}" -np 3 "$bin" run scenarios/collapse.toml --set time.end=0.5 --checkpoint "$ckpt" >/dev/null
file=$(ls "$ckpt"/checkpoint_*.bin | head -n 1)
got=$("${mpirun[@]}" -np 2 "$bin" run scenarios/collapse.toml --set time.end=1 --from "$file" | grep '^state-hash:' || true)
ref=$("$bin" run scenarios/collapse.toml --set time.end=1 --serial | grep '^state-hash:')
rm -rf "$ckpt"
if [ "$got" = "$ref" ]; then
    echo "checkpoint on 3 ranks, resumed on 2: $got"
else
    echo "checkpoint on 3 ranks, resumed on 2: '${got:-no hash}', straight '$ref'" >&2
    failed=1
fi
# `dem2d run` with outputs under mpirun: the folders of -np 2 and 3 against the serial one.
if [ -n "$dem2d" ]; then
    out=$(mktemp -d)
    run=(run scenarios/collapse.toml --set time.end=0.3 --quiet)
    "$dem2d" "${run[@]}" --out "$out/serial" >/dev/null
    # same_folder NAME NP ARGS…: `dem2d ARGS --out` on NP ranks against the serial folder.
    same_folder() {
        local name=$1 np=$2 ref
        shift 2
        ref=$(mktemp -d)
        "$dem2d" "$@" --out "$ref/serial" >/dev/null
        "${mpirun[@]}" -np "$np" "$dem2d" "$@" --out "$ref/np$np" >/dev/null
        if diff -r "$ref/serial" "$ref/np$np" >/dev/null; then
            echo "dem2d run --out, $name: -np $np wrote the serial run's $(find "$ref/serial" -type f | wc -l) files, byte for byte"
        else
            echo "dem2d run --out, $name: -np $np differs from the serial run: $(diff -rq "$ref/serial" "$ref/np$np" | head -n 3)" >&2
            failed=1
        fi
        rm -rf "$ref"
    }
    for np in 2 3; do
        same_folder "collapse to 0.3 s" "$np" "${run[@]}"
    done
    # On a 2 × 2 grid of ranks (`[mpi] grid`).
    same_folder "collapse to 0.3 s on a 2x2 grid" 4 "${run[@]}" --set 'mpi.grid=[2, 2]'
    # Pairs across a periodic seam (their last forces gathered for the outputs).
    same_folder "chute (periodic x) to 0.05 s" 2 run scenarios/chute.toml --set time.end=0.05 --quiet
    same_folder "Lees-Edwards shear to 0.02 s" 3 run scenarios/shear.toml --set time.end=0.02 --quiet
    # SIGTERM to the last rank once the snapshot of t = 0.1 s exists: every rank stops at one
    # step, rank 0 writes the checkpoint and exits 130; resumed on 3 ranks, the folder is the
    # serial run's (plus the checkpoint).
    "${mpirun[@]}" -np 2 "$dem2d" "${run[@]}" --out "$out/stopped" >/dev/null 2>"$out/stopped.err" &
    pid=$!
    while [ ! -e "$out/stopped/particles_000001.vtu" ] && kill -0 "$pid" 2>/dev/null; do
        sleep 0.1
    done
    kill -TERM "$(pgrep -P "$pid" | tail -n 1)" 2>/dev/null || true
    rc=0
    wait "$pid" || rc=$?
    "${mpirun[@]}" -np 3 "$dem2d" run --resume "$out/stopped" --quiet >/dev/null || rc=$?
    rm -rf "$out/stopped/checkpoints"
    if [ "$rc" = 130 ] && diff -r "$out/serial" "$out/stopped" >/dev/null; then
        echo "dem2d run stopped by SIGTERM on 2 ranks ($(grep -o 'stopped at step [0-9]*' "$out/stopped.err")), resumed on 3: the serial run's files"
    else
        echo "dem2d run stopped by SIGTERM on 2 ranks (exit $rc, 130 expected), resumed on 3: $(diff -rq "$out/serial" "$out/stopped" | head -n 3)" >&2
        failed=1
    fi
    rm -rf "$out"
    # `dem2d bench --ranks K` (it starts mpirun itself): the serial bench's state hash, and the
    # rate per core over the ranks.
    ref=$("$dem2d" bench --case settling --particles 10000 --steps 300 | grep '^state_hash:')
    for ranks in 2 3 "4 --grid 2x2"; do
        np=${ranks%% *}
        # shellcheck disable=SC2086 # "4 --grid 2x2": the rank count and the grid's option
        got=$("$dem2d" bench --case settling --particles 10000 --steps 300 --ranks $ranks | grep '^state_hash:\|^ranks:' | tr '\n' ' ' || true)
        if [ "$got" = "ranks: $np $ref " ]; then
            echo "dem2d bench --ranks $ranks: $ref"
        else
            echo "dem2d bench --ranks $ranks gave '${got:-nothing}', serial '$ref'" >&2
            failed=1
        fi
    done
fi
exit $failed
