//! `cargo run --release -p dem2d-bench --example bench -- CASE N THREADS [STEPS] [KERNELS] [SWEEP]`
//! (KERNELS: avx512, avx2 or portable, default the widest the CPU has; SWEEP: `general` (not
//! the monodisperse sweep), `lanes` (the law always in AVX-512 lanes), `pairs` (never), default
//! as `dem2d bench`)
use dem2d_bench::Sweep;
use dem2d_engine::{Kernels, Lanes};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let case: dem2d_bench::Case = a.get(1).map_or("dense", |s| s).parse().unwrap();
    let n: usize = a.get(2).map_or(10_000.0, |s| s.parse::<f64>().unwrap()) as usize;
    let t: usize = a.get(3).map_or(1, |s| s.parse().unwrap());
    let steps = a.get(4).map(|s| s.parse().unwrap());
    let mut sweep = Sweep::default();
    match a.get(5).map(|s| s.as_str()) {
        Some("portable") => sweep.kernels = Kernels::Portable,
        Some("avx2") => sweep.kernels = Kernels::Avx2,
        _ => {}
    }
    match a.get(6).map(|s| s.as_str()) {
        Some("general") => sweep.monodisperse = false,
        Some("lanes") => sweep.lanes = Lanes::Always,
        Some("pairs") => sweep.lanes = Lanes::Never,
        _ => {}
    }
    println!(
        "{}",
        dem2d_bench::run_with(case, n, t, steps, &sweep).unwrap()
    );
}
