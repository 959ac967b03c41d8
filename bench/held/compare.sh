#!/usr/bin/env bash
# The cost of fixed discs: bench/held/fixed.toml (9000 free discs on 1000 fixed ones) against
# bench/held/free.toml (the same 9000 free discs on a smooth floor), run in turn ROUNDS times
# (default 3) to t = 0.02 s (7979 steps), one thread; prints the CPU seconds of each run and
# the CPU time per moving disc-step. Usage: bash bench/held/compare.sh [ROUNDS] [DEM2D]
set -euo pipefail
cd "$(dirname "$0")"
rounds=${1:-3}
bin=${2:-../../target/release/dem2d}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for k in $(seq "$rounds"); do
  for f in fixed free; do
    s=$( { /usr/bin/time -f "%U" "$bin" run "$f.toml" --out "$out/$f" --force --quiet \
          --set time.end=0.02 --set time.threads=1 >/dev/null; } 2>&1 | tail -1)
    python3 -c "print(f'$f  cpu {float(\"$s\"):.2f} s  per moving disc-step {float(\"$s\") / (9000 * 7979) * 1e9:.1f} ns')"
  done
done
