//! The stress tensor of the whole domain and its granular temperature, for the time series:
//! the average over the cell that continuum theories of homogeneous flows (simple shear, the
//! homogeneous cooling state) predict.
//!
//! ```text
//!     σ_αβ = (1/A) [ Σ_c f_c,α b_c,β  −  Σ_i m_i v′_i,α v′_i,β ]        (N/m, tension positive)
//!     T    = Σ_i |v′_i|² / (2 N)                                      (m²/s², per degree of freedom)
//! ```
//!
//! with A the area of the domain box (the periodic cell), f_c the force on the first disc of
//! contact c and b_c = x_b − x_a its branch vector (to the image across a seam, or to the
//! contact point on a wall), and v′_i = v_i − u(y_i) the velocity about the imposed
//! Lees–Edwards profile u = (γ̇ (y − y_mid), 0) (zero without shear). The forces are those of
//! the step just taken, the positions and the half-step velocities those it ended with.

use crate::math::Vec2;
use crate::world::{Partner, World};

/// The domain's mean stress and granular temperature.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CellStress {
    /// σ_xx, σ_xy, σ_yy (N/m); `None` without a domain box (no area to divide by).
    pub stress: Option<[f64; 3]>,
    /// T = ⟨|v − u(y)|²⟩ / 2 per disc (m²/s²); 0 without discs.
    pub granular_temperature: f64,
}

impl World {
    /// The domain's mean stress (contact virial and kinetic part) and granular temperature;
    /// see [`crate::cell_stress`].
    pub fn cell_stress(&self) -> CellStress {
        let p = self.particles();
        let (shear, y_mid) = match self.boundary() {
            Some(b) => (b.shear_rate, 0.5 * (b.lo.y + b.hi.y)),
            None => (0.0, 0.0),
        };
        let mut virial = [0.0f64; 3];
        self.for_each_contact(|c| {
            let b = match c.b {
                Partner::Disc(j) => p.position[j] + c.shift - p.position[c.a],
                Partner::Wall(_) => c.point - c.normal * c.overlap - p.position[c.a],
            };
            virial[0] += c.force.x * b.x;
            virial[1] += 0.5 * (c.force.x * b.y + c.force.y * b.x);
            virial[2] += c.force.y * b.y;
        });
        let mut kin = [0.0f64; 3];
        let mut sum_v2 = 0.0;
        for i in 0..p.len() {
            let u = Vec2::new(shear * (p.position[i].y - y_mid), 0.0);
            let w = p.velocity[i] - u;
            let m = p.mass[i];
            kin[0] += m * w.x * w.x;
            kin[1] += m * w.x * w.y;
            kin[2] += m * w.y * w.y;
            sum_v2 += w.length_squared();
        }
        let stress = self.params().domain.map(|d| {
            let area = d.size().x * d.size().y;
            [0, 1, 2].map(|k| (virial[k] - kin[k]) / area)
        });
        let granular_temperature = if p.is_empty() {
            0.0
        } else {
            sum_v2 / (2.0 * p.len() as f64)
        };
        CellStress {
            stress,
            granular_temperature,
        }
    }
}
