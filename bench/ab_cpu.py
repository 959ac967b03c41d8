#!/usr/bin/env python3
"""bench/ab_cpu.py A B CASE N STEPS ROUNDS [extra bench args...] -- A/B of two dem2d binaries on
`dem2d bench --case CASE --particles N --steps STEPS --threads 1`, alternated A B A B ... ROUNDS
times, timed by CPU time (user + system of each child process, set-up included and equal for
both), which a machine shared with other jobs disturbs far less than wall time. Prints each
round's CPU seconds, the ratio A/B (above 1: B is faster) and the median ratio, and checks that
both end in the same state hash."""
import resource, statistics, subprocess, sys

a, b, case, n, steps, rounds = sys.argv[1:7]
extra = sys.argv[7:]


def run(binary):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run(
        [binary, "bench", "--case", case, "--particles", n, "--steps", steps, "--threads", "1", *extra],
        capture_output=True, text=True, check=True).stdout
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    h = [l.split()[1] for l in out.splitlines() if l.startswith("state_hash:")][0]
    return cpu, h


ratios = []
for k in range(int(rounds)):
    ca, ha = run(a)
    cb, hb = run(b)
    ratios.append(ca / cb)
    print(f"round {k + 1}: A {ca:.3f} s  B {cb:.3f} s  A/B {ca / cb:.4f}  hashes {ha} {hb}"
          + ("" if ha == hb else "  DIFFER"), flush=True)
print(f"median A/B {statistics.median(ratios):.4f} over {len(ratios)} rounds "
      f"(min {min(ratios):.4f}, max {max(ratios):.4f})")
