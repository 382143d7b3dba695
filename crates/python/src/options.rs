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
    let known = names(analysis);
    for (k, v) in &table {
        if !known.contains(&k.as_str()) {
            let p = overturn_model::Problem::new(
                k,
                repr(v),
                format!(
                    "is not an option of {}: the options are {}",
                    analysis.name(),
                    known.join(", ")
                ),
            );
            return Err(errors::problem(py, &p));
        }
    }
    // One key at a time: a type error names its key and value.
    for (k, v) in &table {
        let mut one = toml::Table::new();
        one.insert(k.clone(), v.clone());
        if let Err(constraint) = overturn_analysis::options_parse(analysis, &one) {
            let p = overturn_model::Problem::new(k, repr(v), constraint);
            return Err(errors::problem(py, &p));
        }
    }
    Ok(table)
}

/// A study's refused base options (before any case runs) as an `InputError`.
pub fn options_error(py: Python<'_>, e: &overturn_analysis::AnalysisError, context: &str) -> PyErr {
    errors::input_error(py, format!("{context}: options: {e}"), e.problem().as_ref())
}
