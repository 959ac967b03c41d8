#!/usr/bin/env python3
"""bench/lammps/hertz_damping.py E_RESTITUTION -> prints 'zeta elmp alpha sqrt6zeta'.

dem2d turns a restitution e into the damping ratio zeta of c_n = 2 zeta sqrt(m* S_n) by
integrating the dimensionless Hertz impact with the no-tension clamp
(crates/engine/src/contact/model/restitution.rs, the same classical Runge-Kutta steps and
bisection, repeated here). LAMMPS `damping tsuji` uses eta_n = alpha(e) sqrt(m* k_norm a) with
Tsuji's polynomial alpha(e); since S_n = 2 E* a = (3/2) k_norm a, the two dashpots are equal when
alpha = sqrt(6) zeta. This prints the e to hand to LAMMPS (elmp) for which that holds.
"""
import math,sys
def restitution_of(zeta, power, no_tension):
    damp = 2.0*zeta*math.sqrt(power); half = 0.5*(power-1.0)
    def acc(x,v):
        if x < 0.0: return 0.0
        f = x**power + damp*x**half*v
        return 0.0 if (no_tension and f < 0.0) else -f
    h=1e-3; x=0.0; v=1.0
    for _ in range(100000):
        k1x,k1v=v,acc(x,v)
        k2x,k2v=v+0.5*h*k1v,acc(x+0.5*h*k1x,v+0.5*h*k1v)
        k3x,k3v=v+0.5*h*k2v,acc(x+0.5*h*k2x,v+0.5*h*k2v)
        k4x,k4v=v+h*k3v,acc(x+h*k3x,v+h*k3v)
        xn=x+h/6.0*(k1x+2.0*k2x+2.0*k3x+k4x); vn=v+h/6.0*(k1v+2.0*k2v+2.0*k3v+k4v)
        if xn<=0.0 and vn<0.0:
            f=x/(x-xn); return -(v+f*(vn-v))
        x,v=xn,vn
    return -min(v,0.0)
def zeta_for(e):
    lo,hi=0.0,20.0
    for _ in range(50):
        mid=0.5*(lo+hi)
        if restitution_of(mid,1.5,True)>e: lo=mid
        else: hi=mid
    return 0.5*(lo+hi)
alpha=lambda c: 1.2728-4.2783*c+11.087*c**2-22.348*c**3+27.467*c**4-18.022*c**5+4.8218*c**6
z=zeta_for(float(sys.argv[1]))
target=math.sqrt(6.0)*z
lo,hi=0.0,1.0
for _ in range(60):
    mid=0.5*(lo+hi)
    if alpha(mid)>target: lo=mid
    else: hi=mid
print(z, 0.5*(lo+hi), alpha(0.5*(lo+hi)), target)
