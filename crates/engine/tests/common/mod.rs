//! Helpers shared by the integration tests: materials, worlds and small numerical tools.
//!
//! Every test file uses a subset, hence the `dead_code` allowance.
#![allow(dead_code)]

use dem2d_engine::*;

/// Radius of the test discs (m), as in the paper's scenarios (R = 5 mm).
pub const R: f64 = 0.005;
/// Density of the test discs (kg/m³).
pub const RHO: f64 = 2500.0;
/// Normal stiffness of Table 1 (N/m).
pub const K_N: f64 = 1e5;

/// One material with the given damping ratio ζ, friction tan φ_μ and cohesion c (N); k_s = k_n.
pub fn material(zeta: f64, friction: f64, cohesion: f64) -> Material {
    Material {
        name: "test".into(),
        density: RHO,
        k_n: K_N,
        k_s: K_N,
        friction,
        cohesion,
        damping: Damping::Ratio(zeta),
    }
}

/// A table holding [`material`] only (index 0).
pub fn table(zeta: f64, friction: f64, cohesion: f64) -> MaterialTable {
    MaterialTable::new(vec![material(zeta, friction, cohesion)]).unwrap()
}

/// Parameters with no gravity, no global damping and the no-tension clamp off (the assumptions
/// of the analytic impact solutions), the paper's linked list, one thread.
pub fn free_params(dt: f64) -> Params {
    Params {
        dt,
        gravity: Vec2::ZERO,
        global_damping: 0.0,
        no_tension: false,
        broad_phase: BroadPhase::LinkedList,
        threads: 1,
        ..Params::default()
    }
}

/// Mass of a disc of radius `r` under the default mass model (disc of thickness 0.01 m).
pub fn disc_mass(r: f64) -> f64 {
    Params::default().mass_model.mass_inertia(r, RHO).0
}

/// A moving disc.
pub fn disc(position: Vec2, velocity: Vec2, radius: f64) -> DiscInit {
    DiscInit {
        position,
        velocity,
        omega: 0.0,
        radius,
        material: 0,
    }
}

/// Restitution of a linear spring–dashpot without clamp: e = exp(−ζπ/√(1−ζ²)).
pub fn restitution(zeta: f64) -> f64 {
    (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp()
}

/// Relative difference |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The four walls of the box [0, w] × [0, h], all of material 0, counter-clockwise from the floor.
pub fn add_box(world: &mut World, w: f64, h: f64) {
    let c = [
        Vec2::new(0.0, 0.0),
        Vec2::new(w, 0.0),
        Vec2::new(w, h),
        Vec2::new(0.0, h),
    ];
    for k in 0..4 {
        world
            .add_wall(Wall::fixed(&format!("wall{k}"), c[k], c[(k + 1) % 4], 0))
            .unwrap();
    }
}

/// Least-squares fit s ≈ c0 + c1 t + c2 t²; returns (c0, c1, c2). Times are centred and scaled
/// before the normal equations are solved, for conditioning.
pub fn fit_quadratic(t: &[f64], s: &[f64]) -> (f64, f64, f64) {
    let n = t.len() as f64;
    let t_mid = t.iter().sum::<f64>() / n;
    let scale = t.iter().map(|x| (x - t_mid).abs()).fold(0.0, f64::max);
    let mut m = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for (&ti, &si) in t.iter().zip(s) {
        let u = (ti - t_mid) / scale;
        let p = [1.0, u, u * u];
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] += p[r] * p[c];
            }
            b[r] += p[r] * si;
        }
    }
    // Gaussian elimination with partial pivoting on the 3 × 3 system.
    let mut a = [[0.0f64; 4]; 3];
    for r in 0..3 {
        a[r][..3].copy_from_slice(&m[r]);
        a[r][3] = b[r];
    }
    for col in 0..3 {
        let piv = (col..3)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap();
        a.swap(col, piv);
        let pivot_row = a[col];
        for (r, row) in a.iter_mut().enumerate() {
            if r != col {
                let f = row[col] / pivot_row[col];
                for (x, p) in row.iter_mut().zip(pivot_row).skip(col) {
                    *x -= f * p;
                }
            }
        }
    }
    let d = [a[0][3] / a[0][0], a[1][3] / a[1][1], a[2][3] / a[2][2]];
    // Back from u = (t − t_mid)/scale to t.
    let c2 = d[2] / (scale * scale);
    let c1 = d[1] / scale - 2.0 * c2 * t_mid;
    let c0 = d[0] - d[1] * t_mid / scale + c2 * t_mid * t_mid;
    (c0, c1, c2)
}

/// Bit patterns of each disc's x, y, v_x, v_y, θ, ω, with its id, sorted by id.
pub type StateBits = Vec<(u32, [u64; 6])>;

/// Bit patterns of every disc's state, sorted by id, for bit-identity comparisons.
pub fn state_bits(world: &World) -> StateBits {
    let p = world.particles();
    let mut v: StateBits = (0..p.len())
        .map(|i| {
            (
                p.id[i],
                [
                    p.position[i].x.to_bits(),
                    p.position[i].y.to_bits(),
                    p.velocity[i].x.to_bits(),
                    p.velocity[i].y.to_bits(),
                    p.theta[i].to_bits(),
                    p.omega[i].to_bits(),
                ],
            )
        })
        .collect();
    v.sort_unstable_by_key(|e| e.0);
    v
}
