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

    /// Checks one summary. Worlds with an active source or a moving wall are not checked
    /// (they may gain energy legitimately), nor those with gravity along a periodic axis (a
    /// chute: the potential energy −m g·x jumps when a disc is brought back into the cell).
    pub fn check(&mut self, world: &World, s: &StepSummary) -> Result<(), Box<Diagnosis>> {
        let (g, per) = (world.params().gravity, &world.params().periodic);
        let supplied = (per.x && g.x != 0.0)
            || (per.y && g.y != 0.0)
            || world.walls().any_moving()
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
                     a safety factor of 0.1, or less contact damping (a dashpot with c_n·Δt/m_eff > 1 \
                     is unstable)",
                    world.params().dt
                ),
            }));
        }
        Ok(())
    }
}
