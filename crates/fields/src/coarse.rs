//! The coarse-graining itself: from discs and contacts to fields on the grid.
//!
//! Definitions (2D, SI; σ is tension-positive, the Cauchy convention of Goldhirsch 2010 and
//! Weinhart et al. 2012, so compression is **negative**; pressure P = −(σ_xx + σ_yy)/2):
//!
//! - number density  n(r) = Σ_i φ(r − r_i)                                   (1/m²)
//! - mass density    ρ(r) = Σ_i m_i φ(r − r_i)                               (kg/m²)
//! - area fraction   ν(r) = Σ_i πR_i² φ(r − r_i)                             (–)
//! - momentum        p(r) = Σ_i m_i v_i φ(r − r_i),  velocity V = p/ρ        (kg/(m·s), m/s)
//! - kinetic stress  σᵏ_αβ(r) = −Σ_i m_i v′_iα v′_iβ φ(r − r_i)               (N/m)
//!   with v′_i = v_i − V(r) ([`Fluctuation::FieldPoint`], default) or v_i − V(r_i)
//!   ([`Fluctuation::AtParticle`]).
//! - contact stress  σᶜ_αβ(r) = −Σ_c f_cα b_cβ ∫₀¹ φ(r − r_i + s b_c) ds      (N/m)
//!   over the contacts c = (i, partner), f_c the force on i, b_c the branch vector
//!   r_i − r_j (disc partner) or r_i − c_iw (boundary partner acting at c_iw); the integral runs
//!   along the segment from r_i to r_j (or c_iw) by Gauss–Legendre quadrature.
//!   Then ∂_β σᶜ_αβ = Σ_i Σ_c f φ(r − r_i) − Σ_walls f φ(r − c_iw): the force density on the
//!   discs minus the reaction at the walls, so that discs' and walls' contributions balance.
//! - granular temperature T = −tr σᵏ / (2ρ) (m²/s²): the mass-weighted variance of one velocity
//!   component (2 degrees of freedom); m·T is the energy per disc for discs of mass m.
//! - coordination number Z(r) = Σ_i z_i φ(r − r_i) / n(r), z_i the contacts of disc i.

use crate::fields::Fields;
use crate::grid::Grid;
use crate::input::{contacts_of_world, CgInput, CgPartner};
use crate::kernel::{gauss_legendre_01, Kernel, PreparedKernel};
use crate::periodic::PeriodicCell;
use crate::CgError;
use dem2d_engine::{Vec2, World};
use std::f64::consts::PI;

/// Which optional fields to compute. Number density, mass density, area fraction, momentum and
/// velocity are always computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Which {
    /// Kinetic stress σᵏ (and the granular temperature, which needs it).
    pub kinetic_stress: bool,
    /// Contact stress σᶜ.
    pub contact_stress: bool,
    /// Coordination number Z.
    pub coordination: bool,
}

impl Default for Which {
    fn default() -> Self {
        Self {
            kinetic_stress: true,
            contact_stress: true,
            coordination: true,
        }
    }
}

/// The velocity that the fluctuations v′ of the kinetic stress are measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Fluctuation {
    /// v′_i = v_i − V(r), the coarse-grained velocity at the field point r (Goldhirsch 2010,
    /// Weinhart et al. 2012): the definition for which the coarse-grained momentum balance
    /// holds exactly; σᵏ = −(Σ m_i v_i v_i φ − ρVV). Also includes the variation of V across
    /// the kernel (of order w²|∇V|²ρ).
    #[default]
    FieldPoint,
    /// v′_i = v_i − V(r_i), the coarse-grained velocity at the particle, V(r_i) =
    /// Σ_j m_j v_j φ(r_i − r_j) / Σ_j m_j φ(r_i − r_j). Less sensitive to mean shear.
    AtParticle,
}

/// How a disc's contribution is normalised on the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Normalisation {
    /// The kernel's analytic 2D normalisation (∫φ dA = 1 over the plane); the node sum of a
    /// field times the cell area approximates the integral to the accuracy of the grid.
    #[default]
    Continuous,
    /// Each evaluation point's weights are rescaled so that their sum over the (infinite)
    /// lattice of grid nodes, times the cell area, is exactly 1: the node-sum integral of ρ is
    /// then the total mass to rounding. Changes values by the grid's quadrature error only.
    Discrete,
}

/// Configuration of the coarse-graining.
#[derive(Debug, Clone, PartialEq)]
pub struct CgConfig {
    /// The grid the fields are evaluated on.
    pub grid: Grid,
    /// The kernel's shape.
    pub kernel: Kernel,
    /// Kernel width w (m): the per-component standard deviation (see [`crate::kernel`]).
    /// A grid spacing of w/2 or finer is advised.
    pub width: f64,
    /// Optional fields.
    pub fields: Which,
    /// Reference velocity of the kinetic stress.
    pub fluctuation: Fluctuation,
    /// Normalisation of each contribution on the grid.
    pub normalisation: Normalisation,
    /// Gauss–Legendre points along each branch vector for the contact stress, 1..=6
    /// (default 4).
    pub branch_points: usize,
    /// Whether disc–wall contacts count in the coordination number (default true).
    pub count_wall_contacts: bool,
    /// The periodic cell the discs live in (default `None`): the kernel then wraps across its
    /// periodic sides ([`crate::periodic`]) and the grid must lie within the cell along them
    /// ([`PeriodicCell::grid`]). [`Coarse::from_world`] takes the world's cell when this is
    /// `None`.
    pub periodic: Option<PeriodicCell>,
}

impl CgConfig {
    /// A configuration with the defaults: all fields, field-point fluctuations, continuous
    /// normalisation, 4 Gauss points along each branch, wall contacts counted in Z.
    pub fn new(grid: Grid, kernel: Kernel, width: f64) -> Self {
        Self {
            grid,
            kernel,
            width,
            fields: Which::default(),
            fluctuation: Fluctuation::default(),
            normalisation: Normalisation::default(),
            branch_points: 4,
            count_wall_contacts: true,
            periodic: None,
        }
    }

    /// Cut-off radius of the kernel (m).
    pub fn cutoff(&self) -> f64 {
        self.kernel.cutoff(self.width)
    }

    /// Checks the configuration.
    pub fn validate(&self) -> Result<(), CgError> {
        self.grid.validate()?;
        if !(self.width.is_finite() && self.width > 0.0) {
            return Err(CgError::Config(format!(
                "kernel width {} m must be > 0",
                self.width
            )));
        }
        if !(1..=6).contains(&self.branch_points) {
            return Err(CgError::Config(format!(
                "branch_points = {} must be in 1..=6",
                self.branch_points
            )));
        }
        let c = self.cutoff();
        let h = self.grid.spacing.x.max(self.grid.spacing.y);
        if self.normalisation == Normalisation::Discrete && h >= c {
            return Err(CgError::Config(format!(
                "discrete normalisation needs a grid spacing ({h} m) below the kernel cut-off ({c} m)"
            )));
        }
        if let Some(cell) = &self.periodic {
            cell.validate()?;
            cell.check_grid(&self.grid)?;
        }
        Ok(())
    }
}

/// Coarse-graining entry points.
pub struct Coarse;

impl Coarse {
    /// Fields of the current state of `world` (positions x^{N+1}, velocities v^{N+½}, the last
    /// step's contact forces; see [`crate::Snapshot::from_world`]). On a periodic world the
    /// kernel wraps across the cell's sides (`cfg.periodic`, or else the world's cell).
    pub fn from_world(world: &World, cfg: &CgConfig) -> Result<Fields, CgError> {
        if cfg.periodic.is_none() {
            if let Some(cell) = PeriodicCell::of_world(world) {
                let cfg = CgConfig {
                    periodic: Some(cell),
                    ..cfg.clone()
                };
                return Self::from_world(world, &cfg);
            }
        }
        let p = world.particles();
        let contacts = contacts_of_world(world);
        let input = CgInput {
            time: world.time(),
            positions: &p.position,
            velocities: &p.velocity,
            masses: &p.mass,
            radii: &p.radius,
            contacts: &contacts,
        };
        Self::from_input(&input, cfg)
    }

    /// Fields of raw arrays (for example a saved snapshot).
    pub fn from_input(input: &CgInput, cfg: &CgConfig) -> Result<Fields, CgError> {
        cfg.validate()?;
        input.validate()?;
        match &cfg.periodic {
            Some(cell) => compute(&cell.unfold(input, cfg.cutoff())?.input(), cfg),
            None => compute(input, cfg),
        }
    }
}

/// Scatters kernel weights from a point to the grid nodes within the cut-off.
struct Scatter {
    grid: Grid,
    kernel: PreparedKernel,
    discrete: bool,
}

impl Scatter {
    /// Fills `buf` with (node index, weight) for the grid nodes within the cut-off of `x`;
    /// weight = φ(node − x) (1/m²), rescaled under [`Normalisation::Discrete`].
    fn weights(&self, x: Vec2, buf: &mut Vec<(usize, f64)>) {
        buf.clear();
        let g = &self.grid;
        let c = self.kernel.cutoff();
        let c2 = c * c;
        let lo = (x - Vec2::splat(c) - g.origin) / g.spacing;
        let hi = (x + Vec2::splat(c) - g.origin) / g.spacing;
        let (i0, i1) = (lo.x.ceil() as i64, hi.x.floor() as i64);
        let (j0, j1) = (lo.y.ceil() as i64, hi.y.floor() as i64);
        let (nx, ny) = (g.nx as i64, g.ny as i64);
        if i1 < 0 || j1 < 0 || i0 >= nx || j0 >= ny {
            return;
        }
        let (i0, i1, j0, j1) = if self.discrete {
            (i0, i1, j0, j1)
        } else {
            (i0.max(0), i1.min(nx - 1), j0.max(0), j1.min(ny - 1))
        };
        let mut total = 0.0;
        for j in j0..=j1 {
            let dy = g.origin.y + j as f64 * g.spacing.y - x.y;
            let dy2 = dy * dy;
            if dy2 >= c2 {
                continue;
            }
            let inside_j = (0..ny).contains(&j);
            for i in i0..=i1 {
                let dx = g.origin.x + i as f64 * g.spacing.x - x.x;
                let phi = self.kernel.eval_r2(dx * dx + dy2);
                if phi == 0.0 {
                    continue;
                }
                total += phi;
                if inside_j && (0..nx).contains(&i) {
                    buf.push((j as usize * g.nx + i as usize, phi));
                }
            }
        }
        if self.discrete && total > 0.0 {
            let s = 1.0 / (total * g.cell_area());
            for b in buf.iter_mut() {
                b.1 *= s;
            }
        }
    }
}

/// Adds `s·t` to the 2×2 tensor `acc`, both `[xx, xy, yx, yy]`.
#[inline]
fn add_tensor(acc: &mut [f64; 4], t: &[f64; 4], s: f64) {
    for (a, b) in acc.iter_mut().zip(t) {
        *a += s * b;
    }
}

/// −a ⊗ b as `[xx, xy, yx, yy]`.
#[inline]
fn minus_outer(a: Vec2, b: Vec2) -> [f64; 4] {
    [-a.x * b.x, -a.x * b.y, -a.y * b.x, -a.y * b.y]
}

#[allow(clippy::needless_range_loop)] // several arrays indexed by disc
fn compute(input: &CgInput, cfg: &CgConfig) -> Result<Fields, CgError> {
    let g = cfg.grid;
    let n_nodes = g.len();
    let sc = Scatter {
        grid: g,
        kernel: cfg.kernel.with_width(cfg.width),
        discrete: cfg.normalisation == Normalisation::Discrete,
    };
    let n = input.len();
    let mut number = vec![0.0; n_nodes];
    let mut rho = vec![0.0; n_nodes];
    let mut nu = vec![0.0; n_nodes];
    let mut mom = vec![Vec2::ZERO; n_nodes];
    let mut zn = cfg.fields.coordination.then(|| vec![0.0; n_nodes]);
    let z_of_disc: Vec<f64> = if cfg.fields.coordination {
        let mut z = vec![0.0; n];
        for c in input.contacts {
            match c.partner {
                CgPartner::Disc(j) | CgPartner::Image(j, _) => {
                    z[c.i] += 1.0;
                    z[j] += 1.0;
                }
                CgPartner::Boundary(_) => {
                    if cfg.count_wall_contacts {
                        z[c.i] += 1.0;
                    }
                }
            }
        }
        z
    } else {
        Vec::new()
    };

    let mut buf = Vec::new();
    for i in 0..n {
        sc.weights(input.positions[i], &mut buf);
        let m = input.masses[i];
        let a = PI * input.radii[i] * input.radii[i];
        let mv = input.velocities[i] * m;
        for &(k, phi) in &buf {
            number[k] += phi;
            rho[k] += m * phi;
            nu[k] += a * phi;
            mom[k] += mv * phi;
        }
        if let Some(zn) = zn.as_mut() {
            let z = z_of_disc[i];
            for &(k, phi) in &buf {
                zn[k] += z * phi;
            }
        }
    }
    let velocity: Vec<Vec2> = mom
        .iter()
        .zip(&rho)
        .map(|(&p, &r)| if r > 0.0 { p / r } else { Vec2::ZERO })
        .collect();

    let kinetic = cfg.fields.kinetic_stress.then(|| {
        let mut sk = vec![[0.0; 4]; n_nodes];
        let v_at_particle = match cfg.fluctuation {
            Fluctuation::AtParticle => Some(velocity_at_particles(input, &sc.kernel)),
            Fluctuation::FieldPoint => None,
        };
        for i in 0..n {
            sc.weights(input.positions[i], &mut buf);
            let m = input.masses[i];
            let v = input.velocities[i];
            for &(k, phi) in &buf {
                let dv = match &v_at_particle {
                    Some(vp) => v - vp[i],
                    None => v - velocity[k],
                };
                add_tensor(&mut sk[k], &minus_outer(dv, dv), m * phi);
            }
        }
        sk
    });

    let contact = cfg.fields.contact_stress.then(|| {
        let mut st = vec![[0.0; 4]; n_nodes];
        let quad = gauss_legendre_01(cfg.branch_points);
        for c in input.contacts {
            let a = input.positions[c.i];
            let b = match c.partner {
                CgPartner::Disc(j) => input.positions[j],
                CgPartner::Image(j, shift) => input.positions[j] + shift,
                CgPartner::Boundary(p) => p,
            };
            let t = minus_outer(c.force, a - b);
            for &(s, wq) in &quad {
                sc.weights(a + (b - a) * s, &mut buf);
                for &(k, phi) in &buf {
                    add_tensor(&mut st[k], &t, wq * phi);
                }
            }
        }
        st
    });

    let temperature = kinetic.as_ref().map(|sk| temperature_of(sk, &rho));
    let coordination = zn.map(|zn| coordination_of(&zn, &number));

    Ok(Fields {
        grid: g,
        time: input.time,
        samples: 1,
        number_density: number,
        density: rho,
        area_fraction: nu,
        momentum: mom,
        velocity,
        kinetic_stress: kinetic,
        contact_stress: contact,
        temperature,
        coordination,
    })
}

/// T = −tr σᵏ / (2ρ) where ρ > 0, else 0 (m²/s²).
pub(crate) fn temperature_of(sk: &[[f64; 4]], rho: &[f64]) -> Vec<f64> {
    sk.iter()
        .zip(rho)
        .map(|(s, &r)| {
            if r > 0.0 {
                -(s[0] + s[3]) / (2.0 * r)
            } else {
                0.0
            }
        })
        .collect()
}

/// Z = Σ z φ / n where n > 0, else 0.
pub(crate) fn coordination_of(zn: &[f64], n: &[f64]) -> Vec<f64> {
    zn.iter()
        .zip(n)
        .map(|(&z, &n)| if n > 0.0 { z / n } else { 0.0 })
        .collect()
}

/// V(r_i) = Σ_j m_j v_j φ(r_i − r_j) / Σ_j m_j φ(r_i − r_j) for every disc, by a cell list of
/// side ≥ the cut-off.
fn velocity_at_particles(input: &CgInput, k: &PreparedKernel) -> Vec<Vec2> {
    let n = input.len();
    if n == 0 {
        return Vec::new();
    }
    let (mut lo, mut hi) = (input.positions[0], input.positions[0]);
    for &x in input.positions {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    let size = hi - lo;
    // Cells at least the cut-off, and not more than about 4 per disc.
    let mut cell = k.cutoff();
    let max_cells = (4 * n).max(16) as f64;
    let area = (size.x.max(cell) * size.y.max(cell)).max(1e-300);
    if area / (cell * cell) > max_cells {
        cell = (area / max_cells).sqrt();
    }
    let cx = ((size.x / cell).floor() as usize) + 1;
    let cy = ((size.y / cell).floor() as usize) + 1;
    let cell_of = |x: Vec2| {
        let c = (x - lo) / cell;
        ((c.x as usize).min(cx - 1), (c.y as usize).min(cy - 1))
    };
    let mut head = vec![usize::MAX; cx * cy];
    let mut next = vec![usize::MAX; n];
    for (i, &x) in input.positions.iter().enumerate() {
        let (a, b) = cell_of(x);
        next[i] = head[b * cx + a];
        head[b * cx + a] = i;
    }
    let mut out = vec![Vec2::ZERO; n];
    for (i, &x) in input.positions.iter().enumerate() {
        let (a, b) = cell_of(x);
        let mut num = Vec2::ZERO;
        let mut den = 0.0;
        for bb in b.saturating_sub(1)..=(b + 1).min(cy - 1) {
            for aa in a.saturating_sub(1)..=(a + 1).min(cx - 1) {
                let mut j = head[bb * cx + aa];
                while j != usize::MAX {
                    let phi = k.eval_r2((input.positions[j] - x).length_squared());
                    let w = input.masses[j] * phi;
                    num += input.velocities[j] * w;
                    den += w;
                    j = next[j];
                }
            }
        }
        out[i] = if den > 0.0 {
            num / den
        } else {
            input.velocities[i]
        };
    }
    out
}
