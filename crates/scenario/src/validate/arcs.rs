//! `[[arcs]]` (circular-arc walls) and `[[drums]]` (rotating whole circles touched from inside,
//! optionally lined with driven discs): their checks, the walls they make and the distance of
//! a point to a wall of either shape at t = 0.

use super::{motion, V};
use crate::error::ScenarioError;
use crate::schema::{ArcFile, ArcSideFile, DrumFile, RoughnessFile, ScenarioFile};
use dem2d_engine::contact::geometry::distance_squared_to_segment;
use dem2d_engine::{Arc, ArcSide, DiscInit, Vec2, Wall, WallMotion, WallShape};
use std::f64::consts::TAU;

/// A drum of the scenario: the wall it made and what the set-up checks against it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Drum {
    /// Index of its wall.
    pub wall: usize,
    /// `drums[i]`.
    pub key: String,
    /// Centre (m).
    pub centre: Vec2,
    /// Inner radius (m).
    pub radius: f64,
    /// Lining discs: radius (m) and material index.
    pub lining: Option<(f64, usize)>,
}

impl Drum {
    /// Whether a disc at `p` of radius `r` lies inside the drum (its rim at most `tol` × r
    /// beyond the wall).
    pub fn holds(&self, p: Vec2, r: f64, tol: f64) -> bool {
        (p - self.centre).length() + r * (1.0 - tol) <= self.radius * (1.0 + 1e-12)
    }

    /// The lining discs: n = ⌊π R / r_l⌋ discs of radius r_l with their centres on the circle
    /// (touching or nearly touching each other), the first at angle 0.
    pub fn lining_discs(&self) -> Vec<DiscInit> {
        let Some((r, material)) = self.lining else {
            return Vec::new();
        };
        let n = ((std::f64::consts::PI * self.radius / r).floor() as usize).max(3);
        (0..n)
            .map(|k| {
                let a = TAU * k as f64 / n as f64;
                DiscInit::at_rest(
                    self.centre + self.radius * Vec2::new(a.cos(), a.sin()),
                    r,
                    material,
                )
            })
            .collect()
    }
}

/// The squared distance (m²) from `x` to wall `w` as it stands at t = 0.
pub(crate) fn distance_squared_to_wall(x: Vec2, w: &Wall) -> f64 {
    match &w.shape {
        WallShape::Segment => distance_squared_to_segment(x, w.p, w.q),
        WallShape::Arc(a) => {
            let g = a.geometry(a.centre, 0.0, w.p, w.q);
            (g.closest_point(x) - x).length_squared()
        }
    }
}

/// The extreme points of wall `w` at t = 0 (m), for the bounding box of the walls: the end
/// points, and for an arc the points of its circle at 0°, 90°, 180° and 270° that lie on it.
pub(crate) fn extent(w: &Wall) -> Vec<Vec2> {
    let mut pts = vec![w.p, w.q];
    if let WallShape::Arc(a) = &w.shape {
        let g = a.geometry(a.centre, 0.0, w.p, w.q);
        for u in [Vec2::X, Vec2::Y, -Vec2::X, -Vec2::Y] {
            let x = a.centre + a.radius * u;
            if g.within(x) {
                pts.push(x);
            }
        }
    }
    pts
}

fn angle(v: &V<'_>, key: &str, x: f64) -> Result<f64, ScenarioError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(v.err(key, format!("{x}"), "a finite angle (degrees)"))
    }
}

/// The walls of `[[arcs]]`, appended to `walls` (with their keys in `wall_keys`); fills the
/// defaults in `res`.
pub(crate) fn arcs(
    v: &V<'_>,
    raw: &[ArcFile],
    res: &mut ScenarioFile,
    walls: &mut Vec<Wall>,
    wall_keys: &mut Vec<String>,
) -> Result<(), ScenarioError> {
    for (i, a) in raw.iter().enumerate() {
        let key = |k: &str| format!("arcs[{i}].{k}");
        let centre = v.pair(&key("centre"), a.centre)?;
        let radius = v.positive(&key("radius"), a.radius, "m")?;
        let start = angle(v, &key("start"), a.start.unwrap_or(0.0))?;
        let end = angle(v, &key("end"), a.end.unwrap_or(start + 360.0))?;
        let span = end - start;
        if !(span > 0.0 && span <= 360.0 * (1.0 + 1e-12)) {
            return Err(v.err(
                &key("end"),
                format!("end = {end}° is not within (start, start + 360°] for start = {start}°"),
                "start < end ≤ start + 360 (degrees, counter-clockwise; end − start = 360 is a \
                 whole circle)",
            ));
        }
        let material = v.material(&key("material"), &a.material)?;
        let motion = match (&a.velocity, &a.motion) {
            (Some(_), Some(_)) => {
                return Err(v.err(
                    &key("motion"),
                    "both `velocity` and `motion` are given".into(),
                    "one of them",
                ))
            }
            (Some(vel), None) => {
                let u = v.pair(&key("velocity"), *vel)?;
                if u == Vec2::ZERO {
                    WallMotion::Fixed
                } else {
                    WallMotion::Constant(u)
                }
            }
            (None, None) => WallMotion::Fixed,
            (None, Some(m)) => {
                if m.servo.is_some() {
                    return Err(v.err(
                        &key("motion.servo"),
                        "an arc cannot be servo-controlled".into(),
                        "a translation (constant, piecewise or periodic) and/or a rotation; \
                         servos are for straight [[walls]]",
                    ));
                }
                let (p, q) = (centre, centre + Vec2::X * radius);
                motion::motion(v, &key("motion"), m, p, q, &mut None)?
            }
        };
        let side = a.side.unwrap_or(ArcSideFile::Inside);
        let arc = Arc {
            centre,
            radius,
            start: start.to_radians(),
            span: if span >= 360.0 {
                TAU
            } else {
                span.to_radians()
            },
            side: match side {
                ArcSideFile::Inside => ArcSide::Inside,
                ArcSideFile::Outside => ArcSide::Outside,
            },
        };
        let name = a.name.clone().unwrap_or_else(|| format!("arc{i}"));
        let r = &mut res.arcs[i];
        r.name = Some(name.clone());
        r.start = Some(start);
        r.end = Some(end);
        r.side = Some(side);
        walls.push(Wall::arc(&name, arc, material, motion));
        wall_keys.push(format!("arcs[{i}]"));
    }
    Ok(())
}

/// The walls of `[[drums]]`, appended to `walls`; returns the drums for the disc checks.
pub(crate) fn drums(
    v: &V<'_>,
    raw: &[DrumFile],
    res: &mut ScenarioFile,
    walls: &mut Vec<Wall>,
    wall_keys: &mut Vec<String>,
) -> Result<Vec<Drum>, ScenarioError> {
    let mut out = Vec::new();
    for (i, d) in raw.iter().enumerate() {
        let key = |k: &str| format!("drums[{i}].{k}");
        let centre = v.pair(&key("centre"), d.centre)?;
        let radius = v.positive(&key("radius"), d.radius, "m")?;
        let omega = d.omega.unwrap_or(0.0);
        if !omega.is_finite() {
            return Err(v.err(
                &key("omega"),
                format!("{omega} rad/s"),
                "a finite angular velocity (rad/s), counter-clockwise positive",
            ));
        }
        let material = v.material(&key("material"), &d.material)?;
        let roughness = d.roughness.unwrap_or(RoughnessFile::Smooth);
        let lining = match roughness {
            RoughnessFile::Smooth => {
                for (k, given) in [
                    ("lining_radius", d.lining_radius.is_some()),
                    ("lining_material", d.lining_material.is_some()),
                ] {
                    if given {
                        return Err(v.err(
                            &key(k),
                            format!("`{k}` is given for a smooth drum"),
                            "`roughness = \"discs\"` with it, or no lining keys",
                        ));
                    }
                }
                None
            }
            RoughnessFile::Discs => {
                let Some(r) = d.lining_radius else {
                    return Err(v.err(
                        &key("roughness"),
                        "`roughness = \"discs\"` without `lining_radius`".into(),
                        "`lining_radius` (m), the radius of the lining discs",
                    ));
                };
                let r = v.positive(&key("lining_radius"), r, "m")?;
                if r > 0.25 * radius {
                    return Err(v.err(
                        &key("lining_radius"),
                        format!("{r} m is more than a quarter of the drum's radius {radius} m"),
                        "0 < lining_radius ≤ radius / 4 (m)",
                    ));
                }
                let m = match &d.lining_material {
                    Some(name) => v.material(&key("lining_material"), name)?,
                    None => material,
                };
                Some((r, m))
            }
        };
        let name = d.name.clone().unwrap_or_else(|| {
            if i == 0 {
                "drum".into()
            } else {
                format!("drum{i}")
            }
        });
        let r = &mut res.drums[i];
        r.name = Some(name.clone());
        r.omega = Some(omega);
        r.roughness = Some(roughness);
        if lining.is_some() && r.lining_material.is_none() {
            r.lining_material = Some(d.material.clone());
        }
        let arc = Arc {
            centre,
            radius,
            start: 0.0,
            span: TAU,
            side: ArcSide::Inside,
        };
        let motion = if omega == 0.0 {
            WallMotion::Fixed
        } else {
            WallMotion::Rotation {
                centre,
                omega,
                translation: Box::new(WallMotion::Fixed),
            }
        };
        out.push(Drum {
            wall: walls.len(),
            key: format!("drums[{i}]"),
            centre,
            radius,
            lining,
        });
        walls.push(Wall::arc(&name, arc, material, motion));
        wall_keys.push(format!("drums[{i}]"));
    }
    Ok(out)
}
