//! What to render and how: [`RenderOptions`], and what was made: [`RenderReport`].

use std::path::PathBuf;
use std::str::FromStr;

/// What colours the discs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorBy {
    /// Speed |v| (m/s). The default.
    #[default]
    Speed,
    /// Disc id (insertion order).
    Id,
    /// Sum of the contact-force magnitudes on the disc (N).
    ContactForce,
}

impl ColorBy {
    /// The colour bar's title, with the unit.
    pub fn title(self) -> &'static str {
        match self {
            ColorBy::Speed => "speed (m/s)",
            ColorBy::Id => "disc id",
            ColorBy::ContactForce => "contact force (N)",
        }
    }
}

impl FromStr for ColorBy {
    type Err = String;

    /// `speed`, `id`, or `force` (also `contact-force`, `contact_force`).
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "speed" | "velocity" => Ok(ColorBy::Speed),
            "id" => Ok(ColorBy::Id),
            "force" | "contact-force" | "contact_force" => Ok(ColorBy::ContactForce),
            _ => Err(format!(
                "colour mode '{s}': expected one of speed, id, force"
            )),
        }
    }
}

/// Options of [`crate::render_run`].
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// What colours the discs.
    pub color_by: ColorBy,
    /// Render every `every`-th snapshot (1: all); ignored when `times` is given. ≥ 1.
    pub every: usize,
    /// Frame width (px), at least 64; the height follows from the view box.
    pub width: u32,
    /// Render only the snapshots nearest to these times (s), in this order.
    pub times: Option<Vec<f64>>,
    /// Also put the rendered frames side by side in `DIR/montage.png`.
    pub montage: bool,
    /// Write `DIR/animation.gif`.
    pub gif: bool,
    /// Write `DIR/animation.mp4` when `ffmpeg` is on the PATH.
    pub mp4: bool,
    /// Frames per second of the GIF and the MP4.
    pub fps: u32,
    /// Colour scale (lower, upper), in the unit of `color_by`; `None`: 0 to the largest value
    /// over the rendered frames (for contact forces, the largest of the frames' 99th
    /// percentiles). Values outside are clamped to the ends.
    pub range: Option<(f64, f64)>,
    /// Draw axes with ticks in metres (default true).
    pub axes: bool,
    /// Rectangles drawn over the scene and included in the view (the domain, sources,
    /// sinks); empty by default.
    pub regions: Vec<Region>,
}

/// What a drawn [`Region`] is: it sets the colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RegionKind {
    /// The domain box (grey).
    Domain,
    /// A source, where discs enter (green).
    Source,
    /// A sink, where discs are removed (red).
    Sink,
}

/// A labelled rectangle to draw (m).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// What it is.
    pub kind: RegionKind,
    /// Label drawn at its upper-left corner (e.g. the source's name).
    pub label: String,
    /// Lower-left corner (m).
    pub lo: dem2d_output::Vec2,
    /// Upper-right corner (m).
    pub hi: dem2d_output::Vec2,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            color_by: ColorBy::Speed,
            every: 1,
            width: 800,
            times: None,
            montage: false,
            gif: true,
            mp4: true,
            fps: 10,
            range: None,
            axes: true,
            regions: Vec::new(),
        }
    }
}

/// What [`crate::render_run`] made.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderReport {
    /// The PNG frames, `DIR/frames/frame_NNNNNN.png` with NNNNNN the snapshot number.
    pub frames: Vec<PathBuf>,
    /// Time (s) of each frame's snapshot.
    pub times: Vec<f64>,
    /// Each frame's snapshot, as its number in `particles.pvd`.
    pub snapshots: Vec<usize>,
    /// Frame size (px).
    pub frame_size: (u32, u32),
    /// The colour scale used (lower, upper).
    pub color_range: (f64, f64),
    /// `DIR/animation.gif`, when written.
    pub gif: Option<PathBuf>,
    /// `DIR/animation.mp4`, when written.
    pub mp4: Option<PathBuf>,
    /// Why no MP4 was written (not asked, no ffmpeg on the PATH, ffmpeg failed).
    pub mp4_skipped: Option<String>,
    /// `DIR/montage.png`, when written.
    pub montage: Option<PathBuf>,
}
