//! `[[imports]]`: a run continued from its checkpoint through `run = DIR` with the same
//! physics is bit-identical to the run that never stopped (same disc order, same contact
//! history); a CSV table written by `dem2d_output::write_discs_csv` (what `dem2d export`
//! writes) imports back to the same discs, bit for bit; shift, region and zero_velocities.
//!
//! What it catches: any lost or reordered contact history, a disc order that differs (the
//! broad phase reorders the discs every 20 builds; 1100 discs exceed one 1024-disc chunk, so
//! the reordering runs), a mass computed differently, a velocity not carried, an angle reset,
//! a number written to CSV with fewer digits than it needs.

use dem2d_engine::World;
use dem2d_output::{write_discs_csv, DiscRow};
use dem2d_scenario::{build_world, parse_str};
use std::path::PathBuf;

/// The physics both files share: explicit Δt, thickness and skin, so that nothing depends on
/// the discs present.
const PHYSICS: &str = r#"
seed = 3
[time]
end = 1.0
dt = 2e-5
[contact]
thickness = 0.01
skin = 0.0001
[[materials]]
name = "glass"
density = 2500.0
k_n = 1e5
friction = 0.5
damping_ratio = 0.2
[[materials]]
name = "steel"
density = 7800.0
k_n = 2e5
[[boxes]]
min = [0.0, 0.0]
max = [0.3, 0.2]
material = "steel"
"#;

const LATTICE: &str = r#"
[[lattices]]
origin = [0.0055, 0.0055]
kind = "square"
nx = 50
ny = 22
radius = 0.0025
spacing = 0.0054
jitter = 0.0001
velocity = [0.05, 0.0]
material = "glass"
"#;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dem2d-imports-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn world(text: &str) -> World {
    let s = parse_str(text, "t.toml", &[]).unwrap_or_else(|e| panic!("{e}"));
    build_world(&s).unwrap_or_else(|e| panic!("{e}"))
}

fn steps(w: &mut World, n: usize) {
    for _ in 0..n {
        w.step().unwrap();
    }
}

/// The bits of every disc's id, position, velocity, angle, spin and radius, and of every
/// contact's history.
fn bits(w: &World) -> Vec<u64> {
    let p = w.particles();
    let mut out = Vec::new();
    for i in 0..p.len() {
        out.push(p.id[i] as u64);
        for x in [
            p.position[i].x,
            p.position[i].y,
            p.velocity[i].x,
            p.velocity[i].y,
            p.theta[i],
            p.omega[i],
            p.radius[i],
            p.mass[i],
        ] {
            out.push(x.to_bits());
        }
    }
    let pairs = w.pairs();
    out.extend(pairs.j.iter().map(|&j| j as u64));
    out.extend(pairs.state.iter().map(|s| s.f_s.to_bits()));
    let wc = w.wall_contacts();
    out.extend(wc.wall.iter().map(|&k| k as u64));
    out.extend(wc.state.iter().map(|s| s.f_s.to_bits()));
    out
}

/// The worlds of a continuation: `physics` with `discs` run straight to 2n steps, the same run
/// to n steps with its checkpoint written to a run folder `name`, and `physics` importing that
/// folder (not yet stepped); with the `[[imports]]` table and the folder.
struct Continuation {
    straight: World,
    first: World,
    continued: World,
    import: String,
    dir: PathBuf,
}

fn continuation(physics: &str, discs: &str, n: usize, name: &str) -> Continuation {
    let mut straight = world(&format!("{physics}{discs}"));
    steps(&mut straight, 2 * n);
    let dir = temp(name);
    let mut first = world(&format!("{physics}{discs}"));
    steps(&mut first, n);
    let ck = dir.join("checkpoints");
    std::fs::create_dir_all(&ck).unwrap();
    dem2d_checkpoint::write_checkpoint(&ck, &first, 1).unwrap();
    let import = format!("[[imports]]\nrun = \"{}\"\n", dir.display());
    let continued = world(&format!("{physics}{import}"));
    Continuation {
        straight,
        first,
        continued,
        import,
        dir,
    }
}

#[test]
fn run_continued_from_its_checkpoint_is_bit_identical() {
    const N: usize = 1500;
    let Continuation {
        straight,
        first,
        mut continued,
        import,
        dir,
    } = continuation(PHYSICS, LATTICE, N, "continue");
    let before = first.builds();
    assert_eq!(
        bits(&continued),
        bits(&first),
        "the import is the checkpoint's state"
    );
    assert!(continued.pairs().state.iter().any(|s| s.f_s != 0.0));
    steps(&mut continued, N);
    // Every 20th build reorders the discs: one comes in the continued part.
    let after = continued.builds();
    assert!(after / 20 > before / 20, "{before} → {after}");
    assert_eq!(continued.particles().len(), 1100);
    assert!(
        bits(&continued) == bits(&straight),
        "the continued run differs from the uninterrupted one"
    );
    // A shifted import keeps the disc-disc history but not the walls' (rebuilt).
    let shifted = format!("{import}shift = [0.0, 0.001]\n");
    let w = world(&format!("{PHYSICS}{shifted}"));
    assert_eq!(w.pairs().state, first.pairs().state);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn csv_round_trips_and_import_options_apply() {
    let mut w = world(&format!("{PHYSICS}{LATTICE}"));
    steps(&mut w, 300);
    let p = w.particles();
    let names = ["glass", "steel"];
    let rows: Vec<DiscRow> = (0..p.len())
        .map(|i| DiscRow {
            x: p.position[i].x,
            y: p.position[i].y,
            radius: p.radius[i],
            vx: p.velocity[i].x,
            vy: p.velocity[i].y,
            omega: p.omega[i],
            material: Some(names[p.material[i] as usize].to_string()),
            fixed: false,
            line: 0,
        })
        .collect();
    let dir = temp("csv");
    let file = dir.join("discs.csv");
    write_discs_csv(&file, &rows).unwrap();
    let import = format!("[[imports]]\ncsv = \"{}\"\n", file.display());
    let s = parse_str(&format!("{PHYSICS}{import}"), "t.toml", &[]).unwrap();
    assert_eq!(s.discs.len(), p.len());
    for (i, d) in s.discs.iter().enumerate() {
        let same = d.position.x.to_bits() == p.position[i].x.to_bits()
            && d.position.y.to_bits() == p.position[i].y.to_bits()
            && d.velocity.x.to_bits() == p.velocity[i].x.to_bits()
            && d.velocity.y.to_bits() == p.velocity[i].y.to_bits()
            && d.omega.to_bits() == p.omega[i].to_bits()
            && d.radius.to_bits() == p.radius[i].to_bits()
            && d.material == p.material[i] as usize;
        assert!(same, "disc {i}: {d:?}");
    }
    // Shift, region (after the shift) and zero velocities.
    let opts = format!(
        "{import}shift = [0.01, 0.0]\nregion = [[0.0, 0.0], [0.15, 0.2]]\nzero_velocities = true\n"
    );
    let t = parse_str(&format!("{PHYSICS}{opts}"), "t.toml", &[]).unwrap();
    let inside = (0..p.len())
        .filter(|&i| p.position[i].x + 0.01 <= 0.15)
        .count();
    assert_eq!(t.discs.len(), inside);
    assert!(t.discs.len() < p.len() && !t.discs.is_empty());
    assert!(t
        .discs
        .iter()
        .all(|d| d.velocity.length() == 0.0 && d.omega == 0.0));
    let k = (0..p.len())
        .find(|&i| p.position[i].x + 0.01 <= 0.15)
        .unwrap();
    assert_eq!(t.discs[0].position.x, p.position[k].x + 0.01);
    // The resolved scenario reads back to the same discs.
    let again = parse_str(&dem2d_scenario::resolved_toml(&t), "run.toml", &[]).unwrap();
    assert_eq!(again.discs, t.discs);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn csv_fixed_column_makes_fixed_discs_that_never_move() {
    let dir = temp("csv-fixed");
    let file = dir.join("discs.csv");
    // A floor of three fixed discs and one free disc dropped onto them.
    let mut rows: Vec<DiscRow> = (0..3)
        .map(|k| DiscRow {
            x: 0.1 + 0.01 * k as f64,
            y: 0.005,
            radius: 0.005,
            vx: 0.0,
            vy: 0.0,
            omega: 0.0,
            material: Some("glass".into()),
            fixed: true,
            line: 0,
        })
        .collect();
    rows.push(DiscRow {
        x: 0.115,
        y: 0.02,
        fixed: false,
        ..rows[0].clone()
    });
    write_discs_csv(&file, &rows).unwrap();
    let import = format!("[[imports]]\ncsv = \"{}\"\n", file.display());
    let mut w = world(&format!("{PHYSICS}{import}"));
    let kinds: Vec<bool> = w.particles().kind.iter().map(|k| k.is_held()).collect();
    assert_eq!(kinds, [true, true, true, false]);
    let before: Vec<_> = w.particles().position[..3].to_vec();
    steps(&mut w, 5000);
    assert_eq!(&w.particles().position[..3], &before[..]);
    assert!(
        w.particles().position[3].y < 0.02 - 1e-3,
        "the free disc fell"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// [`PHYSICS`] with Hertz–Mindlin contacts, restitutions and EPSD rolling resistance, and JKR
/// adhesion between the discs and the box through `[[interactions]]`.
const MODELS: &str = r#"
seed = 3
[time]
end = 1.0
dt = 1e-5
[contact]
thickness = 0.01
skin = 0.0001
normal = "hertz"
tangential = "mindlin"
rolling = "epsd"
[[materials]]
name = "glass"
density = 2500.0
friction = 0.5
youngs_modulus = 1e7
poisson_ratio = 0.3
restitution = 0.5
rolling_friction = 0.1
[[materials]]
name = "steel"
density = 7800.0
youngs_modulus = 2e7
poisson_ratio = 0.3
restitution = 0.5
rolling_friction = 0.2
[[interactions]]
materials = ["glass", "steel"]
adhesion = "jkr"
surface_energy = 0.2
[[boxes]]
min = [0.0, 0.0]
max = [0.3, 0.2]
material = "steel"
"#;

/// [`LATTICE`] packed closer (gaps of 20 µm), so that contacts form within the run.
const DENSE: &str = r#"
[[lattices]]
origin = [0.0055, 0.00252]
kind = "square"
nx = 50
ny = 22
radius = 0.0025
spacing = 0.00502
jitter = 0.000005
velocity = [0.05, 0.0]
material = "glass"
"#;

/// Every history slot of every disc–disc and disc–wall contact.
fn slot_bits(w: &World) -> Vec<u64> {
    (w.pairs().model.iter())
        .chain(&w.wall_contacts().model)
        .flat_map(|h| h.slots.iter().chain([&h.torque]).map(|x| x.to_bits()))
        .collect()
}

#[test]
fn run_with_contact_models_continued_through_an_import_is_bit_identical() {
    const N: usize = 1500;
    let Continuation {
        straight,
        first,
        mut continued,
        dir,
        ..
    } = continuation(MODELS, DENSE, N, "continue-models");
    let before = first.builds();
    assert!(continued.general_path());
    assert_eq!(bits(&continued), bits(&first));
    assert_eq!(
        slot_bits(&continued),
        slot_bits(&first),
        "the slots are carried"
    );
    // Mindlin radii, rolling springs, and JKR bonds with the walls cross the import.
    let (pm, wm) = (&first.pairs().model, &first.wall_contacts().model);
    let rolling = pm.iter().filter(|h| h.slots[0] > 0.0 && h.slots[1] != 0.0);
    assert!(rolling.count() > 100);
    assert!(wm.iter().any(|h| h.slots[2] != 0.0));
    steps(&mut continued, N);
    let after = continued.builds();
    assert!(after / 20 > before / 20, "{before} → {after}");
    assert!(
        bits(&continued) == bits(&straight) && slot_bits(&continued) == slot_bits(&straight),
        "the continued run differs from the uninterrupted one"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
