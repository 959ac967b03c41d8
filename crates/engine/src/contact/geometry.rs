//! Contact geometry: overlap and normal of disc–disc (P2, P3) and disc–segment contacts.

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

    #[test]
    fn tangent_is_normal_rotated_clockwise() {
        let e = Vec2::new(1.0, 0.0);
        assert_eq!(tangent(e), Vec2::new(0.0, -1.0));
        // e × t = −1 (the sign the torque formula of the spec relies on).
        let t = tangent(Vec2::new(0.6, 0.8));
        assert!((0.6 * t.y - 0.8 * t.x + 1.0).abs() < 1e-15);
    }
}
