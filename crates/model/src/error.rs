//! Errors of the model layer: parse errors with their location and key, and
//! validation problems that each name the key, the value and the constraint.

use std::fmt;

/// One problem found while validating an input file.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Dotted key path in the file, e.g. `mass.total_kg` or `parts[2].mass_kg`.
    pub key: String,
    /// The offending value as written (or `(missing)`).
    pub value: String,
    /// The constraint that was violated, in words.
    pub constraint: String,
}

impl Problem {
    /// A problem with a key, a value and the constraint it breaks.
    pub fn new(key: impl Into<String>, value: impl fmt::Display, constraint: impl Into<String>) -> Self {
        Problem {
            key: key.into(),
            value: compact_number(value.to_string()),
            constraint: constraint.into(),
        }
    }
}

/// A number whose plain decimal form is mostly zeros (1e308 prints 309 digits,
/// 1e-300 three hundred zeros) in scientific notation; anything else, every
/// significant digit included, as it is.
fn compact_number(text: String) -> String {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => {
            let scientific = format!("{v:e}");
            if scientific.len() + 4 < text.len() {
                scientific
            } else {
                text
            }
        }
        _ => text,
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` = {}: {}", self.key, self.value, self.constraint)
    }
}

/// Error of reading or validating a tractor, weighing or scenario file.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ModelError {
    /// The text is not valid TOML, or a key has the wrong type, is unknown or missing.
    #[error("{0}")]
    Parse(String),
    /// The file parsed but its values break one or more constraints.
    #[error("{}", format_problems(.0))]
    Invalid(Vec<Problem>),
}

impl ModelError {
    /// The list of validation problems (empty for a parse error).
    pub fn problems(&self) -> &[Problem] {
        match self {
            ModelError::Invalid(p) => p,
            ModelError::Parse(_) => &[],
        }
    }

    /// A single-problem validation error.
    pub fn invalid(key: impl Into<String>, value: impl fmt::Display, constraint: impl Into<String>) -> Self {
        ModelError::Invalid(vec![Problem::new(key, value, constraint)])
    }
}

fn format_problems(problems: &[Problem]) -> String {
    let mut s = String::new();
    for (i, p) in problems.iter().enumerate() {
        if i > 0 {
            s.push('\n');
        }
        s.push_str(&p.to_string());
    }
    s
}

/// Collects validation problems so that one run reports all of them.
#[derive(Debug, Default)]
pub struct Checker {
    problems: Vec<Problem>,
}

impl Checker {
    /// An empty checker.
    pub fn new() -> Self {
        Self::default()
    }

    /// Record a problem.
    pub fn push(&mut self, key: impl Into<String>, value: impl fmt::Display, constraint: impl Into<String>) {
        self.problems.push(Problem::new(key, value, constraint));
    }

    /// The file's `schema` key names the format being read (every file format
    /// carries one, so that a file of another format or version is refused by name).
    pub fn schema(&mut self, found: &str, expected: &str) {
        if found != expected {
            self.push("schema", format!("{found:?}"), format!("must be \"{expected}\""));
        }
    }

    /// `true` when no problem has been recorded.
    pub fn is_ok(&self) -> bool {
        self.problems.is_empty()
    }

    /// Finite number check; returns the value when it passes.
    pub fn finite(&mut self, key: impl fmt::Display, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.push(key.to_string(), v, "must be a finite number (not NaN or infinite)");
            false
        }
    }

    /// `v > 0` and finite.
    pub fn positive(&mut self, key: impl fmt::Display, v: f64) -> bool {
        if !self.finite(&key, v) {
            return false;
        }
        if v > 0.0 {
            true
        } else {
            self.push(key.to_string(), v, "must be greater than zero");
            false
        }
    }

    /// `v >= 0` and finite.
    pub fn non_negative(&mut self, key: impl fmt::Display, v: f64) -> bool {
        if !self.finite(&key, v) {
            return false;
        }
        if v >= 0.0 {
            true
        } else {
            self.push(key.to_string(), v, "must not be negative");
            false
        }
    }

    /// `lo <= v <= hi` and finite.
    pub fn in_range(&mut self, key: impl fmt::Display, v: f64, lo: f64, hi: f64) -> bool {
        if !self.finite(&key, v) {
            return false;
        }
        if (lo..=hi).contains(&v) {
            true
        } else {
            self.push(key.to_string(), v, format!("must lie between {lo} and {hi}"));
            false
        }
    }

    /// Inside a [`plausible`](crate::plausible) range (and finite).
    pub fn plausible(&mut self, key: impl fmt::Display, v: f64, range: &crate::plausible::Range) -> bool {
        if !self.finite(&key, v) {
            return false;
        }
        if range.contains(v) {
            true
        } else {
            self.push(key.to_string(), v, range.constraint());
            false
        }
    }

    /// Every component finite.
    pub fn finite_vec(&mut self, key: &str, v: &[f64]) -> bool {
        let mut ok = true;
        for (i, x) in v.iter().enumerate() {
            if !x.is_finite() {
                self.push(
                    format!("{key}[{i}]"),
                    x,
                    "must be a finite number (not NaN or infinite)",
                );
                ok = false;
            }
        }
        ok
    }

    /// Stop early: an error with the problems so far, if there are any.
    pub fn checkpoint(&mut self) -> Result<(), ModelError> {
        if self.problems.is_empty() {
            Ok(())
        } else {
            Err(ModelError::Invalid(std::mem::take(&mut self.problems)))
        }
    }

    /// Turn the collected problems into a result.
    pub fn finish(self) -> Result<(), ModelError> {
        if self.problems.is_empty() {
            Ok(())
        } else {
            Err(ModelError::Invalid(self.problems))
        }
    }
}

/// Parse TOML into `T`, turning serde errors into messages that name the line,
/// the table and the key, so that a user can find the problem without a debugger.
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> Result<T, ModelError> {
    toml::from_str::<T>(text).map_err(|e| ModelError::Parse(describe_toml_error(text, what, &e)))
}

/// [`parse_toml`] for the format whose `schema` is `schema`: a file that does
/// not parse and whose top-level `schema` names another format (a scenario
/// given as a tractor file) is refused by its `schema`, not by the first key
/// that the expected format lacks.
pub fn parse_toml_schema<T: serde::de::DeserializeOwned>(
    text: &str,
    what: &str,
    schema: &str,
) -> Result<T, ModelError> {
    parse_toml(text, what).map_err(|e| match other_schema(text, schema) {
        Some(found) => ModelError::invalid(
            "schema",
            format!("{found:?}"),
            format!("must be \"{schema}\" (the file is of another format)"),
        ),
        None => e,
    })
}

/// The top-level `schema` of `text` where it is a string other than `schema`.
fn other_schema(text: &str, schema: &str) -> Option<String> {
    let table: toml::Table = text.parse().ok()?;
    let found = table.get("schema")?.as_str()?;
    (found != schema).then(|| found.to_string())
}

fn describe_toml_error(text: &str, what: &str, e: &toml::de::Error) -> String {
    let message = e.message().trim().to_string();
    let Some(span) = e.span() else {
        return format!("{what}: {message}");
    };
    let start = span.start.min(text.len());
    let line_no = text[..start].matches('\n').count() + 1;
    let line_start = text[..start].rfind('\n').map(|i| i + 1).unwrap_or(0);
    let line_end = text[start..].find('\n').map(|i| start + i).unwrap_or(text.len());
    let line = text[line_start..line_end].trim();
    // A table header line names a table of the level above it.
    let table = if line.starts_with('[') {
        None
    } else {
        enclosing_table(&text[..line_start])
    };
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.starts_with('['));
    let location = match (table.as_deref(), key) {
        (Some(t), Some(k)) => format!("key `{t}.{k}`"),
        (None, Some(k)) => format!("key `{k}`"),
        (Some(t), None) => format!("table `{t}`"),
        (None, None) if line.starts_with('[') => {
            format!("table header `{}`", line.trim_matches(|c| c == '[' || c == ']'))
        }
        (None, None) => "top level".to_string(),
    };
    let message = message
        .replace("missing field", "missing key")
        .replace("unknown field", "unknown key");
    if line.is_empty() || span.start == 0 && span.end >= text.len().saturating_sub(1) {
        format!("{what}: {message}")
    } else {
        format!("{what}, line {line_no}, {location}: {message}\n    {line}")
    }
}

/// The name of the last `[table]` or `[[array]]` header before the given text end.
fn enclosing_table(before: &str) -> Option<String> {
    before.lines().rev().find_map(|l| {
        let l = l.trim();
        if let Some(inner) = l.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            Some(inner.trim().to_string())
        } else if l.starts_with('[') {
            l.strip_prefix('[')
                .and_then(|r| r.split(']').next())
                .map(|s| s.trim().to_string())
        } else {
            None
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_numbers_are_written_compactly() {
        assert_eq!(Problem::new("k", 1e308, "c").value, "1e308");
        assert_eq!(Problem::new("k", 1e-300, "c").value, "1e-300");
        assert_eq!(Problem::new("k", 0.1 + 0.2, "c").value, "0.30000000000000004");
        assert_eq!(Problem::new("k", "(missing)", "c").value, "(missing)");
        // Every digit of a plain number stays (messages quote the value given).
        let radians = (-1f64).to_radians();
        assert_eq!(Problem::new("k", radians, "c").value, radians.to_string());
        assert_eq!(Problem::new("k", 0.0005, "c").value, "0.0005");
    }

    #[derive(serde::Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Doc {
        a: f64,
        inner: Inner,
    }
    #[derive(serde::Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        total_kg: f64,
    }

    #[test]
    fn unknown_key_names_table_and_key() {
        let text = "a = 1.0\n[inner]\ntotal_lb = 3.0\n";
        let e = parse_toml::<Doc>(text, "test.toml").unwrap_err().to_string();
        assert!(e.contains("inner.total_lb"), "{e}");
        assert!(e.contains("unknown key"), "{e}");
        assert!(e.contains("line 3"), "{e}");
    }

    #[test]
    fn wrong_type_names_key() {
        let text = "a = 1.0\n[inner]\ntotal_kg = \"heavy\"\n";
        let e = parse_toml::<Doc>(text, "test.toml").unwrap_err().to_string();
        assert!(e.contains("inner.total_kg"), "{e}");
    }

    #[test]
    fn missing_block_is_named() {
        let text = "a = 1.0\n";
        let e = parse_toml::<Doc>(text, "test.toml").unwrap_err().to_string();
        assert!(e.contains("missing key `inner`"), "{e}");
    }
}
