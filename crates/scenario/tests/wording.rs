//! Messages for an empty file, a non-finite value, and whole numbers written as floats.

use dem2d_scenario::parse_str;

const BASE: &str = r#"
[time]
end = 0.1
[[materials]]
name = "m"
density = 2500.0
k_n = 1e5
[[fills]]
region = [[0.0, 0.0], [0.2, 0.2]]
radius = 0.005
material = "m"
"#;

#[test]
fn an_empty_file_says_it_is_empty() {
    for (text, want) in [
        ("", "the file is empty"),
        ("\n  \n", "the file is empty"),
        ("# only a note\n", "the file holds only comments"),
    ] {
        let e = parse_str(text, "e.toml", &[]).unwrap_err().to_string();
        assert!(e.contains(want), "{text:?}: {e}");
        assert!(e.starts_with("e.toml"), "{e}");
        assert!(e.contains("docs/scenario.md"), "{e}");
    }
}

#[test]
fn an_infinite_value_is_called_not_finite() {
    let text = format!("{BASE}count = 10\n");
    let e = parse_str(&text, "s.toml", &["time.end=inf".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("`time.end`: inf is not a finite number"), "{e}");
    assert!(!e.contains("is not > 0"), "{e}");
    let e = parse_str(&text, "s.toml", &["time.end=-1".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("-1 s is not > 0"), "{e}");
}

#[test]
fn whole_numbers_may_be_integral_floats() {
    let float = parse_str(&format!("{BASE}count = 1e2\n"), "s.toml", &[]).unwrap();
    let int = parse_str(&format!("{BASE}count = 100\n"), "s.toml", &[]).unwrap();
    assert_eq!(float.discs.len(), 100);
    assert_eq!(float.discs, int.discs);
    let over = parse_str(BASE, "s.toml", &["fills[0].count=5e1".into()]).unwrap();
    assert_eq!(over.discs.len(), 50);
    for bad in ["1.5", "-3.0", "1e300"] {
        let e = parse_str(&format!("{BASE}count = {bad}\n"), "s.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("whole number"), "{bad}: {e}");
        assert!(
            e.contains("fills[0].count") || e.contains("count"),
            "{bad}: {e}"
        );
    }
}
