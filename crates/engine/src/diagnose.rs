//! Energy watch: a run whose total energy rises with nothing to supply it has become unstable.
//!
//! The engine checks every step for non-finite state, excessive overlap, discs faster than half
//! a radius per step and discs outside the domain ([`crate::World::step`]). An energy balance
//! needs the summary of a step, which costs a pass over the discs, so it is checked where the
//! outer layers take summaries anyway: feed each [`StepSummary`] to [`EnergyWatch::check`].

use crate::error::{BlowUpKind, Diagnosis};
use crate::summary::StepSummary;
use crate::world::World;

/// Watches the total energy of summaries for a rise that nothing explains.
#[derive(Debug, Clone)]
pub struct EnergyWatch {
    /// Allowed rise, as a fraction of the largest kinetic + rotational + elastic energy seen.
    pub tolerance: f64,
    lowest: f64,
    scale: f64,
}

impl EnergyWatch {
    /// A watch allowing a rise of `tolerance` times the energy scale (0.05 is a good default:
    /// leapfrog's energy error is far smaller, an instability far larger).
    pub fn new(tolerance: f64) -> Self {
        Self {
            tolerance,
            lowest: f64::INFINITY,
            scale: 0.0,
        }
    }

    /// Checks one summary. Worlds with an active source, a moving wall or an adhesive contact
    /// model are not checked (they may gain energy legitimately), nor those with gravity along
    /// a periodic axis (a chute: the potential energy −m g·x jumps when a disc is brought back
    /// into the cell).
    pub fn check(&mut self, world: &World, s: &StepSummary) -> Result<(), Box<Diagnosis>> {
        let (g, per) = (world.params().gravity, &world.params().periodic);
        // Adhesion releases energy that the summary does not count (its potential).
        let supplied = (per.x && g.x != 0.0)
            || (per.y && g.y != 0.0)
            || world.walls().any_moving()
            || world.materials().has_adhesion()
            || world
                .sources()
                .any(|(src, _)| s.time >= src.start && s.time < src.end);
        if supplied {
            self.lowest = f64::INFINITY;
            return Ok(());
        }
        let total = s.total_energy();
        self.scale = self
            .scale
            .max(s.kinetic_energy + s.rotational_energy + s.elastic_energy);
        if total < self.lowest {
            self.lowest = total;
            return Ok(());
        }
        let rise = total - self.lowest;
        if self.scale > 0.0 && rise > self.tolerance * self.scale {
            let ratio = world
                .critical_time_step()
                .map_or(f64::NAN, |c| world.params().dt / c);
            return Err(Box::new(Diagnosis {
                kind: BlowUpKind::EnergyRising,
                step: s.step,
                time: s.time,
                disc_ids: Vec::new(),
                positions: Vec::new(),
                value: rise,
                advice: format!(
                    "the explicit scheme is unstable: Δt = {:.3e} s is {ratio:.3} of Δt_critical; try \
                     {}, or less contact damping (a dashpot with c_n·Δt/m_eff > 1 is unstable)",
                    world.params().dt,
                    smaller_safety_factor(ratio)
                ),
            }));
        }
        Ok(())
    }
}

/// Advice for a smaller time step: half the safety factor `ratio` = Δt/Δt_critical in use,
/// rounded down to one significant digit ("a safety factor of 0.05 (half the 0.100 in use)").
pub fn smaller_safety_factor(ratio: f64) -> String {
    if !(ratio.is_finite() && ratio > 0.0) {
        return "a smaller Δt".into();
    }
    let half = 0.5 * ratio;
    let mag = 10f64.powf(half.log10().floor());
    format!(
        "a safety factor of {} (half the {ratio:.3} in use)",
        (half / mag).floor() * mag
    )
}

#[cfg(test)]
mod advice_tests {
    #[test]
    fn the_advised_safety_factor_is_below_the_one_in_use() {
        assert_eq!(
            super::smaller_safety_factor(0.1),
            "a safety factor of 0.05 (half the 0.100 in use)"
        );
        assert!(super::smaller_safety_factor(0.9).starts_with("a safety factor of 0.4 "));
        assert_eq!(super::smaller_safety_factor(f64::NAN), "a smaller Δt");
    }
}
