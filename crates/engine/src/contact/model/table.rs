//! The per-material properties of the contact models and their resolution, once at set-up,
//! into one [`PairModel`] per pair of materials (with [`Interaction`] overrides for chosen
//! pairs). The inner loop only looks the pair up.
//!
//! Pair rules (a, b the two materials; a wall's material mixes like a disc's):
//! - E* = 1 / ((1 − ν_a²)/E_a + (1 − ν_b²)/E_b), G* = 1 / ((2 − ν_a)/G_a + (2 − ν_b)/G_b) with
//!   G = E / (2(1 + ν));
//! - restitution e, surface energy γ, liquid volume V, surface tension σ, contact angle θ: the
//!   mean of the two; rolling friction μ_r and rolling damping η_r: the smaller;
//! - R* = R_a R_b / (R_a + R_b) for a pair of discs, R for a disc on a wall (per contact).

use super::restitution::zeta_for;
use super::{AdhesionModel, ModelChoice, NormalModel, RollingModel, TangentialModel};
use crate::material::{Damping, Material};

/// The properties of a material used by the models beyond the linear law. All `None` (or 0)
/// by default, which the linear law does not read.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MaterialModel {
    /// Young's modulus E (Pa), for `hertz` and `mindlin`.
    pub youngs_modulus: Option<f64>,
    /// Poisson ratio ν in (−1, 0.5), for `hertz` and `mindlin`.
    pub poisson_ratio: Option<f64>,
    /// Coefficient of restitution e in (0, 1] of a head-on impact; replaces β and ζ.
    pub restitution: Option<f64>,
    /// Rolling friction μ_r (dimensionless): the rolling torque is limited to μ_r R* F_n.
    pub rolling_friction: Option<f64>,
    /// Rolling damping η_r of the EPSD model (fraction of critical of the rolling spring).
    /// Default 0.3 where `rolling = "epsd"`.
    pub rolling_damping: Option<f64>,
    /// Surface energy γ (J/m²) for `dmt` and `jkr`; the work of adhesion is 2γ.
    pub surface_energy: Option<f64>,
    /// Volume V of a liquid bridge (m³), for `capillary`.
    pub liquid_volume: Option<f64>,
    /// Surface tension σ of the liquid (N/m), for `capillary`.
    pub surface_tension: Option<f64>,
    /// Contact angle θ of the liquid on the solid (rad), for `capillary`. Default 0.
    pub contact_angle: Option<f64>,
}

impl MaterialModel {
    /// Checks ranges; the message names the material and the key.
    pub fn validate(&self, name: &str) -> Result<(), String> {
        let bad = |key: &str, v: f64, allowed: &str| {
            Err(format!(
                "material '{name}': {key} = {v} is out of range: {allowed}"
            ))
        };
        if let Some(e) = self.youngs_modulus {
            if !(e.is_finite() && e > 0.0) {
                return bad("youngs_modulus", e, "a finite modulus > 0 Pa");
            }
        }
        if let Some(nu) = self.poisson_ratio {
            if !(nu > -1.0 && nu < 0.5) {
                return bad("poisson_ratio", nu, "strictly between −1 and 0.5");
            }
        }
        if let Some(e) = self.restitution {
            if !(e > 0.0 && e <= 1.0) {
                return bad("restitution", e, "in (0, 1]");
            }
        }
        let non_negative = [
            ("rolling_friction", self.rolling_friction),
            ("rolling_damping", self.rolling_damping),
            ("surface_energy", self.surface_energy),
            ("liquid_volume", self.liquid_volume),
            ("surface_tension", self.surface_tension),
        ];
        for (key, v) in non_negative {
            if let Some(v) = v {
                if !(v.is_finite() && v >= 0.0) {
                    return bad(key, v, "a finite number ≥ 0");
                }
            }
        }
        if let Some(t) = self.contact_angle {
            if !(0.0..std::f64::consts::FRAC_PI_2).contains(&t) {
                return bad("contact_angle", t, "in [0, π/2) rad");
            }
        }
        Ok(())
    }
}

/// Overrides for one pair of materials (`[[interactions]]`): any model or coefficient given
/// here replaces the mixed one for that pair only.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Interaction {
    /// The two materials (indices; order does not matter).
    pub materials: [usize; 2],
    /// Sub-models; `None` keeps the run-wide choice.
    pub normal: Option<NormalModel>,
    /// Tangential sub-model.
    pub tangential: Option<TangentialModel>,
    /// Rolling sub-model.
    pub rolling: Option<RollingModel>,
    /// Adhesion sub-model.
    pub adhesion: Option<AdhesionModel>,
    /// k_n (N/m).
    pub k_n: Option<f64>,
    /// k_s (N/m).
    pub k_s: Option<f64>,
    /// tan φ_μ.
    pub friction: Option<f64>,
    /// Cohesion c (N).
    pub cohesion: Option<f64>,
    /// β or ζ of the pair.
    pub damping: Option<Damping>,
    /// Model properties of the pair (restitution, μ_r, γ, …; moduli are not overridden).
    pub model: MaterialModel,
}

/// The resolved model of one pair of materials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairModel {
    /// The sub-models.
    pub choice: ModelChoice,
    /// E* (Pa); 0 if the materials give no moduli.
    pub e_star: f64,
    /// G* (Pa); 0 if the materials give no moduli.
    pub g_star: f64,
    /// The restitution the damping was calibrated for, if given.
    pub restitution: Option<f64>,
    /// β (s) of the dashpot c = β S + 2ζ √(m* S), S the spring's stiffness.
    pub beta: f64,
    /// ζ of the dashpot (from `damping_ratio`, or calibrated from the restitution).
    pub zeta: f64,
    /// μ_r.
    pub mu_r: f64,
    /// η_r of the EPSD dashpot.
    pub eta_r: f64,
    /// γ (J/m²).
    pub gamma: f64,
    /// V (m³).
    pub volume: f64,
    /// σ (N/m).
    pub tension: f64,
    /// θ (rad).
    pub angle: f64,
}

impl PairModel {
    /// How far beyond touching (m) this pair still interacts, for a contact of effective
    /// radius at most `r_eff` (m): JKR's pull-off gap, the bridge's rupture distance, else 0.
    pub fn reach(&self, r_eff: f64) -> f64 {
        match self.choice.adhesion {
            AdhesionModel::Jkr => -super::law::jkr_pulloff_overlap(self, r_eff),
            AdhesionModel::Capillary => self.rupture_distance(),
            _ => 0.0,
        }
    }

    /// Rupture distance of the liquid bridge s_c = (1 + θ/2) V^{1/3} (m) (Lian et al. 1993).
    pub fn rupture_distance(&self) -> f64 {
        (1.0 + 0.5 * self.angle) * self.volume.cbrt()
    }
}

fn mean(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(0.5 * (x + y)),
        _ => None,
    }
}

fn smaller(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (Some(x), None) | (None, Some(x)) => Some(x),
        _ => None,
    }
}

/// E* and G* of two materials, if both give E and ν.
fn moduli(a: &MaterialModel, b: &MaterialModel) -> Option<(f64, f64)> {
    let (ea, na, eb, nb) = (
        a.youngs_modulus?,
        a.poisson_ratio?,
        b.youngs_modulus?,
        b.poisson_ratio?,
    );
    let e_star = 1.0 / ((1.0 - na * na) / ea + (1.0 - nb * nb) / eb);
    let (ga, gb) = (ea / (2.0 * (1.0 + na)), eb / (2.0 * (1.0 + nb)));
    let g_star = 1.0 / ((2.0 - na) / ga + (2.0 - nb) / gb);
    Some((e_star, g_star))
}

/// Resolves the pair (a, b): the choice `choice` and the mixed properties, with the
/// override `over` if given; the linear coefficients' damping (β, ζ) come from
/// `damping_beta_zeta`. `no_tension`: the clamp the restitution is calibrated with.
#[allow(clippy::too_many_arguments)]
pub(crate) fn resolve(
    ma: &Material,
    mb: &Material,
    a: &MaterialModel,
    b: &MaterialModel,
    choice: ModelChoice,
    over: Option<&Interaction>,
    beta_zeta: (f64, f64),
    no_tension: bool,
) -> Result<PairModel, String> {
    let pair = format!("materials '{}' and '{}'", ma.name, mb.name);
    let mut choice = choice;
    let mut m = MaterialModel {
        youngs_modulus: None,
        poisson_ratio: None,
        restitution: mean(a.restitution, b.restitution),
        rolling_friction: smaller(a.rolling_friction, b.rolling_friction),
        rolling_damping: smaller(a.rolling_damping, b.rolling_damping),
        surface_energy: mean(a.surface_energy, b.surface_energy),
        liquid_volume: mean(a.liquid_volume, b.liquid_volume),
        surface_tension: mean(a.surface_tension, b.surface_tension),
        contact_angle: mean(a.contact_angle, b.contact_angle),
    };
    if a.restitution.is_some() != b.restitution.is_some() {
        let (with, without) = if a.restitution.is_some() {
            (ma, mb)
        } else {
            (mb, ma)
        };
        let overridden = over.is_some_and(|o| o.model.restitution.is_some() || o.damping.is_some());
        if !overridden {
            return Err(format!(
                "{pair}: '{}' gives restitution and '{}' gives beta/damping_ratio; give both the \
                 same kind, or the pair's damping in [[interactions]]",
                with.name, without.name
            ));
        }
    }
    let (mut beta, mut zeta) = beta_zeta;
    if let Some(o) = over {
        choice.normal = o.normal.unwrap_or(choice.normal);
        choice.tangential = o.tangential.unwrap_or(choice.tangential);
        choice.rolling = o.rolling.unwrap_or(choice.rolling);
        choice.adhesion = o.adhesion.unwrap_or(choice.adhesion);
        let p = &o.model;
        if let Some(d) = o.damping {
            m.restitution = None;
            (beta, zeta) = match d {
                Damping::Beta(b) => (b, 0.0),
                Damping::Ratio(z) => (0.0, z),
            };
        }
        m.restitution = p.restitution.or(m.restitution);
        m.rolling_friction = p.rolling_friction.or(m.rolling_friction);
        m.rolling_damping = p.rolling_damping.or(m.rolling_damping);
        m.surface_energy = p.surface_energy.or(m.surface_energy);
        m.liquid_volume = p.liquid_volume.or(m.liquid_volume);
        m.surface_tension = p.surface_tension.or(m.surface_tension);
        m.contact_angle = p.contact_angle.or(m.contact_angle);
    }
    let needs_moduli =
        choice.normal == NormalModel::Hertz || choice.tangential == TangentialModel::Mindlin;
    let (e_star, g_star) = match moduli(a, b) {
        Some(x) => x,
        None if needs_moduli => {
            let missing = if a.youngs_modulus.is_none() || a.poisson_ratio.is_none() {
                &ma.name
            } else {
                &mb.name
            };
            return Err(format!(
                "{pair}: normal = \"hertz\" and tangential = \"mindlin\" need youngs_modulus and \
                 poisson_ratio, which material '{missing}' does not give"
            ));
        }
        None => (0.0, 0.0),
    };
    let need = |what: &str, key: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            format!("{pair}: {what} needs {key}, given by neither material nor [[interactions]]")
        })
    };
    let mu_r = match choice.rolling {
        RollingModel::None => 0.0,
        _ => need("a rolling model", "rolling_friction", m.rolling_friction)?,
    };
    let gamma = match choice.adhesion {
        AdhesionModel::Dmt | AdhesionModel::Jkr => need(
            "adhesion = \"dmt\"/\"jkr\"",
            "surface_energy",
            m.surface_energy,
        )?,
        _ => 0.0,
    };
    if choice.adhesion == AdhesionModel::Jkr && choice.normal != NormalModel::Hertz {
        return Err(format!(
            "{pair}: adhesion = \"jkr\" needs normal = \"hertz\" (the JKR contact is Hertzian)"
        ));
    }
    let (volume, tension) = match choice.adhesion {
        AdhesionModel::Capillary => (
            need("adhesion = \"capillary\"", "liquid_volume", m.liquid_volume)?,
            need(
                "adhesion = \"capillary\"",
                "surface_tension",
                m.surface_tension,
            )?,
        ),
        _ => (0.0, 0.0),
    };
    if let Some(e) = m.restitution {
        let power = match choice.normal {
            NormalModel::Linear => 1.0,
            NormalModel::Hertz => 1.5,
        };
        beta = 0.0;
        zeta = zeta_for(e, power, no_tension);
    }
    Ok(PairModel {
        choice,
        e_star,
        g_star,
        restitution: m.restitution,
        beta,
        zeta,
        mu_r,
        eta_r: m.rolling_damping.unwrap_or(0.3),
        gamma,
        volume,
        tension,
        angle: m.contact_angle.unwrap_or(0.0),
    })
}
