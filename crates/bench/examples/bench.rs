//! `cargo run --release -p dem2d-bench --example bench -- CASE N THREADS [STEPS] [KERNELS] [general]`
//! (KERNELS: avx512, avx2 or portable, default the widest the CPU has; `general`: not the
//! monodisperse sweep)
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let case: dem2d_bench::Case = a.get(1).map_or("dense", |s| s).parse().unwrap();
    let n: usize = a.get(2).map_or(10_000.0, |s| s.parse::<f64>().unwrap()) as usize;
    let t: usize = a.get(3).map_or(1, |s| s.parse().unwrap());
    let steps = a.get(4).map(|s| s.parse().unwrap());
    let kernels = match a.get(5).map(|s| s.as_str()) {
        Some("portable") => dem2d_engine::Kernels::Portable,
        Some("avx2") => dem2d_engine::Kernels::Avx2,
        _ => dem2d_engine::Kernels::best(),
    };
    let mono = a.get(6).map(|s| s.as_str()) != Some("general");
    println!(
        "{}",
        dem2d_bench::run_with(case, n, t, steps, kernels, mono).unwrap()
    );
}
