//! `docs/file-reference.md`, every key of every file format, generated from
//! the serde definitions of the formats (field names, types, `default`s and
//! doc comments) and checked to be current: the test fails when the page is
//! stale. `OVERTURN_BLESS=1 cargo test -p overturn-testkit --test
//! file_reference` rewrites it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One format: its title, schema, the sources of its definitions and its root struct.
struct Format {
    title: &'static str,
    schema: &'static str,
    sources: &'static [&'static str],
    root: &'static str,
}

const FORMATS: &[Format] = &[
    Format {
        title: "Tractor file",
        schema: "overturn.tractor.v1",
        sources: &["crates/model/src/file.rs", "crates/model/src/rollplane.rs"],
        root: "TractorFile",
    },
    Format {
        title: "Configuration file",
        schema: "overturn.configuration.v1",
        sources: &["crates/model/src/file.rs"],
        root: "ConfigurationFile",
    },
    Format {
        title: "Weighing file",
        schema: "overturn.weighing.v1",
        sources: &["crates/model/src/weighing.rs"],
        root: "WeighingFile",
    },
    Format {
        title: "Handling scenario",
        schema: "overturn.handling-scenario.v1",
        sources: &["crates/planar/src/file.rs", "crates/planar/src/scenario.rs"],
        root: "ScenarioFile",
    },
    Format {
        title: "Braking tests",
        schema: "overturn.braking-tests.v1",
        sources: &["crates/planar/src/file.rs", "crates/planar/src/scenario.rs"],
        root: "BrakingTestsFile",
    },
    Format {
        title: "Impact scenario",
        schema: "overturn.impact-scenario.v1",
        sources: &["crates/rollplane/src/file.rs"],
        root: "ScenarioFile",
    },
    Format {
        title: "Study file",
        schema: "overturn.study.v1",
        sources: &["crates/study/src/file.rs", "crates/model/src/analysis.rs"],
        root: "StudyFile",
    },
];

#[derive(Debug, Clone)]
struct Field {
    key: String,
    ty: String,
    optional: bool,
    doc: String,
}

#[derive(Debug, Clone)]
enum Item {
    Struct(Vec<Field>),
    /// An enum's accepted spellings (unit variants after `rename_all`).
    Enum(Vec<String>),
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn snake(name: &str, rule: &str) -> String {
    let mut s = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_uppercase() {
            if i > 0 && rule != "lowercase" {
                s.push(if rule == "kebab-case" { '-' } else { '_' });
            }
            s.extend(c.to_lowercase());
        } else {
            s.push(c);
        }
    }
    s
}

/// The `Deserialize` structs and enums of one source file.
fn items(text: &str) -> BTreeMap<String, Item> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = BTreeMap::new();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i].trim();
        if !(line.starts_with("#[derive(") && line.contains("Deserialize")) {
            i += 1;
            continue;
        }
        let mut rename_all = String::new();
        let mut j = i + 1;
        while j < lines.len() && !lines[j].contains("struct ") && !lines[j].contains("enum ") {
            if let Some(r) = lines[j].split("rename_all = \"").nth(1) {
                rename_all = r.split('"').next().unwrap_or("").to_string();
            }
            j += 1;
        }
        let Some(decl) = lines.get(j) else { break };
        let is_struct = decl.contains("struct ");
        let name = decl
            .split(if is_struct { "struct " } else { "enum " })
            .nth(1)
            .unwrap_or("")
            .split(|c: char| !c.is_alphanumeric() && c != '_')
            .next()
            .unwrap_or("")
            .to_string();
        let mut doc = String::new();
        let mut attrs = String::new();
        let mut fields = Vec::new();
        let mut variants = Vec::new();
        let mut k = j + 1;
        while k < lines.len() && lines[k].trim() != "}" {
            let l = lines[k].trim();
            if let Some(d) = l.strip_prefix("///") {
                doc.push_str(d.trim());
                doc.push(' ');
            } else if l.starts_with("#[") {
                attrs.push_str(l);
                // An attribute over several lines.
                while !lines[k].trim_end().ends_with(']') && k + 1 < lines.len() {
                    k += 1;
                    attrs.push_str(lines[k].trim());
                }
            } else if !l.is_empty() && !l.starts_with("//") {
                if is_struct {
                    if let Some((key, ty)) = l.trim_start_matches("pub ").split_once(": ") {
                        let key = attrs
                            .split("rename = \"")
                            .nth(1)
                            .and_then(|r| r.split('"').next())
                            .unwrap_or(key)
                            .to_string();
                        let ty = ty.trim_end_matches(',').to_string();
                        // A `Vec` without `#[serde(default)]` must be given (`runs`, `force_n`).
                        let optional = ty.starts_with("Option<") || attrs.contains("default");
                        fields.push(Field {
                            key,
                            ty,
                            optional,
                            doc: doc.trim().to_string(),
                        });
                    }
                } else {
                    let v = l.trim_end_matches(',');
                    if v.chars().all(|c| c.is_alphanumeric()) {
                        variants.push(snake(v, &rename_all));
                    }
                }
                doc.clear();
                attrs.clear();
            }
            k += 1;
        }
        out.insert(
            name,
            if is_struct {
                Item::Struct(fields)
            } else {
                Item::Enum(variants)
            },
        );
        i = k;
    }
    out
}

/// The struct or enum a field's type names (through `Option`, `Vec` and paths).
fn inner(ty: &str) -> (&str, Shape) {
    let mut t = ty;
    let mut shape = Shape::Table;
    loop {
        if let Some(r) = t
            .strip_prefix("BTreeMap<String, ")
            .or_else(|| t.strip_prefix("std::collections::BTreeMap<String, "))
        {
            t = r.strip_suffix('>').unwrap_or(r);
            shape = Shape::Named;
        } else if let Some(r) = t.strip_prefix("Option<") {
            t = r.strip_suffix('>').unwrap_or(r);
        } else if let Some(r) = t.strip_prefix("Vec<") {
            t = r.strip_suffix('>').unwrap_or(r);
            shape = Shape::Array;
        } else {
            break;
        }
    }
    (t.rsplit("::").next().unwrap_or(t), shape)
}

/// How a nested struct appears in TOML.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    /// `[key]`
    Table,
    /// `[[key]]`
    Array,
    /// `[key.NAME]`
    Named,
}

/// The unit a key's suffix names.
fn unit(key: &str) -> &'static str {
    const SUFFIXES: &[(&str, &str)] = &[
        // `[deflection, force]` rows.
        ("_m_force_n", "m, N"),
        ("_n_s_per_m2", "N·s/m²"),
        ("_n_s_per_m", "N·s/m"),
        ("_n_per_m2", "N/m²"),
        ("_n_per_m", "N/m"),
        ("_per_rad", "1/rad"),
        ("_deg_s", "°/s"),
        ("_m_s2", "m/s²"),
        ("_m_s", "m/s"),
        ("_km_h", "km/h"),
        ("_kg_m3", "kg/m³"),
        ("_kg_m2", "kg·m²"),
        ("_kg", "kg"),
        ("_kpa", "kPa"),
        ("_n_m", "N·m"),
        ("_deg", "°"),
        ("_m2", "m²"),
        ("_mm", "mm"),
        ("_m", "m"),
        ("_s", "s"),
        ("_n", "N"),
        ("_j", "J"),
    ];
    SUFFIXES
        .iter()
        .find(|(s, _)| key.ends_with(s))
        .map(|(_, u)| *u)
        .unwrap_or("")
}

fn escape(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The tables of one format, depth first from its root.
fn tables(all: &BTreeMap<String, Item>, name: &str, path: &str, out: &mut String, seen: &mut Vec<String>) {
    let Some(Item::Struct(fields)) = all.get(name) else {
        return;
    };
    if seen.contains(&path.to_string()) {
        return;
    }
    seen.push(path.to_string());
    let heading = if path.is_empty() {
        "top level".to_string()
    } else {
        format!("`{path}`")
    };
    out.push_str(&format!(
        "\n### {heading}\n\n| key | unit | required | meaning |\n| --- | --- | --- | --- |\n"
    ));
    let mut nested = Vec::new();
    for f in fields {
        let (target, shape) = inner(&f.ty);
        let mut doc = f.doc.clone();
        match all.get(target) {
            Some(Item::Enum(v)) if !v.is_empty() => {
                doc = format!(
                    "{doc} One of: {}.",
                    v.iter().map(|x| format!("`{x}`")).collect::<Vec<_>>().join(", ")
                );
            }
            Some(Item::Struct(_)) => {
                let mut p = if path.is_empty() {
                    f.key.clone()
                } else {
                    format!("{path}.{}", f.key)
                };
                if shape == Shape::Named {
                    p.push_str(".NAME");
                }
                let shown = if shape == Shape::Array {
                    format!("[[{p}]]")
                } else {
                    format!("[{p}]")
                };
                doc = format!("{doc} See `{shown}`.");
                nested.push((target.to_string(), p));
            }
            _ => {}
        }
        out.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            f.key,
            unit(&f.key),
            if f.optional { "no" } else { "yes" },
            escape(doc.trim())
        ));
    }
    for (t, p) in nested {
        tables(all, &t, &p, out, seen);
    }
}

fn generate() -> String {
    let mut out = String::from(
        "# File reference\n\n\
         <!-- Generated from the serde definitions of the file formats by\n\
         crates/testkit/tests/file_reference.rs; do not edit: run\n\
         `OVERTURN_BLESS=1 cargo test -p overturn-testkit --test file_reference`. -->\n\n\
         Every key of every input file, as the code defines it: the unit (from the key's\n\
         suffix), whether it must be given, and what it means, with the defaults and ranges\n\
         its description states. Unknown keys are errors in every format; fixed-length arrays\n\
         must have exactly their length. [files.md](files.md) explains configurations, loads,\n\
         the plausible ranges of a tractor and the bounds on a run's work.\n",
    );
    for f in FORMATS {
        let mut all = BTreeMap::new();
        for s in f.sources {
            let text = std::fs::read_to_string(root().join(s)).unwrap_or_else(|e| panic!("{s}: {e}"));
            all.extend(items(&text));
        }
        assert!(all.contains_key(f.root), "{}: no struct {}", f.title, f.root);
        out.push_str(&format!("\n## {} (`{}`)\n", f.title, f.schema));
        let mut seen = Vec::new();
        tables(&all, f.root, "", &mut out, &mut seen);
    }
    out
}

#[test]
fn the_file_reference_is_current() {
    let path = root().join("docs/file-reference.md");
    let fresh = generate();
    if std::env::var_os("OVERTURN_BLESS").is_some() {
        std::fs::write(&path, &fresh).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "docs/file-reference.md is stale (a file format's definition changed): run \
         `OVERTURN_BLESS=1 cargo test -p overturn-testkit --test file_reference` and commit it"
    );
}

/// Every key of every format has a description: an undocumented key would
/// reach users as a blank line.
#[test]
fn every_key_is_described() {
    let text = generate();
    let blank: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("| `") && l.ends_with("|  |"))
        .collect();
    assert!(blank.is_empty(), "keys without a description:\n{}", blank.join("\n"));
}
