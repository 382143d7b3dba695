//! Keyword arguments as an analysis's options table, checked key by key so
//! that an unknown or mistyped option is an `InputError` naming it.

use overturn_analysis::Analysis;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::de::{self, Deserialize, Visitor};

use crate::convert::dict_to_table;
use crate::errors;

/// The option names of a serde struct, read from its `Deserialize` (the
/// fields it passes to `deserialize_struct`).
fn field_names<'de, T: Deserialize<'de>>() -> &'static [&'static str] {
    struct Fields<'a>(&'a mut &'static [&'static str]);
    impl<'de> de::Deserializer<'de> for Fields<'_> {
        type Error = de::value::Error;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
            Err(de::Error::custom("field names only"))
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Self::Error> {
            *self.0 = fields;
            Err(de::Error::custom("field names only"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
            bytes byte_buf option unit unit_struct newtype_struct seq tuple
            tuple_struct map enum identifier ignored_any
        }
    }
    let mut fields: &'static [&'static str] = &[];
    let _ = T::deserialize(Fields(&mut fields));
    fields
}

/// The option names of an analysis (the study file's and the kwargs' names).
pub fn names(analysis: Analysis) -> &'static [&'static str] {
    use overturn_analysis::*;
    match analysis {
        Analysis::Static => field_names::<statics::Options>(),
        Analysis::Turn => field_names::<turn::Options>(),
        Analysis::Backward => field_names::<backward::Options>(),
        Analysis::Scale => field_names::<scale::Options>(),
        Analysis::Tilt => field_names::<tilt::Options>(),
        Analysis::Drive => field_names::<drive::Options>(),
        Analysis::Handling => field_names::<handling::Options>(),
        Analysis::Impact => field_names::<impact::Options>(),
    }
}

/// The option a misspelt name most likely meant: the command's flag written
/// with `-` or without its unit suffix (`heading-step` → `heading_step_deg`),
/// or a name a few edits away (`heading_stp_deg`); `None` where none is near.
pub fn nearest<'a>(wanted: &str, known: &[&'a str]) -> Option<&'a str> {
    let norm = |s: &str| s.trim_start_matches('-').replace('-', "_").to_lowercase();
    let w = norm(wanted);
    let prefix = |k: &str| k == w || k.strip_prefix(w.as_str()).is_some_and(|r| r.starts_with('_'));
    if let Some(k) = known.iter().find(|k| prefix(&norm(k))) {
        return Some(k);
    }
    let (d, k) = known
        .iter()
        .map(|k| (overturn_study::edit_distance(&w, &norm(k)), *k))
        .min()?;
    (d <= (w.chars().count() / 3).max(2)).then_some(k)
}

fn repr(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("{s:?}"),
        v => v.to_string(),
    }
}

/// The kwargs as a TOML table (`None` values left out: the option's default),
/// every key known and every value of the option's type, else an `InputError`.
pub fn table(py: Python<'_>, analysis: Analysis, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<toml::Table> {
    let table = match kwargs {
        Some(k) => dict_to_table(k, "")?,
        None => toml::Table::new(),
    };
    check(analysis, &table, "").map_err(|p| errors::problem(py, &p))?;
    Ok(table)
}

/// A study's refused base options (before any case runs) as an `InputError`.
pub fn options_error(py: Python<'_>, e: &overturn_analysis::AnalysisError, context: &str) -> PyErr {
    errors::input_error(py, format!("{context}: options: {e}"), e.problem().as_ref())
}

/// The first problem of an options table (`prefix` before its keys, as
/// `options.` in a study file): a key that is no option of the analysis
/// (with the nearest one), or a value of the wrong type.
pub fn check(analysis: Analysis, table: &toml::Table, prefix: &str) -> Result<(), overturn_model::Problem> {
    let known = names(analysis);
    for (k, v) in table {
        if !known.contains(&k.as_str()) {
            let hint = match nearest(k, known) {
                Some(n) => format!(" (did you mean `{n}`?)"),
                None => String::new(),
            };
            return Err(overturn_model::Problem::new(
                format!("{prefix}{k}"),
                repr(v),
                format!(
                    "is not an option of {}{hint}: the options are {}",
                    analysis.name(),
                    known.join(", ")
                ),
            ));
        }
    }
    // One key at a time: a type error names its key and value.
    for (k, v) in table {
        let one = toml::Table::from_iter([(k.clone(), v.clone())]);
        if let Err(constraint) = overturn_analysis::options_parse(analysis, &one) {
            return Err(overturn_model::Problem::new(
                format!("{prefix}{k}"),
                repr(v),
                constraint,
            ));
        }
    }
    Ok(())
}
