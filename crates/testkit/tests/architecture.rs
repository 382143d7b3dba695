//! ARCHITECTURE.md's invariants that a text scan can check: no library crate
//! opens a file, prints, parses arguments or writes JSON (only `crates/cli`
//! touches the disk, only `overturn-report` and the CLI serialise), and the
//! crate dependencies run one way, `model, numerics ← stability, rigid3d,
//! planar, rollplane ← report ← analysis ← cli, python`, with `study` on `model` alone
//! (below `analysis`, which runs a study's cases).

use std::fs;
use std::path::{Path, PathBuf};

/// The library crates of ARCHITECTURE.md's invariant, by folder.
const LIBRARIES: [&str; 6] = ["model", "numerics", "stability", "rigid3d", "planar", "rollplane"];

/// Paths and macros a library's source must not use (`Serialize`: only
/// overturn-report builds output documents; the libraries deserialise files).
const FORBIDDEN_IN_SOURCE: [&str; 9] = [
    "std::fs",
    "std::io",
    "clap",
    "serde_json",
    "Serialize",
    "println!",
    "print!",
    "eprintln!",
    "eprint!",
];

/// Crates a library must not depend on.
const FORBIDDEN_DEPENDENCIES: [&str; 2] = ["clap", "serde_json"];

/// Position of each workspace crate in the dependency direction: a crate may
/// depend only on crates of a lower rank.
fn rank(package: &str) -> Option<u8> {
    Some(match package {
        // `model` knows no solver: the two foundations are independent.
        "overturn-numerics" | "overturn-model" => 0,
        // The study engine knows no analysis: it stands on `model` alone.
        "overturn-stability" | "overturn-rigid3d" | "overturn-planar" | "overturn-rollplane" | "overturn-study" => 1,
        "overturn-report" => 2,
        "overturn-analysis" => 3,
        // The front ends: the command line and the Python package, neither on the other.
        "overturn-cli" | "overturn-python" => 4,
        _ => return None,
    })
}

fn crates_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("crates/")
        .to_path_buf()
}

fn library_dirs() -> Vec<PathBuf> {
    LIBRARIES
        .iter()
        .map(|l| {
            let dir = crates_dir().join(l);
            assert!(dir.join("Cargo.toml").is_file(), "crates/{l}: no Cargo.toml");
            dir
        })
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Whether `code` uses `word` as a whole path or macro name (not as part of a
/// longer identifier such as `clapper` or `eprint!`).
fn uses(code: &str, word: &str) -> bool {
    code.match_indices(word).any(|(i, _)| {
        let before = code[..i].chars().next_back();
        let after = code[i + word.len()..].chars().next();
        let starts_a_word = !before.is_some_and(is_ident);
        let ends_a_word = !word.ends_with(is_ident) || !after.is_some_and(is_ident);
        starts_a_word && ends_a_word
    })
}

/// The code of a line: without its `//` comment (doc comments included) and
/// without the contents of string literals, so that prose may name anything.
fn code_of(line: &str) -> String {
    let mut code = String::new();
    let mut in_string = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if in_string => {
                chars.next();
            }
            '"' => {
                in_string = !in_string;
                code.push('"');
            }
            '/' if !in_string && chars.peek() == Some(&'/') => break,
            _ if in_string => {}
            _ => code.push(c),
        }
    }
    code
}

/// `use std::{fs, io::Write}` names `std::fs` without writing it.
fn grouped_std_imports(code: &str) -> Vec<String> {
    let mut found = Vec::new();
    for (i, _) in code.match_indices("std::{") {
        let inner = &code[i + "std::{".len()..];
        let inner = &inner[..inner.find('}').unwrap_or(inner.len())];
        for item in inner.split(',') {
            let head = item.trim().split("::").next().unwrap_or("").trim();
            if !head.is_empty() {
                found.push(format!("std::{head}"));
            }
        }
    }
    found
}

#[test]
fn no_library_crate_touches_files_prints_parses_arguments_or_writes_json() {
    let mut problems = Vec::new();
    for dir in library_dirs() {
        let mut files = Vec::new();
        rust_files(&dir.join("src"), &mut files);
        assert!(!files.is_empty(), "{}: no sources", dir.display());
        files.sort();
        for f in files {
            let text = fs::read_to_string(&f).unwrap();
            // A line continued from a multi-line string is not scanned: the
            // sources keep their literals on one line or in raw test fixtures.
            let mut in_raw = false;
            for (n, line) in text.lines().enumerate() {
                if line.contains("r#\"") && !line.contains("\"#") {
                    in_raw = true;
                    continue;
                }
                if in_raw {
                    in_raw = !line.contains("\"#");
                    continue;
                }
                let code = code_of(line);
                let mut names: Vec<String> = grouped_std_imports(&code);
                names.retain(|n| FORBIDDEN_IN_SOURCE.contains(&n.as_str()));
                names.extend(
                    FORBIDDEN_IN_SOURCE
                        .iter()
                        .filter(|w| uses(&code, w))
                        .map(|w| w.to_string()),
                );
                for w in names {
                    problems.push(format!("{}:{}: uses {w}: {}", f.display(), n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "library crates must leave I/O, printing, argument parsing and JSON to overturn-report and overturn-cli:\n{}",
        problems.join("\n")
    );
}

/// The `name = …` keys of the `[dependencies]` tables of a manifest (also
/// `[target.….dependencies]`; not the dev- and build-dependencies).
fn dependencies(manifest: &str) -> Vec<String> {
    let mut deps = Vec::new();
    let mut in_deps = false;
    for line in manifest.lines() {
        let line = line.split('#').next().unwrap().trim();
        if line.starts_with('[') {
            let table = line.trim_matches(|c| c == '[' || c == ']');
            in_deps = table == "dependencies" || (table.starts_with("target.") && table.ends_with(".dependencies"));
            if let Some(name) = table.strip_prefix("dependencies.") {
                deps.push(name.to_string());
            }
            continue;
        }
        if in_deps {
            if let Some((key, _)) = line.split_once('=') {
                let name = key.trim().split('.').next().unwrap().trim().trim_matches('"');
                if !name.is_empty() {
                    deps.push(name.to_string());
                }
            }
        }
    }
    deps
}

fn package_name(manifest: &str) -> String {
    manifest
        .lines()
        .find_map(|l| l.trim().strip_prefix("name = "))
        .expect("[package] name")
        .trim_matches('"')
        .to_string()
}

#[test]
fn no_library_crate_depends_on_clap_or_serde_json() {
    let mut problems = Vec::new();
    for dir in library_dirs() {
        let manifest = dir.join("Cargo.toml");
        for d in dependencies(&fs::read_to_string(&manifest).unwrap()) {
            if FORBIDDEN_DEPENDENCIES.contains(&d.as_str()) {
                problems.push(format!("{}: depends on {d}", manifest.display()));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn workspace_dependencies_follow_the_architecture() {
    let mut problems = Vec::new();
    let mut seen = 0;
    for e in fs::read_dir(crates_dir()).unwrap() {
        let manifest = e.unwrap().path().join("Cargo.toml");
        let Ok(text) = fs::read_to_string(&manifest) else {
            continue;
        };
        let package = package_name(&text);
        // The testkit is only ever a dev-dependency, outside the direction;
        // a crate the direction does not place yet is not checked here.
        let Some(own) = rank(&package) else {
            continue;
        };
        seen += 1;
        for d in dependencies(&text) {
            if d == "overturn-testkit" {
                problems.push(format!("{package}: overturn-testkit as a normal dependency"));
            } else if let Some(r) = rank(&d) {
                if r >= own {
                    problems.push(format!("{package} depends on {d}, against model, numerics ← stability, rigid3d, planar, rollplane (and study) ← report ← analysis ← cli"));
                }
            }
        }
    }
    assert_eq!(seen, 11, "workspace crates with a place in the dependency direction");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_scan_sees_what_it_forbids() {
    // The checks above pass on an empty match; these make sure they can fail.
    assert!(uses(&code_of("    let t = std::fs::read_to_string(p)?;"), "std::fs"));
    assert!(uses(&code_of("use clap::Parser;"), "clap"));
    assert!(uses(&code_of("serde_json::to_string(&x)"), "serde_json"));
    assert!(uses(&code_of("    println!(\"{x}\");"), "println!"));
    assert!(!uses(&code_of("    eprintln!(\"{x}\");"), "println!"));
    assert!(!uses(&code_of("    // std::fs is for the CLI"), "std::fs"));
    assert!(!uses(&code_of("    let s = \"serde_json\";"), "serde_json"));
    assert!(!uses(&code_of("    let clapper = 1;"), "clap"));
    assert_eq!(grouped_std_imports("use std::{fs, io::Write};"), ["std::fs", "std::io"]);
    assert_eq!(
        dependencies("[dependencies]\nclap.workspace = true\n[dev-dependencies]\nserde_json = \"1\"\n"),
        ["clap"]
    );
    assert_eq!(
        dependencies("[dependencies.serde_json]\nversion = \"1\"\n"),
        ["serde_json"]
    );
}

/// The longest a function may be, in lines from its `fn` line to its closing
/// brace: longer ones are split into named phases (issue 9).
const MAX_FUNCTION_LINES: usize = 200;

/// `src` with comments and the contents of string and character literals
/// blanked, line breaks kept, so that only the code's braces are counted.
fn blank_literals(src: &str) -> String {
    let b: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let ident_at = |j: Option<usize>| j.and_then(|j| b.get(j)).is_some_and(|&c| is_ident(c));
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
            continue;
        }
        if c == '/' && next == Some('*') {
            i += 2;
            while i < b.len() && !(b[i] == '*' && b.get(i + 1) == Some(&'/')) {
                if b[i] == '\n' {
                    out.push('\n');
                }
                i += 1;
            }
            i += 2;
            continue;
        }
        // A raw string `r"…"`, `r#"…"#`, `br"…"` (not a raw identifier `r#type`).
        let before = i.checked_sub(1);
        let raw_start = c == 'r' && (!ident_at(before) || (b[i - 1] == 'b' && !ident_at(i.checked_sub(2))));
        if raw_start {
            let hashes = b[i + 1..].iter().take_while(|&&h| h == '#').count();
            if b.get(i + 1 + hashes) == Some(&'"') {
                i += 2 + hashes;
                while i < b.len()
                    && !(b[i] == '"' && b[i + 1..].iter().take(hashes).filter(|&&h| h == '#').count() == hashes)
                {
                    if b[i] == '\n' {
                        out.push('\n');
                    }
                    i += 1;
                }
                i += 1 + hashes;
                out.push_str("\"\"");
                continue;
            }
        }
        if c == '"' {
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                if b.get(i) == Some(&'\n') {
                    out.push('\n');
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
            continue;
        }
        if c == '\'' {
            // A character literal ('{', '\n', '\u{7b}'), else a lifetime or label.
            if next == Some('\\') {
                i += 2;
                while i < b.len() && b[i] != '\'' {
                    i += 1;
                }
                i += 1;
                out.push_str("' '");
                continue;
            }
            if b.get(i + 2) == Some(&'\'') {
                i += 3;
                out.push_str("' '");
                continue;
            }
        }
        out.push(c);
        i += 1;
    }
    out
}

/// Each function with a body in `src`: its name, first line and length in
/// lines (from the `fn` line to the closing brace).
fn function_lengths(src: &str) -> Vec<(String, usize, usize)> {
    let code = blank_literals(src);
    let lines: Vec<&str> = code.lines().collect();
    let mut found = Vec::new();
    for (start, line) in lines.iter().enumerate() {
        let Some(at) = line.find("fn ").filter(|&k| {
            let head = line[..k].trim();
            let prefix_ok = head.split_whitespace().all(|w| {
                matches!(w, "pub" | "const" | "async" | "unsafe" | "extern" | "\"\"" | "default")
                    || w.starts_with("pub(")
            });
            prefix_ok && (k == 0 || !is_ident(line[..k].chars().next_back().unwrap_or(' ')))
        }) else {
            continue;
        };
        let name: String = line[at + 3..].chars().take_while(|&c| is_ident(c)).collect();
        // The body starts at the first `{` outside the signature's brackets;
        // a `;` there first is a declaration without a body.
        let (mut nesting, mut depth, mut body) = (0i32, 0i32, false);
        let mut end = None;
        'scan: for (n, l) in lines.iter().enumerate().skip(start) {
            let text = if n == start { &l[at..] } else { l };
            for ch in text.chars() {
                match ch {
                    '(' | '[' if !body => nesting += 1,
                    ')' | ']' if !body => nesting -= 1,
                    ';' if !body && nesting == 0 => break 'scan,
                    '{' if body || nesting == 0 => {
                        body = true;
                        depth += 1;
                    }
                    '}' if body => {
                        depth -= 1;
                        if depth == 0 {
                            end = Some(n);
                            break 'scan;
                        }
                    }
                    _ => {}
                }
            }
        }
        if let Some(end) = end {
            found.push((name, start + 1, end - start + 1));
        }
    }
    found
}

#[test]
fn no_function_is_longer_than_200_lines() {
    let mut problems = Vec::new();
    let mut counted = 0;
    let mut crates: Vec<PathBuf> = fs::read_dir(crates_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("src").is_dir())
        .collect();
    crates.sort();
    for dir in crates {
        let mut files = Vec::new();
        rust_files(&dir.join("src"), &mut files);
        files.sort();
        for f in files {
            for (name, line, length) in function_lengths(&fs::read_to_string(&f).unwrap()) {
                counted += 1;
                if length > MAX_FUNCTION_LINES {
                    problems.push(format!("{}:{line}: fn {name} has {length} lines", f.display()));
                }
            }
        }
    }
    // The scan found the workspace's functions (some thousands), not none.
    assert!(counted > 1000, "{counted} functions found");
    assert!(
        problems.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines (split them into named phases):\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_function_length_scan_counts_bodies_not_literals() {
    let long = format!(
        "pub(crate) fn long(a: [f64; 2]) -> f64 {{\n{}    a[0]\n}}\n",
        "    let _ = 1;\n".repeat(198)
    );
    assert_eq!(function_lengths(&long), [("long".to_string(), 1, 201)]);
    let tricky = "fn f<'a>(s: &'a str) -> char {\n    let _ = \"}\";\n    let _ = r#\"{ \"# ;\n    // }\n    let _ = '\\'';\n    '}'\n}\nfn g();\nfn h() {}\n";
    assert_eq!(
        function_lengths(tricky),
        [("f".to_string(), 1, 7), ("h".to_string(), 9, 1)]
    );
}
