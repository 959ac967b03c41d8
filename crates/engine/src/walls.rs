//! Straight walls: segments P→Q with a material and a prescribed rigid translation (spec §2,
//! §3 "Decision — walls").
//!
//! A wall's end points at time t are P₀ + d(t), Q₀ + d(t), where d is the displacement of its
//! motion. The contact law uses the wall's velocity at the half step t − Δt/2, the same instant
//! as the discs' velocities. The engine sums the force each wall receives from the discs.

use crate::math::Vec2;

/// A prescribed rigid translation of a wall.
#[derive(Debug, Clone, PartialEq)]
pub enum WallMotion {
    /// The wall does not move.
    Fixed,
    /// Constant velocity (m/s) from t = 0.
    Constant(Vec2),
    /// Piecewise-constant velocity: `(t_start (s), velocity (m/s))`, sorted by t_start; the wall
    /// is at rest before the first t_start.
    Piecewise(Vec<(f64, Vec2)>),
    /// Harmonic oscillation d(t) = A (sin(2πft + φ) − sin φ).
    Periodic {
        /// Amplitude A (m).
        amplitude: Vec2,
        /// Frequency f (Hz).
        frequency: f64,
        /// Phase φ (rad).
        phase: f64,
    },
}

impl WallMotion {
    /// Displacement d(t) from the initial position (m).
    pub fn displacement(&self, t: f64) -> Vec2 {
        match self {
            WallMotion::Fixed => Vec2::ZERO,
            WallMotion::Constant(v) => *v * t,
            WallMotion::Piecewise(segments) => {
                let mut d = Vec2::ZERO;
                for (k, &(t0, v)) in segments.iter().enumerate() {
                    if t <= t0 {
                        break;
                    }
                    let t1 = segments.get(k + 1).map_or(f64::INFINITY, |s| s.0);
                    d += v * (t.min(t1) - t0);
                }
                d
            }
            WallMotion::Periodic {
                amplitude,
                frequency,
                phase,
            } => {
                let w = std::f64::consts::TAU * frequency;
                *amplitude * ((w * t + phase).sin() - phase.sin())
            }
        }
    }

    /// Velocity d'(t) (m/s).
    pub fn velocity(&self, t: f64) -> Vec2 {
        match self {
            WallMotion::Fixed => Vec2::ZERO,
            WallMotion::Constant(v) => *v,
            WallMotion::Piecewise(segments) => segments
                .iter()
                .rev()
                .find(|s| t > s.0)
                .map_or(Vec2::ZERO, |s| s.1),
            WallMotion::Periodic {
                amplitude,
                frequency,
                phase,
            } => {
                let w = std::f64::consts::TAU * frequency;
                *amplitude * (w * (w * t + phase).cos())
            }
        }
    }

    /// Whether the wall ever moves.
    pub fn is_fixed(&self) -> bool {
        matches!(self, WallMotion::Fixed)
    }
}

/// A wall as given by the user.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// Name, for outputs (the force on each named wall is reported).
    pub name: String,
    /// Initial start point P₀ (m).
    pub p: Vec2,
    /// Initial end point Q₀ (m).
    pub q: Vec2,
    /// Material index.
    pub material: usize,
    /// Prescribed motion.
    pub motion: WallMotion,
}

impl Wall {
    /// A fixed wall from `p` to `q`.
    pub fn fixed(name: &str, p: Vec2, q: Vec2, material: usize) -> Self {
        Self {
            name: name.into(),
            p,
            q,
            material,
            motion: WallMotion::Fixed,
        }
    }
}

/// The walls and their state at the current step.
#[derive(Debug, Clone, Default)]
pub struct Walls {
    /// The walls as given.
    pub walls: Vec<Wall>,
    /// Current start points (m).
    pub p: Vec<Vec2>,
    /// Current end points (m).
    pub q: Vec<Vec2>,
    /// Velocity at the half step (m/s).
    pub velocity: Vec<Vec2>,
    /// Force the discs exert on each wall during the last step (N).
    pub force: Vec<Vec2>,
    /// Material index of each wall.
    pub material: Vec<u16>,
}

impl Walls {
    /// Number of walls.
    pub fn len(&self) -> usize {
        self.walls.len()
    }

    /// Whether there are no walls.
    pub fn is_empty(&self) -> bool {
        self.walls.is_empty()
    }

    pub(crate) fn push(&mut self, wall: Wall) {
        self.p.push(wall.p);
        self.q.push(wall.q);
        self.velocity.push(Vec2::ZERO);
        self.force.push(Vec2::ZERO);
        self.material.push(wall.material as u16);
        self.walls.push(wall);
    }

    /// Places every wall at time `t` with the velocity of the half step before it.
    pub(crate) fn move_to(&mut self, t: f64, dt: f64) {
        for (k, w) in self.walls.iter().enumerate() {
            let d = w.motion.displacement(t);
            self.p[k] = w.p + d;
            self.q[k] = w.q + d;
            self.velocity[k] = w.motion.velocity(t - 0.5 * dt);
        }
    }

    /// Whether any wall moves.
    pub fn any_moving(&self) -> bool {
        self.walls.iter().any(|w| !w.motion.is_fixed())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piecewise_motion_integrates_velocity() {
        let m = WallMotion::Piecewise(vec![
            (1.0, Vec2::new(2.0, 0.0)),
            (2.0, Vec2::new(0.0, -1.0)),
        ]);
        assert_eq!(m.displacement(0.5), Vec2::ZERO);
        assert_eq!(m.displacement(1.5), Vec2::new(1.0, 0.0));
        assert_eq!(m.displacement(3.0), Vec2::new(2.0, -1.0));
        assert_eq!(m.velocity(1.5), Vec2::new(2.0, 0.0));
        assert_eq!(m.velocity(0.5), Vec2::ZERO);
    }

    #[test]
    fn periodic_velocity_is_derivative() {
        let m = WallMotion::Periodic {
            amplitude: Vec2::new(0.01, 0.0),
            frequency: 3.0,
            phase: 0.3,
        };
        let h = 1e-6;
        let t = 0.17;
        let fd = (m.displacement(t + h) - m.displacement(t - h)) / (2.0 * h);
        assert!((fd - m.velocity(t)).length() < 1e-6);
        assert_eq!(m.displacement(0.0), Vec2::ZERO);
    }
}
