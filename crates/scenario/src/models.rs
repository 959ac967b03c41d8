//! The contact-model keys: `[contact]` `normal`/`tangential`/`rolling`/`adhesion`, the model
//! properties of `[[materials]]` and the `[[interactions]]` overrides → the engine's
//! [`ModelChoice`], [`MaterialModel`] and [`Interaction`], every value checked at its key.

use crate::error::ScenarioError;
use crate::schema::*;
use crate::validate::V;
use dem2d_engine::{
    AdhesionModel, Damping, Interaction, MaterialModel, ModelChoice, NormalModel, RollingModel,
    TangentialModel,
};

fn normal(m: NormalModelFile) -> NormalModel {
    match m {
        NormalModelFile::Linear => NormalModel::Linear,
        NormalModelFile::Hertz => NormalModel::Hertz,
    }
}

fn tangential(m: TangentialModelFile) -> TangentialModel {
    match m {
        TangentialModelFile::LinearHistory => TangentialModel::LinearHistory,
        TangentialModelFile::Mindlin => TangentialModel::Mindlin,
    }
}

fn rolling(m: RollingModelFile) -> RollingModel {
    match m {
        RollingModelFile::None => RollingModel::None,
        RollingModelFile::ConstantTorque => RollingModel::ConstantTorque,
        RollingModelFile::Epsd => RollingModel::Epsd,
    }
}

fn adhesion(m: AdhesionModelFile) -> AdhesionModel {
    match m {
        AdhesionModelFile::None => AdhesionModel::None,
        AdhesionModelFile::Dmt => AdhesionModel::Dmt,
        AdhesionModelFile::Jkr => AdhesionModel::Jkr,
        AdhesionModelFile::Capillary => AdhesionModel::Capillary,
    }
}

/// The sub-models of `[contact]` (the paper's linear law where not given).
pub(crate) fn choice(c: &ContactFile) -> ModelChoice {
    ModelChoice {
        normal: c.normal.map_or(NormalModel::Linear, normal),
        tangential: c
            .tangential
            .map_or(TangentialModel::LinearHistory, tangential),
        rolling: c.rolling.map_or(RollingModel::None, rolling),
        adhesion: c.adhesion.map_or(AdhesionModel::None, adhesion),
    }
}

/// The model properties as given under `at` (a `[[materials]]` or `[[interactions]]` entry),
/// each checked at its key.
#[allow(clippy::too_many_arguments)]
fn properties(
    v: &V,
    at: &str,
    youngs_modulus: Option<f64>,
    poisson_ratio: Option<f64>,
    restitution: Option<f64>,
    rolling_friction: Option<f64>,
    rolling_damping: Option<f64>,
    surface_energy: Option<f64>,
    liquid_volume: Option<f64>,
    surface_tension: Option<f64>,
    contact_angle: Option<f64>,
) -> Result<MaterialModel, ScenarioError> {
    let key = |k: &str| format!("{at}.{k}");
    if let Some(e) = youngs_modulus {
        v.positive(&key("youngs_modulus"), e, "Pa")?;
    }
    if let Some(nu) = poisson_ratio {
        if !(nu > -1.0 && nu < 0.5) {
            return Err(v.err(
                &key("poisson_ratio"),
                format!("ν = {nu} is outside (−1, 0.5)"),
                "a Poisson ratio strictly between −1 and 0.5",
            ));
        }
    }
    if youngs_modulus.is_some() != poisson_ratio.is_some() {
        let missing = if youngs_modulus.is_none() {
            "youngs_modulus"
        } else {
            "poisson_ratio"
        };
        return Err(v.err(
            &key(missing),
            format!("`{missing}` is missing"),
            "both `youngs_modulus` (Pa) and `poisson_ratio`, or neither",
        ));
    }
    if let Some(e) = restitution {
        if !(e > 0.0 && e <= 1.0) {
            return Err(v.err(
                &key("restitution"),
                format!("e = {e} is outside (0, 1]"),
                "a coefficient of restitution 0 < e ≤ 1",
            ));
        }
    }
    let units = [
        ("rolling_friction", rolling_friction, ""),
        ("rolling_damping", rolling_damping, ""),
        ("surface_energy", surface_energy, "J/m²"),
        ("surface_tension", surface_tension, "N/m"),
    ];
    for (k, x, unit) in units {
        if let Some(x) = x {
            v.non_negative(&key(k), x, unit)?;
        }
    }
    if let Some(x) = liquid_volume {
        v.positive(&key("liquid_volume"), x, "m³")?;
    }
    if let Some(t) = contact_angle {
        if !(0.0..std::f64::consts::FRAC_PI_2).contains(&t) {
            return Err(v.err(
                &key("contact_angle"),
                format!("θ = {t} rad is outside [0, π/2)"),
                "a contact angle 0 ≤ θ < π/2 (rad)",
            ));
        }
    }
    Ok(MaterialModel {
        youngs_modulus,
        poisson_ratio,
        restitution,
        rolling_friction,
        rolling_damping,
        surface_energy,
        liquid_volume,
        surface_tension,
        contact_angle,
    })
}

/// The model properties of `materials[i]`.
pub(crate) fn material_model(
    v: &V,
    i: usize,
    m: &MaterialFile,
) -> Result<MaterialModel, ScenarioError> {
    properties(
        v,
        &format!("materials[{i}]"),
        m.youngs_modulus,
        m.poisson_ratio,
        m.restitution,
        m.rolling_friction,
        m.rolling_damping,
        m.surface_energy,
        m.liquid_volume,
        m.surface_tension,
        m.contact_angle,
    )
}

/// The `[[interactions]]` (material names must exist; one entry per pair).
pub(crate) fn interactions(v: &V, raw: &ScenarioFile) -> Result<Vec<Interaction>, ScenarioError> {
    let mut out: Vec<Interaction> = Vec::new();
    for (i, o) in raw.interactions.iter().enumerate() {
        let at = format!("interactions[{i}]");
        let key = |k: &str| format!("{at}.{k}");
        let a = v.material(&key("materials"), &o.materials[0])?;
        let b = v.material(&key("materials"), &o.materials[1])?;
        if out
            .iter()
            .any(|p| p.materials == [a, b] || p.materials == [b, a])
        {
            return Err(v.err(
                &key("materials"),
                format!(
                    "the pair `{}`–`{}` has an entry already",
                    o.materials[0], o.materials[1]
                ),
                "one [[interactions]] entry per pair of materials",
            ));
        }
        let given = [o.damping_ratio, o.beta, o.restitution]
            .iter()
            .filter(|x| x.is_some())
            .count();
        if given > 1 {
            return Err(v.err(
                &key("restitution"),
                "more than one of `restitution`, `damping_ratio`, `beta` is given".into(),
                "at most one of them",
            ));
        }
        let damping = match (o.damping_ratio, o.beta) {
            (Some(z), _) => {
                if !(z.is_finite() && (0.0..1.0).contains(&z)) {
                    return Err(v.err(
                        &key("damping_ratio"),
                        format!("ζ = {z} is outside [0, 1)"),
                        "0 ≤ ζ < 1",
                    ));
                }
                Some(Damping::Ratio(z))
            }
            (None, Some(b)) => Some(Damping::Beta(v.non_negative(&key("beta"), b, "s")?)),
            _ => None,
        };
        for (k, x) in [("k_n", o.k_n), ("k_s", o.k_s)] {
            if let Some(x) = x {
                v.positive(&key(k), x, "N/m")?;
            }
        }
        if let Some(x) = o.friction {
            v.non_negative(&key("friction"), x, "")?;
        }
        if let Some(x) = o.cohesion {
            v.non_negative(&key("cohesion"), x, "N")?;
        }
        let model = properties(
            v,
            &at,
            None,
            None,
            o.restitution,
            o.rolling_friction,
            o.rolling_damping,
            o.surface_energy,
            o.liquid_volume,
            o.surface_tension,
            o.contact_angle,
        )?;
        out.push(Interaction {
            materials: [a, b],
            normal: o.normal.map(normal),
            tangential: o.tangential.map(tangential),
            rolling: o.rolling.map(rolling),
            adhesion: o.adhesion.map(adhesion),
            k_n: o.k_n,
            k_s: o.k_s,
            friction: o.friction,
            cohesion: o.cohesion,
            damping,
            model,
        });
    }
    Ok(out)
}
