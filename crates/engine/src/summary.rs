//! The per-step summary the outer layers read (energies, counts, largest overlap).

/// State of the system at one step t_N. Energies use the whole-step velocity
/// v^N = ½(v^{N−½} + v^{N+½}) (P28) and the positions x^N, so that kinetic, elastic and
/// potential energy refer to the same instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepSummary {
    /// Step index N.
    pub step: u64,
    /// Time t_N = N Δt (s).
    pub time: f64,
    /// Number of discs.
    pub particles: usize,
    /// Disc–disc contacts (overlap > 0).
    pub contacts: usize,
    /// Disc–wall contacts (overlap > 0).
    pub wall_contacts: usize,
    /// Translational kinetic energy Σ ½ m |v|² (J).
    pub kinetic_energy: f64,
    /// Rotational kinetic energy Σ ½ I ω² (J).
    pub rotational_energy: f64,
    /// Elastic energy in the contact springs Σ ½ k_n δ² + ½ F_s²/k_s (J); with the other
    /// contact models their springs' energies and the adhesive forces' potential (docs/model.md,
    /// "Contact models").
    pub elastic_energy: f64,
    /// Gravitational potential energy −Σ m g·x (J), zero at the origin.
    pub potential_energy: f64,
    /// Largest overlap over the smaller radius of the pair (dimensionless).
    pub max_overlap_ratio: f64,
    /// The domain's mean stress σ_xx, σ_xy, σ_yy (N/m, tension positive; contact virial plus
    /// kinetic part, at the end of the step; `None` without a domain box, and on steps taken
    /// without a summary): see [`crate::cell_stress`].
    pub stress: Option<[f64; 3]>,
    /// Granular temperature ⟨|v − u(y)|²⟩/2 per disc (m²/s²), u the Lees–Edwards profile.
    pub granular_temperature: f64,
}

impl StepSummary {
    /// Kinetic + rotational + elastic + potential energy (J).
    pub fn total_energy(&self) -> f64 {
        self.kinetic_energy + self.rotational_energy + self.elastic_energy + self.potential_energy
    }
}
