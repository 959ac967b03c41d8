//! Two-thread scaling measured robustly: a 1-thread and a 2-thread world of the same case step
//! in turn, 10 steps each, in one process, so that a drift of the machine's speed (other tenants
//! of a virtual machine) hits both alike.
//!
//! `cargo run --release -p dem2d-bench --example scaling -- CASE N ROUNDS [KERNELS [LANES]]`
//! (KERNELS: avx512, avx2 or portable, default the widest the CPU has; LANES: auto, never or
//! always, whether the law runs in AVX-512 lanes, default auto)
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let case: dem2d_bench::Case = a.get(1).map_or("dense", |s| s).parse().unwrap();
    let n = a.get(2).map_or(1e5, |s| s.parse::<f64>().unwrap()) as usize;
    let rounds: usize = a.get(3).map_or(30, |s| s.parse().unwrap());
    let kernels = match a.get(4).map(|s| s.as_str()) {
        Some("portable") => dem2d_engine::Kernels::Portable,
        Some("avx2") => dem2d_engine::Kernels::Avx2,
        _ => dem2d_engine::Kernels::best(),
    };
    let lanes = match a.get(5).map(|s| s.as_str()) {
        Some("never") => dem2d_engine::Lanes::Never,
        Some("always") => dem2d_engine::Lanes::Always,
        _ => dem2d_engine::Lanes::Auto,
    };
    let mut w1 = dem2d_bench::build(case, n, 1, 1).unwrap();
    let mut w2 = dem2d_bench::build(case, n, 2, 1).unwrap();
    for w in [&mut w1, &mut w2] {
        w.set_kernels(kernels);
        w.set_lanes(lanes);
    }
    w1.step().unwrap();
    w2.step().unwrap();
    let (mut t1, mut t2) = (0.0, 0.0);
    for _ in 0..rounds {
        let t = Instant::now();
        for _ in 0..10 {
            w1.step().unwrap();
        }
        t1 += t.elapsed().as_secs_f64();
        let t = Instant::now();
        for _ in 0..10 {
            w2.step().unwrap();
        }
        t2 += t.elapsed().as_secs_f64();
    }
    let ps = (w1.particles().len() * rounds * 10) as f64;
    println!(
        "{} {n} ({}, lane sweeps {} and {}): 1 thread {:.3e} particle-steps/s, 2 threads {:.3e}, 2t/1t {:.3}",
        case.name(),
        w1.kernels().name(),
        w1.lane_sweeps(),
        w2.lane_sweeps(),
        ps / t1,
        ps / t2,
        t1 / t2
    );
}
