//! Contact geometry: overlap and normal of disc–disc (P2, P3), disc–segment and disc–arc
//! contacts. A wall of any shape enters the contact law through its closest point to the disc's
//! centre; everything after that (normal, overlap, law, forces) is shared.

use crate::math::Vec2;

/// Closest point to `x` on the segment `p`→`q` (m). A degenerate segment returns `p`.
#[inline(always)]
pub fn closest_point_on_segment(x: Vec2, p: Vec2, q: Vec2) -> Vec2 {
    let pq = q - p;
    let len2 = pq.length_squared();
    if len2 == 0.0 {
        return p;
    }
    let s = ((x - p).dot(pq) / len2).clamp(0.0, 1.0);
    p + pq * s
}

/// Squared distance from `x` to the segment `p`→`q` (m²).
#[inline(always)]
pub fn distance_squared_to_segment(x: Vec2, p: Vec2, q: Vec2) -> f64 {
    (closest_point_on_segment(x, p, q) - x).length_squared()
}

/// A circular arc wall as it stands at one instant: the circle, the arc's angular extent
/// (the directions û from the centre with û·m ≥ cos(φ/2), m the unit bisector, φ the span) and
/// its end points, and the side the discs touch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArcGeometry {
    /// Centre C (m).
    pub centre: Vec2,
    /// Radius R (m), > 0.
    pub radius: f64,
    /// Unit bisector m of the arc: the direction from C to the arc's middle.
    pub mid: Vec2,
    /// cos(φ/2) for the span φ (rad); below −1 for a whole circle, so that every direction
    /// lies on the arc.
    pub cos_half: f64,
    /// Start point C + R û(θ₀) (m).
    pub p: Vec2,
    /// End point C + R û(θ₀ + φ) (m); equal to `p` for a whole circle.
    pub q: Vec2,
    /// Whether the discs touch it from inside the circle (else from outside).
    pub inside: bool,
}

impl ArcGeometry {
    /// Whether the direction from the centre to `x` lies within the arc's span (every `x` for a
    /// whole circle; the centre itself counts as within).
    #[inline(always)]
    pub fn within(&self, x: Vec2) -> bool {
        let r = x - self.centre;
        r.dot(self.mid) >= self.cos_half * r.length()
    }

    /// Closest point of the arc to `x` (m): on the circle, C + R (x − C)/|x − C|, when the
    /// direction of `x` lies within the span, else the nearer end point. For `x` at the centre
    /// (every point equally near) the arc's middle C + R m.
    #[inline(always)]
    pub fn closest_point(&self, x: Vec2) -> Vec2 {
        let r = x - self.centre;
        let l = r.length();
        if r.dot(self.mid) >= self.cos_half * l {
            if l == 0.0 {
                return self.centre + self.mid * self.radius;
            }
            return self.centre + r * (self.radius / l);
        }
        if (self.p - x).length_squared() <= (self.q - x).length_squared() {
            self.p
        } else {
            self.q
        }
    }

    /// The side of the circle `x` is on: +1 the touched side (inside for an inside arc), −1 the
    /// other, 0 on the circle.
    #[inline(always)]
    pub fn side(&self, x: Vec2) -> i8 {
        let c = (x - self.centre).length_squared() - self.radius * self.radius;
        let out = (c > 0.0) as i8 - (c < 0.0) as i8;
        if self.inside {
            -out
        } else {
            out
        }
    }

    /// Whether `x` lies in the annulus R − `reach` ≤ |x − C| ≤ R + `reach` (m): the cheap test
    /// that every point within `reach` of the arc passes.
    #[inline(always)]
    pub fn near_circle(&self, x: Vec2, reach: f64) -> bool {
        let l = (x - self.centre).length();
        (l - self.radius).abs() <= reach
    }
}

/// The tangent t = (e_y, −e_x) of a normal e (P4).
#[inline(always)]
pub fn tangent(e: Vec2) -> Vec2 {
    Vec2::new(e.y, -e.x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_interior_and_end_points() {
        let p = Vec2::new(0.0, 0.0);
        let q = Vec2::new(2.0, 0.0);
        assert_eq!(
            closest_point_on_segment(Vec2::new(1.0, 3.0), p, q),
            Vec2::new(1.0, 0.0)
        );
        assert_eq!(closest_point_on_segment(Vec2::new(-1.0, 1.0), p, q), p);
        assert_eq!(closest_point_on_segment(Vec2::new(5.0, -1.0), p, q), q);
        assert_eq!(distance_squared_to_segment(Vec2::new(3.0, 1.0), p, q), 2.0);
    }

    fn arc(start: f64, span: f64, inside: bool) -> ArcGeometry {
        let (c, r) = (Vec2::new(1.0, 2.0), 0.5);
        let at = |a: f64| c + r * Vec2::new(a.cos(), a.sin());
        let half = 0.5 * span;
        ArcGeometry {
            centre: c,
            radius: r,
            mid: Vec2::new((start + half).cos(), (start + half).sin()),
            cos_half: if span >= std::f64::consts::TAU {
                -2.0
            } else {
                half.cos()
            },
            p: at(start),
            q: if span >= std::f64::consts::TAU {
                at(start)
            } else {
                at(start + span)
            },
            inside,
        }
    }

    #[test]
    fn arc_closest_point_on_the_circle_within_the_span() {
        // The upper half circle, from 0 to π.
        let a = arc(0.0, std::f64::consts::PI, true);
        let c = a.centre;
        // From inside and from outside, at 60°: the point of the circle on the same ray.
        for l in [0.1, 0.45, 0.7, 3.0] {
            let x = c + l * Vec2::new(60f64.to_radians().cos(), 60f64.to_radians().sin());
            let want = c + 0.5 * Vec2::new(60f64.to_radians().cos(), 60f64.to_radians().sin());
            assert!((a.closest_point(x) - want).length() < 1e-15, "l = {l}");
            assert!(a.within(x));
        }
        // Straight above the centre: the top of the circle, at distance |l − R|.
        let x = c + Vec2::new(0.0, 0.3);
        assert!((a.closest_point(x) - (c + Vec2::new(0.0, 0.5))).length() < 1e-15);
        assert!(((a.closest_point(x) - x).length() - 0.2).abs() < 1e-15);
        // Sides: inside is the touched side of an inside arc, outside the other.
        assert_eq!(a.side(c + Vec2::new(0.0, 0.3)), 1);
        assert_eq!(a.side(c + Vec2::new(0.0, 0.7)), -1);
        let b = arc(0.0, std::f64::consts::PI, false);
        assert_eq!(b.side(c + Vec2::new(0.0, 0.3)), -1);
        assert_eq!(b.side(c + Vec2::new(0.0, 0.7)), 1);
        // The centre: the arc's middle.
        assert!((a.closest_point(c) - (c + Vec2::new(0.0, 0.5))).length() < 1e-15);
    }

    #[test]
    fn arc_closest_point_beyond_the_span_is_the_nearer_end_point() {
        let a = arc(0.0, std::f64::consts::PI, true);
        let c = a.centre;
        // Below the centre, right of it: the start point (R, 0) is nearer than (−R, 0).
        let x = c + Vec2::new(0.2, -0.3);
        assert!(!a.within(x));
        assert_eq!(a.closest_point(x), a.p);
        let x = c + Vec2::new(-0.2, -0.3);
        assert_eq!(a.closest_point(x), a.q);
        // A quarter arc from 90° to 180°: a point at 45° is nearer its start (0, R).
        let q = arc(
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::FRAC_PI_2,
            false,
        );
        let x = c + Vec2::new(0.6, 0.6);
        assert!(!q.within(x));
        assert!((q.closest_point(x) - (c + Vec2::new(0.0, 0.5))).length() < 1e-15);
        // Just beyond an end, the end point: continuous with the circle's point inside.
        let e = 1e-9;
        let near_end = c + 0.8
            * Vec2::new(
                (std::f64::consts::PI + e).cos(),
                (std::f64::consts::PI + e).sin(),
            );
        assert!((a.closest_point(near_end) - a.q).length() < 1e-8);
    }

    #[test]
    fn whole_circle_every_direction_is_on_the_arc() {
        let a = arc(0.3, std::f64::consts::TAU, true);
        let c = a.centre;
        assert!((a.p - a.q).length() < 1e-15);
        for k in 0..16 {
            let ang = k as f64 * std::f64::consts::TAU / 16.0;
            let u = Vec2::new(ang.cos(), ang.sin());
            let x = c + 0.3 * u;
            assert!(a.within(x));
            assert!((a.closest_point(x) - (c + 0.5 * u)).length() < 1e-15, "{k}");
        }
        assert!(a.near_circle(c + Vec2::new(0.46, 0.0), 0.05));
        assert!(a.near_circle(c + Vec2::new(0.0, -0.54), 0.05));
        assert!(!a.near_circle(c + Vec2::new(0.44, 0.0), 0.05));
        assert!(!a.near_circle(c + Vec2::new(0.56, 0.0), 0.05));
    }

    #[test]
    fn tangent_is_normal_rotated_clockwise() {
        let e = Vec2::new(1.0, 0.0);
        assert_eq!(tangent(e), Vec2::new(0.0, -1.0));
        // e × t = −1 (the sign the torque formula of the spec relies on).
        let t = tangent(Vec2::new(0.6, 0.8));
        assert!((0.6 * t.y - 0.8 * t.x + 1.0).abs() < 1e-15);
    }
}
