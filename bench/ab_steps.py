#!/usr/bin/env python3
"""bench/ab_steps.py ROUNDS CASE N STEPS BIN_A BIN_B [BIN_C ...] [-- extra bench args...]: the
binaries alternated A B (C ...) in each of ROUNDS rounds on `dem2d bench --case CASE --particles N
--steps STEPS --threads 1 EXTRA`, timed by the CPU time of the timed steps alone (the report's
`cpu_time_s`, without the set-up that bench/ab_cpu.py counts). Prints each round's seconds and
state hashes, and per binary the median and least time and the median ratio to the first."""
import statistics, subprocess, sys
rounds = int(sys.argv[1]); case, n, steps = sys.argv[2:5]
rest = sys.argv[5:]; cut = rest.index("--") if "--" in rest else len(rest)
bins, extra = rest[:cut], rest[cut + 1:]
times = {b: [] for b in bins}
for k in range(rounds):
    row = []
    for b in bins:
        out = subprocess.run([b, "bench", "--case", case, "--particles", n, "--steps", steps,
                              "--threads", "1", *extra], capture_output=True, text=True, check=True).stdout
        cpu = float([l.split()[1] for l in out.splitlines() if l.startswith("cpu_time_s:")][0])
        h = [l.split()[1] for l in out.splitlines() if l.startswith("state_hash:")][0]
        times[b].append(cpu); row.append(f"{cpu:.3f} {h}")
    print(f"round {k + 1}: " + " | ".join(row), flush=True)
base = times[bins[0]]
for b in bins:
    r = [x / y for x, y in zip(times[b], base)]
    print(f"{b}: median cpu {statistics.median(times[b]):.3f} s, min {min(times[b]):.3f} s, median ratio to first {statistics.median(r):.4f}")
