//! Key paths (`walls[2].p`): parsing, printing, and the map from each key of the file to its
//! line and column.

use std::collections::HashMap;
use toml::de::{DeTable, DeValue};

/// One step of a key path.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Seg {
    /// A table key.
    Key(String),
    /// An array index.
    Index(usize),
}

/// Prints a path TOML style: `a.b[2].c`.
pub fn format_path(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                let bare = !k.is_empty()
                    && k.chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
                if bare {
                    s.push_str(k);
                } else {
                    s.push_str(&format!("{k:?}"));
                }
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Parses `a.b[2].c` (bare keys, indices in brackets). Errors say what is wrong.
pub fn parse_path(text: &str) -> Result<Vec<Seg>, String> {
    let mut out = Vec::new();
    let mut chars = text.trim().chars().peekable();
    let mut expect_key = true;
    while let Some(&c) = chars.peek() {
        if c == '[' {
            chars.next();
            let mut digits = String::new();
            for d in chars.by_ref() {
                if d == ']' {
                    break;
                }
                digits.push(d);
            }
            let i: usize = digits
                .trim()
                .parse()
                .map_err(|_| format!("`[{digits}]` in `{text}` is not an array index"))?;
            if out.is_empty() {
                return Err(format!("`{text}` must start with a key, not an index"));
            }
            out.push(Seg::Index(i));
            expect_key = false;
        } else if c == '.' {
            chars.next();
            if expect_key {
                return Err(format!("`{text}` has an empty key"));
            }
            expect_key = true;
        } else {
            if !expect_key {
                return Err(format!("`{text}`: expected `.` or `[` before `{c}`"));
            }
            let mut key = String::new();
            while let Some(&k) = chars.peek() {
                if k == '.' || k == '[' {
                    break;
                }
                key.push(k);
                chars.next();
            }
            let key = key.trim().to_string();
            if key.is_empty() {
                return Err(format!("`{text}` has an empty key"));
            }
            out.push(Seg::Key(key));
            expect_key = false;
        }
    }
    if out.is_empty() || expect_key {
        return Err(format!(
            "`{text}` is not a key path like `time.end` or `walls[0].p`"
        ));
    }
    Ok(out)
}

/// Line and column (1-based) of every key and value of a document.
#[derive(Debug, Default, Clone)]
pub struct SpanMap {
    spans: HashMap<Vec<Seg>, std::ops::Range<usize>>,
    line_starts: Vec<usize>,
    text: String,
}

impl SpanMap {
    /// Builds the map of a parsed document (`text` is its source).
    pub fn new(text: &str, doc: &DeTable<'_>) -> Self {
        let mut map = Self {
            spans: HashMap::new(),
            line_starts: std::iter::once(0)
                .chain(text.match_indices('\n').map(|(i, _)| i + 1))
                .collect(),
            text: text.to_string(),
        };
        let mut path = Vec::new();
        map.walk_table(doc, &mut path);
        map
    }

    fn walk_table(&mut self, t: &DeTable<'_>, path: &mut Vec<Seg>) {
        for (k, v) in t {
            path.push(Seg::Key(k.get_ref().to_string()));
            self.spans.insert(path.clone(), k.span());
            self.walk_value(v.get_ref(), v.span(), path, false);
            path.pop();
        }
    }

    fn walk_value(
        &mut self,
        v: &DeValue<'_>,
        span: std::ops::Range<usize>,
        path: &mut Vec<Seg>,
        record: bool,
    ) {
        if record {
            self.spans.insert(path.clone(), span);
        }
        match v {
            DeValue::Table(t) => self.walk_table(t, path),
            DeValue::Array(a) => {
                for (i, item) in a.iter().enumerate() {
                    path.push(Seg::Index(i));
                    self.walk_value(item.get_ref(), item.span(), path, true);
                    path.pop();
                }
            }
            _ => {}
        }
    }

    /// Line and column (1-based) of `path`, or of its nearest ancestor present in the file.
    pub fn locate(&self, path: &[Seg]) -> Option<(usize, usize)> {
        let mut n = path.len();
        loop {
            if let Some(span) = self.spans.get(&path[..n]) {
                return Some(self.line_col(span.start));
            }
            if n == 0 {
                return None;
            }
            n -= 1;
        }
    }

    /// Line and column (1-based, column in characters) of byte offset `at`.
    pub fn line_col(&self, at: usize) -> (usize, usize) {
        let at = at.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= at).max(1);
        let start = self.line_starts[line - 1];
        let column = self
            .text
            .get(start..at)
            .map_or(at - start, |s| s.chars().count())
            + 1;
        (line, column)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_round_trip() {
        let p = parse_path("walls[2].p").unwrap();
        assert_eq!(
            p,
            vec![
                Seg::Key("walls".into()),
                Seg::Index(2),
                Seg::Key("p".into())
            ]
        );
        assert_eq!(format_path(&p), "walls[2].p");
        assert!(parse_path("a..b").is_err());
        assert!(parse_path("[0]").is_err());
        assert!(parse_path("a.").is_err());
        assert!(parse_path("a[x]").is_err());
        assert!(parse_path("").is_err());
    }

    #[test]
    fn locates_keys() {
        let text = "seed = 1\n[time]\nend = 2.0\n[[walls]]\np = [0, 0]\n[[walls]]\np = [1, 0]\n";
        let doc = DeTable::parse(text).unwrap();
        let m = SpanMap::new(text, doc.get_ref());
        assert_eq!(m.locate(&parse_path("time.end").unwrap()), Some((3, 1)));
        assert_eq!(m.locate(&parse_path("walls[1].p").unwrap()), Some((7, 1)));
        // A missing key falls back to its parent.
        assert_eq!(m.locate(&parse_path("walls[1].q").unwrap()).unwrap().0, 6);
    }
}
