//! The rows as a Parquet file (pandas, polars, DuckDB, Arrow read it directly).
//!
//! Written with the `parquet` crate's own column writer: no Arrow, no
//! compression codec, so the bytes depend only on the rows (and the `parquet`
//! version, which is pinned by the lock file).

use std::sync::Arc;

use ::parquet::basic::{ConvertedType, LogicalType, Repetition, Type as PhysicalType};
use ::parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use ::parquet::errors::ParquetError;
use ::parquet::file::metadata::KeyValue;
use ::parquet::file::properties::WriterProperties;
use ::parquet::file::writer::SerializedFileWriter;
use ::parquet::schema::types::Type;

use super::columns;
use crate::design::{InputValue, Study};
use crate::error::StudyError;
use crate::run::Row;

/// Cases per row group. Fixed, so that the file is the same however the rows
/// were computed.
pub const ROW_GROUP_CASES: usize = 65_536;

/// The Parquet type of a column of the cases table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParquetColumnType {
    /// `INT64`, required (the case index).
    Int64,
    /// `DOUBLE`, required (a numeric input).
    Double,
    /// `DOUBLE`, optional: null where the output is missing (NaN in the CSV's sense: empty).
    OptionalDouble,
    /// `BOOLEAN`, required (a boolean input grid).
    Boolean,
    /// `BYTE_ARRAY` with logical type `STRING` (UTF-8), required: text inputs,
    /// `status`, `message` (empty for an ok case).
    Text,
}

/// The type of each column, in [`columns`] order: `case` INT64, inputs DOUBLE
/// (BOOLEAN or STRING for a grid of booleans or strings; STRING for a grid
/// that mixes kinds, written as in the CSV), outputs optional DOUBLE, `status`
/// and `message` STRING. It follows from the study's design alone, so that a
/// table can be written before its rows are all there.
pub fn column_types(study: &Study) -> Vec<ParquetColumnType> {
    let mut t = vec![ParquetColumnType::Int64];
    for j in 0..study.inputs().len() {
        let kind = match study.grid_values(j) {
            None => ParquetColumnType::Double,
            Some(v) if v.iter().all(|v| matches!(v, InputValue::Number(_))) => ParquetColumnType::Double,
            Some(v) if v.iter().all(|v| matches!(v, InputValue::Bool(_))) => ParquetColumnType::Boolean,
            Some(_) => ParquetColumnType::Text,
        };
        t.push(kind);
    }
    t.extend(study.output_names().iter().map(|_| ParquetColumnType::OptionalDouble));
    t.extend([ParquetColumnType::Text, ParquetColumnType::Text]);
    t
}

fn input_text(v: &InputValue) -> String {
    match v {
        InputValue::Number(x) => x.to_string(),
        InputValue::Text(s) => s.clone(),
        InputValue::Bool(b) => b.to_string(),
    }
}

fn sink(e: ParquetError) -> StudyError {
    StudyError::Sink(format!("writing cases.parquet: {e}"))
}

/// The rows (in the given order) as the bytes of a Parquet file (see [`ParquetTable`]).
pub fn parquet(study: &Study, rows: &[Row]) -> Result<Vec<u8>, StudyError> {
    let mut t = ParquetTable::new(study)?;
    let mut bytes = Vec::new();
    for r in rows {
        t.push(r.clone())?;
        bytes.extend(t.take_bytes());
    }
    bytes.extend(t.finish()?);
    Ok(bytes)
}

/// The cases table as a Parquet file, written as the rows come: one row per
/// case, the columns of [`columns`] named by their CSV header (`name (unit)`),
/// typed as [`column_types`] says; uncompressed, in row groups of
/// [`ROW_GROUP_CASES`]. The file's key–value metadata holds `overturn.study`
/// (the study's name) and `overturn.study_hash`. It holds at most one row
/// group's rows; the caller takes the finished bytes as they are made.
pub struct ParquetTable {
    writer: SerializedFileWriter<Vec<u8>>,
    types: Vec<ParquetColumnType>,
    n_in: usize,
    group: Vec<Row>,
}

impl ParquetTable {
    /// A table for the study's rows, its header written.
    pub fn new(study: &Study) -> Result<ParquetTable, StudyError> {
        let cols = columns(study);
        let types = column_types(study);
        let fields = cols
            .iter()
            .zip(&types)
            .map(|(c, t)| {
                let name = c.header();
                let b = match t {
                    ParquetColumnType::Int64 => Type::primitive_type_builder(&name, PhysicalType::INT64),
                    ParquetColumnType::Double | ParquetColumnType::OptionalDouble => {
                        Type::primitive_type_builder(&name, PhysicalType::DOUBLE)
                    }
                    ParquetColumnType::Boolean => Type::primitive_type_builder(&name, PhysicalType::BOOLEAN),
                    ParquetColumnType::Text => Type::primitive_type_builder(&name, PhysicalType::BYTE_ARRAY)
                        .with_logical_type(Some(LogicalType::String))
                        .with_converted_type(ConvertedType::UTF8),
                };
                let repetition = if *t == ParquetColumnType::OptionalDouble {
                    Repetition::OPTIONAL
                } else {
                    Repetition::REQUIRED
                };
                b.with_repetition(repetition).build().map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(sink)?;
        let schema = Type::group_type_builder("cases")
            .with_fields(fields)
            .build()
            .map_err(sink)?;
        let props = WriterProperties::builder()
            .set_key_value_metadata(Some(vec![
                KeyValue::new("overturn.study".into(), study.file().name.clone()),
                KeyValue::new("overturn.study_hash".into(), study.hash().to_string()),
            ]))
            .set_max_row_group_row_count(Some(ROW_GROUP_CASES))
            .build();
        let writer = SerializedFileWriter::new(Vec::new(), Arc::new(schema), Arc::new(props)).map_err(sink)?;
        Ok(ParquetTable {
            writer,
            types,
            n_in: study.inputs().len(),
            group: Vec::new(),
        })
    }

    /// Add the next row; a full row group is written.
    pub fn push(&mut self, row: Row) -> Result<(), StudyError> {
        self.group.push(row);
        if self.group.len() == ROW_GROUP_CASES {
            self.write_group()?;
        }
        Ok(())
    }

    /// The bytes finished so far and not yet taken (they follow the ones taken before).
    pub fn take_bytes(&mut self) -> Vec<u8> {
        // The writer counts the bytes it wrote itself, so taking them leaves its offsets right.
        std::mem::take(self.writer.inner_mut())
    }

    /// Write the last row group and the footer: the remaining bytes.
    pub fn finish(mut self) -> Result<Vec<u8>, StudyError> {
        if !self.group.is_empty() {
            self.write_group()?;
        }
        self.writer.into_inner().map_err(sink)
    }

    fn write_group(&mut self) -> Result<(), StudyError> {
        let group = std::mem::take(&mut self.group);
        let (types, n_in) = (&self.types, self.n_in);
        let n_cols = types.len();
        let mut rg = self.writer.next_row_group().map_err(sink)?;
        let mut j = 0;
        while let Some(mut col) = rg.next_column().map_err(sink)? {
            match types[j] {
                ParquetColumnType::Int64 => {
                    let v: Vec<i64> = group.iter().map(|r| r.case as i64).collect();
                    col.typed::<Int64Type>().write_batch(&v, None, None)
                }
                ParquetColumnType::Double => {
                    let v: Vec<f64> = group
                        .iter()
                        .map(|r| r.inputs[j - 1].as_f64().unwrap_or(f64::NAN))
                        .collect();
                    col.typed::<DoubleType>().write_batch(&v, None, None)
                }
                ParquetColumnType::Boolean => {
                    let v: Vec<bool> = group
                        .iter()
                        .map(|r| matches!(r.inputs[j - 1], InputValue::Bool(true)))
                        .collect();
                    col.typed::<BoolType>().write_batch(&v, None, None)
                }
                ParquetColumnType::OptionalDouble => {
                    let k = j - 1 - n_in;
                    let v: Vec<f64> = group.iter().filter_map(|r| r.outputs[k]).collect();
                    let def: Vec<i16> = group.iter().map(|r| i16::from(r.outputs[k].is_some())).collect();
                    col.typed::<DoubleType>().write_batch(&v, Some(&def), None)
                }
                ParquetColumnType::Text => {
                    let v: Vec<ByteArray> = group
                        .iter()
                        .map(|r| {
                            ByteArray::from(if j <= n_in {
                                input_text(&r.inputs[j - 1]).into_bytes()
                            } else if j == n_cols - 2 {
                                r.status.name().as_bytes().to_vec()
                            } else {
                                r.message.as_bytes().to_vec()
                            })
                        })
                        .collect();
                    col.typed::<ByteArrayType>().write_batch(&v, None, None)
                }
            }
            .map_err(sink)?;
            col.close().map_err(sink)?;
            j += 1;
        }
        rg.close().map_err(sink)?;
        Ok(())
    }
}
