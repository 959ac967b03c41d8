//! What `dem2d check` reports about a scenario: discs, masses, Δt against Δt_critical, the
//! damping of each pair of materials, the broad phase.

use dem2d_engine::{BroadPhase, Damping, MassModel, World};
use dem2d_scenario::Scenario;

/// Restitution coefficient e = exp(−ζπ/√(1−ζ²)) of a linear spring–dashpot (no clamp); 0 at
/// and above critical damping.
pub fn restitution(zeta: f64) -> f64 {
    if zeta >= 1.0 {
        0.0
    } else {
        (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp()
    }
}

/// What `dem2d check` prints: (label, value) lines, in order. A label may be empty (a note
/// on the line above) and labels of lines that belong to the one above start with two
/// spaces.
pub fn report(s: &Scenario, world: &World) -> Vec<(String, String)> {
    let mut o = Vec::new();
    let mut line = |k: &str, v: String| o.push((k.to_string(), v));
    line("scenario", format!("{} (valid)", s.file()));
    line("initial discs", s.discs.len().to_string());
    for src in &s.sources {
        let limit = src
            .max_count
            .map_or(String::new(), |m| format!(", at most {m}"));
        line(
            &format!("source `{}`", src.name),
            format!(
                "{} at start + {} /s from t = {} s to {} s{limit}",
                src.initial, src.rate, src.start, src.end
            ),
        );
    }
    line(
        "walls",
        format!(
            "{} ({})",
            s.walls.len(),
            s.walls
                .iter()
                .map(|w| w.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    );
    for w in &s.walls {
        if let dem2d_engine::WallMotion::Servo(sv) = &w.motion {
            line(
                &format!("servo `{}`", w.name),
                format!(
                    "P = {} N/m along [{}, {}], gain {:.4e} m²/(N·s), max speed {} m/s, \
                     tangential [{}, {}] m/s",
                    sv.pressure,
                    sv.direction.x,
                    sv.direction.y,
                    sv.gain,
                    sv.max_speed,
                    sv.tangential.x,
                    sv.tangential.y
                ),
            );
        }
    }
    if let Some(b) = world.boundary() {
        let axes = match (b.px, b.py) {
            (true, true) => "x and y",
            (true, false) => "x",
            _ => "y",
        };
        let shear = if b.sheared() {
            format!(
                ", Lees–Edwards shear γ̇ = {} 1/s (image above at {} m/s)",
                b.shear_rate, b.shear_speed
            )
        } else {
            String::new()
        };
        line(
            "periodic",
            format!("along {axes}, cell {} × {} m{shear}", b.l.x, b.l.y),
        );
    }
    line("materials", s.materials.len().to_string());
    let mass_model = match s.params.mass_model {
        MassModel::Disc { thickness } => format!("disc, thickness {thickness} m (m = ρπR²t)"),
        MassModel::Sphere => "sphere (m = 4/3 πR³ρ)".into(),
        MassModel::SphereMassDiscInertia => "sphere mass, disc inertia".into(),
    };
    line("mass model", mass_model);
    // Masses of the discs present and of what the sources insert.
    let mut masses: Vec<(f64, usize)> = s
        .discs
        .iter()
        .map(|d| (s.mass_of(d.radius, d.material), d.material))
        .collect();
    for src in &s.sources {
        for r in [src.size.min_radius(), src.size.max_radius()] {
            masses.push((s.mass_of(r, src.material), src.material));
        }
    }
    let r_max = s
        .discs
        .iter()
        .map(|d| d.radius)
        .chain(s.sources.iter().map(|x| x.size.max_radius()))
        .fold(0.0, f64::max);
    if !masses.is_empty() {
        let lo = masses.iter().map(|m| m.0).fold(f64::INFINITY, f64::min);
        let hi = masses.iter().map(|m| m.0).fold(0.0, f64::max);
        line("disc mass (kg)", format!("{lo:.4e} to {hi:.4e}"));
    }
    line("time step Δt (s)", format!("{:.6e}", s.params.dt));
    match s.dt_critical {
        Some(c) => {
            line(
                "Δt_critical (s)",
                format!("{c:.6e}  (2√(m_min/k_max), P35)"),
            );
            line("Δt / Δt_critical", format!("{:.4}", s.params.dt / c));
        }
        None => line("Δt_critical (s)", "undefined (no discs)".into()),
    }
    line("steps", format!("{} to t = {} s", s.steps(), s.end_time));
    line(
        "output",
        format!(
            "every {} s ({} records) to {}",
            s.output.interval,
            (s.end_time / s.output.interval).floor() as u64 + 1,
            s.output.dir
        ),
    );
    // Damping per material used by discs: disc–disc pair at the median mass of that material,
    // and disc–wall with every wall material.
    let table = world.materials();
    let mut used: Vec<usize> = masses.iter().map(|m| m.1).collect();
    used.sort_unstable();
    used.dedup();
    let mut wall_mats: Vec<usize> = s.walls.iter().map(|w| w.material).collect();
    wall_mats.sort_unstable();
    wall_mats.dedup();
    for &m in &used {
        let mut ms: Vec<f64> = masses.iter().filter(|x| x.1 == m).map(|x| x.0).collect();
        ms.sort_by(f64::total_cmp);
        let median = ms[ms.len() / 2];
        let name = &s.materials[m].name;
        let given = match s.materials[m].damping {
            Damping::Beta(b) => format!("β = {b:.4e} s given"),
            Damping::Ratio(z) => format!("ζ = {z} given"),
        };
        line(&format!("damping `{name}`"), given);
        let mut pair_line = |label: String, other: usize, m_eff: f64| {
            let pm = table.pair_model(m, other);
            if let Some(e) = pm.restitution {
                // Calibrated for the pair's normal model (docs/model.md, "Contact models").
                let model = format!("{:?}", pm.choice.normal).to_lowercase();
                line(
                    &format!("  {label}"),
                    format!(
                        "restitution e = {e} given ({model} spring, ζ = {:.4})",
                        pm.zeta
                    ),
                );
                return;
            }
            let p = table.pair(m, other);
            let beta = p.beta_for(m_eff);
            let zeta = beta / (2.0 * (m_eff / p.k_n).sqrt());
            line(
                &format!("  {label}"),
                format!(
                    "m_eff = {m_eff:.4e} kg: β = {beta:.4e} s, ζ = {zeta:.4}, e = {:.4}",
                    restitution(zeta)
                ),
            );
        };
        pair_line(format!("{name}–{name}"), m, median / 2.0);
        for &w in &wall_mats {
            pair_line(format!("{name}–wall({})", s.materials[w].name), w, median);
        }
    }
    if !used.is_empty() {
        let e_note = if s.params.no_tension {
            "e = exp(−ζπ/√(1−ζ²)) of the linear spring–dashpot; the no-tension clamp makes the real e slightly higher"
        } else {
            "e = exp(−ζπ/√(1−ζ²)) of the linear spring–dashpot"
        };
        line("", e_note.into());
    }
    let (bp, cell) = match s.params.broad_phase {
        BroadPhase::LinkedList => (
            "linked list (P1), rebuilt every step".to_string(),
            2.0 * r_max,
        ),
        BroadPhase::VerletCells { skin } => {
            let skin = skin.unwrap_or(0.2 * r_max);
            (
                format!("Verlet cells, skin {skin:.4e} m"),
                2.0 * r_max + skin,
            )
        }
    };
    line("broad phase", bp);
    line(
        "cell size (m)",
        format!("{cell:.4e}  (2 R_max + skin, R_max = {r_max:.4e} m)"),
    );
    line(
        "gravity (m/s²)",
        format!("[{}, {}]", s.params.gravity.x, s.params.gravity.y),
    );
    line(
        "global damping α (1/s)",
        format!("{}", s.params.global_damping),
    );
    if let Some(d) = s.params.domain {
        line(
            "domain (m)",
            format!("[{}, {}] × [{}, {}]", d.min.x, d.max.x, d.min.y, d.max.y),
        );
    }
    o
}

#[cfg(test)]
mod tests {
    #[test]
    fn restitution_of_ten_percent() {
        assert!((super::restitution(0.1) - 0.7292).abs() < 1e-4);
        assert_eq!(super::restitution(1.0), 0.0);
        assert_eq!(super::restitution(0.0), 1.0);
    }
}
