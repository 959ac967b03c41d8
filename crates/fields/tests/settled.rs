//! A packing settled under gravity in a box with frictionless side walls: the coarse-grained
//! vertical normal stress at height y, averaged along x, equals minus the weight of the
//! material above per unit width, −∫_y^∞ ρ̄ g dy′ (σ is tension-positive).

mod common;

use common::*;
use dem2d_fields::*;
use std::sync::OnceLock;

fn packing() -> &'static Packing {
    static P: OnceLock<Packing> = OnceLock::new();
    P.get_or_init(|| {
        let t = std::time::Instant::now();
        let p = settled_packing(20, 15, 3);
        println!(
            "settled {} discs in {} steps ({:.2} s wall), kinetic energy {:.3e} J, top {:.4} m",
            p.world.particles().len(),
            p.steps,
            t.elapsed().as_secs_f64(),
            p.kinetic,
            p.top
        );
        p
    })
}

struct Comparison {
    /// (y, σ_yy, −weight above) at the compared rows.
    rows: Vec<(f64, f64, f64)>,
    max_rel: f64,
    rms_rel: f64,
}

/// Profile-averaged σ_yy against −g∫ρ̄ dy over heights in [lo, hi] (m).
fn compare(p: &Packing, kernel: Kernel, width: f64, lo: f64, hi: f64) -> Comparison {
    let c = kernel.cutoff(width);
    let h = R / 2.0;
    let grid = Grid::covering(
        Vec2::new(-c - h, -c - h),
        Vec2::new(p.width + c + h, p.top + c + h),
        h,
    );
    let f = Coarse::from_world(&p.world, &CgConfig::new(grid, kernel, width)).unwrap();
    let prof = f.profile(Axis::Y);
    let ys = &prof.coordinate;
    let rho = &prof.fields.density;
    let syy: Vec<f64> = prof.fields.stress().iter().map(|s| s[3]).collect();
    // weight[j] = g ∫_{y_j}^{top} ρ̄ dy by the trapezoidal rule from the top row down.
    let mut weight = vec![0.0; ys.len()];
    for j in (0..ys.len() - 1).rev() {
        weight[j] = weight[j + 1] + G * 0.5 * (rho[j] + rho[j + 1]) * (ys[j + 1] - ys[j]);
    }
    let mut rows = Vec::new();
    for j in 0..ys.len() {
        if ys[j] >= lo && ys[j] <= hi {
            rows.push((ys[j], syy[j], -weight[j]));
        }
    }
    let rels: Vec<f64> = rows.iter().map(|r| rel(r.1, r.2)).collect();
    let max_rel = rels.iter().copied().fold(0.0, f64::max);
    let rms_rel = (rels.iter().map(|e| e * e).sum::<f64>() / rels.len() as f64).sqrt();
    Comparison {
        rows,
        max_rel,
        rms_rel,
    }
}

#[test]
fn vertical_stress_matches_weight_above() {
    let p = packing();
    let (pairs, walls) = count_contacts(&contacts_of_world(&p.world));
    println!("{pairs} disc–disc and {walls} disc–wall contacts");
    for kernel in [Kernel::Gaussian, Kernel::Lucy] {
        let w = R;
        let c = kernel.cutoff(w);
        // Away from the floor and the free surface by the cut-off plus one diameter.
        let (lo, hi) = (c + 2.0 * R, p.top - c - 2.0 * R);
        let cmp = compare(p, kernel, w, lo, hi);
        let mid = cmp.rows[cmp.rows.len() / 2];
        println!(
            "{kernel:?} w = {w} m: y in [{lo:.4}, {hi:.4}] m, {} rows; at y = {:.4} m σ_yy = {:.5} N/m vs −weight {:.5} N/m ({:.2} %); max {:.2} %, rms {:.2} %",
            cmp.rows.len(),
            mid.0,
            mid.1,
            mid.2,
            100.0 * rel(mid.1, mid.2),
            100.0 * cmp.max_rel,
            100.0 * cmp.rms_rel
        );
        assert!(cmp.rows.len() >= 10);
        assert!(
            cmp.max_rel < 0.05,
            "{kernel:?}: max deviation {}",
            cmp.max_rel
        );
    }
}

#[test]
fn floor_carries_the_weight() {
    // The check of the set-up itself: frictionless side walls, so the floor takes the weight.
    let p = packing();
    let weight: f64 = p.world.particles().mass.iter().sum::<f64>() * G;
    let floor = p.world.walls().force[0].y;
    println!("floor force {floor:.6} N vs weight {weight:.6} N");
    assert!(rel(-floor, weight) < 1e-3);
}

#[test]
fn stress_deviation_from_weight_shrinks_with_width() {
    // Kernel-width trend on the stress: with the band [lo, hi] fixed by the widest kernel,
    // the rms deviation of σ_yy from the weight decreases as w grows from R/2 to 2R.
    let p = packing();
    let widths = [0.5 * R, R, 2.0 * R];
    let c_max = Kernel::Gaussian.cutoff(2.0 * R);
    let (lo, hi) = (c_max + R, p.top - c_max - R);
    let mut last = f64::INFINITY;
    for w in widths {
        let cmp = compare(p, Kernel::Gaussian, w, lo, hi);
        println!(
            "w = {w} m: rms deviation {:.3} %, max {:.3} % over y in [{lo:.4}, {hi:.4}]",
            100.0 * cmp.rms_rel,
            100.0 * cmp.max_rel
        );
        assert!(cmp.rms_rel < last);
        last = cmp.rms_rel;
    }
}
