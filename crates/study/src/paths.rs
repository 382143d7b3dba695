//! Key paths into TOML trees (`mass.cog_m[2]`) and JSON documents
//! (`sides.right.general.overturn_deg`), with suggestions of the nearest valid
//! paths when one does not exist.

use crate::error::Problem;

/// One step of a path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Segment {
    /// A table's (object's) key.
    Key(String),
    /// An array's index, from 0.
    Index(usize),
}

/// Parse `a.b[2].c` (keys of letters, digits, `_` and `-`; indices in
/// brackets); `key` names the path's place in messages.
pub fn parse_path(key: &str, text: &str) -> Result<Vec<Segment>, Problem> {
    let bad = |why: &str| Problem::new(key, format!("\"{text}\""), why.to_string());
    let mut out = Vec::new();
    let mut rest = text;
    if rest.is_empty() {
        return Err(bad("must name a key path such as `mass.cog_m[2]`"));
    }
    loop {
        let end = rest.find(['.', '[']).unwrap_or(rest.len());
        let name = &rest[..end];
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(bad(
                "must be keys of letters, digits, `_` or `-` joined by `.`, with `[i]` for array elements",
            ));
        }
        out.push(Segment::Key(name.to_string()));
        rest = &rest[end..];
        while let Some(r) = rest.strip_prefix('[') {
            let close = r.find(']').ok_or_else(|| bad("has a `[` without its `]`"))?;
            let i: usize = r[..close]
                .parse()
                .map_err(|_| bad("array indices must be whole numbers from 0, e.g. `cog_m[2]`"))?;
            out.push(Segment::Index(i));
            rest = &r[close + 1..];
        }
        if rest.is_empty() {
            return Ok(out);
        }
        rest = rest
            .strip_prefix('.')
            .ok_or_else(|| bad("expected `.` or `[` after an array index"))?;
    }
}

/// The path in the file's own notation.
pub(crate) fn path_text(segments: &[Segment]) -> String {
    let mut s = String::new();
    for seg in segments {
        match seg {
            Segment::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Segment::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Levenshtein distance (characters): the nearest keys of a message.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The `count` candidates nearest to `wanted`: by the edit distance to the
/// candidate or to its tail from any of its dots (a bare
/// `critical_speed_kmh` finds `directions.left.critical_speed_km_h`, which
/// whole paths would rank below every short one), then by the distance to
/// the whole candidate, then alphabetically.
pub(crate) fn nearest(wanted: &str, candidates: &[String], count: usize) -> Vec<String> {
    let score = |c: &str| {
        let tails = c.match_indices('.').map(|(i, _)| edit_distance(wanted, &c[i + 1..]));
        let whole = edit_distance(wanted, c);
        (tails.fold(whole, usize::min), whole)
    };
    let mut scored: Vec<((usize, usize), &String)> = candidates.iter().map(|c| (score(c), c)).collect();
    scored.sort();
    scored.into_iter().take(count).map(|(_, c)| c.clone()).collect()
}

fn list(items: &[String]) -> String {
    items.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ")
}

// ---------------------------------------------------------------- TOML trees

/// Every path in a TOML tree: tables, arrays and their elements, and leaves.
pub(crate) fn toml_paths(v: &toml::Value) -> Vec<String> {
    fn walk(v: &toml::Value, prefix: &mut Vec<Segment>, out: &mut Vec<String>) {
        match v {
            toml::Value::Table(t) => {
                for (k, x) in t {
                    prefix.push(Segment::Key(k.clone()));
                    out.push(path_text(prefix));
                    walk(x, prefix, out);
                    prefix.pop();
                }
            }
            toml::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    prefix.push(Segment::Index(i));
                    out.push(path_text(prefix));
                    walk(x, prefix, out);
                    prefix.pop();
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(v, &mut Vec::new(), &mut out);
    out
}

/// Where a path ends in a tree: the parent container and the last step.
pub(crate) enum Slot<'a> {
    /// The value exists.
    Present(&'a mut toml::Value),
    /// The parent table exists but has no such key.
    MissingLeaf(&'a mut toml::Table, String),
}

/// Follow `segments` in `root`. `file` names the tree in messages (`tractor file`),
/// `key` is the study key that asked (`tractor:mass.cog_m[2]`). An absent last key
/// of an existing table is handed back as [`Slot::MissingLeaf`]: the caller decides
/// (study options accept it, base files do not: [`missing_leaf_problem`]).
pub(crate) fn locate<'a>(
    root: &'a mut toml::Value,
    segments: &[Segment],
    key: &str,
    file: &str,
) -> Result<Slot<'a>, Problem> {
    // How far the path goes (immutably first, to word the error).
    let mut depth = 0;
    let mut cur: &toml::Value = root;
    for seg in segments {
        let next = match (seg, cur) {
            (Segment::Key(k), toml::Value::Table(t)) => t.get(k),
            (Segment::Index(i), toml::Value::Array(a)) => a.get(*i),
            _ => None,
        };
        match next {
            Some(n) => {
                cur = n;
                depth += 1;
            }
            None => break,
        }
    }
    if depth < segments.len() {
        let here = path_text(&segments[..depth]);
        let last = depth + 1 == segments.len();
        let constraint = match (&segments[depth], cur) {
            (Segment::Key(_), toml::Value::Table(_)) if last => {
                let mut cur = &mut *root;
                for seg in &segments[..depth] {
                    cur = step_mut(cur, seg).expect("walked above");
                }
                let (toml::Value::Table(t), Segment::Key(k)) = (cur, &segments[depth]) else {
                    unreachable!("matched above")
                };
                return Ok(Slot::MissingLeaf(t, k.clone()));
            }
            (Segment::Key(k), toml::Value::Table(_)) => {
                let block = if here.is_empty() {
                    k.clone()
                } else {
                    format!("{here}.{k}")
                };
                let near = nearest(&path_text(segments), &toml_paths(root), 5);
                let sugg = if near.is_empty() {
                    String::new()
                } else {
                    format!("; nearest keys: {}", list(&near))
                };
                format!("the {file} has no block `{block}`{sugg}")
            }
            (Segment::Key(_), _) => format!("`{here}` is a value, not a table"),
            (Segment::Index(i), toml::Value::Array(a)) => {
                format!("index {i} is out of range: `{here}` has {} elements", a.len())
            }
            (Segment::Index(_), _) => format!("`{here}` is not an array"),
        };
        return Err(Problem::new(key, format!("\"{}\"", path_text(segments)), constraint));
    }
    let mut cur = root;
    for seg in segments {
        cur = step_mut(cur, seg).expect("walked above");
    }
    Ok(Slot::Present(cur))
}

/// The error for an absent leaf that the caller does not accept.
pub(crate) fn missing_leaf_problem(root: &toml::Value, segments: &[Segment], key: &str, file: &str) -> Problem {
    let near = nearest(&path_text(segments), &toml_paths(root), 5);
    let here = path_text(&segments[..segments.len() - 1]);
    let within = if here.is_empty() {
        String::new()
    } else {
        format!(" in `{here}`")
    };
    let hint = if segments.len() > 1 {
        " (to vary a key the file leaves at its default, write it in the file)"
    } else {
        ""
    };
    let sugg = if near.is_empty() {
        String::new()
    } else {
        format!("; nearest keys: {}", list(&near))
    };
    Problem::new(
        key,
        format!("\"{}\"", path_text(segments)),
        format!("the {file} has no such key{within}{hint}{sugg}"),
    )
}

fn step_mut<'a>(v: &'a mut toml::Value, seg: &Segment) -> Option<&'a mut toml::Value> {
    match (seg, v) {
        (Segment::Key(k), toml::Value::Table(t)) => t.get_mut(k),
        (Segment::Index(i), toml::Value::Array(a)) => a.get_mut(*i),
        _ => None,
    }
}

/// Read a value (no suggestions; used after the path has been checked).
pub(crate) fn get<'a>(root: &'a toml::Value, segments: &[Segment]) -> Option<&'a toml::Value> {
    let mut cur = root;
    for seg in segments {
        cur = match (seg, cur) {
            (Segment::Key(k), toml::Value::Table(t)) => t.get(k)?,
            (Segment::Index(i), toml::Value::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

// ---------------------------------------------------------------- JSON documents

/// Every leaf that reads as a number (numbers and booleans), in document
/// order: a null may stand for an object or a string, so it is no suggestion.
pub(crate) fn json_leaf_paths(v: &serde_json::Value) -> Vec<String> {
    fn walk(v: &serde_json::Value, prefix: &mut Vec<Segment>, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    prefix.push(Segment::Key(k.clone()));
                    walk(x, prefix, out);
                    prefix.pop();
                }
            }
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    prefix.push(Segment::Index(i));
                    walk(x, prefix, out);
                    prefix.pop();
                }
            }
            serde_json::Value::String(_) | serde_json::Value::Null => {}
            _ => out.push(path_text(prefix)),
        }
    }
    let mut out = Vec::new();
    walk(v, &mut Vec::new(), &mut out);
    out
}

/// The value at a path in a JSON document, if the document has it.
pub fn json_at<'a>(doc: &'a serde_json::Value, segments: &[Segment]) -> Option<&'a serde_json::Value> {
    segments.iter().try_fold(doc, |cur, seg| match (seg, cur) {
        (Segment::Key(k), serde_json::Value::Object(m)) => m.get(k),
        (Segment::Index(i), serde_json::Value::Array(a)) => a.get(*i),
        _ => None,
    })
}

/// Where a path leads in a JSON document ([`json_reach`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reached<'a> {
    /// The value at the path.
    Value(&'a serde_json::Value),
    /// The path goes through a null or past an array's end: this document
    /// has no value there (another case's may), so the output is missing.
    Missing,
}

/// Follow a path in a JSON document: `None` where it leaves the document
/// otherwise (a key that an object lacks, a step into a number or a string,
/// a key into an array or an index into an object), as a typo does.
pub fn json_reach<'a>(doc: &'a serde_json::Value, segments: &[Segment]) -> Option<Reached<'a>> {
    let mut cur = doc;
    for seg in segments {
        cur = match (seg, cur) {
            (_, serde_json::Value::Null) => return Some(Reached::Missing),
            (Segment::Key(k), serde_json::Value::Object(m)) => m.get(k)?,
            (Segment::Index(i), serde_json::Value::Array(a)) => match a.get(*i) {
                Some(v) => v,
                None => return Some(Reached::Missing),
            },
            _ => return None,
        };
    }
    Some(Reached::Value(cur))
}

/// Follow a path in a JSON document; the error lists the nearest output paths.
pub(crate) fn json_get<'a>(
    doc: &'a serde_json::Value,
    segments: &[Segment],
    key: &str,
) -> Result<&'a serde_json::Value, Problem> {
    json_at(doc, segments).ok_or_else(|| not_in_document(doc, segments, key))
}

/// [`json_reach`], with the error of [`json_get`] where the path leaves the document.
pub(crate) fn json_output<'a>(
    doc: &'a serde_json::Value,
    segments: &[Segment],
    key: &dyn Fn() -> String,
) -> Result<Reached<'a>, Problem> {
    // The key formatted only for the message: this runs for every case.
    json_reach(doc, segments).ok_or_else(|| not_in_document(doc, segments, &key()))
}

fn not_in_document(doc: &serde_json::Value, segments: &[Segment], key: &str) -> Problem {
    let all = json_leaf_paths(doc);
    let near = nearest(&path_text(segments), &all, 8);
    Problem::new(
        key,
        format!("\"{}\"", path_text(segments)),
        format!(
            "is not in the analysis document; the nearest of its {} numeric paths: {}",
            all.len(),
            list(&near)
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_parse_and_print() {
        let p = parse_path("k", "mass.cog_m[2]").unwrap();
        assert_eq!(
            p,
            vec![
                Segment::Key("mass".into()),
                Segment::Key("cog_m".into()),
                Segment::Index(2)
            ]
        );
        assert_eq!(path_text(&p), "mass.cog_m[2]");
        assert_eq!(path_text(&parse_path("k", "a[0][1].b").unwrap()), "a[0][1].b");
        for bad in ["", "a..b", "a[x]", "a[1", "a.", "a b", "a[0]b"] {
            assert!(parse_path("k", bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn edit_distance_counts_edits() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("rear_trak_m", "rear_track_m"), 1);
    }

    #[test]
    fn a_bare_leaf_name_finds_its_full_paths_first() {
        // The turn document's paths: a leaf name without its block was
        // answered with the shortest paths (`radius_m`, `slope`, ...).
        let paths: Vec<String> = [
            "radius_m",
            "gravity_m_s2",
            "slope",
            "directions.left.critical_lateral_accel_g",
            "directions.left.critical_speed_km_h",
            "directions.left.critical_speed_m_s",
            "directions.right.critical_speed_km_h",
        ]
        .map(String::from)
        .to_vec();
        assert_eq!(
            nearest("critical_speed_kmh", &paths, 2),
            [
                "directions.left.critical_speed_km_h",
                "directions.right.critical_speed_km_h"
            ]
        );
        // A whole path with a typo still ranks by the whole path first.
        assert_eq!(
            nearest("directions.right.critical_sped_km_h", &paths, 1),
            ["directions.right.critical_speed_km_h"]
        );
    }
}
