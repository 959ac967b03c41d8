//! Every file in tests/bad/ is refused with its own error. Each file starts with two comment
//! lines: `# expect: TEXT` (a part of the message) and `# key: KEY` (the key path the message
//! must name; empty for syntax errors).

use std::path::Path;

fn header(text: &str, tag: &str) -> Option<String> {
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("# {tag}:")))
        .map(|s| s.trim().to_string())
}

#[test]
fn every_bad_file_names_its_key() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 30, "only {} bad files", files.len());
    let mut failures = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let expect = header(&text, "expect").expect("# expect: line");
        let key = header(&text, "key").expect("# key: line");
        match dem2d_scenario::load(f, &[]) {
            Ok(_) => failures.push(format!("{}: accepted", f.display())),
            Err(e) => {
                let msg = e.to_string();
                if !msg.contains(&expect) {
                    failures.push(format!("{}: message lacks {expect:?}: {msg}", f.display()));
                }
                if e.key != key {
                    failures.push(format!(
                        "{}: key {:?}, expected {key:?}: {msg}",
                        f.display(),
                        e.key
                    ));
                }
                if !key.is_empty() && !msg.contains(&format!("`{key}`")) {
                    failures.push(format!(
                        "{}: message does not name `{key}`: {msg}",
                        f.display()
                    ));
                }
                if e.line().is_none() && key != "materials" {
                    failures.push(format!("{}: no line number: {msg}", f.display()));
                }
                assert!(msg.starts_with(&f.display().to_string()), "{msg}");
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
