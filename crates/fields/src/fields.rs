//! The fields on the grid, and their averages over time (samples) and space (profiles).
//!
//! Averaging, in time or along an axis, averages the *densities* n, ρ, ν, p, σᶜ, Σ z φ and the
//! second moment Σ m v v φ = ρVV − σᵏ; the averaged velocity is then V̄ = p̄/ρ̄ and the
//! averaged kinetic stress σ̄ᵏ = −(⟨Σ m v v φ⟩ − ρ̄ V̄ V̄) = ⟨σᵏ⟩ − (⟨ρVV⟩ − ρ̄ V̄ V̄): the
//! fluctuations are measured from the averaged velocity, as with a kernel widened in time or
//! along the axis (Weinhart et al. 2012). T and Z follow from the averaged fields.

use crate::coarse::{coordination_of, temperature_of};
use crate::grid::Grid;
use crate::CgError;
use dem2d_engine::Vec2;

/// Coarse-grained fields at the nodes of a grid. Vectors have one entry per node (index
/// `j·nx + i`); tensors are `[xx, xy, yx, yy]` with σ_αβ = −Σ f_α b_β (tension positive).
/// 2D densities are per unit area: with the disc mass model (m = ρ_s πR² t), divide by the
/// thickness t for 3D values (kg/m³, Pa).
#[derive(Debug, Clone, PartialEq)]
pub struct Fields {
    /// The grid.
    pub grid: Grid,
    /// Time of the sample, or the mean time of the averaged samples (s).
    pub time: f64,
    /// Number of instantaneous samples averaged into these fields (1 for one snapshot).
    pub samples: usize,
    /// Number density n (1/m²).
    pub number_density: Vec<f64>,
    /// Mass density ρ (kg/m²).
    pub density: Vec<f64>,
    /// Area fraction ν from πR² (dimensionless).
    pub area_fraction: Vec<f64>,
    /// Momentum density p (kg/(m·s)).
    pub momentum: Vec<Vec2>,
    /// Velocity V = p/ρ, 0 where ρ = 0 (m/s).
    pub velocity: Vec<Vec2>,
    /// Kinetic stress σᵏ (N/m), symmetric; `None` if not computed.
    pub kinetic_stress: Option<Vec<[f64; 4]>>,
    /// Contact stress σᶜ (N/m); `None` if not computed.
    pub contact_stress: Option<Vec<[f64; 4]>>,
    /// Granular temperature T = −tr σᵏ/(2ρ) (m²/s²), 0 where ρ = 0; with σᵏ.
    pub temperature: Option<Vec<f64>>,
    /// Coordination number Z (contacts per disc); `None` if not computed.
    pub coordination: Option<Vec<f64>>,
}

impl Fields {
    /// Total stress σ = σᵏ + σᶜ (N/m), with whichever parts were computed.
    pub fn stress(&self) -> Vec<[f64; 4]> {
        let mut s = vec![[0.0; 4]; self.grid.len()];
        for part in [&self.kinetic_stress, &self.contact_stress]
            .into_iter()
            .flatten()
        {
            for (a, b) in s.iter_mut().zip(part) {
                for c in 0..4 {
                    a[c] += b[c];
                }
            }
        }
        s
    }

    /// Pressure P = −(σ_xx + σ_yy)/2 of the total stress (N/m), positive in compression.
    pub fn pressure(&self) -> Vec<f64> {
        self.stress().iter().map(|s| -0.5 * (s[0] + s[3])).collect()
    }

    /// Node-sum integral Σ_k `values[k]`·dx·dy of a scalar field over the grid (field unit × m²).
    pub fn integral(&self, values: &[f64]) -> f64 {
        values.iter().sum::<f64>() * self.grid.cell_area()
    }

    /// The profile along `axis`: the fields as functions of that coordinate, averaged over
    /// every node of the other direction (see the module docs for how velocity and kinetic
    /// stress are averaged). [`Axis::Y`] gives fields of y averaged along x.
    pub fn profile(&self, axis: Axis) -> Profile {
        self.profile_across(axis, Across::Grid)
    }

    /// As [`Fields::profile`], averaging only over the nodes whose other coordinate lies in
    /// [`from`, `to`] (m). Slots with no node in range are zero.
    pub fn profile_within(&self, axis: Axis, from: f64, to: f64) -> Profile {
        self.profile_across(axis, Across::Nodes { from, to })
    }

    /// The profile along `axis`, averaged across it as `across` says.
    pub fn profile_across(&self, axis: Axis, across: Across) -> Profile {
        let g = &self.grid;
        let (slots, grid) = match axis {
            Axis::Y => (
                g.ny,
                Grid::new(
                    Vec2::new(
                        g.origin.x + 0.5 * (g.nx - 1) as f64 * g.spacing.x,
                        g.origin.y,
                    ),
                    Vec2::new(g.nx as f64 * g.spacing.x, g.spacing.y),
                    1,
                    g.ny,
                ),
            ),
            Axis::X => (
                g.nx,
                Grid::new(
                    Vec2::new(
                        g.origin.x,
                        g.origin.y + 0.5 * (g.ny - 1) as f64 * g.spacing.y,
                    ),
                    Vec2::new(g.spacing.x, g.ny as f64 * g.spacing.y),
                    g.nx,
                    1,
                ),
            ),
        };
        let (from, to) = match across {
            Across::Grid | Across::Occupied { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Across::Nodes { from, to } => (from, to),
        };
        let mut m = Moments::new(slots, self);
        for j in 0..g.ny {
            for i in 0..g.nx {
                let (slot, other) = match axis {
                    Axis::Y => (j, g.origin.x + i as f64 * g.spacing.x),
                    Axis::X => (i, g.origin.y + j as f64 * g.spacing.y),
                };
                if (from..=to).contains(&other) {
                    m.add_node(slot, self, g.index(i, j), 1.0);
                }
            }
        }
        if let Across::Occupied { from, to } = across {
            // Every node summed, divided by the region's width in node spacings: the sum times
            // the spacing is the integral across the grid, which holds what the kernel spread
            // past `from` and `to`.
            let step = match axis {
                Axis::Y => g.spacing.x,
                Axis::X => g.spacing.y,
            };
            let n = ((to - from) / step).max(f64::MIN_POSITIVE);
            m.count.iter_mut().for_each(|c| *c = n);
        }
        let coordinate = match axis {
            Axis::Y => g.ys(),
            Axis::X => g.xs(),
        };
        let mut fields = m.finish(grid, self.time);
        fields.samples = self.samples;
        Profile {
            axis,
            coordinate,
            fields,
            across,
        }
    }

    /// Which optional fields are present, to check that samples can be averaged together.
    fn layout(&self) -> (Grid, bool, bool, bool) {
        (
            self.grid,
            self.kinetic_stress.is_some(),
            self.contact_stress.is_some(),
            self.coordination.is_some(),
        )
    }
}

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
}

impl Axis {
    /// `x` or `y`.
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
        }
    }
}

/// Fields as functions of one coordinate, averaged along the other.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The coordinate the fields depend on ([`Axis::Y`]: a profile in y, averaged along x).
    pub axis: Axis,
    /// Node coordinates along `axis` (m).
    pub coordinate: Vec<f64>,
    /// The averaged fields on a 1 × ny (or nx × 1) grid whose spacing across is the grid's
    /// width.
    pub fields: Fields,
    /// What was averaged over, across `axis`.
    pub across: Across,
}

/// What a [`Profile`] averages over, across its axis (along x for a profile in y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Across {
    /// Every node of the grid: the mean over the grid's width, which reaches past the discs by
    /// the kernel's cut-off on each side.
    Grid,
    /// The nodes whose other coordinate lies in [`from`, `to`] (m): their mean.
    Nodes {
        /// Lower end (m).
        from: f64,
        /// Upper end (m).
        to: f64,
    },
    /// The region [`from`, `to`] (m) that holds the discs (the walls' inner box): the integral
    /// across the whole grid divided by `to − from`, so that what the kernel spread past the
    /// region's edges is counted in it. This is the mean over the region of the discs'
    /// unsmoothed fields when no disc reaches outside it (for a bed between side walls,
    /// −σ_yy is then the weight above per unit width).
    Occupied {
        /// Lower end (m).
        from: f64,
        /// Upper end (m).
        to: f64,
    },
}

impl Across {
    /// One line for a file header, e.g. `averaged along x over the discs' region x in
    /// [0, 0.2] m (integral across the grid / 0.2 m)`.
    pub fn describe(&self, axis: Axis) -> String {
        let other = match axis {
            Axis::Y => "x",
            Axis::X => "y",
        };
        match *self {
            Across::Grid => format!("averaged along {other} over every node of the grid"),
            Across::Nodes { from, to } => format!(
                "averaged along {other} over the nodes with {other} in [{from:e}, {to:e}] m"
            ),
            Across::Occupied { from, to } => format!(
                "averaged along {other} over the region the discs occupy, {other} in \
                 [{from:e}, {to:e}] m (integral across the grid / {:e} m)",
                to - from
            ),
        }
    }
}

/// Running sums of the averaged densities, one slot per output node.
#[derive(Debug, Clone)]
struct Moments {
    count: Vec<f64>,
    number: Vec<f64>,
    rho: Vec<f64>,
    nu: Vec<f64>,
    mom: Vec<Vec2>,
    /// ρVV as [xx, xy, yy].
    rvv: Vec<[f64; 3]>,
    sk: Option<Vec<[f64; 4]>>,
    sc: Option<Vec<[f64; 4]>>,
    zn: Option<Vec<f64>>,
}

impl Moments {
    fn new(slots: usize, like: &Fields) -> Self {
        Self {
            count: vec![0.0; slots],
            number: vec![0.0; slots],
            rho: vec![0.0; slots],
            nu: vec![0.0; slots],
            mom: vec![Vec2::ZERO; slots],
            rvv: vec![[0.0; 3]; slots],
            sk: like.kinetic_stress.as_ref().map(|_| vec![[0.0; 4]; slots]),
            sc: like.contact_stress.as_ref().map(|_| vec![[0.0; 4]; slots]),
            zn: like.coordination.as_ref().map(|_| vec![0.0; slots]),
        }
    }

    /// Adds node `k` of `f` into slot `s` with weight `w`.
    fn add_node(&mut self, s: usize, f: &Fields, k: usize, w: f64) {
        self.count[s] += w;
        self.number[s] += w * f.number_density[k];
        let r = f.density[k];
        self.rho[s] += w * r;
        self.nu[s] += w * f.area_fraction[k];
        self.mom[s] += f.momentum[k] * w;
        let v = f.velocity[k];
        let rvv = &mut self.rvv[s];
        rvv[0] += w * r * v.x * v.x;
        rvv[1] += w * r * v.x * v.y;
        rvv[2] += w * r * v.y * v.y;
        if let (Some(acc), Some(src)) = (self.sk.as_mut(), f.kinetic_stress.as_ref()) {
            for c in 0..4 {
                acc[s][c] += w * src[k][c];
            }
        }
        if let (Some(acc), Some(src)) = (self.sc.as_mut(), f.contact_stress.as_ref()) {
            for c in 0..4 {
                acc[s][c] += w * src[k][c];
            }
        }
        if let (Some(acc), Some(z)) = (self.zn.as_mut(), f.coordination.as_ref()) {
            acc[s] += w * z[k] * f.number_density[k];
        }
    }

    fn finish(&self, grid: Grid, time: f64) -> Fields {
        let inv: Vec<f64> = self
            .count
            .iter()
            .map(|&c| if c > 0.0 { 1.0 / c } else { 0.0 })
            .collect();
        let scale = |v: &[f64]| -> Vec<f64> { v.iter().zip(&inv).map(|(a, s)| a * s).collect() };
        let number = scale(&self.number);
        let rho = scale(&self.rho);
        let nu = scale(&self.nu);
        let mom: Vec<Vec2> = self.mom.iter().zip(&inv).map(|(&a, &s)| a * s).collect();
        let velocity: Vec<Vec2> = mom
            .iter()
            .zip(&rho)
            .map(|(&p, &r)| if r > 0.0 { p / r } else { Vec2::ZERO })
            .collect();
        let kinetic = self.sk.as_ref().map(|sk| {
            (0..sk.len())
                .map(|s| {
                    let (r, v) = (rho[s], velocity[s]);
                    let d = [
                        self.rvv[s][0] * inv[s] - r * v.x * v.x,
                        self.rvv[s][1] * inv[s] - r * v.x * v.y,
                        self.rvv[s][2] * inv[s] - r * v.y * v.y,
                    ];
                    let m = sk[s].map(|x| x * inv[s]);
                    [m[0] - d[0], m[1] - d[1], m[2] - d[1], m[3] - d[2]]
                })
                .collect::<Vec<_>>()
        });
        let contact = self.sc.as_ref().map(|sc| {
            sc.iter()
                .zip(&inv)
                .map(|(t, &s)| t.map(|x| x * s))
                .collect::<Vec<_>>()
        });
        let temperature = kinetic.as_ref().map(|sk| temperature_of(sk, &rho));
        let coordination = self
            .zn
            .as_ref()
            .map(|zn| coordination_of(&scale(zn), &number));
        Fields {
            grid,
            time,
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
        }
    }
}

/// Averages fields over a window of samples in time (each sample with equal weight).
#[derive(Debug, Clone, Default)]
pub struct TimeAverage {
    moments: Option<(Moments, (Grid, bool, bool, bool))>,
    samples: usize,
    time_sum: f64,
}

impl TimeAverage {
    /// An empty average.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one sample (itself possibly an average, counted with its `samples` weight). Fails
    /// if its grid or set of fields differs from the first sample's.
    pub fn add(&mut self, f: &Fields) -> Result<(), CgError> {
        let layout = f.layout();
        let (m, l) = self
            .moments
            .get_or_insert_with(|| (Moments::new(f.grid.len(), f), layout));
        if *l != layout {
            return Err(CgError::Input(
                "time average: every sample must have the same grid and fields".into(),
            ));
        }
        let w = f.samples.max(1);
        for k in 0..f.grid.len() {
            m.add_node(k, f, k, w as f64);
        }
        self.samples += w;
        self.time_sum += f.time * w as f64;
        Ok(())
    }

    /// Number of samples added.
    pub fn len(&self) -> usize {
        self.samples
    }

    /// Whether no sample was added.
    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    /// The averaged fields, with `time` the mean sample time; `None` before the first sample.
    pub fn mean(&self) -> Option<Fields> {
        let (m, (grid, ..)) = self.moments.as_ref()?;
        let mut f = m.finish(*grid, self.time_sum / self.samples as f64);
        f.samples = self.samples;
        Some(f)
    }

    /// Forgets every sample.
    pub fn clear(&mut self) {
        *self = Self::default();
    }
}
