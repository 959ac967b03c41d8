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
use crate::contact::model::table::{resolve, Interaction, MaterialModel, PairModel};
use crate::contact::model::{ModelChoice, NormalModel, RollingModel, TangentialModel};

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

    /// Replaces the coefficients that `o` gives.
    fn override_with(&mut self, o: &Interaction) {
        self.k_n = o.k_n.unwrap_or(self.k_n);
        self.k_s = o.k_s.unwrap_or(self.k_s);
        self.friction = o.friction.unwrap_or(self.friction);
        self.cohesion = o.cohesion.unwrap_or(self.cohesion);
        if let Some(d) = o.damping {
            (self.beta, self.zeta) = match d {
                Damping::Beta(b) => (b, 0.0),
                Damping::Ratio(z) => (0.0, z),
            };
        }
        self.zeta_factor = 2.0 * self.zeta / self.k_n.sqrt();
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

/// All materials and their mixed pair coefficients and models, indexed `a * n + b`.
#[derive(Debug, Clone)]
pub struct MaterialTable {
    materials: Vec<Material>,
    pairs: Vec<PairCoeffs>,
    /// The materials' model properties (moduli, restitution, …), in index order.
    models: Vec<MaterialModel>,
    /// The resolved model of every pair.
    pair_models: Vec<PairModel>,
    /// Whether some pair uses a model other than the paper's linear law.
    general: bool,
    /// The no-tension clamp the restitutions were calibrated for (`None`: none given).
    calibrated_for: Option<bool>,
    /// Whether the table has `[[interactions]]` overrides.
    overridden: bool,
    /// The run-wide choice of sub-models and the overrides the table was built from (kept so
    /// that a checkpoint can build the same table again).
    choice: ModelChoice,
    interactions: Vec<Interaction>,
}

impl MaterialTable {
    /// Builds the table; every material must pass [`Material::validate`].
    pub fn new(materials: Vec<Material>) -> Result<Self, String> {
        let n = materials.len();
        Self::with_models(
            materials,
            vec![MaterialModel::default(); n],
            ModelChoice::default(),
            &[],
            true,
        )
    }

    /// Builds the table with the materials' model properties `models` (one per material),
    /// the sub-models `choice` of every pair and the `interactions` overrides of chosen pairs;
    /// restitutions are calibrated for the no-tension clamp `no_tension` (which the world's
    /// parameters must then use). Every material must pass [`Material::validate`] and
    /// [`MaterialModel::validate`]; a model lacking a parameter is refused with a message
    /// naming the materials and the key.
    pub fn with_models(
        materials: Vec<Material>,
        models: Vec<MaterialModel>,
        choice: ModelChoice,
        interactions: &[Interaction],
        no_tension: bool,
    ) -> Result<Self, String> {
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
        if models.len() != n {
            return Err(format!(
                "{} model property sets for {n} materials",
                models.len()
            ));
        }
        for (m, p) in materials.iter().zip(&models) {
            p.validate(&m.name)?;
        }
        for o in interactions {
            if o.materials.iter().any(|&k| k >= n) {
                return Err(format!(
                    "interaction {:?}: material index out of range ({n} materials)",
                    o.materials
                ));
            }
        }
        let mut pairs = Vec::with_capacity(n * n);
        let mut pair_models = Vec::with_capacity(n * n);
        for (ia, a) in materials.iter().enumerate() {
            for (ib, b) in materials.iter().enumerate() {
                let over = interactions
                    .iter()
                    .rev()
                    .find(|o| o.materials == [ia, ib] || o.materials == [ib, ia]);
                let mut pc = PairCoeffs::mix(a, b);
                if let Some(o) = over {
                    pc.override_with(o);
                }
                let pm = resolve(
                    a,
                    b,
                    &models[ia],
                    &models[ib],
                    choice,
                    over,
                    (pc.beta, pc.zeta),
                    no_tension,
                )?;
                if pm.restitution.is_some() {
                    // The damping calibrated from the restitution, in the linear law's terms.
                    pc.beta = pm.beta;
                    pc.zeta = pm.zeta;
                    pc.zeta_factor = 2.0 * pm.zeta / pc.k_n.sqrt();
                }
                pairs.push(pc);
                pair_models.push(pm);
            }
        }
        let general = pair_models.iter().any(|p| !p.choice.is_linear());
        let calibrated_for = pair_models
            .iter()
            .any(|p| p.restitution.is_some())
            .then_some(no_tension);
        Ok(Self {
            materials,
            pairs,
            models,
            pair_models,
            general,
            calibrated_for,
            overridden: !interactions.is_empty(),
            choice,
            interactions: interactions.to_vec(),
        })
    }

    /// The run-wide choice of sub-models the table was built with (before overrides).
    pub fn choice(&self) -> ModelChoice {
        self.choice
    }

    /// The `[[interactions]]` overrides the table was built with.
    pub fn interactions(&self) -> &[Interaction] {
        &self.interactions
    }

    /// The resolved model of materials `a` and `b`.
    #[inline(always)]
    pub fn pair_model(&self, a: usize, b: usize) -> &PairModel {
        &self.pair_models[a * self.materials.len() + b]
    }

    /// The materials' model properties, in index order.
    pub fn models(&self) -> &[MaterialModel] {
        &self.models
    }

    /// Whether some pair uses a model other than the paper's linear law (then the world runs
    /// the general sweep).
    pub fn is_general(&self) -> bool {
        self.general
    }

    /// Whether the table is exactly what [`MaterialTable::new`] makes of its materials: the
    /// linear law everywhere, no overrides and no restitution.
    pub fn is_plain(&self) -> bool {
        !self.general && !self.overridden && self.calibrated_for.is_none()
    }

    /// Whether some pair uses an adhesion model (DMT, JKR, capillary).
    pub fn has_adhesion(&self) -> bool {
        use crate::contact::model::AdhesionModel;
        self.pair_models
            .iter()
            .any(|p| p.choice.adhesion != AdhesionModel::None)
    }

    /// The no-tension clamp the restitutions were calibrated for, if any was given.
    pub fn calibrated_for(&self) -> Option<bool> {
        self.calibrated_for
    }

    /// How far beyond touching (m) some pair still interacts (adhesion), for contacts of
    /// effective radius at most `r_max` (m).
    pub fn reach(&self, r_max: f64) -> f64 {
        self.pair_models
            .iter()
            .map(|p| p.reach(r_max))
            .fold(0.0, f64::max)
    }

    /// The largest contact stiffness (N/m) for the critical time step, for discs of radius at
    /// most `r_max` (m) whose overlap never exceeds `overlap_ratio` × R (the diagnosis limit
    /// stops a run beyond it): k_n and k_s of the linear pairs; for Hertz S_n = 2E*√(R*δ) and
    /// for Mindlin 8G*√(R*δ) at R* = R = `r_max` (a disc on a wall, the largest R*) and
    /// δ = `overlap_ratio` R; for EPSD the rolling spring as a linear one, 2.5 k_r / R*² (the
    /// disc's I ≥ 0.4 m R²).
    pub fn max_stiffness_for(&self, r_max: f64, overlap_ratio: f64) -> f64 {
        let a = r_max * overlap_ratio.sqrt();
        let mut k = 0.0f64;
        for (pc, pm) in self.pairs.iter().zip(&self.pair_models) {
            let s_n = match pm.choice.normal {
                NormalModel::Linear => pc.k_n,
                NormalModel::Hertz => 2.0 * pm.e_star * a,
            };
            let k_t = match pm.choice.tangential {
                TangentialModel::LinearHistory => pc.k_s,
                TangentialModel::Mindlin => 8.0 * pm.g_star * a,
            };
            let k_r = match pm.choice.rolling {
                RollingModel::Epsd => 2.5 * 2.25 * pm.mu_r * pm.mu_r * s_n,
                _ => 0.0,
            };
            k = k.max(s_n).max(k_t).max(k_r);
        }
        k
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
