//! Fuzzing the scenario parser and validator: arbitrary input must give a
//! `ScenarioError` or a `Scenario`, never a panic, a hang or an allocation blow-up.
//!
//! Two generators, both seeded (a failure names its case and writes the input to
//! `target/fuzz-failure.toml`):
//! - structured TOML built from the real sections and key names, each value of the key's type
//!   most of the time and of any TOML type otherwise, with "interesting" numbers (0, −0, NaN,
//!   ±inf, 1e300, u32::MAX, 1e12, i64::MIN …), unknown and duplicated keys and random `--set`
//!   overrides;
//! - random byte mutations (bit flips, insertions of bytes and TOML tokens, deletions,
//!   duplications, numbers replaced by interesting ones) of the shipped scenarios and of the
//!   malformed corpus in `tests/bad`.
//!
//! A counting allocator records the peak of live heap bytes of each case. `cargo test` runs
//! 20 000 cases; `cargo test -p dem2d-scenario --test fuzz -- --ignored` runs 1 000 000.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The system allocator, counting live bytes and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                let live = LIVE.fetch_add(new_size - layout.size(), Ordering::Relaxed)
                    + (new_size - layout.size());
                PEAK.fetch_max(live, Ordering::Relaxed);
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Most time one case may take.
const CASE_TIME: Duration = Duration::from_secs(5);
/// Most heap one case may hold at once (above what was live before it).
const CASE_HEAP: usize = 512 << 20;

/// SplitMix64.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
    fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The type of a key's value.
#[derive(Clone, Copy)]
enum Kind {
    Float,
    Int,
    Bool,
    Name,
    Word(&'static [&'static str]),
    Pair,
    Region,
    Motion,
    Size,
}

use Kind::*;

const MATERIAL: &[(&str, Kind)] = &[
    ("name", Name),
    ("density", Float),
    ("k_n", Float),
    ("k_s", Float),
    ("friction", Float),
    ("cohesion", Float),
    ("damping_ratio", Float),
    ("beta", Float),
];
const CONTACT: &[(&str, Kind)] = &[
    ("normal_force", Word(&["overlap", "incremental"])),
    ("no_tension", Bool),
    (
        "mass_model",
        Word(&["disc", "sphere", "sphere-disc-inertia"]),
    ),
    ("thickness", Float),
    ("global_damping", Float),
    ("gravity", Pair),
    ("broad_phase", Word(&["verlet", "linked-list"])),
    ("skin", Float),
    ("max_overlap_ratio", Float),
];
const TIME: &[(&str, Kind)] = &[
    ("end", Float),
    ("dt", Float),
    ("safety_factor", Float),
    ("threads", Int),
];
const OUTPUT: &[(&str, Kind)] = &[
    ("interval", Float),
    ("vtu", Bool),
    ("csv", Bool),
    ("plots", Bool),
    ("dir", Name),
    ("checkpoint_interval", Float),
    ("checkpoint_keep", Int),
];
const FIELDS: &[(&str, Kind)] = &[
    ("enabled", Bool),
    ("kernel", Word(&["gaussian", "lucy"])),
    ("width", Float),
    ("spacing", Float),
    ("interval", Float),
    ("window", Int),
    ("profile", Word(&["x", "y", "none"])),
    ("region", Region),
];
const DOMAIN: &[(&str, Kind)] = &[("min", Pair), ("max", Pair)];
const WALL: &[(&str, Kind)] = &[
    ("name", Name),
    ("p", Pair),
    ("q", Pair),
    ("material", Name),
    ("velocity", Pair),
    ("motion", Motion),
];
const BOX: &[(&str, Kind)] = &[
    ("name", Name),
    ("min", Pair),
    ("max", Pair),
    ("material", Name),
];
const DISC: &[(&str, Kind)] = &[
    ("position", Pair),
    ("velocity", Pair),
    ("omega", Float),
    ("radius", Float),
    ("material", Name),
];
const LATTICE: &[(&str, Kind)] = &[
    ("kind", Word(&["square", "hex"])),
    ("origin", Pair),
    ("nx", Int),
    ("ny", Int),
    ("spacing", Float),
    ("radius", Float),
    ("material", Name),
    ("jitter", Float),
    ("velocity", Pair),
    ("seed", Int),
];
const FILL: &[(&str, Kind)] = &[
    ("region", Region),
    ("radius", Float),
    ("size", Size),
    ("count", Int),
    ("fraction", Float),
    ("material", Name),
    ("velocity", Pair),
    ("seed", Int),
    ("attempts", Int),
];
const SOURCE: &[(&str, Kind)] = &[
    ("name", Name),
    ("region", Region),
    ("rate", Float),
    ("initial", Int),
    ("start", Float),
    ("end", Float),
    ("max_count", Int),
    ("velocity", Pair),
    ("omega", Float),
    ("radius", Float),
    ("size", Size),
    ("material", Name),
    ("attempts", Int),
    ("seed", Int),
];
const SINK: &[(&str, Kind)] = &[("name", Name), ("region", Region)];

/// The keys of a table and their types.
type Keys = &'static [(&'static str, Kind)];

/// (section, is an array of tables, keys).
const SECTIONS: &[(&str, bool, Keys)] = &[
    ("domain", false, DOMAIN),
    ("contact", false, CONTACT),
    ("time", false, TIME),
    ("output", false, OUTPUT),
    ("fields", false, FIELDS),
    ("materials", true, MATERIAL),
    ("walls", true, WALL),
    ("boxes", true, BOX),
    ("discs", true, DISC),
    ("lattices", true, LATTICE),
    ("fills", true, FILL),
    ("sources", true, SOURCE),
    ("sinks", true, SINK),
];

const FLOATS: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    0.1,
    0.005,
    0.01,
    1e-5,
    1e-300,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN_POSITIVE,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    2500.0,
    1e5,
    1e12,
    0.8,
    0.999_999,
];

/// Whole numbers. The largest disc counts that pass validation (1000 × 1000 discs) keep a
/// case within its time and heap bounds; counts above the limit of 2·10⁷ initial discs must be
/// refused before anything is allocated.
const INTS: &[i64] = &[
    0,
    1,
    2,
    3,
    5,
    10,
    20,
    100,
    1000,
    65_535,
    20_000_001,
    4_294_967_295,
    4_294_967_296,
    1_000_000_000_000,
    i64::MAX,
    i64::MIN,
    -1,
];

const NAMES: &[&str] = &[
    "glass", "m", "", "box", "floor", "a\\\"b", "é", "\\u0000", "glass ",
];

fn float(rng: &mut Rng) -> String {
    let x = if rng.chance(0.6) {
        *rng.pick(FLOATS)
    } else {
        let e = rng.below(12) as i32 - 8;
        (rng.unit() * 2.0 - 0.5) * 10f64.powi(e)
    };
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:?}")
    }
}

fn int(rng: &mut Rng) -> String {
    if rng.chance(0.8) {
        rng.pick(INTS).to_string()
    } else {
        rng.below(50).to_string()
    }
}

fn pair(rng: &mut Rng) -> String {
    match rng.below(10) {
        0 => format!("[{}]", float(rng)),
        1 => format!("[{}, {}, {}]", float(rng), float(rng), float(rng)),
        _ => format!("[{}, {}]", float(rng), float(rng)),
    }
}

/// A value of any TOML type.
fn any(rng: &mut Rng, depth: u32) -> String {
    match rng.below(if depth > 2 { 6 } else { 8 }) {
        0 => int(rng),
        1 => float(rng),
        2 => if rng.chance(0.5) { "true" } else { "false" }.into(),
        3 => format!("\"{}\"", rng.pick(NAMES)),
        4 => "1979-05-27T07:32:00Z".into(),
        5 => "[]".into(),
        6 => {
            let n = rng.below(4);
            let items: Vec<String> = (0..n).map(|_| any(rng, depth + 1)).collect();
            format!("[{}]", items.join(", "))
        }
        _ => {
            let n = rng.below(3);
            let items: Vec<String> = (0..n)
                .map(|k| format!("k{k} = {}", any(rng, depth + 1)))
                .collect();
            format!("{{ {} }}", items.join(", "))
        }
    }
}

fn typed(rng: &mut Rng, kind: Kind) -> String {
    if rng.chance(0.1) {
        return any(rng, 0);
    }
    match kind {
        Float => float(rng),
        Int => int(rng),
        Bool => if rng.chance(0.5) { "true" } else { "false" }.into(),
        Name => format!("\"{}\"", rng.pick(NAMES)),
        Word(words) => {
            if rng.chance(0.9) {
                format!("\"{}\"", rng.pick(words))
            } else {
                format!("\"{}x\"", rng.pick(words))
            }
        }
        Pair => pair(rng),
        Region => format!("[{}, {}]", pair(rng), pair(rng)),
        Motion => match rng.below(4) {
            0 => format!("{{ constant = {} }}", pair(rng)),
            1 => {
                let n = rng.below(4);
                let pts: Vec<String> = (0..n)
                    .map(|_| format!("[{}, {}, {}]", float(rng), float(rng), float(rng)))
                    .collect();
                format!("{{ piecewise = [{}] }}", pts.join(", "))
            }
            2 => format!(
                "{{ periodic = {{ amplitude = {}, frequency = {}, phase = {} }} }}",
                pair(rng),
                float(rng),
                float(rng)
            ),
            _ => format!("{{ spin = {} }}", float(rng)),
        },
        Size => match rng.below(4) {
            0 => format!("{{ fixed = {} }}", float(rng)),
            1 => format!(
                "{{ uniform = {{ min = {}, max = {} }} }}",
                float(rng),
                float(rng)
            ),
            2 => format!(
                "{{ normal = {{ mean = {}, std_dev = {}, min = {}, max = {} }} }}",
                float(rng),
                float(rng),
                float(rng),
                float(rng)
            ),
            _ => {
                let n = rng.below(4);
                let pts: Vec<String> = (0..n).map(|_| pair(rng)).collect();
                format!("{{ choice = [{}] }}", pts.join(", "))
            }
        },
    }
}

/// The keys of one table: each present with some probability, sometimes misspelled or twice.
fn table_body(rng: &mut Rng, keys: &[(&str, Kind)], out: &mut String) {
    for &(k, kind) in keys {
        if rng.chance(0.65) {
            out.push_str(&format!("{k} = {}\n", typed(rng, kind)));
        }
        if rng.chance(0.01) {
            out.push_str(&format!("{k} = {}\n", typed(rng, kind)));
        }
    }
    if rng.chance(0.05) {
        let (k, _) = rng.pick(keys);
        out.push_str(&format!("{k}s = {}\n", any(rng, 0)));
    }
}

/// A scenario of random structure. A plausible material and end time come first often, so
/// that most cases get past the first checks into the deeper ones.
fn structured(rng: &mut Rng) -> (String, Vec<String>) {
    let mut s = String::new();
    if rng.chance(0.5) {
        s.push_str(&format!("seed = {}\n", int(rng)));
    }
    if rng.chance(0.7) {
        s.push_str(
            "[[materials]]\nname = \"glass\"\ndensity = 2500.0\nk_n = 1e5\n\n[time]\nend = 0.01\n",
        );
        if rng.chance(0.5) {
            table_body(rng, TIME, &mut s);
        }
    }
    for &(name, array, keys) in SECTIONS {
        if array {
            for _ in 0..rng.below(4) {
                s.push_str(&format!("\n[[{name}]]\n"));
                table_body(rng, keys, &mut s);
            }
        } else if rng.chance(0.4) && !(name == "time" && s.contains("[time]")) {
            s.push_str(&format!("\n[{name}]\n"));
            table_body(rng, keys, &mut s);
        }
    }
    if rng.chance(0.02) {
        s.push_str(&format!(
            "\n[{}]\nx = 1\n",
            rng.pick(&["tim", "wall", "extra"])
        ));
    }
    let mut sets = Vec::new();
    for _ in 0..rng.below(3) {
        if rng.chance(0.2) {
            sets.push(
                rng.pick(&["=", "a..b=1", "walls[99999999999].p=1", "time", "[0]=1"])
                    .to_string(),
            );
            continue;
        }
        let &(sec, array, keys) = rng.pick(SECTIONS);
        let &(k, kind) = rng.pick(keys);
        let path = if array {
            format!("{sec}[{}].{k}", rng.below(3))
        } else {
            format!("{sec}.{k}")
        };
        sets.push(format!("{path}={}", typed(rng, kind)));
    }
    (s, sets)
}

const TOKENS: &[&str] = &[
    "[",
    "]",
    "[[",
    "]]",
    "{",
    "}",
    "=",
    "\"",
    "'",
    "\"\"\"",
    ",",
    ".",
    "#",
    "\n",
    "\\",
    "nan",
    "inf",
    "-",
    "1e999",
    "0x",
    "\n[[lattices]]\n",
    "\n[time]\n",
    "\u{feff}",
    "\r",
    "\t",
    "é",
];

fn mutate(rng: &mut Rng, base: &[u8]) -> String {
    let mut b = base.to_vec();
    for _ in 0..1 + rng.below(8) {
        let n = b.len();
        let at = rng.below(n + 1);
        match rng.below(8) {
            0 if n > 0 => b[at.min(n - 1)] ^= 1 << rng.below(8),
            1 if n > 0 => b[at.min(n - 1)] = rng.next() as u8,
            2 => b.insert(at, rng.next() as u8),
            3 => {
                let t = rng.pick(TOKENS).as_bytes();
                b.splice(at..at, t.iter().copied());
            }
            4 => {
                let end = (at + 1 + rng.below(16)).min(n);
                b.drain(at.min(end)..end);
            }
            5 => {
                let end = (at + 1 + rng.below(64)).min(n);
                let piece = b[at.min(end)..end].to_vec();
                let to = rng.below(b.len() + 1);
                b.splice(to..to, piece);
            }
            _ => {
                // A number replaced by an interesting one.
                let digits: Vec<usize> = (0..n).filter(|&i| b[i].is_ascii_digit()).collect();
                if let Some(&i) = digits.get(rng.below(digits.len().max(1))) {
                    let mut j = i;
                    while j < b.len() && (b[j].is_ascii_alphanumeric() || b"._+-".contains(&b[j])) {
                        j += 1;
                    }
                    let with = if rng.chance(0.5) {
                        int(rng)
                    } else {
                        float(rng)
                    };
                    b.splice(i..j, with.bytes());
                }
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// The shipped scenarios and the malformed corpus.
fn corpus() -> Vec<Vec<u8>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in [root.join("../../scenarios"), root.join("tests/bad")] {
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        names.sort();
        files.extend(names.iter().map(|p| std::fs::read(p).unwrap()));
    }
    assert!(files.len() >= 33, "{} corpus files", files.len());
    files
}

/// Statistics of a fuzzing run.
#[derive(Default, Debug)]
struct Stats {
    cases: u64,
    accepted: u64,
    slowest: Duration,
    largest_heap: usize,
}

fn one(case: u64, text: &str, sets: &[String], stats: &mut Stats) {
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let start = Instant::now();
    let result = std::panic::catch_unwind(|| dem2d_scenario::parse_str(text, "fuzz.toml", sets));
    let took = start.elapsed();
    let heap = PEAK.load(Ordering::Relaxed).saturating_sub(before);
    let fail = |why: String| -> ! {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/fuzz-failure.toml");
        let _ = std::fs::write(&path, format!("# --set {sets:?}\n{text}"));
        panic!("case {case}: {why}; input in {}", path.display());
    };
    match result {
        Err(_) => fail("panic".into()),
        Ok(Ok(_)) => stats.accepted += 1,
        Ok(Err(e)) => {
            if e.to_string().is_empty() {
                fail("empty error message".into());
            }
        }
    }
    if took > CASE_TIME {
        fail(format!("took {took:?}"));
    }
    if heap > CASE_HEAP {
        fail(format!("held {heap} bytes of heap at once"));
    }
    stats.cases += 1;
    stats.slowest = stats.slowest.max(took);
    stats.largest_heap = stats.largest_heap.max(heap);
}

fn fuzz(cases: u64, seed: u64) -> Stats {
    let corpus = corpus();
    let mut rng = Rng(seed);
    let mut stats = Stats::default();
    for case in 0..cases {
        if case % 2 == 0 {
            let (text, sets) = structured(&mut rng);
            one(case, &text, &sets, &mut stats);
        } else {
            let base = rng.pick(&corpus).clone();
            let text = mutate(&mut rng, &base);
            one(case, &text, &[], &mut stats);
        }
    }
    stats
}

#[test]
fn fuzz_20_000_cases() {
    let start = Instant::now();
    let s = fuzz(20_000, 1);
    eprintln!("{s:?} in {:?}", start.elapsed());
    assert_eq!(s.cases, 20_000);
    // The generators reach valid scenarios too, not only the first refusal.
    assert!(s.accepted > 100, "{s:?}");
}

#[test]
#[ignore = "1 000 000 cases, a few minutes: cargo test -p dem2d-scenario --test fuzz -- --ignored"]
fn fuzz_1_000_000_cases() {
    let start = Instant::now();
    let s = fuzz(1_000_000, 2);
    eprintln!("{s:?} in {:?}", start.elapsed());
    assert_eq!(s.cases, 1_000_000);
}

#[test]
fn huge_counts_are_refused_without_allocating() {
    let base = "[[materials]]\nname = \"m\"\ndensity = 1.0\nk_n = 1.0\n[time]\nend = 1.0\n\
                [domain]\nmin = [-1e300, -1e300]\nmax = [1e300, 1e300]\n";
    let cases = [
        ("[[lattices]]\nkind = \"square\"\norigin = [0.0, 0.0]\nnx = 1000000000000\nny = 1\nradius = 0.1\nmaterial = \"m\"\n", "lattices[0].nx"),
        ("[[lattices]]\nkind = \"square\"\norigin = [0.0, 0.0]\nnx = 1e12\nny = 1\nradius = 0.1\nmaterial = \"m\"\n", "lattices[0].nx"),
        ("[[lattices]]\nkind = \"hex\"\norigin = [0.0, 0.0]\nnx = 4294967295\nny = 4294967295\nradius = 0.1\nmaterial = \"m\"\n", "lattices[0].nx"),
        ("[[lattices]]\nkind = \"hex\"\norigin = [0.0, 0.0]\nnx = 20000\nny = 1001\nradius = 0.1\nmaterial = \"m\"\n", "lattices[0].nx"),
        ("[[fills]]\nregion = [[0.0, 0.0], [1e9, 1e9]]\nradius = 0.1\ncount = 20000001\nmaterial = \"m\"\n", "fills[0].count"),
        ("[[fills]]\nregion = [[0.0, 0.0], [1e9, 1e9]]\nradius = 0.1\nfraction = 0.5\nmaterial = \"m\"\n", "fills[0].fraction"),
        ("[[fills]]\nregion = [[0.0, 0.0], [1.0, 1.0]]\nradius = 0.1\ncount = 10\nattempts = 4294967295\nmaterial = \"m\"\n", "fills[0].attempts"),
    ];
    for (extra, key) in cases {
        let text = format!("{base}{extra}");
        let before = LIVE.load(Ordering::Relaxed);
        PEAK.store(before, Ordering::Relaxed);
        let start = Instant::now();
        let e = dem2d_scenario::parse_str(&text, "huge.toml", &[]).unwrap_err();
        let heap = PEAK.load(Ordering::Relaxed).saturating_sub(before);
        assert_eq!(e.key, key, "{e}");
        assert!(
            start.elapsed() < Duration::from_secs(1),
            "{key}: {:?}",
            start.elapsed()
        );
        assert!(heap < 16 << 20, "{key}: {heap} bytes");
    }
    // A lattice that cannot fit in the walls is refused before its discs are made.
    let boxed = "[[materials]]\nname = \"m\"\ndensity = 1.0\nk_n = 1.0\n[time]\nend = 1.0\n\
                 [[boxes]]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\nmaterial = \"m\"\n\
                 [[lattices]]\nkind = \"square\"\norigin = [0.1, 0.1]\nnx = 4000\nny = 4000\n\
                 radius = 0.001\nmaterial = \"m\"\n";
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let e = dem2d_scenario::parse_str(boxed, "huge.toml", &[]).unwrap_err();
    assert!(
        e.to_string()
            .contains("reaching outside the walls' bounding box"),
        "{e}"
    );
    assert!(PEAK.load(Ordering::Relaxed).saturating_sub(before) < 16 << 20);
}
