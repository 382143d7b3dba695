//! The rows as tables: CSV text and Parquet bytes, with the same columns and
//! the unit of each in its name (`cog_m (m)`), whole or row by row. No I/O
//! here: the command line writes the bytes to files as they come.

use crate::design::Study;

mod csv;
mod parquet;

pub use self::csv::{csv, csv_header, csv_row};
pub use self::parquet::{column_types, parquet, ParquetColumnType, ParquetTable, ROW_GROUP_CASES};

/// Unit suffixes of the file and document keys, longest first, with the unit
/// they stand for.
const UNIT_SUFFIXES: [(&str, &str); 31] = [
    // Rates: before the units they end in (`_per_m` ends in `_m`, `_per_s` in `_s`).
    ("_n_m_s_per_rad", "N·m·s/rad"),
    ("_n_m_per_rad", "N·m/rad"),
    ("_n_s_per_m2", "N·s/m²"),
    ("_n_s_per_m", "N·s/m"),
    ("_n_per_m2", "N/m²"),
    ("_n_per_m", "N/m"),
    ("_deg_per_s", "deg/s"),
    ("_per_rad", "1/rad"),
    ("_km_h", "km/h"),
    ("_kg_m2", "kg·m²"),
    ("_kg_m3", "kg/m³"),
    ("_m_s2", "m/s²"),
    ("_deg_s", "deg/s"),
    ("_rad_s", "rad/s"),
    ("_n_m", "N·m"),
    ("_m_s", "m/s"),
    ("_kmh", "km/h"),
    ("_kpa", "kPa"),
    ("_deg", "deg"),
    ("_rad", "rad"),
    ("_m2", "m²"),
    ("_kg", "kg"),
    ("_kn", "kN"),
    ("_nm", "N·m"),
    ("_ms", "ms"),
    ("_hz", "Hz"),
    ("_m", "m"),
    ("_s", "s"),
    ("_n", "N"),
    ("_j", "J"),
    ("_w", "W"),
];

/// The unit of a key or document path by its last key's suffix
/// (`mass.cog_m[2]` → m, `sides.right.general.overturn_deg` → deg), if it has one.
pub fn unit_of_path(path: &str) -> Option<&'static str> {
    let last = path.rsplit(['.', ':']).next()?;
    let last = last.split('[').next()?;
    UNIT_SUFFIXES
        .iter()
        .find(|(s, _)| last.ends_with(s) && last.len() > s.len())
        .map(|&(_, u)| u)
}

/// One column of the table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// Column name (the input's or output's name; `case`, `status`, `message`).
    pub name: String,
    /// Unit, if the key or path says one.
    pub unit: Option<&'static str>,
}

/// The columns in table order: `case`, the inputs, the outputs, `status`, `message`.
pub fn columns(study: &Study) -> Vec<Column> {
    let mut c = vec![Column {
        name: "case".into(),
        unit: None,
    }];
    for i in study.inputs() {
        let unit = if i.key.starts_with("add_mass") {
            Some("kg")
        } else {
            unit_of_path(&i.key)
        };
        c.push(Column { name: i.name, unit });
    }
    for (name, path) in study.output_names().into_iter().zip(study.output_paths()) {
        c.push(Column {
            name,
            unit: unit_of_path(&path),
        });
    }
    for name in ["status", "message"] {
        c.push(Column {
            name: name.into(),
            unit: None,
        });
    }
    c
}

impl Column {
    /// The column's header: `name (unit)`, or `name` without a unit.
    pub fn header(&self) -> String {
        match self.unit {
            Some(u) => format!("{} ({u})", self.name),
            None => self.name.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_from_suffixes() {
        assert_eq!(unit_of_path("tractor:mass.cog_m[2]"), Some("m"));
        assert_eq!(unit_of_path("sides.right.general.overturn_deg"), Some("deg"));
        assert_eq!(unit_of_path("rops_energy_j"), Some("J"));
        assert_eq!(unit_of_path("tractor:mass.inertia_kg_m2[0]"), Some("kg·m²"));
        assert_eq!(unit_of_path("option:side"), None);
        assert_eq!(unit_of_path("stops"), None);
    }
}
