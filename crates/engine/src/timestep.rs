//! The critical time step (paper §2.5, P35).

/// Δt_critical = 2 √(m / k) (P35) for a mass `m` (kg) on a spring `k` (N/m), in seconds.
///
/// The engine applies it with m the smallest disc mass and k the largest stiffness present
/// (spec §6). It is the stability limit of one mass on one spring; two discs in contact
/// (m_eff = m/2), the tangential spring acting through rotation, and several contacts per disc
/// all lower the real limit, so runs use a safety factor well below 1 (0.1 to 0.2 is usual).
pub fn critical_time_step(m: f64, k: f64) -> f64 {
    2.0 * (m / k).sqrt()
}

#[cfg(test)]
mod tests {
    #[test]
    fn p35() {
        // m = 1 kg on k = 4 N/m: ω = 2 rad/s, Δt_crit = 2/ω = 1 s.
        assert_eq!(super::critical_time_step(1.0, 4.0), 1.0);
    }
}
