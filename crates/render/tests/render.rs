//! Renders a tiny run written with the engine and the output crate, and checks the pictures.

use dem2d_engine::*;
use dem2d_output::{read_snapshot, RunOutput};
use dem2d_render::colormap::viridis;
use dem2d_render::view::View;
use dem2d_render::*;
use std::path::Path;

fn material() -> Material {
    Material {
        name: "m".into(),
        density: 2500.0,
        k_n: 1e5,
        k_s: 1e5,
        friction: 0.45,
        cohesion: 0.0,
        damping: Damping::Ratio(0.1),
    }
}

/// A 0.1 m box without gravity: disc 0 at rest, disc 1 moving at 0.5 m/s, disc 2 at 0.25 m/s;
/// four snapshots 0.02 s apart.
fn tiny_run(dir: &Path) {
    let params = Params {
        dt: 1e-4,
        gravity: Vec2::ZERO,
        ..Params::default()
    };
    let mut w = World::new(params, MaterialTable::new(vec![material()]).unwrap()).unwrap();
    let c = [
        Vec2::new(0.0, 0.0),
        Vec2::new(0.1, 0.0),
        Vec2::new(0.1, 0.1),
        Vec2::new(0.0, 0.1),
    ];
    for k in 0..4 {
        w.add_wall(Wall::fixed(&format!("w{k}"), c[k], c[(k + 1) % 4], 0))
            .unwrap();
    }
    let discs = [
        (Vec2::new(0.02, 0.02), Vec2::ZERO),
        (Vec2::new(0.03, 0.07), Vec2::new(0.5, 0.0)),
        (Vec2::new(0.08, 0.03), Vec2::new(0.0, 0.25)),
    ];
    for (p, v) in discs {
        w.add_disc(DiscInit {
            position: p,
            velocity: v,
            omega: 0.0,
            radius: 0.01,
            material: 0,
        })
        .unwrap();
    }
    let mut out = RunOutput::create(dir, &w, "").unwrap();
    for _ in 0..4 {
        let mut s = w.step_with_summary().unwrap();
        for _ in 0..199 {
            s = w.step_with_summary().unwrap();
        }
        out.record(&w, &s).unwrap();
    }
    out.finish().unwrap();
}

fn decode(path: &Path) -> (u32, u32, Vec<u8>, png::ColorType) {
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut r = png::Decoder::new(f).read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf, info.color_type)
}

fn pixel(img: &(u32, u32, Vec<u8>, png::ColorType), x: f32, y: f32) -> [u8; 3] {
    let ch = match img.3 {
        png::ColorType::Rgba => 4,
        png::ColorType::Rgb => 3,
        c => panic!("{c:?}"),
    };
    let k = ch * (y as usize * img.0 as usize + x as usize);
    [img.2[k], img.2[k + 1], img.2[k + 2]]
}

#[test]
fn frames_gif_and_disc_colours() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    tiny_run(dir);
    let opts = RenderOptions {
        width: 200,
        mp4: false,
        axes: false,
        ..RenderOptions::default()
    };
    let report = render_run(dir, &opts).unwrap();
    assert_eq!(report.frames.len(), 4);
    assert_eq!(report.frames[3], dir.join("frames/frame_000003.png"));
    assert_eq!(
        report.gif.as_deref(),
        Some(dir.join("animation.gif").as_path())
    );
    assert_eq!(report.mp4, None);
    assert!(report.mp4_skipped.is_some());
    let (fw, fh) = report.frame_size;
    assert_eq!(fw, 200);
    assert!(fh > 200 && fh % 2 == 0, "{fh}");
    // the colour scale is 0 .. the fastest disc
    assert!(
        (report.color_range.1 - 0.5).abs() < 1e-9,
        "{:?}",
        report.color_range
    );

    let snap = read_snapshot(&dir.join("particles_000003.vtu")).unwrap();
    let img = decode(&report.frames[3]);
    assert_eq!((img.0, img.1), (fw, fh));
    let view = View::fit(Vec2::ZERO, Vec2::new(0.1, 0.1), 200);
    let speeds = snap.speed();
    for (i, speed) in speeds.iter().enumerate() {
        let (x, y) = view.to_px(snap.position[i]);
        let want = viridis(speed / report.color_range.1);
        assert_eq!(pixel(&img, x, y), want, "disc {i} at ({x}, {y})");
    }
    // the walls are dark, the background white
    let (x, y) = view.to_px(Vec2::new(0.05, 0.0));
    assert!(pixel(&img, x, y).iter().all(|&c| c < 80));
    let (x, y) = view.to_px(Vec2::new(0.05, 0.05));
    assert_eq!(pixel(&img, x, y), [255, 255, 255]);

    // the GIF decodes to 4 frames of the frame size
    let f = std::fs::File::open(dir.join("animation.gif")).unwrap();
    let mut opts = ::gif::DecodeOptions::new();
    opts.set_color_output(::gif::ColorOutput::Indexed);
    let mut dec = opts.read_info(f).unwrap();
    assert_eq!((dec.width() as u32, dec.height() as u32), (fw, fh));
    let mut n = 0;
    while dec.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    assert_eq!(n, 4);
}

#[test]
fn times_montage_and_id_colours() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    tiny_run(dir);
    let opts = RenderOptions {
        width: 160,
        color_by: ColorBy::Id,
        times: Some(vec![0.0, 0.079]),
        montage: true,
        gif: false,
        mp4: false,
        axes: false,
        ..RenderOptions::default()
    };
    let report = render_run(dir, &opts).unwrap();
    assert_eq!(
        report.frames,
        [
            dir.join("frames/frame_000000.png"),
            dir.join("frames/frame_000003.png")
        ]
    );
    assert!(report.gif.is_none());
    assert!(!dir.join("frames/frame_000001.png").exists());
    let m = decode(&dir.join("montage.png"));
    let (fw, fh) = report.frame_size;
    assert_eq!((m.0, m.1), (2 * fw + montage::GAP, fh));
    // disc id 2 has the top colour of the id scale, in the second panel too
    let snap = read_snapshot(&dir.join("particles_000003.vtu")).unwrap();
    let view = View::fit(Vec2::ZERO, Vec2::new(0.1, 0.1), 160);
    let k = snap.id.iter().position(|&i| i == 2).unwrap();
    let (x, y) = view.to_px(snap.position[k]);
    assert_eq!(pixel(&m, x + (fw + montage::GAP) as f32, y), viridis(1.0));
}

#[test]
fn bad_options_and_empty_dirs_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    assert!(render_run(tmp.path(), &RenderOptions::default()).is_err());
    tiny_run(tmp.path());
    let opts = RenderOptions {
        width: 10,
        ..RenderOptions::default()
    };
    let e = render_run(tmp.path(), &opts).unwrap_err().to_string();
    assert!(e.contains("width"), "{e}");
    assert_eq!("force".parse::<ColorBy>().unwrap(), ColorBy::ContactForce);
    assert!("colour".parse::<ColorBy>().is_err());
}

#[test]
fn axes_in_metres_and_regions_in_the_view() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    tiny_run(dir);
    let plain = RenderOptions {
        width: 400,
        gif: false,
        mp4: false,
        axes: false,
        ..RenderOptions::default()
    };
    // a sink region beside the box, 0.1 m to its right: the view grows to hold it
    let sink = Region {
        kind: RegionKind::Sink,
        label: "out".into(),
        lo: Vec2::new(0.15, 0.0),
        hi: Vec2::new(0.2, 0.05),
    };
    let opts = RenderOptions {
        axes: true,
        regions: vec![sink.clone()],
        ..plain.clone()
    };
    let bare = render_run(dir, &plain).unwrap();
    let rep = render_run(dir, &opts).unwrap();
    let style = frame::FrameStyle {
        view: View::fit(Vec2::ZERO, Vec2::new(0.2, 0.1), 400),
        range: rep.color_range,
        title: String::new(),
        time_decimals: 3,
        axes: true,
    };
    let (left, extra) = style.axes_margins();
    assert!(left > 0 && extra > 0);
    assert_eq!(rep.frame_size, style.size());
    assert_eq!(rep.frame_size.1 % 2, 0);
    assert!(
        rep.frame_size.1 < bare.frame_size.1,
        "the wider view is less tall"
    );
    let img = decode(&rep.frames[0]);
    // the x axis: a dark line under the scene from the left margin on, with a tick at x = 0.1 m
    let top = (extra - (8 + 10)) as f32;
    let axis_y = top + style.view.height as f32;
    let (x01, _) = style.view.to_px(Vec2::new(0.1, 0.0));
    let x01 = left as f32 + x01;
    assert!(
        pixel(&img, x01, axis_y + 2.0).iter().all(|&c| c < 80),
        "tick"
    );
    assert!(
        pixel(&img, x01 + 7.0, axis_y + 2.0)
            .iter()
            .all(|&c| c > 200),
        "between ticks"
    );
    assert!(
        pixel(&img, left as f32 + 20.0, axis_y)
            .iter()
            .all(|&c| c < 80),
        "axis line"
    );
    // the sink's dashed outline is red at its left edge's middle (a dash covers it or its
    // neighbours)
    let (sx, sy) = style.view.to_px(Vec2::new(0.15, 0.025));
    let red = (-3..=3).any(|d| {
        let p = pixel(&img, left as f32 + sx, top + sy + d as f32);
        p[0] > 150 && p[1] < 100
    });
    assert!(red, "sink outline");
}
