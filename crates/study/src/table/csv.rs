//! The rows as CSV text.

use super::columns;
use crate::design::{InputValue, Study};
use crate::run::Row;

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The rows as CSV: [`csv_header`], then [`csv_row`] of each row in the given order.
pub fn csv(study: &Study, rows: &[Row]) -> String {
    let mut out = csv_header(study);
    for r in rows {
        csv_row(r, &mut out);
    }
    out
}

/// The CSV header line: `name (unit)` (just `name` without a unit) of each column.
pub fn csv_header(study: &Study) -> String {
    let header: Vec<String> = columns(study).iter().map(|c| csv_field(&c.header())).collect();
    let mut out = header.join(",");
    out.push('\n');
    out
}

/// One row as a CSV line appended to `out`: numbers in the shortest form that
/// reads back to the same value, a missing output empty. Written straight
/// into `out` (`write!`): this runs for every case.
pub fn csv_row(r: &Row, out: &mut String) {
    use std::fmt::Write as _;
    // Writing to a String cannot fail.
    let _ = write!(out, "{}", r.case);
    for v in &r.inputs {
        out.push(',');
        match v {
            InputValue::Number(x) => {
                let _ = write!(out, "{x}");
            }
            InputValue::Text(s) => push_field(out, s),
            InputValue::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        }
    }
    for v in &r.outputs {
        out.push(',');
        if let Some(x) = v {
            let _ = write!(out, "{x}");
        }
    }
    out.push(',');
    out.push_str(r.status.name());
    out.push(',');
    push_field(out, &r.message);
    out.push('\n');
}

/// [`csv_field`] appended to `out`, copied only where it needs quotes.
fn push_field(out: &mut String, s: &str) {
    if s.contains([',', '"', '\n', '\r']) {
        out.push_str(&csv_field(s));
    } else {
        out.push_str(s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_quoted_when_needed() {
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(csv_field("plain"), "plain");
    }
}
