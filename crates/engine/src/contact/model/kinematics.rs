//! Contact kinematics, computed once per contact for every model: overlap, normal, contact
//! point and relative velocities (P2–P7), for a disc–disc pair (with an optional image shift
//! of the second disc, for pairs across a periodic seam) and for a disc–wall contact.

use crate::contact::geometry::tangent;
use crate::math::Vec2;

/// The kinematics of one contact, body a first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Overlap δ = R_a + R_b − |d| (m); negative is a gap (adhesive models act across it).
    pub overlap: f64,
    /// Unit normal e from a towards b (P3).
    pub e: Vec2,
    /// Tangent t = (e_y, −e_x) (P4).
    pub t: Vec2,
    /// Contact point on a's surface along e (m).
    pub point: Vec2,
    /// Normal relative velocity (v_a − v_b)·e (m/s), approaching positive (P6).
    pub v_n: f64,
    /// Tangential relative velocity at the contact (v_a − v_b)·t − (ω_a R_a + ω_b R_b) (m/s)
    /// (P7).
    pub v_s: f64,
    /// Relative rotation rate ω_a − ω_b (rad/s), the rolling variable.
    pub w_rel: f64,
}

/// A disc as kinematics reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscMotion {
    /// Centre (m).
    pub x: Vec2,
    /// Velocity (m/s).
    pub v: Vec2,
    /// ω R, the surface speed of its spin (m/s).
    pub w_r: f64,
    /// Radius R (m).
    pub r: f64,
}

/// Disc–disc kinematics of a and b, b shifted by the image offset `shift` (m) moving at
/// `shift_v` (m/s) (both zero inside the domain). `None` when the centres are at least
/// R_a + R_b + `reach` apart (`reach` ≥ 0, m: the range of an adhesive force) or coincide.
#[inline(always)]
pub fn disc_disc(
    a: &DiscMotion,
    b: &DiscMotion,
    shift: Vec2,
    shift_v: Vec2,
    reach: f64,
) -> Option<Kinematics> {
    let d = (b.x + shift) - a.x;
    let dist2 = d.length_squared();
    let touch = a.r + b.r;
    let range = touch + reach;
    if dist2 >= range * range || dist2 == 0.0 {
        return None;
    }
    // |d| and 1/|d| = |d|/|d|² as the fast sweep computes them (the same bits).
    let dist = dist2.sqrt();
    let e = d * (dist * (1.0 / dist2));
    let t = tangent(e);
    let dv = a.v - (b.v + shift_v);
    Some(Kinematics {
        overlap: touch - dist,
        e,
        t,
        point: a.x + e * a.r,
        v_n: dv.dot(e),
        v_s: dv.dot(t) - (a.w_r + b.w_r),
        w_rel: a.w_r / a.r - b.w_r / b.r,
    })
}

/// Disc–wall kinematics of disc a against a wall whose closest point to the disc's centre is
/// `at` (m; of a segment, [`closest_point_on_segment`], or of an arc,
/// [`crate::contact::geometry::ArcGeometry::closest_point`]), the wall moving there at `v_wall`
/// (m/s), a body of infinite radius that does not spin. `None` when the disc's centre is at
/// least R + `reach` from the wall or on it.
#[inline(always)]
pub fn disc_wall(a: &DiscMotion, at: Vec2, v_wall: Vec2, reach: f64) -> Option<Kinematics> {
    let d = at - a.x;
    let dist2 = d.length_squared();
    let range = a.r + reach;
    if dist2 >= range * range || dist2 == 0.0 {
        return None;
    }
    let dist = dist2.sqrt();
    let e = d / dist;
    let t = tangent(e);
    let dv = a.v - v_wall;
    Some(Kinematics {
        overlap: a.r - dist,
        e,
        t,
        point: a.x + e * a.r,
        v_n: dv.dot(e),
        v_s: dv.dot(t) - a.w_r,
        w_rel: a.w_r / a.r,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::geometry::closest_point_on_segment;

    #[test]
    fn pair_and_wall_agree_with_p2_to_p7() {
        let a = DiscMotion {
            x: Vec2::ZERO,
            v: Vec2::new(1.0, 0.5),
            w_r: 0.02,
            r: 0.01,
        };
        let b = DiscMotion {
            x: Vec2::new(0.019, 0.0),
            v: Vec2::new(-1.0, 0.0),
            w_r: 0.03,
            r: 0.01,
        };
        let k = disc_disc(&a, &b, Vec2::ZERO, Vec2::ZERO, 0.0).unwrap();
        assert!((k.overlap - 0.001).abs() < 1e-15);
        assert!((k.e - Vec2::new(1.0, 0.0)).length() < 1e-15);
        assert!((k.v_n - 2.0).abs() < 1e-15);
        // t = (0, −1): (v_a − v_b)·t = −0.5, minus (2 + 3)·0.01.
        assert!((k.v_s - (-0.5 - 0.05)).abs() < 1e-15);
        assert!((k.w_rel + 1.0).abs() < 1e-12);
        // The same pair through an image shift of one period.
        let far = DiscMotion {
            x: b.x - Vec2::new(1.0, 0.0),
            ..b
        };
        let s = disc_disc(&a, &far, Vec2::new(1.0, 0.0), Vec2::ZERO, 0.0).unwrap();
        assert!((s.overlap - k.overlap).abs() < 1e-12);
        assert!(disc_disc(&a, &b, Vec2::ZERO, Vec2::ZERO, 0.0).is_some());
        let apart = DiscMotion {
            x: Vec2::new(0.0205, 0.0),
            ..b
        };
        assert!(disc_disc(&a, &apart, Vec2::ZERO, Vec2::ZERO, 0.0).is_none());
        assert!(disc_disc(&a, &apart, Vec2::ZERO, Vec2::ZERO, 0.001).is_some());
        // A floor below a: e = (0, −1), t = (−1, 0).
        let at = closest_point_on_segment(a.x, Vec2::new(-1.0, -0.009), Vec2::new(1.0, -0.009));
        let w = disc_wall(&a, at, Vec2::ZERO, 0.0).unwrap();
        assert!((w.overlap - 0.001).abs() < 1e-15);
        assert_eq!(w.e, Vec2::new(0.0, -1.0));
        assert!((w.v_s - (-1.0 - 0.02)).abs() < 1e-15);
    }
}
