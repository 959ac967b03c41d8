//! The cost of the contact models: one standard case (dense by default, or the first argument:
//! dense, settling, flowing) at 1e5 discs (or the second argument), one thread, with
//! 1. the linear law on the fast sweep, 2. the linear law forced through the general sweep,
//! 3. Hertz–Mindlin with restitution, 4. the same with EPSD rolling resistance.
//!
//! `cargo run --release -p dem2d-bench --example models -- dense 100000 [steps]`

use dem2d_bench::{build, build_with, default_steps, hertz_materials, Case};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = match args.get(1).map(String::as_str).unwrap_or("dense") {
        "settling" => Case::Settling,
        "flowing" => Case::Flowing,
        _ => Case::Dense,
    };
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let steps = args
        .get(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default_steps(case, n));
    let variants: [(&str, u8); 4] = [
        ("linear, fast sweep", 0),
        ("linear, general sweep", 1),
        ("hertz-mindlin", 2),
        ("hertz-mindlin + epsd", 3),
    ];
    for (name, v) in variants {
        let mut w = match v {
            0 | 1 => build(case, n, 1, 0),
            2 => build_with(case, n, 1, 0, hertz_materials(false)),
            _ => build_with(case, n, 1, 0, hertz_materials(true)),
        }
        .expect("benchmark world");
        if v == 1 {
            w.set_general_path(true).expect("overlap normal force");
        }
        w.step().expect("first step"); // the first build
        let t = Instant::now();
        for _ in 0..steps {
            w.step().expect("step");
        }
        let s = t.elapsed().as_secs_f64();
        let contacts = w.step_with_summary().map(|x| x.contacts).unwrap_or(0);
        println!(
            "{name:24} {} discs {steps} steps: {s:.3} s, {:.3e} particle-steps/s, {contacts} contacts",
            w.particles().len(),
            (w.particles().len() as f64 * steps as f64) / s
        );
    }
}
