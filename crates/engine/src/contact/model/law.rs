//! The general contact law: the sub-models of a pair applied to one contact's kinematics.
//!
//! Compression is positive. With S_n = dF_e/dδ the normal spring's stiffness and m* the
//! effective mass, the dashpot is c_n = β S_n + 2ζ √(m* S_n) and c_t = (c_n / S_n) k_t (for the
//! linear law these are the paper's c_n = β k_n, c_s = β k_s, P25). The total normal force is
//! F_n = max(F_e + c_n v_n, 0) − F_adh (the clamp only with `no_tension`), the tangential
//! spring is ΔF_s = k_t v_s Δt with |F_s| ≤ μ F_press + c (P14), F_press the force pressing the
//! surfaces together, and a rolling model adds a pure torque. See docs/model.md for each
//! equation and its source.

use super::kinematics::Kinematics;
use super::table::PairModel;
use super::{
    AdhesionModel, ModelChoice, ModelState, NormalModel, RollingModel, TangentialModel, SLOT_BOND,
    SLOT_RADIUS, SLOT_ROLLING,
};
use crate::contact::cundall_strack::law;
use crate::material::PairCoeffs;
use std::f64::consts::PI;

/// What the law needs of the two bodies beyond the kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactBodies {
    /// Effective mass m* = m_a m_b / (m_a + m_b), or m_a against a wall (kg).
    pub m_eff: f64,
    /// Effective radius R* = R_a R_b / (R_a + R_b), or R_a against a wall (m).
    pub r_eff: f64,
    /// Effective moment of inertia I* = I_a I_b / (I_a + I_b), or I_a against a wall (kg m²).
    pub i_eff: f64,
}

/// The result of the law for one contact.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModelForce {
    /// Total normal force (N), compression positive.
    pub normal: f64,
    /// Total tangential force F_s + D_s along +t (N).
    pub tangential: f64,
    /// Pure (rolling) torque on the first body (N·m); the second gets −torque.
    pub torque: f64,
    /// Energy stored in the contact (J): its normal spring with the adhesive force's potential
    /// ([`adhesion_energy`], [`jkr_energy`]), its tangential and rolling springs.
    pub elastic: f64,
}

/// The overlap (m, negative) at which a JKR contact of effective radius `r_eff` (m) breaks
/// under displacement control: where dδ/da = 0, δ_c = −(3/4) c u_m with c = 2√(πγ/E*) and
/// u_m = (c R*/4)^{1/3}, since δ(a) = a²/R* − c √a.
pub fn jkr_pulloff_overlap(pm: &PairModel, r_eff: f64) -> f64 {
    let c = 2.0 * (PI * pm.gamma / pm.e_star).sqrt();
    let u_m = (c * r_eff / 4.0).cbrt();
    -0.75 * c * u_m
}

/// The JKR contact radius a (m) at overlap δ (m) on the stable branch: the root u = √a > u_m of
/// u⁴/R* − c u = δ, by Newton's method from above (the function is convex, so the iterates
/// decrease monotonically to the root).
pub fn jkr_contact_radius(pm: &PairModel, r_eff: f64, overlap: f64) -> f64 {
    let c = 2.0 * (PI * pm.gamma / pm.e_star).sqrt();
    let g = |u: f64| u * u * u * u / r_eff - c * u - overlap;
    // A start with g ≥ 0 on the right of the minimum (see the module's test).
    let mut u = (2.0 * c * r_eff)
        .cbrt()
        .max((2.0 * r_eff * overlap.max(0.0)).sqrt().sqrt());
    for _ in 0..60 {
        let d = 4.0 * u * u * u / r_eff - c;
        let next = u - g(u) / d;
        // Stop once the iterates no longer decrease (or turn NaN).
        if next.partial_cmp(&u) != Some(std::cmp::Ordering::Less) {
            break;
        }
        u = next;
    }
    u * u
}

/// The JKR force (N, compression positive) split as F = F_H − F_att: F_H = 4E*a³/(3R*) and
/// F_att = 4√(πγE*a³) (work of adhesion 2γ). Its minimum over a is −3πγR*.
#[inline]
fn jkr_parts(pm: &PairModel, r_eff: f64, a: f64) -> (f64, f64) {
    let a3 = a * a * a;
    (
        4.0 * pm.e_star * a3 / (3.0 * r_eff),
        4.0 * (PI * pm.gamma * pm.e_star * a3).sqrt(),
    )
}

/// The capillary force (N, attractive) of a liquid bridge across the gap `gap` (m, ≤ 0 when
/// touching) at effective radius `r_eff`: Willett et al. (2000) for equal spheres of radius
/// R = 2R*, F = 2πRσ cos θ / (1 + 2.1 ŝ + 10 ŝ²), ŝ = (s/2)√(R/V); the full 2πRσ cos θ while the
/// bodies touch.
pub fn capillary_force(pm: &PairModel, r_eff: f64, gap: f64) -> f64 {
    let r = 2.0 * r_eff;
    let s = 0.5 * gap.max(0.0) * (r / pm.volume).sqrt();
    2.0 * PI * r * pm.tension * pm.angle.cos() / (1.0 + 2.1 * s + 10.0 * s * s)
}

/// The potential of the adhesive force (J, zero for bodies apart), for the summary's energy:
/// −F_adh δ for DMT (a constant pull while touching); for a liquid bridge −F₀ max(δ, 0) minus the
/// work of its force from the gap max(−δ, 0) to rupture at s_c, ∫ F ds =
/// (F₀/k) [G(k s_c) − G(k s)] with k = ½√(R/V) and G(u) = (2/√Δ) atan((20u + 2.1)/√Δ),
/// Δ = 40 − 2.1² (Willett's force integrated); 0 otherwise (JKR's is in [`jkr_energy`]).
pub fn adhesion_energy(pm: &PairModel, adhesion: AdhesionModel, r_eff: f64, delta: f64) -> f64 {
    match adhesion {
        AdhesionModel::Dmt => -4.0 * PI * pm.gamma * r_eff * delta.max(0.0),
        AdhesionModel::Capillary => {
            let f0 = capillary_force(pm, r_eff, 0.0);
            let k = 0.5 * (2.0 * r_eff / pm.volume).sqrt();
            let root = (40.0f64 - 2.1 * 2.1).sqrt();
            let g = |u: f64| 2.0 / root * ((20.0 * u + 2.1) / root).atan();
            let s = (-delta).max(0.0).min(pm.rupture_distance());
            let work = f0 / k * (g(k * pm.rupture_distance()) - g(k * s));
            -f0 * delta.max(0.0) - work
        }
        _ => 0.0,
    }
}

/// The potential of a JKR contact of radius `a` (m), elastic and adhesive together (J): the
/// integral of its force F = 4E*a³/(3R*) − 2E* c a^{3/2} along δ(a) = a²/R* − c√a from a = 0,
/// U = 8E*a⁵/(15R*²) − (4/3) E* c a^{7/2}/R* + ½E* c² a², c = 2√(πγ/E*). At the JKR radius of
/// δ = 0 it is −0.3 E* c² a₀² (the energy a contact releases as it forms), at pull-off
/// +0.2 E* c² a_c² (what it loses as it breaks).
pub fn jkr_energy(pm: &PairModel, r_eff: f64, a: f64) -> f64 {
    let c = 2.0 * (PI * pm.gamma / pm.e_star).sqrt();
    let e = pm.e_star;
    let a2 = a * a;
    8.0 * e * a2 * a2 * a / (15.0 * r_eff * r_eff) - 4.0 / 3.0 * e * c * a2 * a.sqrt() * a / r_eff
        + 0.5 * e * c * c * a2
}

/// Applies the pair's model (`pc`: its linear coefficients, friction and cohesion; `pm`: its
/// sub-models) to one contact, updating the tangential spring `f_s` (N) and the history slots
/// `h`. Returns `None` when the bodies do not interact (apart, or a gap with no adhesive bond);
/// the caller then drops the history.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn model_law(
    pc: &PairCoeffs,
    pm: &PairModel,
    k: &Kinematics,
    b: &ContactBodies,
    no_tension: bool,
    dt: f64,
    f_s: &mut f64,
    h: &mut ModelState,
) -> Option<ModelForce> {
    model_law_for::<DYNAMIC>(pc, pm, k, b, no_tension, dt, f_s, h)
}

/// The code of a choice read from the pair's [`PairModel`] at run time (any choice).
pub const DYNAMIC: u8 = 0;

/// The compile-time code of a choice of sub-models (never [`DYNAMIC`]): one bit for the
/// normal model, one for the tangential, two each for rolling and adhesion, plus one.
pub const fn choice_code(c: ModelChoice) -> u8 {
    let n = match c.normal {
        NormalModel::Linear => 0,
        NormalModel::Hertz => 1,
    };
    let t = match c.tangential {
        TangentialModel::LinearHistory => 0,
        TangentialModel::Mindlin => 1,
    };
    let r = match c.rolling {
        RollingModel::None => 0,
        RollingModel::ConstantTorque => 1,
        RollingModel::Epsd => 2,
    };
    let a = match c.adhesion {
        AdhesionModel::None => 0,
        AdhesionModel::Dmt => 1,
        AdhesionModel::Jkr => 2,
        AdhesionModel::Capillary => 3,
    };
    1 + (n | t << 1 | r << 2 | a << 4)
}

/// The choice of a code of [`choice_code`] (not [`DYNAMIC`]).
pub const fn choice_of_code(code: u8) -> ModelChoice {
    let c = code.wrapping_sub(1);
    ModelChoice {
        normal: if c & 1 == 0 {
            NormalModel::Linear
        } else {
            NormalModel::Hertz
        },
        tangential: if c & 2 == 0 {
            TangentialModel::LinearHistory
        } else {
            TangentialModel::Mindlin
        },
        rolling: match (c >> 2) & 3 {
            0 => RollingModel::None,
            1 => RollingModel::ConstantTorque,
            _ => RollingModel::Epsd,
        },
        adhesion: match (c >> 4) & 3 {
            0 => AdhesionModel::None,
            1 => AdhesionModel::Dmt,
            2 => AdhesionModel::Jkr,
            _ => AdhesionModel::Capillary,
        },
    }
}

/// [`model_law`] with the choice of sub-models fixed at compile time by `CODE`
/// ([`choice_code`]; it must be `choice_code(pm.choice)`), so that no branch on the model kind
/// is left in the compiled law; [`DYNAMIC`] reads `pm.choice` instead. Both give the same bits.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn model_law_for<const CODE: u8>(
    pc: &PairCoeffs,
    pm: &PairModel,
    k: &Kinematics,
    b: &ContactBodies,
    no_tension: bool,
    dt: f64,
    f_s: &mut f64,
    h: &mut ModelState,
) -> Option<ModelForce> {
    let choice = if CODE == DYNAMIC {
        pm.choice
    } else {
        const { choice_of_code(CODE) }
    };
    let delta = k.overlap;
    let r = b.r_eff;
    if choice.is_linear() {
        // The paper's law, with the same operations as the fast sweep (same bits).
        if delta < 0.0 {
            return None;
        }
        let beta = if pc.zeta_factor == 0.0 {
            pc.beta
        } else {
            pc.beta_for(b.m_eff)
        };
        let c = pc.with_beta(beta);
        let mut dummy = 0.0;
        let f = law::<false>(delta, k.v_n, k.v_s, &c, no_tension, dt, f_s, &mut dummy);
        h.torque = 0.0;
        return Some(ModelForce {
            normal: f.normal,
            tangential: f.tangential,
            torque: 0.0,
            elastic: 0.5 * c.k_n * delta * delta + 0.5 * *f_s * *f_s / c.k_s,
        });
    }
    // Adhesive bonds: formed at contact, held across a gap down to the pull-off overlap (JKR)
    // or up to the rupture distance (capillary).
    let bonded = h.slots[SLOT_BOND] != 0.0;
    let holds = match choice.adhesion {
        AdhesionModel::Jkr | AdhesionModel::Capillary => bonded && delta > -pm.reach(r),
        _ => false,
    };
    if delta < 0.0 && !holds {
        return None;
    }
    if matches!(
        choice.adhesion,
        AdhesionModel::Jkr | AdhesionModel::Capillary
    ) {
        h.slots[SLOT_BOND] = 1.0;
    }
    // Normal spring: force F_e, stiffness S_n, contact radius a; the attraction F_adh and the
    // force pressing the surfaces together for the sliding limit.
    let solid = delta >= 0.0 || choice.adhesion == AdhesionModel::Jkr;
    let (f_e, s_n, a, f_adh) = match (choice.normal, choice.adhesion) {
        (_, AdhesionModel::Jkr) => {
            let a = jkr_contact_radius(pm, r, delta);
            let (f_h, f_att) = jkr_parts(pm, r, a);
            (f_h, 2.0 * pm.e_star * a, a, f_att)
        }
        (NormalModel::Linear, _) if solid => (pc.k_n * delta, pc.k_n, (r * delta).sqrt(), 0.0),
        (NormalModel::Hertz, _) if solid => {
            let a = (r * delta).sqrt();
            (
                4.0 / 3.0 * pm.e_star * a * delta,
                2.0 * pm.e_star * a,
                a,
                0.0,
            )
        }
        _ => (0.0, 0.0, 0.0, 0.0),
    };
    let f_adh = match choice.adhesion {
        AdhesionModel::None => 0.0,
        AdhesionModel::Dmt => 4.0 * PI * pm.gamma * r,
        AdhesionModel::Jkr => f_adh,
        AdhesionModel::Capillary => capillary_force(pm, r, -delta),
    };
    let c_n = if s_n > 0.0 {
        pm.beta * s_n + 2.0 * pm.zeta * (b.m_eff * s_n).sqrt()
    } else {
        0.0
    };
    let mut repulsion = f_e + c_n * k.v_n;
    if no_tension && repulsion < 0.0 {
        repulsion = 0.0;
    }
    let normal = repulsion - f_adh;
    let press = match choice.adhesion {
        // As LAMMPS: |F_e + 2 F_pulloff| with F_e the net elastic force.
        AdhesionModel::Jkr => (f_e - f_adh + 6.0 * PI * pm.gamma * r).abs(),
        _ => f_e + f_adh,
    };
    let mut out = ModelForce {
        normal,
        ..ModelForce::default()
    };
    if !solid || s_n == 0.0 {
        // Only a bridge across the gap: no tangential force, no rolling resistance.
        *f_s = 0.0;
        h.slots[SLOT_RADIUS] = 0.0;
        h.slots[SLOT_ROLLING] = 0.0;
        h.torque = 0.0;
        out.elastic = adhesion_energy(pm, choice.adhesion, r, delta);
        return Some(out);
    }
    // Tangential spring.
    let k_t = match choice.tangential {
        TangentialModel::LinearHistory => pc.k_s,
        TangentialModel::Mindlin => {
            let a_old = h.slots[SLOT_RADIUS];
            if a < a_old {
                *f_s *= a / a_old; // unloading: the spring shrinks with the contact
            }
            h.slots[SLOT_RADIUS] = a;
            8.0 * pm.g_star * a
        }
    };
    let c_t = c_n / s_n * k_t;
    let trial = *f_s + k.v_s * (k_t * dt);
    let limit = press * pc.friction + pc.cohesion;
    if trial.abs() > limit {
        *f_s = limit.copysign(trial);
        out.tangential = *f_s;
    } else {
        *f_s = trial;
        out.tangential = trial + c_t * k.v_s;
    }
    let normal_energy = match (choice.normal, choice.adhesion) {
        (_, AdhesionModel::Jkr) => jkr_energy(pm, r, a),
        (NormalModel::Linear, _) => 0.5 * f_e * delta,
        (NormalModel::Hertz, _) => 0.4 * f_e * delta,
    } + adhesion_energy(pm, choice.adhesion, r, delta);
    out.elastic = normal_energy
        + if k_t > 0.0 {
            0.5 * *f_s * *f_s / k_t
        } else {
            0.0
        };
    // Rolling resistance: a pure torque against the relative rotation.
    let m_max = pm.mu_r * r * press.max(0.0);
    out.torque = match choice.rolling {
        RollingModel::None => 0.0,
        RollingModel::ConstantTorque => {
            // At most what stops the relative rotation within the step: no reversal, so a
            // disc that has stopped rolling neither rocks nor creeps.
            let stop = k.w_rel.abs() * b.i_eff / dt;
            -m_max.min(stop).copysign(k.w_rel)
        }
        RollingModel::Epsd => {
            let k_r = 2.25 * pm.mu_r * pm.mu_r * r * r * s_n;
            let mut m_k = h.slots[SLOT_ROLLING] - k_r * k.w_rel * dt;
            let torque = if m_k.abs() >= m_max {
                m_k = m_max.copysign(m_k); // fully mobilised: no viscous part
                m_k
            } else {
                m_k - pm.eta_r * 2.0 * (b.i_eff * k_r).sqrt() * k.w_rel
            };
            h.slots[SLOT_ROLLING] = m_k;
            if k_r > 0.0 {
                out.elastic += 0.5 * m_k * m_k / k_r;
            }
            torque
        }
    };
    h.torque = out.torque;
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::model::ModelChoice;
    use crate::math::Vec2;

    fn pm(choice: ModelChoice) -> PairModel {
        PairModel {
            choice,
            e_star: 1e8,
            g_star: 4e7,
            restitution: None,
            beta: 0.0,
            zeta: 0.0,
            mu_r: 0.1,
            eta_r: 0.3,
            gamma: 0.05,
            volume: 1e-9,
            tension: 0.072,
            angle: 0.0,
        }
    }

    #[test]
    fn jkr_radius_solves_its_equation_and_pulloff_is_the_minimum_of_delta() {
        let p = pm(ModelChoice {
            normal: NormalModel::Hertz,
            adhesion: AdhesionModel::Jkr,
            ..ModelChoice::default()
        });
        let r = 0.005;
        let c = 2.0 * (PI * p.gamma / p.e_star).sqrt();
        for delta in [1e-5, 1e-7, 0.0, -1e-8] {
            let a = jkr_contact_radius(&p, r, delta);
            let back = a * a / r - c * a.sqrt();
            assert!((back - delta).abs() < 1e-12 * r, "δ {delta}: {back}");
        }
        // δ(a) is smallest at the pull-off overlap.
        let dc = jkr_pulloff_overlap(&p, r);
        let min = (1..10_000)
            .map(|k| {
                let a = k as f64 * 1e-8;
                a * a / r - c * a.sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        assert!((min - dc).abs() < 1e-4 * dc.abs(), "{min} vs {dc}");
    }

    #[test]
    fn capillary_force_at_contact_and_across_a_gap() {
        let p = pm(ModelChoice::default());
        let r = 0.005;
        let f0 = capillary_force(&p, r, 0.0);
        assert!((f0 - 2.0 * PI * 0.01 * 0.072).abs() < 1e-15);
        let s = 1e-4;
        let sh = 0.5 * s * (0.01f64 / 1e-9).sqrt();
        let f = capillary_force(&p, r, s);
        assert!((f - f0 / (1.0 + 2.1 * sh + 10.0 * sh * sh)).abs() < 1e-15);
    }

    #[test]
    fn constant_torque_never_reverses_the_rotation() {
        let p = pm(ModelChoice {
            rolling: RollingModel::ConstantTorque,
            ..ModelChoice::default()
        });
        let pc = crate::material::PairCoeffs {
            k_n: 1e5,
            k_s: 1e5,
            friction: 0.5,
            cohesion: 0.0,
            beta: 0.0,
            zeta: 0.0,
            zeta_factor: 0.0,
        };
        let b = ContactBodies {
            m_eff: 1e-3,
            r_eff: 0.005,
            i_eff: 1e-8,
        };
        let k = |w: f64| Kinematics {
            overlap: 1e-5,
            e: Vec2::new(0.0, -1.0),
            t: Vec2::new(-1.0, 0.0),
            point: Vec2::ZERO,
            v_n: 0.0,
            v_s: 0.0,
            w_rel: w,
        };
        let (mut f_s, mut h) = (0.0, ModelState::default());
        // Fast: the full μ_r R* F_n = 0.1 · 0.005 · 1 N.
        let f = model_law(&pc, &p, &k(10.0), &b, true, 1e-6, &mut f_s, &mut h).unwrap();
        assert!((f.torque + 5e-4).abs() < 1e-15, "{}", f.torque);
        // Slow: only what stops it in one step, I ω / Δt.
        let f = model_law(&pc, &p, &k(-1e-3), &b, true, 1e-6, &mut f_s, &mut h).unwrap();
        assert!((f.torque - 1e-8 * 1e-3 / 1e-6).abs() < 1e-18);
        let f = model_law(&pc, &p, &k(0.0), &b, true, 1e-6, &mut f_s, &mut h).unwrap();
        assert_eq!(f.torque, 0.0);
    }
}
