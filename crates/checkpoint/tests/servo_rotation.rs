//! A run with a servo-controlled lid and a rotating, translating paddle, checkpointed at step
//! T and continued to 2T, is bit-identical to a run straight to 2T: the servo's state (its
//! displacement and speed) and the end points of the last neighbour-list build travel in the
//! checkpoint (format version 2).

mod common;
use common::*;
use dem2d_checkpoint::*;
use dem2d_engine::*;

const T: u64 = 2000;

fn world_with_servo_and_rotation() -> World {
    let mut w = world(200, 1);
    w.add_wall(Wall {
        name: "lid".into(),
        p: Vec2::new(0.0, 0.5),
        q: Vec2::new(0.3, 0.5),
        material: 0,
        motion: WallMotion::Servo(Servo {
            pressure: 50.0,
            direction: Vec2::new(0.0, -1.0),
            gain: 1e-6,
            max_speed: 0.05,
            tangential: Vec2::new(0.02, 0.0),
            displacement: 0.0,
            speed: 0.0,
        }),
        shape: dem2d_engine::WallShape::Segment,
    })
    .unwrap();
    w.add_wall(Wall {
        name: "stirrer".into(),
        p: Vec2::new(0.15, 0.095),
        q: Vec2::new(0.22, 0.095),
        material: 1,
        motion: WallMotion::Rotation {
            centre: Vec2::new(0.15, 0.095),
            omega: -8.0,
            translation: Box::new(WallMotion::Periodic {
                amplitude: Vec2::new(0.01, 0.0),
                frequency: 5.0,
                phase: 0.0,
            }),
        },
        shape: dem2d_engine::WallShape::Segment,
    })
    .unwrap();
    w
}

#[test]
fn resumed_run_with_servo_and_rotating_walls_is_bit_identical() {
    let mut straight = world_with_servo_and_rotation();
    let mut stirred = false;
    for _ in 0..2 * T {
        straight.step().unwrap();
        stirred |= straight.walls().force[6] != Vec2::ZERO;
    }
    assert!(stirred, "the stirrer must push discs");
    let dir = temp_dir();
    let mut first = world_with_servo_and_rotation();
    for _ in 0..T {
        first.step().unwrap();
    }
    // The servo has moved and the stirrer has touched discs by T.
    let lid = first.walls().walls[5].motion.clone();
    let WallMotion::Servo(s) = lid else {
        panic!("the lid is a servo")
    };
    assert!(s.displacement > 0.0 && s.speed > 0.0, "{s:?}");
    let path = write_checkpoint(dir.path(), &first, 2).unwrap();
    drop(first);
    let mut resumed = load_world(&path, 1).unwrap();
    for _ in 0..T {
        resumed.step().unwrap();
    }
    assert_eq!(straight.state_hash(), resumed.state_hash());
    let bits = |v: &[Vec2]| -> Vec<(u64, u64)> {
        v.iter().map(|x| (x.x.to_bits(), x.y.to_bits())).collect()
    };
    assert_eq!(bits(&straight.walls().p), bits(&resumed.walls().p));
    assert_eq!(bits(&straight.walls().q), bits(&resumed.walls().q));
    assert_eq!(bits(&straight.walls().force), bits(&resumed.walls().force));
}
