//! The binary layout of a checkpoint (see `docs/restart.md` for the table of fields).
//!
//! ```text
//! offset  size  field
//! 0       8     magic "DEM2DCKP"
//! 8       4     format version (u32)
//! 12      4+n   dem2d version that wrote the file (u32 length, UTF-8)
//! ..      8     body length B (u64)
//! ..      B     body: every field of WorldState, in declaration order
//! ..      4     CRC-32 of every preceding byte
//! ```
//!
//! All integers and floats are little-endian; f64 are stored by their bits (NaN payloads and
//! signed zeros survive). Sequences are a u64 element count followed by the elements; enums a
//! u8 tag followed by the variant's fields; `Option` a u8 0/1 then the value; `bool` a u8 0/1.
//!
//! Writing and reading destructure every engine struct without `..`, so a field added to the
//! engine is a compile error here until the format (and [`FORMAT_VERSION`]) is updated.

use crate::crc::crc32;
use crate::error::CheckpointError;
use dem2d_engine::contact::model::HISTORY_SLOTS;
use dem2d_engine::contact::store::{ContactState, PairList, WallContactList};
use dem2d_engine::*;
use std::path::Path;

/// The first 8 bytes of every checkpoint.
pub const MAGIC: &[u8; 8] = b"DEM2DCKP";

/// Version of the layout written by this build. Version 1 is still read; any other version is
/// refused. Version 2 added rotating and servo walls (motion tags 4, 5) and `wall_q_build`,
/// and, after the fields of version 1, the periodic boundaries (periodic axes, shear rate), the
/// pairs across a periodic seam and the step of the last neighbour-list build; a version-1 file
/// reads as an open domain without those walls. Version 3 added, after every version-2 field,
/// the shapes of the circular-arc walls (a version-2 file has straight walls only). Version 4
/// added, after every version-3 field, the contact models: the materials' model properties,
/// the run-wide choice of sub-models, the `[[interactions]]` overrides and every contact's
/// history slots (an older file has the linear law and no slots).
pub const FORMAT_VERSION: u32 = 4;

/// The oldest format version this build reads.
pub const OLDEST_READABLE_VERSION: u32 = 1;

/// Version of dem2d recorded in the files this build writes.
pub const DEM2D_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Longest dem2d version string accepted in a header (bytes).
const MAX_VERSION_STRING: usize = 256;

// ----- writing ---------------------------------------------------------------------------

/// Appends little-endian values to a buffer.
struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    fn u8(&mut self, x: u8) {
        self.buf.push(x);
    }
    fn u16(&mut self, x: u16) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    fn u32(&mut self, x: u32) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    fn usize(&mut self, x: usize) {
        self.u64(x as u64);
    }
    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    fn bool(&mut self, x: bool) {
        self.u8(x as u8);
    }
    fn vec2(&mut self, v: Vec2) {
        self.f64(v.x);
        self.f64(v.y);
    }
    fn aabb(&mut self, b: &Aabb) {
        self.vec2(b.min);
        self.vec2(b.max);
    }
    fn str(&mut self, s: &str) {
        self.usize(s.len());
        self.buf.extend_from_slice(s.as_bytes());
    }
    fn seq<T>(&mut self, items: &[T], mut f: impl FnMut(&mut Self, &T)) {
        self.usize(items.len());
        for x in items {
            f(self, x);
        }
    }
}

/// Encodes a complete checkpoint file: header, body and CRC-32.
pub fn encode_state(state: &WorldState) -> Vec<u8> {
    encode_state_version(state, FORMAT_VERSION)
}

/// Encodes in format `version` (this one; 2 for a state without arcs, or 1 for a state without
/// rotating or servo walls either: the tests' way to make files of the older layouts).
fn encode_state_version(state: &WorldState, version: u32) -> Vec<u8> {
    let mut body = Writer { buf: Vec::new() };
    write_state(&mut body, state, version);
    let mut w = Writer {
        buf: Vec::with_capacity(body.buf.len() + 64),
    };
    w.buf.extend_from_slice(MAGIC);
    w.u32(version);
    w.u32(DEM2D_VERSION.len() as u32);
    w.buf.extend_from_slice(DEM2D_VERSION.as_bytes());
    w.u64(body.buf.len() as u64);
    w.buf.extend_from_slice(&body.buf);
    let crc = crc32(&w.buf);
    w.u32(crc);
    w.buf
}

fn write_state(w: &mut Writer, s: &WorldState, version: u32) {
    let WorldState {
        params,
        materials,
        material_models,
        choice,
        interactions,
        particles,
        walls,
        pairs,
        wall_contacts,
        sources,
        source_state,
        sinks,
        step,
        next_id,
        x_build,
        wall_p_build,
        wall_q_build,
        max_disp2,
        needs_rebuild,
        builds,
        images,
        build_step,
    } = s;
    write_params(w, params);
    w.seq(materials, write_material);
    write_particles(w, particles);
    w.seq(walls, write_wall);
    write_pairs(w, pairs);
    write_wall_contacts(w, wall_contacts);
    w.seq(sources, write_source);
    w.seq(source_state, write_source_state);
    w.seq(sinks, write_sink);
    w.u64(*step);
    w.u32(*next_id);
    w.seq(x_build, |w, &v| w.vec2(v));
    w.seq(wall_p_build, |w, &v| w.vec2(v));
    if version >= 2 {
        w.seq(wall_q_build, |w, &v| w.vec2(v));
    }
    w.f64(*max_disp2);
    w.bool(*needs_rebuild);
    w.u64(*builds);
    if version >= 2 {
        let p = &params.periodic;
        w.bool(p.x);
        w.bool(p.y);
        w.f64(p.shear_rate);
        write_images(w, images);
        w.u64(*build_step);
        write_held(w, &particles.kind);
        // The mass each sink removed, after the held discs (a file that ends before it was
        // written before sinks counted mass: 0).
        w.seq(sinks, |w, s| w.f64(s.mass_removed));
    }
    if version >= 3 {
        write_arcs(w, walls);
    }
    if version >= 4 {
        w.seq(material_models, write_material_model);
        write_choice(w, choice);
        w.seq(interactions, write_interaction);
        w.seq(&pairs.model, write_model_state);
        w.seq(&wall_contacts.model, write_model_state);
        w.seq(&images.model, write_model_state);
    }
}

// ----- contact models (version 4 on) ----------------------------------------------------

// The model fields are of fixed size, `None` included (a u8 flag and then the value, 0 when
// absent), so that a sequence of them never decodes into more than twice its bytes.

fn write_opt_f64(w: &mut Writer, x: &Option<f64>) {
    w.u8(x.is_some() as u8);
    w.f64(x.unwrap_or(0.0));
}

fn read_opt_f64(r: &mut Reader, what: &str) -> DecodeResult<Option<f64>> {
    let some = r.tag(2, what)? == 1;
    let v = r.f64(what)?;
    Ok(some.then_some(v))
}

/// A material's model properties: nine `Option<f64>` (flag u8 and f64 each, 0 when absent) in
/// declaration order.
fn write_material_model(w: &mut Writer, m: &MaterialModel) {
    let MaterialModel {
        youngs_modulus,
        poisson_ratio,
        restitution,
        rolling_friction,
        rolling_damping,
        surface_energy,
        liquid_volume,
        surface_tension,
        contact_angle,
    } = m;
    for x in [
        youngs_modulus,
        poisson_ratio,
        restitution,
        rolling_friction,
        rolling_damping,
        surface_energy,
        liquid_volume,
        surface_tension,
        contact_angle,
    ] {
        write_opt_f64(w, x);
    }
}

fn read_material_model(r: &mut Reader) -> DecodeResult<MaterialModel> {
    Ok(MaterialModel {
        youngs_modulus: read_opt_f64(r, "material_model.youngs_modulus")?,
        poisson_ratio: read_opt_f64(r, "material_model.poisson_ratio")?,
        restitution: read_opt_f64(r, "material_model.restitution")?,
        rolling_friction: read_opt_f64(r, "material_model.rolling_friction")?,
        rolling_damping: read_opt_f64(r, "material_model.rolling_damping")?,
        surface_energy: read_opt_f64(r, "material_model.surface_energy")?,
        liquid_volume: read_opt_f64(r, "material_model.liquid_volume")?,
        surface_tension: read_opt_f64(r, "material_model.surface_tension")?,
        contact_angle: read_opt_f64(r, "material_model.contact_angle")?,
    })
}

/// The variants of each sub-model in the order of their tags.
const NORMALS: [NormalModel; 2] = [NormalModel::Linear, NormalModel::Hertz];
const TANGENTIALS: [TangentialModel; 2] =
    [TangentialModel::LinearHistory, TangentialModel::Mindlin];
const ROLLINGS: [RollingModel; 3] = [
    RollingModel::None,
    RollingModel::ConstantTorque,
    RollingModel::Epsd,
];
const ADHESIONS: [AdhesionModel; 4] = [
    AdhesionModel::None,
    AdhesionModel::Dmt,
    AdhesionModel::Jkr,
    AdhesionModel::Capillary,
];

/// The tag of `x`: its index in `all` (every variant is listed).
fn tag_of<T: PartialEq>(all: &[T], x: &T) -> u8 {
    all.iter().position(|v| v == x).unwrap_or(0) as u8
}

/// The variant of the tag read next, refused unless it is below `all.len()`.
fn read_variant<T: Copy>(r: &mut Reader, all: &[T], what: &str) -> DecodeResult<T> {
    Ok(all[r.tag(all.len() as u8, what)? as usize])
}

/// The choice of sub-models: four u8 tags (normal 0 linear, 1 hertz; tangential 0
/// linear_history, 1 mindlin; rolling 0 none, 1 constant_torque, 2 epsd; adhesion 0 none,
/// 1 dmt, 2 jkr, 3 capillary).
fn write_choice(w: &mut Writer, c: &ModelChoice) {
    let ModelChoice {
        normal,
        tangential,
        rolling,
        adhesion,
    } = c;
    w.u8(tag_of(&NORMALS, normal));
    w.u8(tag_of(&TANGENTIALS, tangential));
    w.u8(tag_of(&ROLLINGS, rolling));
    w.u8(tag_of(&ADHESIONS, adhesion));
}

fn read_choice(r: &mut Reader) -> DecodeResult<ModelChoice> {
    Ok(ModelChoice {
        normal: read_variant(r, &NORMALS, "choice.normal")?,
        tangential: read_variant(r, &TANGENTIALS, "choice.tangential")?,
        rolling: read_variant(r, &ROLLINGS, "choice.rolling")?,
        adhesion: read_variant(r, &ADHESIONS, "choice.adhesion")?,
    })
}

/// An `[[interactions]]` override: the two material indices (u64), the four sub-models as
/// a flag u8 and their tag u8 each, k_n, k_s, friction, cohesion as `Option<f64>`, the damping
/// (u8 0 none, 1 β, 2 ζ, then an f64), and the model properties: 150 bytes.
fn write_interaction(w: &mut Writer, o: &Interaction) {
    let Interaction {
        materials,
        normal,
        tangential,
        rolling,
        adhesion,
        k_n,
        k_s,
        friction,
        cohesion,
        damping,
        model,
    } = o;
    w.usize(materials[0]);
    w.usize(materials[1]);
    let opt_tag = |w: &mut Writer, t: Option<u8>| {
        w.u8(t.is_some() as u8);
        w.u8(t.unwrap_or(0));
    };
    opt_tag(w, normal.map(|m| tag_of(&NORMALS, &m)));
    opt_tag(w, tangential.map(|m| tag_of(&TANGENTIALS, &m)));
    opt_tag(w, rolling.map(|m| tag_of(&ROLLINGS, &m)));
    opt_tag(w, adhesion.map(|m| tag_of(&ADHESIONS, &m)));
    for x in [k_n, k_s, friction, cohesion] {
        write_opt_f64(w, x);
    }
    let (tag, value) = match damping {
        None => (0, 0.0),
        Some(Damping::Beta(b)) => (1, *b),
        Some(Damping::Ratio(z)) => (2, *z),
    };
    w.u8(tag);
    w.f64(value);
    write_material_model(w, model);
}

fn read_interaction(r: &mut Reader) -> DecodeResult<Interaction> {
    let materials = [
        r.usize("interaction.materials")?,
        r.usize("interaction.materials")?,
    ];
    fn opt<T: Copy>(r: &mut Reader, all: &[T], what: &str) -> DecodeResult<Option<T>> {
        let some = r.tag(2, what)? == 1;
        Ok(Some(read_variant(r, all, what)?).filter(|_| some))
    }
    let normal = opt(r, &NORMALS, "interaction.normal")?;
    let tangential = opt(r, &TANGENTIALS, "interaction.tangential")?;
    let rolling = opt(r, &ROLLINGS, "interaction.rolling")?;
    let adhesion = opt(r, &ADHESIONS, "interaction.adhesion")?;
    let k_n = read_opt_f64(r, "interaction.k_n")?;
    let k_s = read_opt_f64(r, "interaction.k_s")?;
    let friction = read_opt_f64(r, "interaction.friction")?;
    let cohesion = read_opt_f64(r, "interaction.cohesion")?;
    let tag = r.tag(3, "interaction.damping")?;
    let value = r.f64("interaction.damping")?;
    let damping = match tag {
        0 => None,
        1 => Some(Damping::Beta(value)),
        _ => Some(Damping::Ratio(value)),
    };
    let model = read_material_model(r)?;
    Ok(Interaction {
        materials,
        normal,
        tangential,
        rolling,
        adhesion,
        k_n,
        k_s,
        friction,
        cohesion,
        damping,
        model,
    })
}

/// A contact's history slots and its last pure torque: five f64.
fn write_model_state(w: &mut Writer, h: &ModelState) {
    let ModelState { slots, torque } = h;
    for x in slots {
        w.f64(*x);
    }
    w.f64(*torque);
}

fn read_model_state(r: &mut Reader, what: &str) -> DecodeResult<ModelState> {
    let mut slots = [0.0; HISTORY_SLOTS];
    for x in &mut slots {
        *x = r.f64(what)?;
    }
    Ok(ModelState {
        slots,
        torque: r.f64(what)?,
    })
}

/// The arc walls, after every version-2 field: a sequence of (wall index u64, centre (m),
/// radius (m), start (rad), span (rad), side u8: 0 inside, 1 outside), straight walls omitted.
fn write_arcs(w: &mut Writer, walls: &[Wall]) {
    let arcs: Vec<(usize, Arc)> = (walls.iter().enumerate())
        .filter_map(|(k, wall)| wall.as_arc().map(|a| (k, *a)))
        .collect();
    w.seq(&arcs, |w, (k, a)| {
        w.usize(*k);
        w.vec2(a.centre);
        w.f64(a.radius);
        w.f64(a.start);
        w.f64(a.span);
        w.u8(match a.side {
            ArcSide::Inside => 0,
            ArcSide::Outside => 1,
        });
    });
}

/// Reads the arcs of [`write_arcs`] into `walls`.
fn read_arcs(r: &mut Reader, walls: &mut [Wall]) -> DecodeResult<()> {
    let arcs = r.seq(49, "arc walls", |r| {
        let k = r.usize("arc wall index")?;
        let arc = Arc {
            centre: r.vec2("arc.centre")?,
            radius: r.f64("arc.radius")?,
            start: r.f64("arc.start")?,
            span: r.f64("arc.span")?,
            side: match r.tag(2, "arc.side")? {
                0 => ArcSide::Inside,
                _ => ArcSide::Outside,
            },
        };
        Ok((k, arc))
    })?;
    let n = walls.len();
    for (k, arc) in arcs {
        match walls.get_mut(k) {
            Some(w) => w.shape = WallShape::Arc(arc),
            None => return Err(format!("arc wall index {k} of {n} walls")),
        }
    }
    Ok(())
}

/// The held discs, after every other version-2 field: a sequence of (disc index u64, tag u8:
/// 1 fixed, 2 driven followed by wall u16, anchor (m), θ₀ (rad)), free discs omitted.
fn write_held(w: &mut Writer, kind: &[DiscKind]) {
    let held: Vec<(usize, DiscKind)> = (kind.iter().copied().enumerate())
        .filter(|(_, k)| k.is_held())
        .collect();
    w.seq(&held, |w, &(i, k)| {
        w.usize(i);
        match k {
            DiscKind::Free => w.u8(0),
            DiscKind::Fixed => w.u8(1),
            DiscKind::Driven {
                wall,
                anchor,
                theta0,
            } => {
                w.u8(2);
                w.u16(wall);
                w.vec2(anchor);
                w.f64(theta0);
            }
        }
    });
}

/// The held discs of [`write_held`] for `n` discs; a version-2 file that ends before them
/// (written before they were added) has none.
fn read_held(r: &mut Reader, n: usize) -> DecodeResult<Vec<DiscKind>> {
    let mut kind = vec![DiscKind::Free; n];
    if r.remaining() == 0 {
        return Ok(kind);
    }
    let held = r.seq(9, "held discs", |r| {
        let i = r.usize("held disc index")?;
        let k = match r.tag(3, "held disc kind")? {
            0 => DiscKind::Free,
            1 => DiscKind::Fixed,
            _ => DiscKind::Driven {
                wall: r.u16("driven disc wall")?,
                anchor: r.vec2("driven disc anchor")?,
                theta0: r.f64("driven disc theta0")?,
            },
        };
        Ok((i, k))
    })?;
    for (i, k) in held {
        match kind.get_mut(i) {
            Some(slot) => *slot = k,
            None => return Err(format!("held disc index {i} of {n} discs")),
        }
    }
    Ok(kind)
}

fn write_images(w: &mut Writer, p: &ImagePairs) {
    let ImagePairs {
        i,
        j,
        image,
        state,
        f_n,
        model: _, // written after the version-3 fields (see write_state)
    } = p;
    w.seq(i, |w, &x| w.u32(x));
    w.seq(j, |w, &x| w.u32(x));
    w.seq(image, |w, &[a, b]| {
        w.u8(a as u8);
        w.u8(b as u8);
    });
    w.seq(state, write_contact_state);
    w.seq(f_n, |w, &x| w.f64(x));
}

fn read_images(r: &mut Reader) -> DecodeResult<ImagePairs> {
    Ok(ImagePairs {
        i: r.seq(4, "images.i", |r| r.u32("images.i"))?,
        j: r.seq(4, "images.j", |r| r.u32("images.j"))?,
        image: r.seq(2, "images.image", |r| {
            let at = r.pos;
            let a = r.u8("images.image")? as i8;
            let b = r.u8("images.image")? as i8;
            if a.abs() > 8 || b.abs() > 8 {
                return Err(format!(
                    "images.image at byte {at}: ({a}, {b}) is not an image"
                ));
            }
            Ok([a, b])
        })?,
        state: r.seq(32, "images.state", |r| {
            read_contact_state(r, "images.state")
        })?,
        f_n: r.seq(8, "images.f_n", |r| r.f64("images.f_n"))?,
        model: Vec::new(), // read after the version-3 fields (see read_state)
    })
}

fn write_params(w: &mut Writer, p: &Params) {
    let Params {
        dt,
        gravity,
        global_damping,
        normal_force,
        no_tension,
        mass_model,
        broad_phase,
        threads,
        seed,
        max_overlap_ratio,
        domain,
        periodic: _, // written after the version-1 fields (see write_state)
        reorder_interval,
    } = p;
    w.f64(*dt);
    w.vec2(*gravity);
    w.f64(*global_damping);
    w.u8(match normal_force {
        NormalForceMode::Overlap => 0,
        NormalForceMode::Incremental => 1,
    });
    w.bool(*no_tension);
    match *mass_model {
        MassModel::Disc { thickness } => {
            w.u8(0);
            w.f64(thickness);
        }
        MassModel::Sphere => w.u8(1),
        MassModel::SphereMassDiscInertia => w.u8(2),
    }
    match *broad_phase {
        BroadPhase::LinkedList => w.u8(0),
        BroadPhase::VerletCells { skin } => {
            w.u8(1);
            match skin {
                None => w.u8(0),
                Some(s) => {
                    w.u8(1);
                    w.f64(s);
                }
            }
        }
    }
    w.usize(*threads);
    w.u64(*seed);
    w.f64(*max_overlap_ratio);
    match domain {
        None => w.u8(0),
        Some(b) => {
            w.u8(1);
            w.aabb(b);
        }
    }
    w.u32(*reorder_interval);
}

fn write_material(w: &mut Writer, m: &Material) {
    let Material {
        name,
        density,
        k_n,
        k_s,
        friction,
        cohesion,
        damping,
    } = m;
    w.str(name);
    w.f64(*density);
    w.f64(*k_n);
    w.f64(*k_s);
    w.f64(*friction);
    w.f64(*cohesion);
    match *damping {
        Damping::Beta(b) => {
            w.u8(0);
            w.f64(b);
        }
        Damping::Ratio(z) => {
            w.u8(1);
            w.f64(z);
        }
    }
}

fn write_particles(w: &mut Writer, p: &Particles) {
    let Particles {
        id,
        position,
        velocity,
        theta,
        omega,
        radius,
        mass,
        inv_mass,
        inv_inertia,
        material,
        kind: _, // the held discs are written after the version-2 fields (see write_state)
    } = p;
    w.seq(id, |w, &x| w.u32(x));
    w.seq(position, |w, &x| w.vec2(x));
    w.seq(velocity, |w, &x| w.vec2(x));
    w.seq(theta, |w, &x| w.f64(x));
    w.seq(omega, |w, &x| w.f64(x));
    w.seq(radius, |w, &x| w.f64(x));
    w.seq(mass, |w, &x| w.f64(x));
    w.seq(inv_mass, |w, &x| w.f64(x));
    w.seq(inv_inertia, |w, &x| w.f64(x));
    w.seq(material, |w, &x| w.u16(x));
}

fn write_wall(w: &mut Writer, wall: &Wall) {
    let Wall {
        name,
        p,
        q,
        material,
        motion,
        shape: _, // the arcs are written after the version-2 fields (see write_state)
    } = wall;
    w.str(name);
    w.vec2(*p);
    w.vec2(*q);
    w.usize(*material);
    write_motion(w, motion);
}

fn write_motion(w: &mut Writer, motion: &WallMotion) {
    match motion {
        WallMotion::Fixed => w.u8(0),
        WallMotion::Constant(v) => {
            w.u8(1);
            w.vec2(*v);
        }
        WallMotion::Piecewise(segments) => {
            w.u8(2);
            w.seq(segments, |w, &(t, v)| {
                w.f64(t);
                w.vec2(v);
            });
        }
        WallMotion::Periodic {
            amplitude,
            frequency,
            phase,
        } => {
            w.u8(3);
            w.vec2(*amplitude);
            w.f64(*frequency);
            w.f64(*phase);
        }
        WallMotion::Rotation {
            centre,
            omega,
            translation,
        } => {
            w.u8(4);
            w.vec2(*centre);
            w.f64(*omega);
            write_motion(w, translation);
        }
        WallMotion::Servo(Servo {
            pressure,
            direction,
            gain,
            max_speed,
            tangential,
            displacement,
            speed,
        }) => {
            w.u8(5);
            w.f64(*pressure);
            w.vec2(*direction);
            w.f64(*gain);
            w.f64(*max_speed);
            w.vec2(*tangential);
            w.f64(*displacement);
            w.f64(*speed);
        }
    }
}

fn write_contact_state(w: &mut Writer, s: &ContactState) {
    let ContactState { f_s, force, f_t } = s;
    w.f64(*f_s);
    w.vec2(*force);
    w.f64(*f_t);
}

fn write_pairs(w: &mut Writer, p: &PairList) {
    let PairList {
        first,
        j,
        state,
        f_n,
        incremental,
        // Written after the version-3 fields (see write_state); `general` follows from them.
        model: _,
        general: _,
        // A cache of the sweep's, made anew from the records.
        live: _,
    } = p;
    w.seq(first, |w, &x| w.u32(x));
    w.seq(j, |w, &x| w.u32(x));
    w.seq(state, write_contact_state);
    w.seq(f_n, |w, &x| w.f64(x));
    w.bool(*incremental);
}

fn write_wall_contacts(w: &mut Writer, c: &WallContactList) {
    let WallContactList {
        first,
        wall,
        disc,
        state,
        f_n,
        incremental,
        side,
        // As for the pairs.
        model: _,
        general: _,
    } = c;
    w.seq(first, |w, &x| w.u32(x));
    w.seq(wall, |w, &x| w.u16(x));
    w.seq(disc, |w, &x| w.u32(x));
    w.seq(state, write_contact_state);
    w.seq(f_n, |w, &x| w.f64(x));
    w.bool(*incremental);
    w.seq(side, |w, &x| w.u8(x as u8));
}

fn write_source(w: &mut Writer, s: &Source) {
    let Source {
        name,
        region,
        rate,
        initial,
        start,
        end,
        max_count,
        velocity,
        omega,
        size,
        material,
        attempts,
        seed,
    } = s;
    w.str(name);
    w.aabb(region);
    w.f64(*rate);
    w.u32(*initial);
    w.f64(*start);
    w.f64(*end);
    match max_count {
        None => w.u8(0),
        Some(m) => {
            w.u8(1);
            w.u64(*m);
        }
    }
    w.vec2(*velocity);
    w.f64(*omega);
    match size {
        SizeDistribution::Fixed(r) => {
            w.u8(0);
            w.f64(*r);
        }
        SizeDistribution::Uniform { min, max } => {
            w.u8(1);
            w.f64(*min);
            w.f64(*max);
        }
        SizeDistribution::Normal {
            mean,
            std_dev,
            min,
            max,
        } => {
            w.u8(2);
            w.f64(*mean);
            w.f64(*std_dev);
            w.f64(*min);
            w.f64(*max);
        }
        SizeDistribution::Choice(c) => {
            w.u8(3);
            w.seq(c, |w, &(r, weight)| {
                w.f64(r);
                w.f64(weight);
            });
        }
    }
    w.usize(*material);
    w.u32(*attempts);
    w.u64(*seed);
}

fn write_source_state(w: &mut Writer, s: &SourceState) {
    let SourceState {
        owed,
        inserted,
        failed_attempts,
        started,
        rng,
    } = s;
    w.f64(*owed);
    w.u64(*inserted);
    w.u64(*failed_attempts);
    w.bool(*started);
    for x in rng.state() {
        w.u64(x);
    }
}

fn write_sink(w: &mut Writer, s: &Sink) {
    let Sink {
        name,
        region,
        removed,
        mass_removed: _, // written after the held discs (see write_state)
    } = s;
    w.str(name);
    w.aabb(region);
    w.u64(*removed);
}

// ----- reading ---------------------------------------------------------------------------

/// Reads little-endian values from a byte slice; every read is bounds-checked and every length
/// is checked against the bytes that remain before anything is allocated.
struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

/// A decoding failure: what was being read and why.
type DecodeResult<T> = Result<T, String>;

impl<'a> Reader<'a> {
    fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }

    fn take(&mut self, n: usize, what: &str) -> DecodeResult<&'a [u8]> {
        if n > self.remaining() {
            return Err(format!(
                "{what} at byte {} needs {n} bytes, only {} remain",
                self.pos,
                self.remaining()
            ));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn array<const N: usize>(&mut self, what: &str) -> DecodeResult<[u8; N]> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N, what)?);
        Ok(a)
    }

    fn u8(&mut self, what: &str) -> DecodeResult<u8> {
        Ok(self.array::<1>(what)?[0])
    }
    fn u16(&mut self, what: &str) -> DecodeResult<u16> {
        Ok(u16::from_le_bytes(self.array(what)?))
    }
    fn u32(&mut self, what: &str) -> DecodeResult<u32> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }
    fn u64(&mut self, what: &str) -> DecodeResult<u64> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }
    fn usize(&mut self, what: &str) -> DecodeResult<usize> {
        let at = self.pos;
        let x = self.u64(what)?;
        usize::try_from(x).map_err(|_| format!("{what} at byte {at}: {x} does not fit in usize"))
    }
    fn f64(&mut self, what: &str) -> DecodeResult<f64> {
        Ok(f64::from_bits(self.u64(what)?))
    }
    fn bool(&mut self, what: &str) -> DecodeResult<bool> {
        let at = self.pos;
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            x => Err(format!("{what} at byte {at}: {x} is not a bool (0 or 1)")),
        }
    }
    /// An enum tag or an `Option` flag: a u8 below `n`.
    fn tag(&mut self, n: u8, what: &str) -> DecodeResult<u8> {
        let at = self.pos;
        let t = self.u8(what)?;
        if t >= n {
            return Err(format!(
                "{what} at byte {at}: unknown variant tag {t} (expected 0..{n})"
            ));
        }
        Ok(t)
    }
    fn vec2(&mut self, what: &str) -> DecodeResult<Vec2> {
        Ok(Vec2::new(self.f64(what)?, self.f64(what)?))
    }
    fn aabb(&mut self, what: &str) -> DecodeResult<Aabb> {
        Ok(Aabb {
            min: self.vec2(what)?,
            max: self.vec2(what)?,
        })
    }

    /// An element count, refused unless `count × min_size` bytes remain (`min_size` ≥ 1 is the
    /// smallest encoding of one element), so that a corrupted count never allocates more than
    /// the file could describe.
    fn len(&mut self, min_size: usize, what: &str) -> DecodeResult<usize> {
        let at = self.pos;
        let n = self.u64(what)?;
        let need = n.checked_mul(min_size.max(1) as u64);
        match need {
            Some(need) if need <= self.remaining() as u64 => Ok(n as usize),
            _ => Err(format!(
                "{what} at byte {at}: length {n} needs at least {n}×{min_size} bytes, only {} remain",
                self.remaining()
            )),
        }
    }

    fn string(&mut self, what: &str) -> DecodeResult<String> {
        let n = self.len(1, what)?;
        let at = self.pos;
        let bytes = self.take(n, what)?;
        String::from_utf8(bytes.to_vec())
            .map_err(|_| format!("{what} at byte {at}: not valid UTF-8"))
    }

    fn seq<T>(
        &mut self,
        min_size: usize,
        what: &str,
        mut f: impl FnMut(&mut Self) -> DecodeResult<T>,
    ) -> DecodeResult<Vec<T>> {
        let n = self.len(min_size, what)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(f(self)?);
        }
        Ok(v)
    }
}

/// Decodes a complete checkpoint file. `path` only names the file in error messages.
///
/// Checks, in order: the magic bytes, the format version, the length given in the header
/// (truncation), the CRC-32, then decodes the body field by field. Never panics, and never
/// allocates more than a small multiple of `bytes.len()`.
pub fn decode_state(bytes: &[u8], path: &Path) -> Result<WorldState, CheckpointError> {
    let path_buf = || path.to_path_buf();
    let truncated = |detail: String| CheckpointError::Truncated {
        path: path_buf(),
        detail,
    };
    let malformed = |detail: String| CheckpointError::Malformed {
        path: path_buf(),
        detail,
    };
    if bytes.len() < MAGIC.len() {
        return Err(if MAGIC.starts_with(bytes) && !bytes.is_empty() {
            truncated(format!("{} bytes, not even the magic bytes", bytes.len()))
        } else if bytes.is_empty() {
            truncated("the file is empty".into())
        } else {
            CheckpointError::NotACheckpoint { path: path_buf() }
        });
    }
    if &bytes[..MAGIC.len()] != MAGIC {
        return Err(CheckpointError::NotACheckpoint { path: path_buf() });
    }
    let mut r = Reader { buf: bytes, pos: 8 };
    let version = r
        .u32("format version")
        .map_err(|_| truncated(format!("{} bytes, the header is incomplete", bytes.len())))?;
    // The dem2d version string that follows the format version is part of every version's
    // header, as is the CRC-32 of everything before the last 4 bytes.
    let writer = read_version_string(&mut r);
    if !(OLDEST_READABLE_VERSION..=FORMAT_VERSION).contains(&version) {
        let crc_ok = bytes.len() >= 16 && {
            let (data, tail) = bytes.split_at(bytes.len() - 4);
            crc32(data).to_le_bytes() == tail
        };
        if !crc_ok {
            return Err(malformed(format!(
                "the header claims format version {version} but the file's checksum does not \
                 match: the file is corrupted (or from a dem2d that cannot be identified)"
            )));
        }
        return Err(CheckpointError::Version {
            path: path_buf(),
            found: version,
            expected: FORMAT_VERSION,
            writer: writer.ok(),
        });
    }
    writer.map_err(|e| match e {
        HeaderError::Short => truncated(format!("{} bytes, the header is incomplete", bytes.len())),
        HeaderError::Bad(e) => malformed(e),
    })?;
    let body_len = r
        .u64("body length")
        .map_err(|_| truncated(format!("{} bytes, the header is incomplete", bytes.len())))?;
    let header_len = r.pos as u64;
    let expected = header_len
        .checked_add(body_len)
        .and_then(|x| x.checked_add(4));
    let actual = bytes.len() as u64;
    match expected {
        Some(e) if e == actual => {}
        Some(e) if e > actual => {
            return Err(truncated(format!(
                "{actual} bytes, the header says {e} (the end is missing)"
            )))
        }
        Some(e) => {
            return Err(malformed(format!(
                "{actual} bytes, the header says {e} ({} unexpected bytes at the end)",
                actual - e
            )))
        }
        None => {
            return Err(truncated(format!(
                "{actual} bytes, the header gives an impossible body length {body_len}"
            )))
        }
    }
    let (data, tail) = bytes.split_at(bytes.len() - 4);
    let stored = u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    let computed = crc32(data);
    if stored != computed {
        return Err(CheckpointError::Checksum {
            path: path_buf(),
            stored,
            computed,
        });
    }
    let mut body = Reader {
        buf: data,
        pos: r.pos,
    };
    let state = read_state(&mut body, version).map_err(malformed)?;
    if body.remaining() != 0 {
        return Err(malformed(format!(
            "{} unread bytes after the last field",
            body.remaining()
        )));
    }
    check_state(&state).map_err(malformed)?;
    Ok(state)
}

/// Why the dem2d version string of a header could not be read.
enum HeaderError {
    /// The file ends inside it.
    Short,
    /// It is too long or not UTF-8.
    Bad(String),
}

fn read_version_string(r: &mut Reader) -> Result<String, HeaderError> {
    let at = r.pos;
    let n = r
        .u32("dem2d version length")
        .map_err(|_| HeaderError::Short)? as usize;
    if n > MAX_VERSION_STRING {
        return Err(HeaderError::Bad(format!(
            "dem2d version at byte {at}: length {n} is longer than {MAX_VERSION_STRING}"
        )));
    }
    let bytes = r.take(n, "dem2d version").map_err(|_| HeaderError::Short)?;
    String::from_utf8(bytes.to_vec())
        .map_err(|_| HeaderError::Bad("dem2d version: not valid UTF-8".into()))
}

/// Checks that `World::from_state` does not make but that the engine relies on: a source's
/// size distribution and rate (validated by `World::add_source` only), one side per wall
/// candidate (indexed alongside `wall` by the next neighbour-list build), and every pair's
/// second disc within the rows of the list (the sweep indexes discs by it).
fn check_state(s: &WorldState) -> DecodeResult<()> {
    let rows = s.pairs.discs();
    if let Some(k) = s.pairs.j.iter().position(|&j| j as usize >= rows) {
        // World::from_state checks j against the rows; refused here with the file's context.
        return Err(format!(
            "pairs: second disc {} of pair {k} is beyond the {rows} rows of the list",
            s.pairs.j[k]
        ));
    }
    let wc = &s.wall_contacts;
    if wc.side.len() != wc.wall.len() {
        return Err(format!(
            "wall_contacts: {} sides for {} candidates",
            wc.side.len(),
            wc.wall.len()
        ));
    }
    for src in &s.sources {
        src.size
            .validate()
            .map_err(|e| format!("source '{}': {e}", src.name))?;
        if !(src.rate.is_finite() && src.rate >= 0.0) {
            return Err(format!(
                "source '{}': rate {} must be finite and ≥ 0",
                src.name, src.rate
            ));
        }
    }
    Ok(())
}

fn read_state(r: &mut Reader, version: u32) -> DecodeResult<WorldState> {
    let mut params = read_params(r)?;
    let materials = r.seq(57, "materials", read_material)?;
    let mut particles = read_particles(r)?;
    let mut walls = r.seq(49, "walls", |r| read_wall(r, version))?;
    let mut pairs = read_pairs(r)?;
    let mut wall_contacts = read_wall_contacts(r)?;
    let sources = r.seq(122, "sources", read_source)?;
    let source_state = r.seq(57, "source states", read_source_state)?;
    let sinks = r.seq(48, "sinks", read_sink)?;
    let step = r.u64("step")?;
    let next_id = r.u32("next_id")?;
    let x_build = r.seq(16, "x_build", |r| r.vec2("x_build"))?;
    let wall_p_build = r.seq(16, "wall_p_build", |r| r.vec2("wall_p_build"))?;
    let wall_q_build = if version >= 2 {
        r.seq(16, "wall_q_build", |r| r.vec2("wall_q_build"))?
    } else {
        // Version 1 walls only translate: the end keeps its offset from the start.
        (wall_p_build.iter().zip(&walls))
            .map(|(&p, w)| p + (w.q - w.p))
            .collect()
    };
    let max_disp2 = r.f64("max_disp2")?;
    let needs_rebuild = r.bool("needs_rebuild")?;
    let builds = r.u64("builds")?;
    let (images, build_step) = if version >= 2 {
        params.periodic = Periodicity {
            x: r.bool("params.periodic.x")?,
            y: r.bool("params.periodic.y")?,
            shear_rate: r.f64("params.periodic.shear_rate")?,
        };
        (read_images(r)?, r.u64("build_step")?)
    } else {
        (ImagePairs::default(), 0)
    };
    particles.kind = if version >= 2 {
        read_held(r, particles.id.len())?
    } else {
        vec![DiscKind::Free; particles.id.len()]
    };
    let mut sinks = sinks;
    // The sinks' masses: always in version 3; in version 2 only in files written once sinks
    // counted mass (older ones end before it: 0).
    if version >= 3 || (version >= 2 && r.remaining() > 0) {
        let mass = r.seq(8, "sink masses removed", |r| r.f64("sink.mass_removed"))?;
        if mass.len() != sinks.len() {
            return Err(format!(
                "{} sink masses for {} sinks",
                mass.len(),
                sinks.len()
            ));
        }
        for (s, m) in sinks.iter_mut().zip(mass) {
            s.mass_removed = m;
        }
    }
    if version >= 3 {
        read_arcs(r, &mut walls)?;
    }
    let mut images = images;
    // Before version 4: the linear law everywhere, no overrides, no history slots.
    let (material_models, choice, interactions) = if version >= 4 {
        let models = r.seq(81, "material models", read_material_model)?;
        let choice = read_choice(r)?;
        let interactions = r.seq(150, "interactions", read_interaction)?;
        pairs.model = r.seq(40, "pairs.model", |r| read_model_state(r, "pairs.model"))?;
        wall_contacts.model = r.seq(40, "wall_contacts.model", |r| {
            read_model_state(r, "wall_contacts.model")
        })?;
        images.model = r.seq(40, "images.model", |r| read_model_state(r, "images.model"))?;
        (models, choice, interactions)
    } else {
        (
            vec![MaterialModel::default(); materials.len()],
            ModelChoice::default(),
            Vec::new(),
        )
    };
    if material_models.len() != materials.len() {
        return Err(format!(
            "{} material model property sets for {} materials",
            material_models.len(),
            materials.len()
        ));
    }
    let general =
        !(pairs.model.is_empty() && wall_contacts.model.is_empty() && images.model.is_empty());
    let slots_ok = |n: usize, m: usize| m == n || m == 0;
    if general
        && !(slots_ok(pairs.j.len(), pairs.model.len())
            && slots_ok(wall_contacts.wall.len(), wall_contacts.model.len())
            && slots_ok(images.i.len(), images.model.len()))
    {
        return Err(format!(
            "contact-model history slots: {} for {} pairs, {} for {} wall candidates, {} for \
             {} image pairs",
            pairs.model.len(),
            pairs.j.len(),
            wall_contacts.model.len(),
            wall_contacts.wall.len(),
            images.model.len(),
            images.i.len()
        ));
    }
    pairs.general = general;
    wall_contacts.general = general;
    Ok(WorldState {
        params,
        materials,
        material_models,
        choice,
        interactions,
        particles,
        walls,
        pairs,
        wall_contacts,
        sources,
        source_state,
        sinks,
        step,
        next_id,
        x_build,
        wall_p_build,
        wall_q_build,
        max_disp2,
        needs_rebuild,
        builds,
        images,
        build_step,
    })
}

fn read_params(r: &mut Reader) -> DecodeResult<Params> {
    let dt = r.f64("params.dt")?;
    let gravity = r.vec2("params.gravity")?;
    let global_damping = r.f64("params.global_damping")?;
    let normal_force = match r.tag(2, "params.normal_force")? {
        0 => NormalForceMode::Overlap,
        _ => NormalForceMode::Incremental,
    };
    let no_tension = r.bool("params.no_tension")?;
    let mass_model = match r.tag(3, "params.mass_model")? {
        0 => MassModel::Disc {
            thickness: r.f64("params.mass_model.thickness")?,
        },
        1 => MassModel::Sphere,
        _ => MassModel::SphereMassDiscInertia,
    };
    let broad_phase = match r.tag(2, "params.broad_phase")? {
        0 => BroadPhase::LinkedList,
        _ => BroadPhase::VerletCells {
            skin: match r.tag(2, "params.broad_phase.skin")? {
                0 => None,
                _ => Some(r.f64("params.broad_phase.skin")?),
            },
        },
    };
    let threads = r.usize("params.threads")?;
    let seed = r.u64("params.seed")?;
    let max_overlap_ratio = r.f64("params.max_overlap_ratio")?;
    let domain = match r.tag(2, "params.domain")? {
        0 => None,
        _ => Some(r.aabb("params.domain")?),
    };
    let reorder_interval = r.u32("params.reorder_interval")?;
    Ok(Params {
        dt,
        gravity,
        global_damping,
        normal_force,
        no_tension,
        mass_model,
        broad_phase,
        threads,
        seed,
        max_overlap_ratio,
        domain,
        periodic: Periodicity::default(), // read after the version-1 fields (read_state)
        reorder_interval,
    })
}

fn read_material(r: &mut Reader) -> DecodeResult<Material> {
    let name = r.string("material.name")?;
    let density = r.f64("material.density")?;
    let k_n = r.f64("material.k_n")?;
    let k_s = r.f64("material.k_s")?;
    let friction = r.f64("material.friction")?;
    let cohesion = r.f64("material.cohesion")?;
    let damping = match r.tag(2, "material.damping")? {
        0 => Damping::Beta(r.f64("material.damping")?),
        _ => Damping::Ratio(r.f64("material.damping")?),
    };
    Ok(Material {
        name,
        density,
        k_n,
        k_s,
        friction,
        cohesion,
        damping,
    })
}

fn read_particles(r: &mut Reader) -> DecodeResult<Particles> {
    Ok(Particles {
        id: r.seq(4, "particles.id", |r| r.u32("particles.id"))?,
        position: r.seq(16, "particles.position", |r| r.vec2("particles.position"))?,
        velocity: r.seq(16, "particles.velocity", |r| r.vec2("particles.velocity"))?,
        theta: r.seq(8, "particles.theta", |r| r.f64("particles.theta"))?,
        omega: r.seq(8, "particles.omega", |r| r.f64("particles.omega"))?,
        radius: r.seq(8, "particles.radius", |r| r.f64("particles.radius"))?,
        mass: r.seq(8, "particles.mass", |r| r.f64("particles.mass"))?,
        inv_mass: r.seq(8, "particles.inv_mass", |r| r.f64("particles.inv_mass"))?,
        inv_inertia: r.seq(8, "particles.inv_inertia", |r| {
            r.f64("particles.inv_inertia")
        })?,
        material: r.seq(2, "particles.material", |r| r.u16("particles.material"))?,
        kind: Vec::new(), // filled by read_state
    })
}

fn read_wall(r: &mut Reader, version: u32) -> DecodeResult<Wall> {
    let name = r.string("wall.name")?;
    let p = r.vec2("wall.p")?;
    let q = r.vec2("wall.q")?;
    let material = r.usize("wall.material")?;
    let motion = read_motion(r, version, true)?;
    Ok(Wall {
        name,
        p,
        q,
        material,
        motion,
        shape: WallShape::Segment, // arcs from version 3 on, set by read_state
    })
}

/// A wall's motion; rotations and servos from version 2 on, and not inside a rotation.
fn read_motion(r: &mut Reader, version: u32, outer: bool) -> DecodeResult<WallMotion> {
    let tags = if version >= 2 && outer { 6 } else { 4 };
    Ok(match r.tag(tags, "wall.motion")? {
        0 => WallMotion::Fixed,
        1 => WallMotion::Constant(r.vec2("wall.motion.velocity")?),
        2 => WallMotion::Piecewise(r.seq(24, "wall.motion.segments", |r| {
            Ok((
                r.f64("wall.motion.t_start")?,
                r.vec2("wall.motion.velocity")?,
            ))
        })?),
        3 => WallMotion::Periodic {
            amplitude: r.vec2("wall.motion.amplitude")?,
            frequency: r.f64("wall.motion.frequency")?,
            phase: r.f64("wall.motion.phase")?,
        },
        4 => WallMotion::Rotation {
            centre: r.vec2("wall.motion.centre")?,
            omega: r.f64("wall.motion.omega")?,
            translation: Box::new(read_motion(r, version, false)?),
        },
        _ => WallMotion::Servo(Servo {
            pressure: r.f64("wall.motion.pressure")?,
            direction: r.vec2("wall.motion.direction")?,
            gain: r.f64("wall.motion.gain")?,
            max_speed: r.f64("wall.motion.max_speed")?,
            tangential: r.vec2("wall.motion.tangential")?,
            displacement: r.f64("wall.motion.displacement")?,
            speed: r.f64("wall.motion.speed")?,
        }),
    })
}

fn read_contact_state(r: &mut Reader, what: &str) -> DecodeResult<ContactState> {
    Ok(ContactState {
        f_s: r.f64(what)?,
        force: r.vec2(what)?,
        f_t: r.f64(what)?,
    })
}

fn read_pairs(r: &mut Reader) -> DecodeResult<PairList> {
    Ok(PairList {
        first: r.seq(4, "pairs.first", |r| r.u32("pairs.first"))?,
        j: r.seq(4, "pairs.j", |r| r.u32("pairs.j"))?,
        state: r.seq(32, "pairs.state", |r| read_contact_state(r, "pairs.state"))?,
        f_n: r.seq(8, "pairs.f_n", |r| r.f64("pairs.f_n"))?,
        incremental: r.bool("pairs.incremental")?,
        model: Vec::new(),
        general: false,
        live: Default::default(),
    })
}

fn read_wall_contacts(r: &mut Reader) -> DecodeResult<WallContactList> {
    Ok(WallContactList {
        first: r.seq(4, "wall_contacts.first", |r| r.u32("wall_contacts.first"))?,
        wall: r.seq(2, "wall_contacts.wall", |r| r.u16("wall_contacts.wall"))?,
        disc: r.seq(4, "wall_contacts.disc", |r| r.u32("wall_contacts.disc"))?,
        state: r.seq(32, "wall_contacts.state", |r| {
            read_contact_state(r, "wall_contacts.state")
        })?,
        f_n: r.seq(8, "wall_contacts.f_n", |r| r.f64("wall_contacts.f_n"))?,
        incremental: r.bool("wall_contacts.incremental")?,
        model: Vec::new(),
        general: false,
        side: r.seq(1, "wall_contacts.side", |r| {
            let at = r.pos;
            match r.u8("wall_contacts.side")? as i8 {
                s @ -1..=1 => Ok(s),
                s => Err(format!(
                    "wall_contacts.side at byte {at}: {s} is not a side (-1, 0 or 1)"
                )),
            }
        })?,
    })
}

fn read_source(r: &mut Reader) -> DecodeResult<Source> {
    let name = r.string("source.name")?;
    let region = r.aabb("source.region")?;
    let rate = r.f64("source.rate")?;
    let initial = r.u32("source.initial")?;
    let start = r.f64("source.start")?;
    let end = r.f64("source.end")?;
    let max_count = match r.tag(2, "source.max_count")? {
        0 => None,
        _ => Some(r.u64("source.max_count")?),
    };
    let velocity = r.vec2("source.velocity")?;
    let omega = r.f64("source.omega")?;
    let size = match r.tag(4, "source.size")? {
        0 => SizeDistribution::Fixed(r.f64("source.size.radius")?),
        1 => SizeDistribution::Uniform {
            min: r.f64("source.size.min")?,
            max: r.f64("source.size.max")?,
        },
        2 => SizeDistribution::Normal {
            mean: r.f64("source.size.mean")?,
            std_dev: r.f64("source.size.std_dev")?,
            min: r.f64("source.size.min")?,
            max: r.f64("source.size.max")?,
        },
        _ => SizeDistribution::Choice(r.seq(16, "source.size.choices", |r| {
            Ok((r.f64("source.size.radius")?, r.f64("source.size.weight")?))
        })?),
    };
    let material = r.usize("source.material")?;
    let attempts = r.u32("source.attempts")?;
    let seed = r.u64("source.seed")?;
    Ok(Source {
        name,
        region,
        rate,
        initial,
        start,
        end,
        max_count,
        velocity,
        omega,
        size,
        material,
        attempts,
        seed,
    })
}

fn read_source_state(r: &mut Reader) -> DecodeResult<SourceState> {
    let owed = r.f64("source_state.owed")?;
    let inserted = r.u64("source_state.inserted")?;
    let failed_attempts = r.u64("source_state.failed_attempts")?;
    let started = r.bool("source_state.started")?;
    let mut s = [0u64; 4];
    for x in &mut s {
        *x = r.u64("source_state.rng")?;
    }
    Ok(SourceState {
        owed,
        inserted,
        failed_attempts,
        started,
        rng: Rng::from_state(s),
    })
}

fn read_sink(r: &mut Reader) -> DecodeResult<Sink> {
    Ok(Sink {
        name: r.string("sink.name")?,
        region: r.aabb("sink.region")?,
        removed: r.u64("sink.removed")?,
        mass_removed: 0.0, // read after the held discs (see read_state)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A world with a fixed and a translating wall and discs touching them, stepped a little.
    fn translating_world() -> World {
        let m = Material {
            name: "m".into(),
            density: 2500.0,
            k_n: 1e5,
            k_s: 1e5,
            friction: 0.4,
            cohesion: 0.0,
            damping: Damping::Ratio(0.2),
        };
        let params = Params {
            dt: 1e-5,
            threads: 1,
            ..Params::default()
        };
        let mut w = World::new(params, MaterialTable::new(vec![m]).unwrap()).unwrap();
        let floor = Wall::fixed("floor", Vec2::new(-0.1, 0.0), Vec2::new(0.1, 0.0), 0);
        w.add_wall(floor).unwrap();
        let mut paddle = Wall::fixed("paddle", Vec2::new(0.05, 0.0), Vec2::new(0.05, 0.05), 0);
        paddle.motion = WallMotion::Constant(Vec2::new(-0.1, 0.0));
        w.add_wall(paddle).unwrap();
        for k in 0..8 {
            let x = Vec2::new(-0.035 + 0.01 * k as f64, 0.0049);
            w.add_disc(DiscInit::at_rest(x, 0.005, 0)).unwrap();
        }
        for _ in 0..300 {
            w.step().unwrap();
        }
        w
    }

    #[test]
    fn version_1_files_are_read_and_resume_the_same() {
        let world = translating_world();
        let state = world.to_state();
        let path = Path::new("v1.bin");
        let v1 = encode_state_version(&state, 1);
        assert_eq!(u32::from_le_bytes([v1[8], v1[9], v1[10], v1[11]]), 1);
        let read = decode_state(&v1, path).unwrap();
        // The end points at the last build follow from the start points for translations.
        assert_eq!(read.wall_q_build, state.wall_q_build);
        let (mut a, mut b) = (
            World::from_state(state).unwrap(),
            World::from_state(read).unwrap(),
        );
        for _ in 0..300 {
            a.step().unwrap();
            b.step().unwrap();
        }
        assert_eq!(a.state_hash(), b.state_hash());
        // Version 4 is what this build writes.
        let v4 = encode_state(&a.to_state());
        assert_eq!(u32::from_le_bytes([v4[8], v4[9], v4[10], v4[11]]), 4);
    }

    /// Encodes the translating world in format `version`, reads it back, and checks that
    /// both states resume the same; returns the state read.
    fn resumes_the_same(version: u32) -> WorldState {
        let state = translating_world().to_state();
        let old = encode_state_version(&state, version);
        assert_eq!(
            u32::from_le_bytes([old[8], old[9], old[10], old[11]]),
            version
        );
        let read = decode_state(&old, Path::new("old.bin")).unwrap();
        assert_eq!(read.walls, state.walls);
        let (mut a, mut b) = (
            World::from_state(state).unwrap(),
            World::from_state(read.clone()).unwrap(),
        );
        for _ in 0..300 {
            a.step().unwrap();
            b.step().unwrap();
        }
        assert_eq!(a.state_hash(), b.state_hash());
        read
    }

    #[test]
    fn version_2_and_3_files_are_read_and_resume_the_same() {
        resumes_the_same(2);
        // Before version 4: the linear law, no overrides, no history slots.
        let read = resumes_the_same(3);
        assert_eq!(read.choice, ModelChoice::default());
        assert!(read.interactions.is_empty() && read.pairs.model.is_empty());
        assert_eq!(read.material_models, vec![MaterialModel::default()]);
    }

    #[test]
    fn version_1_has_no_rotation_or_servo_tags() {
        let mut world = translating_world().to_state();
        world.walls[1].motion = WallMotion::Rotation {
            centre: Vec2::ZERO,
            omega: 1.0,
            translation: Box::new(WallMotion::Fixed),
        };
        let v1 = encode_state_version(&world, 1);
        let e = decode_state(&v1, Path::new("x.bin"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("wall.motion") && e.contains("unknown variant tag 4"),
            "{e}"
        );
        let v2 = encode_state(&world);
        let back = decode_state(&v2, Path::new("x.bin")).unwrap();
        assert_eq!(back.walls[1].motion, world.walls[1].motion);
    }
}
