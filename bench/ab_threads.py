#!/usr/bin/env python3
"""bench/ab_threads.py ROUNDS CASE N STEPS OLD NEW [MODEL]: two dem2d binaries on two threads against one
thread, wall time of the timed steps, alternated (NEW on 1 thread, OLD on 2, NEW on 2) in each
round; prints each round, the medians of 2t/1t and the paired old/new time of two threads. Run
it under `chrt -f 10`."""
import statistics, subprocess, sys
rounds=int(sys.argv[1]); case=sys.argv[2]; n=sys.argv[3]; steps=sys.argv[4]; old=sys.argv[5]; new=sys.argv[6]
model=sys.argv[7] if len(sys.argv)>7 else "linear"
def run(b,t):
    out=subprocess.run([b,"bench","--case",case,"--particles",n,"--steps",steps,"--threads",str(t),"--model",model],capture_output=True,text=True,check=True).stdout
    w=float(out.split("wall_time_s:")[1].split()[0]); h=[l.split()[1] for l in out.splitlines() if l.startswith("state_hash:")][0]
    return w,h
ro=[];rn=[];pair=[]
for k in range(rounds):
    w1,h1=run(new,1); wo,ho=run(old,2); wn,hn=run(new,2)
    ro.append(w1/wo); rn.append(w1/wn); pair.append(wo/wn)
    print(f"round {k+1}: 1t {w1:.4f} s; 2t old {wo:.4f} ({w1/wo:.3f}) new {wn:.4f} ({w1/wn:.3f}); hashes {h1} {ho} {hn}",flush=True)
print(f"# median 2t/1t old {statistics.median(ro):.3f} new {statistics.median(rn):.3f}; paired old/new 2t time median {statistics.median(pair):.3f}")
