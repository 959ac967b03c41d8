//! A run with circular-arc walls — a turning drum lined with 12 driven discs and a translating
//! outside arc — checkpointed at step T and continued to 2T, is bit-identical to a run
//! straight to 2T: the arcs' shapes travel in the checkpoint (format version 3), and a
//! checkpoint read back gives the same walls.

mod common;
use common::*;
use dem2d_checkpoint::*;
use dem2d_engine::*;
use std::f64::consts::TAU;

const T: u64 = 3000;

fn world_with_arcs() -> World {
    let params = Params {
        dt: 2e-5,
        seed: 7,
        global_damping: 0.05,
        gravity: Vec2::new(0.0, -9.81),
        ..Params::default()
    };
    let m = Material {
        name: "glass".into(),
        density: 2500.0,
        k_n: 1e5,
        k_s: 1e5,
        friction: 0.5,
        cohesion: 0.0,
        damping: Damping::Ratio(0.3),
    };
    let mut w = World::new(params, MaterialTable::new(vec![m]).unwrap()).unwrap();
    let c = Vec2::new(0.1, 0.1);
    let drum = Arc {
        centre: c,
        radius: 0.1,
        start: 0.0,
        span: TAU,
        side: ArcSide::Inside,
    };
    let turning = WallMotion::Rotation {
        centre: c,
        omega: 3.0,
        translation: Box::new(WallMotion::Fixed),
    };
    let k = w.add_wall(Wall::arc("drum", drum, 0, turning)).unwrap();
    // A cylinder in the flow, moving slowly to the left.
    let bump = Arc {
        centre: Vec2::new(0.12, 0.06),
        radius: 0.012,
        start: 0.0,
        span: TAU,
        side: ArcSide::Outside,
    };
    let slide = WallMotion::Constant(Vec2::new(-0.05, 0.0));
    w.add_wall(Wall::arc("bump", bump, 0, slide)).unwrap();
    for j in 0..12 {
        let a = TAU * j as f64 / 12.0;
        let x = c + 0.1 * Vec2::new(a.cos(), a.sin());
        w.add_driven_disc(DiscInit::at_rest(x, 0.003, 0), k)
            .unwrap();
    }
    // Discs of a 12 × 6 grid in the lower half, clear of the lining and the cylinder.
    for i in 0..12 {
        for j in 0..6 {
            let x = Vec2::new(0.035 + 0.011 * i as f64, 0.03 + 0.011 * j as f64);
            let clear_of_bump = (x - Vec2::new(0.12, 0.06)).length() > 0.02;
            let inside_lining = (x - c).length() + 0.005 < 0.094;
            if !(clear_of_bump && inside_lining) {
                continue;
            }
            w.add_disc(DiscInit::at_rest(x, 0.005, 0)).unwrap();
        }
    }
    w
}

#[test]
fn resumed_run_with_arcs_and_a_lined_drum_is_bit_identical() {
    let mut straight = world_with_arcs();
    for _ in 0..2 * T {
        straight.step().unwrap();
    }
    assert!(
        straight.walls().force[0] != Vec2::ZERO,
        "the drum must carry discs"
    );
    assert!(straight.walls().torque[0] != 0.0);
    let dir = temp_dir();
    let mut first = world_with_arcs();
    for _ in 0..T {
        first.step().unwrap();
    }
    let path = write_checkpoint(dir.path(), &first, 2).unwrap();
    let walls = first.walls().walls.clone();
    drop(first);
    let mut resumed = load_world(&path, 1).unwrap();
    assert_eq!(resumed.walls().walls, walls, "the walls read back");
    for _ in 0..T {
        resumed.step().unwrap();
    }
    assert_eq!(straight.state_hash(), resumed.state_hash());
    let bits = |v: &[Vec2]| -> Vec<(u64, u64)> {
        v.iter().map(|x| (x.x.to_bits(), x.y.to_bits())).collect()
    };
    assert_eq!(
        bits(&straight.particles().position),
        bits(&resumed.particles().position)
    );
    assert_eq!(bits(&straight.walls().force), bits(&resumed.walls().force));
    let t_bits = |w: &World| -> Vec<u64> { w.walls().torque.iter().map(|t| t.to_bits()).collect() };
    assert_eq!(t_bits(&straight), t_bits(&resumed));
}
