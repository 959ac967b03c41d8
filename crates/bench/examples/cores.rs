//! How fast each core runs when both are busy, against one alone: the same arithmetic-only
//! loop (no memory traffic) on one thread, then on two threads at once. A ratio below 1 is the
//! machine (a shared turbo budget, or cores that are hyper-threads of one), not the code: it
//! bounds what two threads of any program can gain here.
//!
//! `cargo run --release -p dem2d-bench --example cores -- [SECONDS]`
use std::hint::black_box;
use std::time::Instant;

/// Eight independent multiply–add chains for `iters` rounds; returns the time taken (s).
fn spin(iters: u64) -> f64 {
    let start = Instant::now();
    let mut x = [1.0f64, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7];
    let (a, b) = (black_box(0.999_999_9), black_box(1e-9));
    for _ in 0..iters {
        for v in &mut x {
            *v = *v * a + b;
        }
    }
    black_box(x);
    start.elapsed().as_secs_f64()
}

fn main() {
    let seconds: f64 = std::env::args()
        .nth(1)
        .map_or(1.0, |s| s.parse().expect("SECONDS must be a number"));
    // Calibrate to about `seconds` on one thread.
    let probe = 2_000_000;
    let iters = (probe as f64 * seconds / spin(probe).max(1e-6)) as u64;
    let alone = spin(iters);
    let both: Vec<f64> = std::thread::scope(|s| {
        let h: Vec<_> = (0..2).map(|_| s.spawn(move || spin(iters))).collect();
        h.into_iter()
            .map(|h| h.join().unwrap_or(f64::NAN))
            .collect()
    });
    let slowest = both.iter().copied().fold(0.0, f64::max);
    println!(
        "one core alone: {alone:.3} s; two at once: {:.3} s and {:.3} s; each core's speed with both busy: {:.2} of alone (2-thread ceiling {:.2}x)",
        both[0],
        both[1],
        alone / slowest,
        2.0 * alone / slowest
    );
}
