//! The validated [`Scenario`] → an engine [`World`], and the resolved scenario as TOML.

use crate::error::ScenarioError;
use crate::validate::{Hold, ImportHistory, Scenario};
use dem2d_engine::contact::store::WallContactList;
use dem2d_engine::{EngineError, MaterialTable, World};

/// Builds the world: materials, walls, initial discs, sources and sinks, and checks Δt against
/// Δt_critical once more, as the engine sees it.
pub fn build_world(s: &Scenario) -> Result<World, ScenarioError> {
    let engine = |key: &str, e: EngineError| {
        let allowed = match &e {
            EngineError::TimeStepTooLarge { critical, .. } => {
                format!("Δt ≤ Δt_critical = {critical:.6e} s")
            }
            _ => String::new(),
        };
        s.error(key, e.to_string(), &allowed)
    };
    let table = MaterialTable::with_models(
        s.materials.clone(),
        s.material_models.clone(),
        s.choice,
        &s.interactions,
        s.params.no_tension,
    )
    .map_err(|e| s.error("materials", e, "valid materials"))?;
    let mut world = World::new(s.params.clone(), table).map_err(|e| engine("contact", e))?;
    for (i, w) in s.walls.iter().enumerate() {
        world
            .add_wall(w.clone())
            .map_err(|e| engine(&format!("walls[{i}]"), e))?;
    }
    for (k, d) in s.discs.iter().enumerate() {
        match s.disc_hold[k] {
            Hold::Free => world.add_disc(*d),
            Hold::Fixed => world.add_fixed_disc(*d),
            Hold::With(w) => world.add_driven_disc(*d, w),
        }
        .map_err(|e| engine(&s.disc_origin[k], e))?;
    }
    for (i, src) in s.sources.iter().enumerate() {
        world
            .add_source(src.clone())
            .map_err(|e| engine(&format!("sources[{i}]"), e))?;
    }
    for sink in &s.sinks {
        world.add_sink(sink.clone());
    }
    world.check_time_step().map_err(|e| engine("time.dt", e))?;
    if let Some(h) = &s.import_history {
        world = with_history(world, h).map_err(|e| engine("imports[0]", e))?;
    }
    Ok(world)
}

/// The world with the first import's ids, angles and contact history (and, when carried
/// whole, the broad phase's bookkeeping) put back, through its state.
fn with_history(world: World, h: &ImportHistory) -> Result<World, EngineError> {
    let mut st = world.to_state();
    let n = h.discs;
    let p = &mut st.particles;
    p.id[..n].copy_from_slice(&h.id);
    p.theta[..n].copy_from_slice(&h.theta);
    // Discs after the import's get ids after the run's.
    let mut next = h.next_id.max(h.id.iter().max().map_or(0, |&m| m + 1));
    for id in &mut p.id[n..] {
        *id = next;
        next += 1;
    }
    st.next_id = next;
    st.pairs = h.pairs.clone();
    match &h.carried {
        Some(c) => {
            st.wall_contacts = c.wall_contacts.clone();
            st.x_build = c.x_build.clone();
            st.wall_p_build = c.wall_p_build.clone();
            st.wall_q_build = c.wall_q_build.clone();
            st.max_disp2 = c.max_disp2;
            st.needs_rebuild = c.needs_rebuild;
            st.builds = c.builds;
        }
        None => {
            st.wall_contacts = WallContactList {
                incremental: st.wall_contacts.incremental,
                ..WallContactList::default()
            };
            st.needs_rebuild = true;
        }
    }
    World::from_state(st)
}

/// The scenario with every default filled in, as TOML (for `run.toml`), after a comment
/// naming the source file and how Δt was chosen. Reading it back gives the same run.
pub fn resolved_toml(s: &Scenario) -> String {
    let body = toml::to_string(&s.resolved)
        .unwrap_or_else(|e| format!("# the resolved scenario could not be written: {e}\n"));
    let mut head = format!("# Resolved from `{}`: every default filled in.\n", s.file());
    if let (Some(f), Some(c)) = (s.safety_factor, s.dt_critical) {
        head.push_str(&format!(
            "# Δt = {:.6e} s = {f:.4} × Δt_critical ({c:.6e} s).\n",
            s.params.dt
        ));
    }
    head.push('\n');
    head + &body
}
