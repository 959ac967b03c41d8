//! A minimal scanner for the XML that this crate writes: start and empty-element tags with
//! their attributes, and the text between tags. Not a general XML parser.

/// One start tag (`<Name a="b">`), empty-element tag (`<Name/>`) or end tag (`</Name>`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tag<'a> {
    /// Element name.
    pub name: &'a str,
    /// Attributes, raw (still escaped).
    pub attrs: Vec<(&'a str, &'a str)>,
    /// `</Name>`.
    pub end: bool,
    /// `<Name/>`.
    pub empty: bool,
    /// Byte index just past the `>`.
    pub after: usize,
}

impl<'a> Tag<'a> {
    /// The raw value of attribute `key`.
    pub fn attr(&self, key: &str) -> Option<&'a str> {
        self.attrs.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)
    }
}

/// Undoes the five XML escapes.
pub(crate) fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The tags of `text` in order; skips `<?…?>` and `<!--…-->`.
pub(crate) fn tags(text: &str) -> Vec<Tag<'_>> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(k) = text[i..].find('<') {
        let start = i + k;
        if text[start..].starts_with("<!--") {
            i = text[start..].find("-->").map_or(b.len(), |e| start + e + 3);
            continue;
        }
        let Some(e) = text[start..].find('>') else {
            break;
        };
        let end = start + e;
        i = end + 1;
        if text[start..].starts_with("<?") {
            continue;
        }
        let mut inner = &text[start + 1..end];
        let is_end = inner.starts_with('/');
        if is_end {
            inner = &inner[1..];
        }
        let empty = inner.ends_with('/');
        if empty {
            inner = &inner[..inner.len() - 1];
        }
        let inner = inner.trim();
        let name_end = inner
            .find(|c: char| c.is_ascii_whitespace())
            .unwrap_or(inner.len());
        let name = &inner[..name_end];
        let mut attrs = Vec::new();
        let mut rest = &inner[name_end..];
        while let Some(eq) = rest.find('=') {
            let key = rest[..eq].trim();
            let after = rest[eq + 1..].trim_start();
            let Some(q) = after.chars().next().filter(|c| *c == '"' || *c == '\'') else {
                break;
            };
            let Some(close) = after[1..].find(q) else {
                break;
            };
            attrs.push((key, &after[1..1 + close]));
            rest = &after[close + 2..];
        }
        out.push(Tag {
            name,
            attrs,
            end: is_end,
            empty,
            after: i,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scans_tags_and_attributes() {
        let t = tags("<?xml version=\"1.0\"?><!-- c --><A x=\"1\" y='b c'><B/></A>");
        assert_eq!(t.len(), 3);
        assert_eq!(t[0].name, "A");
        assert_eq!(t[0].attr("y"), Some("b c"));
        assert!(t[1].empty && t[1].name == "B");
        assert!(t[2].end);
        assert_eq!(unescape("a&amp;lt;"), "a&lt;");
    }
}
