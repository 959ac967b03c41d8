//! Errors of the engine: bad set-up values and runs that blow up.

use crate::math::Vec2;
use std::fmt;

/// What went wrong in a run (see [`Diagnosis`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlowUpKind {
    /// A position or velocity is NaN or infinite.
    NonFinite,
    /// An overlap exceeds the allowed fraction of the smaller radius.
    Overlap,
    /// A disc's centre reached a wall (it is passing through).
    ThroughWall,
    /// A disc left the domain.
    OutsideDomain,
    /// A disc moves more than half the smallest radius in one step (it can pass through a wall
    /// or another disc unseen).
    TooFast,
    /// The total energy rose although nothing supplies energy (no source, no moving wall).
    EnergyRising,
}

/// A diagnosis of a run that has become unphysical: where, when and the likely cause.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnosis {
    /// What happened.
    pub kind: BlowUpKind,
    /// Step at which it was detected.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Ids of the discs involved.
    pub disc_ids: Vec<u32>,
    /// Their positions (m).
    pub positions: Vec<Vec2>,
    /// Measured value (overlap ratio, …) where it applies.
    pub value: f64,
    /// Likely cause and fix, in words.
    pub advice: String,
}

impl fmt::Display for Diagnosis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.kind {
            BlowUpKind::NonFinite => "a disc's position or velocity is not finite".to_string(),
            BlowUpKind::Overlap => format!("overlap of {:.3} of the radius", self.value),
            BlowUpKind::ThroughWall => "a disc's centre reached a wall".to_string(),
            BlowUpKind::OutsideDomain => "a disc left the domain".to_string(),
            BlowUpKind::TooFast => {
                format!(
                    "a disc moves {:.3} of the smallest radius in one step",
                    self.value
                )
            }
            BlowUpKind::EnergyRising => format!(
                "the total energy rose by {:.3e} J with no source of energy",
                self.value
            ),
        };
        write!(
            f,
            "run stopped at step {} (t = {:.6e} s): {what}",
            self.step, self.time
        )?;
        for (id, p) in self.disc_ids.iter().zip(&self.positions) {
            write!(f, "; disc {id} at ({:.6e}, {:.6e}) m", p.x, p.y)?;
        }
        write!(f, ". {}", self.advice)
    }
}

/// An error of the engine.
#[derive(Debug, Clone, PartialEq)]
pub enum EngineError {
    /// The requested time step exceeds Δt_critical (P35).
    TimeStepTooLarge {
        /// Requested Δt (s).
        dt: f64,
        /// Δt_critical = 2√(m_min/k_max) (s).
        critical: f64,
    },
    /// A value given to the engine is out of range; the message names it.
    InvalidInput(String),
    /// The run became unphysical.
    BlowUp(Box<Diagnosis>),
}

impl fmt::Display for EngineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EngineError::TimeStepTooLarge { dt, critical } => write!(
                f,
                "time step Δt = {dt:.6e} s exceeds the critical time step Δt_critical = {critical:.6e} s \
                 (2√(m_min/k_max), P35); use Δt ≤ {critical:.6e} s, in practice 0.1–0.2 of it"
            ),
            EngineError::InvalidInput(m) => f.write_str(m),
            EngineError::BlowUp(d) => d.fmt(f),
        }
    }
}

impl std::error::Error for EngineError {}
