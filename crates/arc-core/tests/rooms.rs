//! The rooms of docs/architecture.md, checked on the source of arc-core: plant/, control/ and
//! sensing/ use the shared modules at the crate root (kinematics, airframe, measurement, state,
//! vehicle, reference/, ...) and never one another, nor sim/; the shared modules use no room;
//! sim/ may use them all.
//!
//! A path counts when it starts with `crate::` or a chain of `super::` (so `crate::plant::x`,
//! `crate::{kinematics::R, plant::Plant}` and `super::super::sensing` all count); comments do
//! not. An integration test, so that it runs with std in every build of the crate's tests,
//! `--no-default-features` included.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// The rooms, each with the rooms it must never use.
const RULES: [(&str, &[&str]); 3] = [
    ("plant", &["control", "sensing", "sim"]),
    ("control", &["plant", "sensing", "sim"]),
    ("sensing", &["plant", "control", "sim"]),
];

/// What no shared module (a file at the crate root, or reference/) may use.
const SHARED_NEVER: &[&str] = &["plant", "control", "sensing", "sim"];

/// Folders whose modules are shared like the files at the root (lib.rs, which declares the
/// rooms and re-exports from them, is the one file at the root left out).
const SHARED_DIRS: &[&str] = &["reference"];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every .rs file below `dir`, sorted.
fn rust_files(dir: &Path) -> io::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut entries = fs::read_dir(dir)?
        .map(|e| e.map(|e| e.path()))
        .collect::<io::Result<Vec<_>>>()?;
    entries.sort();
    for p in entries {
        if p.is_dir() {
            out.extend(rust_files(&p)?);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
    Ok(out)
}

/// The source without its comments (line, doc and nested block comments) and without the
/// contents of string and character literals, so that neither can hide or fake a path.
fn code_only(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let at = |i: usize| c.get(i).copied().unwrap_or('\0');
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < c.len() {
        let ch = at(i);
        if ch == '/' && at(i + 1) == '/' {
            while i < c.len() && at(i) != '\n' {
                i += 1;
            }
        } else if ch == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < c.len() {
                if at(i) == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if at(i) == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(' ');
        } else if ch == 'r' && (at(i + 1) == '"' || at(i + 1) == '#') && !ident(at_prev(&c, i)) {
            // Raw string r"…" or r#"…"#: skip to the closing quote and as many #.
            let mut j = i + 1;
            let mut hashes = 0;
            while at(j) == '#' {
                hashes += 1;
                j += 1;
            }
            if at(j) != '"' {
                out.push(ch);
                i += 1;
                continue;
            }
            j += 1;
            while j < c.len() && !(at(j) == '"' && (1..=hashes).all(|k| at(j + k) == '#')) {
                j += 1;
            }
            i = j + 1 + hashes;
            out.push_str("\"\"");
        } else if ch == '"' {
            i += 1;
            while i < c.len() && at(i) != '"' {
                i += if at(i) == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if ch == '\'' && (at(i + 1) == '\\' || at(i + 2) == '\'') {
            // A character literal ('x', '\n', '\u{..}'); otherwise a lifetime.
            i += 1;
            while i < c.len() && at(i) != '\'' {
                i += if at(i) == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("' '");
        } else {
            out.push(ch);
            i += 1;
        }
    }
    out
}

fn at_prev(c: &[char], i: usize) -> char {
    i.checked_sub(1)
        .and_then(|j| c.get(j))
        .copied()
        .unwrap_or(' ')
}

fn ident(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

/// The first segment after the crate root of every `crate::…` or `super::…` path: for
/// `crate::{a::b, c}` both a and c.
fn root_segments(code: &str) -> Vec<String> {
    let c = tokens_joined(code);
    let text: String = c.iter().collect();
    let mut out = Vec::new();
    for start in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(k) = text.get(from..).and_then(|t| t.find(start)) {
            let mut i = from + k;
            from = i + start.len();
            // It must begin an identifier (`$crate` counts too).
            if ident(at_prev(&c, i)) {
                continue;
            }
            // crate::…, super::super::…: every chain resolves upwards, at the root at most.
            while let Some(p) = ["crate::", "super::"]
                .into_iter()
                .find(|p| text.get(i..).is_some_and(|t| t.starts_with(p)))
            {
                i += p.len();
            }
            from = i;
            out.extend(segments_at(&c, i));
        }
    }
    out
}

/// The characters of `code` with whitespace runs made one space and no space left around
/// `::`, braces and commas, so that `crate :: { a , b }` reads `crate::{a,b}`.
fn tokens_joined(code: &str) -> Vec<char> {
    let mut out: Vec<char> = Vec::with_capacity(code.len());
    let punct = |ch: char| matches!(ch, ':' | '{' | '}' | ',');
    let mut space = false;
    for ch in code.chars() {
        if ch.is_whitespace() {
            space = true;
            continue;
        }
        if space && !punct(ch) && !out.last().is_some_and(|p| punct(*p)) && !out.is_empty() {
            out.push(' ');
        }
        space = false;
        out.push(ch);
    }
    out
}

/// The leading identifiers at `i`: one for `a::…`, each item's for a group `{a::…, b}`.
fn segments_at(c: &[char], i: usize) -> Vec<String> {
    let word = |mut j: usize| {
        let mut w = String::new();
        while let Some(ch) = c.get(j).copied().filter(|ch| ident(*ch)) {
            w.push(ch);
            j += 1;
        }
        w
    };
    if c.get(i) != Some(&'{') {
        return vec![word(i)];
    }
    let mut out = vec![word(i + 1)];
    let mut depth = 0;
    let mut j = i;
    while let Some(&ch) = c.get(j) {
        match ch {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            ',' if depth == 1 => out.push(word(j + 1)),
            _ => {}
        }
        j += 1;
    }
    out
}

/// "file: path" for every room in `never` that a file below `files` uses.
fn violations(files: &[PathBuf], never: &[&str]) -> io::Result<Vec<String>> {
    let mut out = Vec::new();
    for f in files {
        let text = fs::read_to_string(f)?;
        for seg in root_segments(&code_only(&text)) {
            if never.contains(&seg.as_str()) {
                let name = f.strip_prefix(src()).unwrap_or(f).display().to_string();
                out.push(format!("src/{name} uses crate::{seg}"));
            }
        }
    }
    Ok(out)
}

#[test]
fn rooms_use_shared_modules_never_each_other() -> io::Result<()> {
    let mut bad = Vec::new();
    for (room, never) in RULES {
        let files = rust_files(&src().join(room))?;
        assert!(!files.is_empty(), "no source in src/{room}");
        bad.extend(violations(&files, never)?);
    }
    let mut shared: Vec<PathBuf> = rust_files(&src())?
        .into_iter()
        .filter(|p| p.parent() == Some(src().as_path()) && !p.ends_with("lib.rs"))
        .collect();
    for d in SHARED_DIRS {
        shared.extend(rust_files(&src().join(d))?);
    }
    assert!(shared.iter().any(|p| p.ends_with("kinematics.rs")));
    bad.extend(violations(&shared, SHARED_NEVER)?);
    assert!(
        bad.is_empty(),
        "room rules of docs/architecture.md broken:\n  {}",
        bad.join("\n  ")
    );
    Ok(())
}

#[test]
fn the_scanner_sees_every_form_of_path() {
    let src = r##"
        use crate::kinematics::rotation;
        use crate::{airframe::Commands, plant::{rotors, Plant}};
        use super::super::sensing::SensorSuite;
        fn f() { crate :: control :: flags::LANDED; }
        // crate::sim in a comment
        /* crate::sim /* nested */ crate::sim */
        const S: &str = "crate::sim";
        const R: &str = r#"crate::sim "quoted" "#;
        const C: char = '"'; fn g<'a>(x: &'a u8) { $crate::reference::x(); }
    "##;
    let segs = root_segments(&code_only(src));
    assert_eq!(
        segs,
        [
            "kinematics",
            "airframe",
            "plant",
            "control",
            "reference",
            "sensing"
        ]
    );
}
