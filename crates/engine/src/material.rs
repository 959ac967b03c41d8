//! Materials and the table of mixed contact coefficients for every pair of materials.
//!
//! A contact's stiffness, friction, cohesion and damping come from the two touching materials
//! (disc–disc, or disc–wall with the wall's material) by the pair rules of the spec (§3):
//! - friction tan φ_μ and cohesion c: the smaller of the two values;
//! - stiffnesses k_n, k_s: the two materials' springs in series with each carrying half the
//!   deformation, k = 2 k_a k_b / (k_a + k_b) (the harmonic mean); equal materials give k itself;
//! - damping: β and ζ are each the mean of the two materials' values (a material gives one of
//!   them, the other being 0), so equal materials give their own value.
//!
//! The table is computed once; the inner loop only looks coefficients up.

use crate::contact::cundall_strack::ContactCoeffs;

/// How a material gives its contact damping (spec §5, P23–P25).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// β in seconds: c_n = β k_n, c_s = β k_s (P25), the paper's literal form.
    Beta(f64),
    /// Damping ratio ζ (dimensionless, fraction of critical damping of the normal spring):
    /// β = 2ζ √(m_eff / k_n) per contact, m_eff = m_a m_b / (m_a + m_b), or the disc's mass
    /// against a wall. The restitution of a head-on impact is then e = exp(−ζπ/√(1−ζ²)).
    Ratio(f64),
}

/// A material: the properties of a disc or a wall that enter the contact law.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name, for messages and outputs.
    pub name: String,
    /// Density ρ (kg/m³); used for disc masses, ignored for walls.
    pub density: f64,
    /// Normal stiffness k_n (N/m).
    pub k_n: f64,
    /// Tangential stiffness k_s (N/m).
    pub k_s: f64,
    /// Friction coefficient tan φ_μ (dimensionless).
    pub friction: f64,
    /// Cohesion c of the sliding limit (P14), a force (N).
    pub cohesion: f64,
    /// Contact damping.
    pub damping: Damping,
}

impl Material {
    /// Checks that every value is finite and in range; returns a message naming the field.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("density", self.density),
            ("k_n", self.k_n),
            ("k_s", self.k_s),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "material '{}': {name} = {v} must be a finite number > 0",
                    self.name
                ));
            }
        }
        let non_negative = [("friction", self.friction), ("cohesion", self.cohesion)];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "material '{}': {name} = {v} must be a finite number ≥ 0",
                    self.name
                ));
            }
        }
        match self.damping {
            Damping::Beta(b) if !(b.is_finite() && b >= 0.0) => Err(format!(
                "material '{}': damping β = {b} s must be ≥ 0",
                self.name
            )),
            Damping::Ratio(z) if !(z.is_finite() && (0.0..1.0).contains(&z)) => Err(format!(
                "material '{}': damping ratio ζ = {z} must be in [0, 1) (1 is critical damping)",
                self.name
            )),
            _ => Ok(()),
        }
    }

    fn beta_zeta(&self) -> (f64, f64) {
        match self.damping {
            Damping::Beta(b) => (b, 0.0),
            Damping::Ratio(z) => (0.0, z),
        }
    }
}

/// Mixed coefficients of one pair of materials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairCoeffs {
    /// Normal stiffness (N/m).
    pub k_n: f64,
    /// Tangential stiffness (N/m).
    pub k_s: f64,
    /// tan φ_μ (dimensionless).
    pub friction: f64,
    /// Cohesion c (N).
    pub cohesion: f64,
    /// β part of the damping (s).
    pub beta: f64,
    /// ζ part of the damping (dimensionless); adds 2ζ√(m_eff/k_n) to β per contact.
    pub zeta: f64,
    /// Precomputed 2ζ/√k_n, so that β = beta + zeta_factor·√m_eff (s/√kg).
    pub zeta_factor: f64,
}

impl PairCoeffs {
    /// The pair rule of the module docs.
    pub fn mix(a: &Material, b: &Material) -> Self {
        let harmonic = |x: f64, y: f64| 2.0 * x * y / (x + y);
        let (ba, za) = a.beta_zeta();
        let (bb, zb) = b.beta_zeta();
        let k_n = harmonic(a.k_n, b.k_n);
        let zeta = 0.5 * (za + zb);
        Self {
            k_n,
            k_s: harmonic(a.k_s, b.k_s),
            friction: a.friction.min(b.friction),
            cohesion: a.cohesion.min(b.cohesion),
            beta: 0.5 * (ba + bb),
            zeta,
            zeta_factor: 2.0 * zeta / k_n.sqrt(),
        }
    }

    /// β (s) for a contact of effective mass `m_eff` (kg): c_n = β k_n, c_s = β k_s (P25).
    #[inline(always)]
    pub fn beta_for(&self, m_eff: f64) -> f64 {
        self.beta + self.zeta_factor * m_eff.sqrt()
    }

    /// The coefficients of one contact with damping β (s): c_n = β k_n, c_s = β k_s (P25).
    #[inline(always)]
    pub fn with_beta(&self, beta: f64) -> ContactCoeffs {
        ContactCoeffs {
            k_n: self.k_n,
            k_s: self.k_s,
            c_n: beta * self.k_n,
            c_s: beta * self.k_s,
            friction: self.friction,
            cohesion: self.cohesion,
        }
    }
}

/// All materials and their mixed pair coefficients, indexed `a * n + b`.
#[derive(Debug, Clone)]
pub struct MaterialTable {
    materials: Vec<Material>,
    pairs: Vec<PairCoeffs>,
}

impl MaterialTable {
    /// Builds the table; every material must pass [`Material::validate`].
    pub fn new(materials: Vec<Material>) -> Result<Self, String> {
        if materials.is_empty() {
            return Err("at least one material is needed".into());
        }
        if materials.len() > u16::MAX as usize {
            return Err(format!("at most {} materials are allowed", u16::MAX));
        }
        for m in &materials {
            m.validate()?;
        }
        let n = materials.len();
        let mut pairs = Vec::with_capacity(n * n);
        for a in &materials {
            for b in &materials {
                pairs.push(PairCoeffs::mix(a, b));
            }
        }
        Ok(Self { materials, pairs })
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// Whether the table is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// The materials, in index order.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// Mixed coefficients of materials `a` and `b`.
    #[inline(always)]
    pub fn pair(&self, a: usize, b: usize) -> &PairCoeffs {
        &self.pairs[a * self.materials.len() + b]
    }

    /// Index of the material called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.materials.iter().position(|m| m.name == name)
    }

    /// Largest stiffness (max of k_n, k_s) over all pairs (N/m), for the critical time step.
    pub fn max_stiffness(&self) -> f64 {
        self.pairs
            .iter()
            .map(|p| p.k_n.max(p.k_s))
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(k_n: f64, friction: f64, damping: Damping) -> Material {
        Material {
            name: "m".into(),
            density: 2500.0,
            k_n,
            k_s: k_n,
            friction,
            cohesion: 1.0,
            damping,
        }
    }

    #[test]
    fn pair_rules() {
        let a = mat(1e5, 0.45, Damping::Beta(2e-5));
        let b = mat(3e5, 0.17, Damping::Ratio(0.2));
        let ab = PairCoeffs::mix(&a, &b);
        assert!((ab.k_n - 1.5e5).abs() < 1e-9); // 2·1e5·3e5/4e5
        assert_eq!(ab.friction, 0.17);
        assert_eq!(ab.beta, 1e-5);
        assert_eq!(ab.zeta, 0.1);
        let aa = PairCoeffs::mix(&a, &a);
        assert!((aa.k_n - 1e5).abs() < 1e-9);
        assert_eq!(aa.beta_for(1.0), 2e-5);
        let bb = PairCoeffs::mix(&b, &b);
        // β = 2ζ√(m/k): m = 3 kg, k = 3e5 → 2·0.2·√1e-5
        assert!((bb.beta_for(3.0) - 0.4 * 1e-5f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn validation_names_the_field() {
        let mut m = mat(1e5, 0.45, Damping::Ratio(1.5));
        assert!(m.validate().unwrap_err().contains("damping ratio"));
        m.damping = Damping::Beta(0.0);
        m.k_s = -1.0;
        assert!(m.validate().unwrap_err().contains("k_s"));
    }
}
