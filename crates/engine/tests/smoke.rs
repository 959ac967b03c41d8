use dem2d_engine::*;

fn mat(zeta: f64) -> MaterialTable {
    MaterialTable::new(vec![Material {
        name: "m".into(),
        density: 2500.0,
        k_n: 1e5,
        k_s: 1e5,
        friction: 0.0,
        cohesion: 0.0,
        damping: Damping::Ratio(zeta),
    }])
    .unwrap()
}

#[test]
fn head_on_restitution_quick() {
    let zeta = 0.3;
    let params = Params { dt: 1e-6, gravity: Vec2::ZERO, no_tension: false, ..Params::default() };
    let mut w = World::new(params, mat(zeta)).unwrap();
    let r = 0.005;
    w.add_disc(DiscInit { position: Vec2::new(-r - 1e-5, 0.0), velocity: Vec2::new(0.5, 0.0), omega: 0.0, radius: r, material: 0 }).unwrap();
    w.add_disc(DiscInit { position: Vec2::new(r + 1e-5, 0.0), velocity: Vec2::new(-0.5, 0.0), omega: 0.0, radius: r, material: 0 }).unwrap();
    for _ in 0..20000 {
        w.step().unwrap();
    }
    let v = w.particles().velocity[1].x - w.particles().velocity[0].x;
    let e = v / 1.0;
    let e_th = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
    assert!((e - e_th).abs() / e_th < 0.01, "e = {e}, expected {e_th}");
}
