//! `[[walls]].motion`: a translation (`constant`, `piecewise`, `periodic`), a `rotation`
//! composed with at most one translation, or a `servo` alone; and the servo gain, resolved
//! once the discs and Δt are known.

use super::V;
use crate::error::ScenarioError;
use crate::schema::{AxisFile, MotionFile, PeriodicFile, ServoFile};
use dem2d_engine::{MaterialTable, Servo, Vec2, Wall, WallMotion};

/// Default `servo.gain_fraction`: half the stable limit.
pub const DEFAULT_GAIN_FRACTION: f64 = 0.5;

/// A servo wall whose gain is resolved by [`resolve_servo_gains`].
#[derive(Debug, Clone)]
pub(crate) struct PendingServo {
    /// Index of the wall.
    pub wall: usize,
    /// The key of its `servo` table.
    pub key: String,
    /// `Some(fraction)` of g_max, or `None` for an explicit gain (then checked against it).
    pub fraction: Option<f64>,
}

/// The motion of wall `p`→`q` at `key`; a servo is returned with its gain still to resolve
/// (NaN when given as a fraction), and then `pending` is set.
pub(crate) fn motion(
    v: &V<'_>,
    key: &str,
    m: &MotionFile,
    p: Vec2,
    q: Vec2,
    pending: &mut Option<(String, Option<f64>)>,
) -> Result<WallMotion, ScenarioError> {
    let translations = [
        m.constant.is_some().then_some("constant"),
        m.piecewise.is_some().then_some("piecewise"),
        m.periodic.is_some().then_some("periodic"),
    ];
    let given: Vec<&str> = translations.iter().flatten().copied().collect();
    if let Some(servo) = &m.servo {
        let mut others = given.clone();
        if m.rotation.is_some() {
            others.push("rotation");
        }
        if let Some(o) = others.first() {
            return Err(v.err(
                &format!("{key}.{o}"),
                format!("`servo` and `{o}` are both given"),
                "a servo alone (its `tangential` speed adds a constant slide along the wall)",
            ));
        }
        let k = format!("{key}.servo");
        let (motion, fraction) = servo_motion(v, &k, servo, p, q)?;
        *pending = Some((k, fraction));
        return Ok(motion);
    }
    if given.len() > 1 {
        return Err(v.err(
            &format!("{key}.{}", given[1]),
            format!("`{}` and `{}` are both given", given[0], given[1]),
            "at most one translation (constant, piecewise or periodic), optionally with a \
             rotation",
        ));
    }
    let translation = if let Some(u) = m.constant {
        WallMotion::Constant(v.pair(&format!("{key}.constant"), u)?)
    } else if let Some(steps) = &m.piecewise {
        piecewise(v, &format!("{key}.piecewise"), steps)?
    } else if let Some(per) = &m.periodic {
        periodic(v, &format!("{key}.periodic"), per)?
    } else if m.rotation.is_none() {
        return Err(v.err(
            key,
            "the motion table is empty".into(),
            "one of `constant`, `piecewise`, `periodic`, `rotation` (with at most one \
             translation) or `servo`",
        ));
    } else {
        WallMotion::Fixed
    };
    let Some(rot) = &m.rotation else {
        return Ok(translation);
    };
    let k = format!("{key}.rotation");
    let centre = v.pair(&format!("{k}.centre"), rot.centre)?;
    if !rot.omega.is_finite() {
        return Err(v.err(
            &format!("{k}.omega"),
            format!("{} rad/s", rot.omega),
            "a finite angular velocity (rad/s), counter-clockwise positive",
        ));
    }
    Ok(WallMotion::Rotation {
        centre,
        omega: rot.omega,
        translation: Box::new(translation),
    })
}

fn piecewise(v: &V<'_>, k: &str, steps: &[[f64; 3]]) -> Result<WallMotion, ScenarioError> {
    if steps.is_empty() {
        return Err(v.err(k, "no steps".into(), "[[t, vx, vy], ...] with t increasing"));
    }
    let mut out: Vec<(f64, Vec2)> = Vec::new();
    for (i, s) in steps.iter().enumerate() {
        if !s.iter().all(|x| x.is_finite()) {
            return Err(v.err(
                &format!("{k}[{i}]"),
                "not finite".into(),
                "[t (s), vx (m/s), vy (m/s)], all finite",
            ));
        }
        if let Some(&(t0, _)) = out.last() {
            if s[0] <= t0 {
                return Err(v.err(
                    &format!("{k}[{i}]"),
                    format!("t = {} s does not come after {t0} s", s[0]),
                    "start times strictly increasing",
                ));
            }
        }
        out.push((s[0], Vec2::new(s[1], s[2])));
    }
    Ok(WallMotion::Piecewise(out))
}

fn periodic(v: &V<'_>, k: &str, per: &PeriodicFile) -> Result<WallMotion, ScenarioError> {
    let p = per.phase.unwrap_or(0.0);
    if !p.is_finite() {
        return Err(v.err(
            &format!("{k}.phase"),
            format!("{p}"),
            "a finite angle (rad)",
        ));
    }
    Ok(WallMotion::Periodic {
        amplitude: v.pair(&format!("{k}.amplitude"), per.amplitude)?,
        frequency: v.non_negative(&format!("{k}.frequency"), per.frequency, "Hz")?,
        phase: p,
    })
}

fn servo_motion(
    v: &V<'_>,
    k: &str,
    s: &ServoFile,
    p: Vec2,
    q: Vec2,
) -> Result<(WallMotion, Option<f64>), ScenarioError> {
    let pressure = v.positive(&format!("{k}.pressure"), s.pressure, "N/m")?;
    let max_speed = v.positive(&format!("{k}.max_speed"), s.max_speed, "m/s")?;
    let direction = match s.axis {
        AxisFile::PlusX => Vec2::X,
        AxisFile::MinusX => Vec2::new(-1.0, 0.0),
        AxisFile::PlusY => Vec2::Y,
        AxisFile::MinusY => Vec2::new(0.0, -1.0),
    };
    let along = (q - p).normalize();
    if (q - p).perp_dot(direction).abs() < 1e-9 * (q - p).length() {
        return Err(v.err(
            &format!("{k}.axis"),
            "the wall lies along its servo axis, so it cannot press along it".into(),
            "an axis across the wall: \"x\" or \"-x\" for a vertical wall, \"y\" or \"-y\" for \
             a horizontal one (the direction in which it advances into the discs)",
        ));
    }
    let tangential = s.tangential.unwrap_or(0.0);
    if !tangential.is_finite() {
        return Err(v.err(
            &format!("{k}.tangential"),
            format!("{tangential} m/s"),
            "a finite speed along the wall from p to q (m/s)",
        ));
    }
    let (gain, fraction) = match (s.gain, s.gain_fraction) {
        (Some(_), Some(_)) => {
            return Err(v.err(
                &format!("{k}.gain_fraction"),
                "both `gain` and `gain_fraction` are given".into(),
                "one of them: `gain` (m²/(N·s)) or `gain_fraction` of the stable limit",
            ))
        }
        (Some(g), None) => (v.positive(&format!("{k}.gain"), g, "m²/(N·s)")?, None),
        (None, f) => {
            let f = f.unwrap_or(DEFAULT_GAIN_FRACTION);
            if !(f.is_finite() && f > 0.0 && f <= 1.0) {
                return Err(v.err(
                    &format!("{k}.gain_fraction"),
                    format!("{f} is outside (0, 1]"),
                    "a fraction of the stable limit g_max in (0, 1]; 0.01 to 1 is the \
                     documented range (docs/scenario.md)",
                ));
            }
            (f64::NAN, Some(f))
        }
    };
    let servo = Servo {
        pressure,
        direction,
        gain,
        max_speed,
        tangential: along * tangential,
        displacement: 0.0,
        speed: 0.0,
    };
    Ok((WallMotion::Servo(servo), fraction))
}

/// Sets each pending servo's gain from its fraction of g_max = 2 r_min / (k_n (Δt + 2β)), or
/// refuses an explicit gain above g_max; `r_min` and `m_max` are the smallest radius (m) and
/// the largest mass (kg) of the discs present or inserted. Returns the gains.
pub(crate) fn resolve_servo_gains(
    v: &V<'_>,
    walls: &mut [Wall],
    pending: &[PendingServo],
    table: &MaterialTable,
    r_min: f64,
    m_max: f64,
    dt: f64,
) -> Result<Vec<f64>, ScenarioError> {
    let mut gains = Vec::new();
    for ps in pending {
        let w = &mut walls[ps.wall];
        let pairs = (0..table.len()).map(|m| table.pair(m, w.material));
        let k_n = pairs.clone().map(|c| c.k_n).fold(0.0, f64::max);
        let beta = pairs.map(|c| c.beta_for(m_max)).fold(0.0, f64::max);
        let g_max = Servo::max_gain(k_n, beta, r_min, dt);
        let WallMotion::Servo(s) = &mut w.motion else {
            continue;
        };
        match ps.fraction {
            Some(f) if g_max.is_finite() => s.gain = f * g_max,
            Some(_) => {
                return Err(v.err(
                    &format!("{}.gain_fraction", ps.key),
                    "there are no discs, so the stable limit of the gain is undefined".into(),
                    "an explicit `gain` (m²/(N·s))",
                ))
            }
            None if s.gain > g_max => {
                return Err(v.err(
                    &format!("{}.gain", ps.key),
                    format!(
                        "{:e} m²/(N·s) is above the stable limit g_max = 2 r_min / (k_n (Δt + \
                         2β)) = {g_max:e} (r_min = {r_min:e} m, k_n = {k_n:e} N/m, β = \
                         {beta:e} s, Δt = {dt:e} s)",
                        s.gain
                    ),
                    &format!("0 < gain ≤ {g_max:e} m²/(N·s), or `gain_fraction` in (0, 1]"),
                ))
            }
            None => {}
        }
        gains.push(s.gain);
    }
    Ok(gains)
}
