//! Straight walls: segments P→Q with a material and a prescribed rigid motion (spec §2,
//! §3 "Decision — walls").
//!
//! A translating wall's end points at time t are P₀ + d(t), Q₀ + d(t), where d is the
//! displacement of its motion. A rotating wall ([`WallMotion::Rotation`]) turns rigidly at ω
//! about a centre that itself translates by d(t): X(t) = C₀ + d(t) + R(ωt)(X₀ − C₀). A servo
//! wall ([`WallMotion::Servo`]) moves along a direction so as to hold a pressure, from the force
//! of the step before. The contact law uses the wall's velocity at the half step t − Δt/2, the
//! same instant as the discs' velocities; at a contact point x the wall's velocity is
//! v + ω × (x − C(t)). The engine sums the force each wall receives from the discs.
//!
//! A wall is a segment or a circular arc ([`WallShape`]); an arc moves rigidly as a segment
//! does (its centre and end points carried by the motion, its span turned by ωt). The contact
//! law sees a wall only through its closest point to a disc's centre.

use crate::contact::geometry::ArcGeometry;
use crate::math::Vec2;
use std::f64::consts::TAU;

/// Which side of a circular arc the discs touch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArcSide {
    /// From inside the circle (a drum, a curved hopper's floor).
    Inside,
    /// From outside the circle (a cylinder in the flow).
    Outside,
}

/// A circular arc at t = 0: the points C + R (cos θ, sin θ) for θ from `start` to
/// `start + span`, counter-clockwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    /// Centre C₀ (m).
    pub centre: Vec2,
    /// Radius R (m), > 0.
    pub radius: f64,
    /// Start angle θ₀ (rad), counter-clockwise from +x.
    pub start: f64,
    /// Angular extent φ (rad), 0 < φ ≤ 2π; 2π is a whole circle.
    pub span: f64,
    /// The side the discs touch.
    pub side: ArcSide,
}

impl Arc {
    /// Whether the arc is a whole circle (φ ≥ 2π).
    pub fn is_full(&self) -> bool {
        self.span >= TAU
    }

    /// The point of the circle at angle `a` (rad) about the centre `c` (m).
    fn at(&self, c: Vec2, a: f64) -> Vec2 {
        let (sin, cos) = a.sin_cos();
        c + self.radius * Vec2::new(cos, sin)
    }

    /// Start point at t = 0 (m).
    pub fn start_point(&self) -> Vec2 {
        self.at(self.centre, self.start)
    }

    /// End point at t = 0 (m): the start point for a whole circle.
    pub fn end_point(&self) -> Vec2 {
        if self.is_full() {
            self.start_point()
        } else {
            self.at(self.centre, self.start + self.span)
        }
    }

    /// The arc's geometry once its centre is at `c` (m) and it has turned by `turn` (rad).
    pub fn geometry(&self, c: Vec2, turn: f64, p: Vec2, q: Vec2) -> ArcGeometry {
        let half = 0.5 * self.span.min(TAU);
        let m = self.start + half + turn;
        ArcGeometry {
            centre: c,
            radius: self.radius,
            mid: Vec2::new(m.cos(), m.sin()),
            cos_half: if self.is_full() { -2.0 } else { half.cos() },
            p,
            q,
            inside: self.side == ArcSide::Inside,
        }
    }

    /// `n` + 1 points along the arc (n ≥ 1 chords) once its centre is at `c` (m) and it has
    /// turned by `turn` (rad): for drawing and VTK.
    pub fn polyline(&self, c: Vec2, turn: f64, n: usize) -> Vec<Vec2> {
        let n = n.max(1);
        let span = self.span.min(TAU);
        (0..=n)
            .map(|k| self.at(c, self.start + turn + span * k as f64 / n as f64))
            .collect()
    }
}

/// The shape of a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallShape {
    /// The straight segment from the wall's `p` to its `q`.
    Segment,
    /// A circular arc (the wall's `p` and `q` are its end points).
    Arc(Arc),
}

/// A prescribed rigid motion of a wall.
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
    /// Rigid rotation at a constant angular velocity about a centre, the centre carried by a
    /// translation: X(t) = C₀ + d(t) + R(ωt)(X₀ − C₀).
    Rotation {
        /// Centre of rotation C₀ at t = 0 (m).
        centre: Vec2,
        /// Angular velocity ω (rad/s), counter-clockwise positive.
        omega: f64,
        /// Translation of the centre (any motion but a rotation or a servo).
        translation: Box<WallMotion>,
    },
    /// Pressure-controlled motion along a direction (see [`Servo`]).
    Servo(Servo),
}

/// A servo-controlled wall: it advances along `direction` (into the bed) at the speed
///
/// v = clamp(g (P − p), −v_max, v_max),   p = −F·u / L,
///
/// where F is the force the discs exerted on the wall in the step before (N), u the unit
/// `direction`, L the wall's length across u (m) and p the pressure it measures (N/m); and
/// besides at the constant `tangential` velocity. Explicit in time: the speed of the half step
/// t_N + Δt/2 follows from the force computed at t_N.
///
/// Stability. While the discs under the wall hold still (the stiffest response a bed can
/// give), n_c touching discs with contact stiffness k_n and dashpot c_n = β k_n make the wall
/// force f_n = K x_n + C v_n (K = n_c k_n, C = n_c c_n; x_n the wall's advance, v_n the speed
/// of the step before). With v_{n+1} = −(g/L) e_n for the force error e_n, the error obeys
/// e_{n+1} = (1 − a − b) e_n + b e_{n−1}, a = g K Δt / L, b = g C / L, which is stable (Jury's
/// conditions) for a + 2b < 2 and b < 1, and does not ring for a + 2b ≤ 1. At most
/// L / (2 r_min) discs fit side by side along the wall, hence the limit
///
/// g ≤ g_max = 2 r_min / (k_n (Δt + 2β))   ([`Servo::max_gain`]),
///
/// with k_n and β the stiffest and most damped disc–wall contact, at which a + 2b ≤ 1 against
/// any bed; a bed that yields (discs that move, a deeper packing in series) responds more
/// softly and is more stable still. The dashpot term matters: at Δt = 0.1 Δt_critical and
/// ζ = 0.3, 2β = 6 Δt. Smaller gains are stable but slower: the error decays as exp(−t / τ)
/// with τ ≈ L / (g K_bed), K_bed the stiffness of the whole bed as the wall sees it (N/m).
#[derive(Debug, Clone, PartialEq)]
pub struct Servo {
    /// Target pressure P, force per unit length (N/m), > 0.
    pub pressure: f64,
    /// Unit vector u: the direction in which the wall advances into the bed.
    pub direction: Vec2,
    /// Gain g (m²/(N·s)): wall speed per unit pressure error.
    pub gain: f64,
    /// Largest servo speed v_max (m/s).
    pub max_speed: f64,
    /// Constant velocity added to the servo's (m/s), normally along the wall (plane shear).
    pub tangential: Vec2,
    /// State: displacement along u since t = 0 (m).
    pub displacement: f64,
    /// State: servo speed of the last half step (m/s).
    pub speed: f64,
}

impl Servo {
    /// The largest gain of the documented stable range, g_max = 2 r_min / (k_n (Δt + 2β))
    /// (m²/(N·s)), for the smallest disc radius r_min (m), the stiffest disc–wall normal
    /// stiffness k_n (N/m), the largest damping time β = c_n / k_n of a disc–wall contact (s)
    /// and the time step Δt (s). See [`Servo`].
    pub fn max_gain(k_n: f64, beta: f64, r_min: f64, dt: f64) -> f64 {
        2.0 * r_min / (k_n * (dt + 2.0 * beta))
    }

    /// The wall's length across `direction` for end points `p`, `q` (m).
    pub fn length(&self, p: Vec2, q: Vec2) -> f64 {
        (q - p).perp_dot(self.direction).abs()
    }

    /// The pressure (N/m) that force `f` (N, on the wall) exerts on a wall from `p` to `q`.
    pub fn pressure_of(&self, f: Vec2, p: Vec2, q: Vec2) -> f64 {
        -f.dot(self.direction) / self.length(p, q)
    }
}

impl WallMotion {
    /// Displacement d(t) from the initial position (m): of the centre for a rotation; for a
    /// servo, its current state (whatever `t`) plus the tangential part at `t`.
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
            WallMotion::Rotation { translation, .. } => translation.displacement(t),
            WallMotion::Servo(s) => s.direction * s.displacement + s.tangential * t,
        }
    }

    /// Velocity d'(t) (m/s): of the centre for a rotation; for a servo, the speed of its last
    /// half step along its direction plus the tangential velocity.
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
            WallMotion::Rotation { translation, .. } => translation.velocity(t),
            WallMotion::Servo(s) => s.direction * s.speed + s.tangential,
        }
    }

    /// Angular velocity (rad/s) and centre at time `t` (m); (0, 0) for a translation.
    pub fn spin(&self, t: f64) -> (f64, Vec2) {
        match self {
            WallMotion::Rotation {
                centre,
                omega,
                translation,
            } => (*omega, *centre + translation.displacement(t)),
            _ => (0.0, Vec2::ZERO),
        }
    }

    /// The wall's end points at time `t` for initial end points `p`, `q` (m).
    pub fn end_points(&self, p: Vec2, q: Vec2, t: f64) -> (Vec2, Vec2) {
        match self {
            WallMotion::Rotation {
                centre,
                omega,
                translation,
            } => {
                let c = *centre + translation.displacement(t);
                let (sin, cos) = (omega * t).sin_cos();
                let turn = |x: Vec2| {
                    let r = x - *centre;
                    c + Vec2::new(cos * r.x - sin * r.y, sin * r.x + cos * r.y)
                };
                (turn(p), turn(q))
            }
            _ => {
                let d = self.displacement(t);
                (p + d, q + d)
            }
        }
    }

    /// The angle the wall has turned by at time `t` (rad): ωt for a rotation, else 0.
    pub fn turn(&self, t: f64) -> f64 {
        match self {
            WallMotion::Rotation { omega, .. } => omega * t,
            _ => 0.0,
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
    /// Segment or arc.
    pub shape: WallShape,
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
            shape: WallShape::Segment,
        }
    }

    /// A circular-arc wall with a motion (its `p`, `q` the arc's end points at t = 0).
    pub fn arc(name: &str, arc: Arc, material: usize, motion: WallMotion) -> Self {
        Self {
            name: name.into(),
            p: arc.start_point(),
            q: arc.end_point(),
            material,
            motion,
            shape: WallShape::Arc(arc),
        }
    }

    /// The arc, if the wall is one.
    pub fn as_arc(&self) -> Option<&Arc> {
        match &self.shape {
            WallShape::Arc(a) => Some(a),
            WallShape::Segment => None,
        }
    }

    /// The wall as a polyline at time `t` (m): its two end points for a segment, `n` chords for
    /// an arc. For outputs.
    pub fn polyline(&self, t: f64, n: usize) -> Vec<Vec2> {
        match &self.shape {
            WallShape::Segment => {
                let (p, q) = self.motion.end_points(self.p, self.q, t);
                vec![p, q]
            }
            WallShape::Arc(a) => {
                let c = self.motion.end_points(a.centre, a.centre, t).0;
                a.polyline(c, self.motion.turn(t), n)
            }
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
    /// Velocity at the half step (m/s): of the centre of rotation for a rotating wall.
    pub velocity: Vec<Vec2>,
    /// Angular velocity (rad/s); 0 for a translating wall.
    pub omega: Vec<f64>,
    /// Current centre of rotation (m); unused when `omega` is 0.
    pub centre: Vec<Vec2>,
    /// Force the discs exert on each wall during the last step (N).
    pub force: Vec<Vec2>,
    /// Material index of each wall.
    pub material: Vec<u16>,
    /// The current geometry of each arc wall (`None` for a segment).
    pub arc: Vec<Option<ArcGeometry>>,
    /// Whether any wall is an arc (the straight-wall path checks only this).
    pub any_arc: bool,
    /// Torque the discs exert on each arc wall about its current centre during the last step
    /// (N·m, counter-clockwise positive); 0 for a segment.
    pub torque: Vec<f64>,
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
        self.omega.push(0.0);
        self.centre.push(Vec2::ZERO);
        self.force.push(Vec2::ZERO);
        self.material.push(wall.material as u16);
        self.torque.push(0.0);
        self.arc.push(
            wall.as_arc()
                .map(|a| a.geometry(a.centre, 0.0, wall.p, wall.q)),
        );
        self.any_arc |= wall.as_arc().is_some();
        self.walls.push(wall);
    }

    /// Places every wall at time `t` with the velocity of the half step before it.
    pub(crate) fn move_to(&mut self, t: f64, dt: f64) {
        for (k, w) in self.walls.iter().enumerate() {
            (self.p[k], self.q[k]) = w.motion.end_points(w.p, w.q, t);
            self.velocity[k] = w.motion.velocity(t - 0.5 * dt);
            (self.omega[k], self.centre[k]) = w.motion.spin(t);
            if let WallShape::Arc(a) = &w.shape {
                let c = w.motion.end_points(a.centre, a.centre, t).0;
                self.arc[k] = Some(a.geometry(c, w.motion.turn(t), self.p[k], self.q[k]));
            }
        }
    }

    /// Advances every servo wall's state by one step from the force of the step just computed
    /// (see [`Servo`]): its speed for the next half step and its displacement at the next
    /// step. Called once per step, after the wall forces are summed. `carried[k]` is the force
    /// (N) the free discs exert on the discs wall `k` drives (empty: none); a servo wall
    /// holds its pressure against the sum, so that a rough plate of driven discs works as a
    /// smooth one.
    pub(crate) fn servo_step(&mut self, dt: f64, carried: &[Vec2]) {
        for (k, w) in self.walls.iter_mut().enumerate() {
            if let WallMotion::Servo(s) = &mut w.motion {
                let f = match carried.get(k) {
                    Some(&c) => self.force[k] + c,
                    None => self.force[k],
                };
                let p = s.pressure_of(f, w.p, w.q);
                let v = (s.gain * (s.pressure - p)).clamp(-s.max_speed, s.max_speed);
                s.speed = v;
                s.displacement += v * dt;
            }
        }
    }

    /// Refuses a servo wall whose gain is above [`Servo::max_gain`] for its stiffest and most
    /// damped contact with a disc material, or whose geometry or parameters make no sense.
    /// `r_min` and `m_max` are the smallest radius (m) and the largest mass (kg) of the discs
    /// that can touch it.
    pub(crate) fn check_servos(
        &self,
        materials: &crate::material::MaterialTable,
        r_min: f64,
        m_max: f64,
        dt: f64,
    ) -> Result<(), String> {
        for w in &self.walls {
            let WallMotion::Servo(s) = &w.motion else {
                continue;
            };
            let name = &w.name;
            let ok = |x: f64| x.is_finite() && x > 0.0;
            if !(ok(s.pressure) && ok(s.gain) && ok(s.max_speed) && s.tangential.is_finite()) {
                return Err(format!(
                    "servo wall '{name}': pressure, gain and max_speed must be finite and > 0, \
                     the tangential velocity finite"
                ));
            }
            if !((s.direction.length() - 1.0).abs() < 1e-12 && s.length(w.p, w.q) > 0.0) {
                return Err(format!(
                    "servo wall '{name}': the direction must be a unit vector not along the wall"
                ));
            }
            if !r_min.is_finite() {
                continue;
            }
            let pairs = (0..materials.len()).map(|m| materials.pair(m, w.material));
            let k_n = pairs.clone().map(|c| c.k_n).fold(0.0, f64::max);
            let beta = pairs.map(|c| c.beta_for(m_max)).fold(0.0, f64::max);
            let g_max = Servo::max_gain(k_n, beta, r_min, dt);
            if s.gain > g_max {
                return Err(format!(
                    "servo wall '{name}': gain {:e} m²/(N·s) is above the stable limit \
                     2 r_min / (k_n (Δt + 2β)) = {g_max:e} (r_min = {r_min:e} m, k_n = {k_n:e} \
                     N/m, β = {beta:e} s, Δt = {dt:e} s)",
                    s.gain
                ));
            }
        }
        Ok(())
    }

    /// Whether any wall is servo-controlled.
    pub fn any_servo(&self) -> bool {
        self.walls
            .iter()
            .any(|w| matches!(w.motion, WallMotion::Servo(_)))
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

    #[test]
    fn rotation_composes_with_translation() {
        let (c0, omega) = (Vec2::new(1.0, 2.0), 0.7);
        let m = WallMotion::Rotation {
            centre: c0,
            omega,
            translation: Box::new(WallMotion::Constant(Vec2::new(0.3, -0.1))),
        };
        let (p0, q0) = (Vec2::new(2.0, 2.0), Vec2::new(1.0, 4.0));
        let t = 1.3;
        let (p, q) = m.end_points(p0, q0, t);
        let c = c0 + Vec2::new(0.3, -0.1) * t;
        let a = omega * t;
        assert!((p - (c + Vec2::new(a.cos(), a.sin()))).length() < 1e-15);
        assert!((q - (c + 2.0 * Vec2::new(-a.sin(), a.cos()))).length() < 1e-15);
        assert_eq!(m.spin(t), (omega, c));
        // The velocity of a material point, v + ω × (x − C(t)), is the derivative of its path.
        let h = 1e-6;
        let path = |t: f64| m.end_points(p0, q0, t).0;
        let fd = (path(t + h) - path(t - h)) / (2.0 * h);
        let (w, c) = m.spin(t);
        let v = m.velocity(t) + w * (p - c).perp();
        assert!((fd - v).length() < 1e-9, "{fd} against {v}");
    }

    #[test]
    fn servo_moves_against_the_pressure_error_within_its_speed_limit() {
        let servo = Servo {
            pressure: 100.0,
            direction: Vec2::new(0.0, -1.0),
            gain: 1e-3,
            max_speed: 0.05,
            tangential: Vec2::new(0.2, 0.0),
            displacement: 0.0,
            speed: 0.0,
        };
        let lid = Wall {
            name: "lid".into(),
            p: Vec2::new(0.0, 1.0),
            q: Vec2::new(0.5, 1.0),
            material: 0,
            motion: WallMotion::Servo(servo),
            shape: WallShape::Segment,
        };
        let mut walls = Walls::default();
        walls.push(lid);
        let dt = 1e-4;
        // Discs push up with 40 N on 0.5 m: 80 N/m, below 100: the lid advances down at
        // g (P − p) = 0.02 m/s.
        walls.force[0] = Vec2::new(3.0, 40.0);
        walls.servo_step(dt, &[]);
        walls.move_to(dt, dt);
        assert!((walls.velocity[0] - Vec2::new(0.2, -0.02)).length() < 1e-15);
        assert!((walls.p[0] - Vec2::new(0.2 * dt, 1.0 - 0.02 * dt)).length() < 1e-15);
        // Far too much force: it retreats at the speed limit.
        walls.force[0] = Vec2::new(0.0, 1e6);
        walls.servo_step(dt, &[]);
        walls.move_to(2.0 * dt, dt);
        assert!((walls.velocity[0] - Vec2::new(0.2, 0.05)).length() < 1e-15);
        let y = 1.0 - 0.02 * dt + 0.05 * dt;
        assert!((walls.p[0].y - y).abs() < 1e-15);
    }
}
