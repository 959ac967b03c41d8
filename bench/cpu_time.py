#!/usr/bin/env python3
"""bench/cpu_time.py [DEM2D] -- CPU time (not wall time) of the timed steps of the shear bench:
the CPU used by `dem2d bench --case shear --particles 100000 --steps 1000` minus that of the
same with --steps 1 (set-up and the untimed first step), as particle-steps per CPU-second.
On a shared machine this is the figure to set against LAMMPS's rate divided by its own
"% CPU use". DEM2D defaults to target/release/dem2d."""
import resource, subprocess, sys
DEM2D = sys.argv[1] if len(sys.argv) > 1 else "target/release/dem2d"
def run(steps):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([DEM2D,"bench","--case","shear","--particles","100000","--threads","1","--steps",str(steps)],capture_output=True,text=True).stdout
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime-before.ru_utime)+(after.ru_stime-before.ru_stime)
    wall = [l for l in out.splitlines() if "wall_time_s" in l][0].split("wall_time_s: ")[1].split()[0]
    return cpu, float(wall), out
c1,w1,_ = run(1)
c2,w2,out = run(1000)
print(out)
print(f"process cpu_s (1 step run): {c1:.3f}  (1000 step run): {c2:.3f}  timed wall_s: {w2:.3f}")
print(f"cpu of the 999 extra steps: {c2-c1:.3f} s -> particle-steps per cpu-second: {1e5*999/(c2-c1):.4g}")
