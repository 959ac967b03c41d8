//! Reading: TOML text → value tree → `--set` overrides → [`ScenarioFile`], with every error
//! located at its key.

use crate::error::{Origin, ScenarioError};
use crate::paths::{format_path, parse_path, Seg, SpanMap};
use crate::schema::ScenarioFile;
use toml::de::DeTable;
use toml::{Table, Value};

/// What errors need to be located: the file's name, its key spans and the overrides.
#[derive(Debug, Clone, Default)]
pub struct Context {
    /// The scenario file's name as given.
    pub file: String,
    spans: SpanMap,
    overrides: Vec<(Vec<Seg>, String)>,
    /// Where long set-up work is reported (nowhere by default).
    pub progress: crate::SetupProgress,
}

impl Context {
    /// An error at `key` (a path like `walls[2].p`, or empty).
    pub fn error(
        &self,
        key: &str,
        problem: impl Into<String>,
        allowed: impl Into<String>,
    ) -> ScenarioError {
        let origin = match parse_path(key) {
            Ok(path) => self.origin_of(&path),
            Err(_) => Origin::Unknown,
        };
        ScenarioError {
            file: self.file.clone(),
            origin,
            key: key.to_string(),
            problem: problem.into(),
            allowed: allowed.into(),
        }
    }

    fn origin_of(&self, path: &[Seg]) -> Origin {
        // A key set (or created) by an override is located at the override.
        let set_by = self
            .overrides
            .iter()
            .filter(|(p, _)| path.starts_with(p))
            .max_by_key(|(p, _)| p.len());
        if let Some((_, text)) = set_by {
            return Origin::Override(text.clone());
        }
        match self.spans.locate(path) {
            Some((line, column)) => Origin::File { line, column },
            None => self
                .overrides
                .iter()
                .find(|(p, _)| p.starts_with(path))
                .map_or(Origin::Unknown, |(_, t)| Origin::Override(t.clone())),
        }
    }
}

/// Parses `text` (the contents of `file`), applies the `--set key=value` overrides and
/// deserialises the result. Never panics.
pub fn read_file(
    text: &str,
    file: &str,
    overrides: &[String],
) -> Result<(ScenarioFile, Context), ScenarioError> {
    let mut ctx = Context {
        file: file.to_string(),
        ..Context::default()
    };
    let blank = text
        .lines()
        .all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'));
    if blank {
        return Err(ScenarioError {
            file: ctx.file.clone(),
            origin: Origin::Unknown,
            key: String::new(),
            problem: if text.trim().is_empty() {
                "the file is empty".into()
            } else {
                "the file holds only comments".into()
            },
            allowed: "a scenario: at least one [[materials]] table and discs, a fill, a lattice \
                      or a source (docs/scenario.md has every key and an example)"
                .into(),
        });
    }
    let doc = DeTable::parse(text).map_err(|e| toml_error(&ctx, text, &e))?;
    ctx.spans = SpanMap::new(text, doc.get_ref());
    let mut table: Table = toml::from_str(text).map_err(|e| toml_error(&ctx, text, &e))?;
    for o in overrides {
        apply_override(&mut table, o, &mut ctx)?;
    }
    let raw: ScenarioFile =
        serde_path_to_error::deserialize(Value::Table(table)).map_err(|e| serde_error(&ctx, e))?;
    Ok((raw, ctx))
}

fn toml_error(ctx: &Context, text: &str, e: &toml::de::Error) -> ScenarioError {
    let origin = e.span().map_or(Origin::Unknown, |s| {
        let map = SpanMap::new(text, &DeTable::default());
        let (line, column) = map.line_col(s.start);
        Origin::File { line, column }
    });
    ScenarioError {
        file: ctx.file.clone(),
        origin,
        key: String::new(),
        problem: format!("not valid TOML: {}", e.message().trim()),
        allowed: "TOML syntax (https://toml.io)".into(),
    }
}

/// Splits `key=value`, parses the value as TOML (a bare word is taken as a string) and sets it
/// in the tree, creating tables on the way.
fn apply_override(table: &mut Table, text: &str, ctx: &mut Context) -> Result<(), ScenarioError> {
    let bad = |problem: String| {
        ScenarioError {
        file: ctx.file.clone(),
        origin: Origin::Override(text.to_string()),
        key: String::new(),
        problem,
        allowed: "`--set key=value`, key a path like `time.end` or `materials[0].k_n`, value a TOML value".into(),
    }
    };
    let Some((key, value)) = text.split_once('=') else {
        return Err(bad(format!("`{text}` has no `=`")));
    };
    let path = parse_path(key).map_err(bad)?;
    let value = parse_value(value.trim());
    let key_text = format_path(&path);
    let located = |problem: String| ScenarioError {
        file: ctx.file.clone(),
        origin: Origin::Override(text.to_string()),
        key: key_text.clone(),
        problem,
        allowed: "a key that exists (array entries must exist before they are set)".into(),
    };
    // `time.dt` and `time.safety_factor` exclude each other: setting one drops the other.
    let time_key = |k: &str| path == [Seg::Key("time".into()), Seg::Key(k.into())];
    for (a, b) in [("dt", "safety_factor"), ("safety_factor", "dt")] {
        if time_key(a) {
            if let Some(Value::Table(t)) = table.get_mut("time") {
                t.remove(b);
            }
        }
    }
    set_path(table, &path, value).map_err(located)?;
    ctx.overrides.push((path, text.to_string()));
    Ok(())
}

fn parse_value(text: &str) -> Value {
    match toml::from_str::<Table>(&format!("v = {text}")) {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| Value::String(text.into())),
        Err(_) => Value::String(text.to_string()),
    }
}

fn set_path(table: &mut Table, path: &[Seg], value: Value) -> Result<(), String> {
    let Some((Seg::Key(first), rest)) = path.split_first() else {
        return Err("a key path starts with a key".into());
    };
    if rest.is_empty() {
        table.insert(first.clone(), value);
        return Ok(());
    }
    let slot = table.entry(first.clone()).or_insert_with(|| match rest[0] {
        Seg::Key(_) => Value::Table(Table::new()),
        Seg::Index(_) => Value::Array(Vec::new()),
    });
    set_in_value(slot, rest, value, first)
}

fn set_in_value(slot: &mut Value, path: &[Seg], value: Value, name: &str) -> Result<(), String> {
    match (&path[0], slot) {
        (Seg::Key(_), Value::Table(t)) => set_path(t, path, value),
        (Seg::Index(i), Value::Array(a)) => {
            let len = a.len();
            let Some(item) = a.get_mut(*i) else {
                return Err(format!(
                    "`{name}` has {len} entr{}, so index {i} does not exist",
                    if len == 1 { "y" } else { "ies" }
                ));
            };
            if path.len() == 1 {
                *item = value;
                Ok(())
            } else {
                set_in_value(item, &path[1..], value, &format!("{name}[{i}]"))
            }
        }
        (Seg::Key(k), other) => Err(format!(
            "`{name}` is a {}, not a table, so it has no key `{k}`",
            other.type_str()
        )),
        (Seg::Index(i), other) => Err(format!(
            "`{name}` is a {}, not an array, so it has no index {i}",
            other.type_str()
        )),
    }
}

/// Turns a serde error into one at its key, with "did you mean" for unknown keys and values.
fn serde_error(ctx: &Context, e: serde_path_to_error::Error<toml::de::Error>) -> ScenarioError {
    let mut path: Vec<Seg> = Vec::new();
    for seg in e.path().iter() {
        match seg {
            serde_path_to_error::Segment::Seq { index } => path.push(Seg::Index(*index)),
            serde_path_to_error::Segment::Map { key } => path.push(Seg::Key(key.clone())),
            serde_path_to_error::Segment::Enum { variant } => path.push(Seg::Key(variant.clone())),
            serde_path_to_error::Segment::Unknown => {}
        }
    }
    let message = e.inner().message().trim().to_string();
    let names: Vec<&str> = message.split('`').skip(1).step_by(2).collect();
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let unknown = rest.split('`').next().unwrap_or_default().to_string();
        if path.last() != Some(&Seg::Key(unknown.clone())) {
            path.push(Seg::Key(unknown.clone()));
        }
        let known = &names[1.min(names.len())..];
        return ctx.error(
            &format_path(&path),
            format!("unknown key `{unknown}`{}", did_you_mean(&unknown, known)),
            allowed_list("keys", known),
        );
    }
    if let Some(rest) = message.strip_prefix("unknown variant `") {
        let unknown = rest.split('`').next().unwrap_or_default().to_string();
        let known = &names[1.min(names.len())..];
        return ctx.error(
            &format_path(&path),
            format!("unknown value `{unknown}`{}", did_you_mean(&unknown, known)),
            allowed_list("values", known),
        );
    }
    if let Some(rest) = message.strip_prefix("missing field `") {
        let missing = rest.split('`').next().unwrap_or_default().to_string();
        let key = format_path(&path);
        let full = if key.is_empty() {
            missing.clone()
        } else {
            format!("{key}.{missing}")
        };
        return ctx.error(
            &full,
            format!("required key `{missing}` is missing"),
            "see docs/scenario.md for the keys of each section",
        );
    }
    let (problem, allowed) = match message.split_once(", expected ") {
        Some((p, a)) => (p.to_string(), a.to_string()),
        None => (message.clone(), String::new()),
    };
    ctx.error(&format_path(&path), problem, friendly_expected(&allowed))
}

fn friendly_expected(expected: &str) -> String {
    match expected {
        "f64" => "a number (SI units)".into(),
        "u64" | "u32" | "usize" => "a whole number ≥ 0".into(),
        "a boolean" => "true or false".into(),
        "fewer elements in array" => "fewer elements (a point or vector is [x, y])".into(),
        _ => expected.to_string(),
    }
}

fn allowed_list(what: &str, known: &[&str]) -> String {
    if known.is_empty() {
        format!("no {what} here")
    } else {
        known
            .iter()
            .map(|k| format!("`{k}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// `" (did you mean `x`?)"` for the closest of `known`, or nothing.
pub(crate) fn did_you_mean(unknown: &str, known: &[&str]) -> String {
    let limit = (unknown.chars().count() / 3).max(1);
    known
        .iter()
        .map(|k| {
            let d = strsim::damerau_levenshtein(unknown, k);
            let jw = strsim::jaro_winkler(unknown, k);
            (d, jw, k)
        })
        .filter(|(d, jw, _)| *d <= limit || *jw > 0.8)
        .min_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)))
        .map_or(String::new(), |(_, _, k)| format!(" (did you mean `{k}`?)"))
}
