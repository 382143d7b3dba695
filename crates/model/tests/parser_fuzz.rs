//! The tractor and weighing parsers against arbitrary and mutated input:
//! never a panic, and every refusal a message.
//!
//! Runs 2,000 cases per property in `cargo test` (4,000 inputs); the full run
//! of one million inputs is
//! `PROPTEST_CASES=500000 cargo test --release -p overturn-model --test parser_fuzz`
//! (docs/validation.md §12 gives its last result).

use overturn_model::{Tractor, WeighingRecord};
use proptest::prelude::*;

const TRACTORS: [&str; 6] = [
    include_str!("../../../examples/reference_4wd.toml"),
    include_str!("../../../examples/tracked_miniature_1to11.toml"),
    include_str!("../../../examples/fiat_666dt.toml"),
    include_str!("../../../examples/daeho_rt135_1to20.toml"),
    include_str!("../../../examples/reference_4wd_front_loader.toml"),
    include_str!("../../../examples/rigid_box.toml"),
];

const WEIGHINGS: [&str; 2] = [
    include_str!("../../../examples/weighing_reference_4wd.toml"),
    include_str!("../../../examples/weighing_tracked_miniature.toml"),
];

/// Values a number may be replaced by: the edges of every range and of f64.
const NUMBERS: [&str; 16] = [
    "0",
    "-0.0",
    "-1",
    "1e-300",
    "5e-324",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "1e-9",
    "1e15",
    "0.5",
    "99999999999999999999",
    "\"junk\"",
    "[1, 2, 3, 4]",
];

/// One edit of a file's text.
#[derive(Debug, Clone)]
enum Edit {
    /// Replace the `k`-th number token by one of [`NUMBERS`].
    Number(usize, usize),
    /// Delete line `k`.
    DeleteLine(usize),
    /// Repeat line `k`.
    RepeatLine(usize),
    /// Cut the text at byte `k` (on a character boundary).
    Truncate(usize),
    /// Insert raw bytes at `k`.
    Insert(usize, String),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<usize>(), 0..NUMBERS.len()).prop_map(|(k, v)| Edit::Number(k, v)),
        2 => any::<usize>().prop_map(Edit::DeleteLine),
        1 => any::<usize>().prop_map(Edit::RepeatLine),
        1 => any::<usize>().prop_map(Edit::Truncate),
        1 => (any::<usize>(), "[\\[\\]{}=,.\"#a-z0-9 \n-]{1,12}").prop_map(|(k, s)| Edit::Insert(k, s)),
    ]
}

/// Byte ranges of the number tokens of `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let j = (i..b.len())
                .find(|&j| !(b[j].is_ascii_digit() || matches!(b[j], b'.' | b'e' | b'E' | b'-' | b'+')))
                .unwrap_or(b.len());
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn floor_boundary(text: &str, k: usize) -> usize {
    let mut k = k.min(text.len());
    while !text.is_char_boundary(k) {
        k -= 1;
    }
    k
}

fn apply(text: &str, e: &Edit) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() {
        return text.to_string();
    }
    match e {
        Edit::Number(k, v) => {
            let spans = numbers(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[k % spans.len()];
            format!("{}{}{}", &text[..a], NUMBERS[*v], &text[b..])
        }
        Edit::DeleteLine(k) => {
            let k = k % lines.len();
            lines
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, l)| *l)
                .collect::<Vec<_>>()
                .join("\n")
        }
        Edit::RepeatLine(k) => {
            let k = k % lines.len();
            let mut v = lines.clone();
            v.insert(k, lines[k]);
            v.join("\n")
        }
        Edit::Truncate(k) => text[..floor_boundary(text, k % (text.len() + 1))].to_string(),
        Edit::Insert(k, s) => {
            let k = floor_boundary(text, k % (text.len() + 1));
            format!("{}{s}{}", &text[..k], &text[k..])
        }
    }
}

/// Parse and validate; a tractor that passes is asked for what every
/// analysis builds on.
fn exercise_tractor(text: &str) {
    match Tractor::from_toml_str(text, "fuzz.toml") {
        Ok(t) => {
            let _ = t.ground_contacts();
            let _ = t.support_polygon();
            let _ = t.corners();
            let _ = t.rear_body();
            assert!(t.mass.is_finite() && t.mass > 0.0);
            assert!(t.cog.iter().all(|v| v.is_finite()));
            assert!(t.inertia.iter().all(|v| v.is_finite()));
        }
        Err(e) => assert!(!e.to_string().trim().is_empty()),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    /// Up to four edits of an example tractor or weighing file.
    #[test]
    fn mutated_files_never_panic(file in 0..TRACTORS.len() + WEIGHINGS.len(), edits in prop::collection::vec(edit(), 1..5)) {
        let base = if file < TRACTORS.len() { TRACTORS[file] } else { WEIGHINGS[file - TRACTORS.len()] };
        let text = edits.iter().fold(base.to_string(), |t, e| apply(&t, e));
        if file < TRACTORS.len() {
            exercise_tractor(&text);
        } else if let Err(e) = WeighingRecord::from_toml_str(&text, "fuzz.toml") {
            prop_assert!(!e.to_string().trim().is_empty());
        }
    }

    /// Arbitrary bytes, read as UTF-8 where they are.
    #[test]
    fn arbitrary_text_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        exercise_tractor(&text);
        let _ = WeighingRecord::from_toml_str(&text, "fuzz.toml");
    }
}
