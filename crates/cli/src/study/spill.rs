//! The rows of a study as a temporary binary file beside its outputs, for the
//! passes of the summary and the plots after the first (docs/studies.md):
//! reading it again costs a few bytes a case instead of the whole chunks, and
//! memory stays what one row needs.
//!
//! A row is its status (one byte), each input as a tag byte and a number
//! (f64), a text (u32, an index into the texts kept in memory) or a boolean
//! (one byte), then each output as an f64 (NaN where there is none: a
//! document never holds a NaN). The file is `.cases-spill.PID.tmp`: removed
//! when the run ends, and by the next run into the folder if this one is killed.

use std::collections::HashMap;
use std::fs::{self, File};
use std::io::{BufReader, BufWriter, Read, Seek, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;
use overturn_study::{InputValue, Replay, Row, Status, Study, StudyError};

const STATUSES: [Status; 3] = [Status::Ok, Status::Invalid, Status::Failed];

/// The rows written so far, read again by [`Replay`].
pub struct RowSpill {
    path: PathBuf,
    file: Option<BufWriter<File>>,
    rows: u64,
    inputs: usize,
    outputs: usize,
    texts: Vec<String>,
    text_index: HashMap<String, u32>,
    row: Vec<u8>,
}

impl RowSpill {
    /// An empty spill file for `study`'s rows in `dir`.
    pub fn create(dir: &Path, study: &Study) -> anyhow::Result<RowSpill> {
        let path = dir.join(format!(".cases-spill.{}.tmp", std::process::id()));
        let file = fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(&path)
            .with_context(|| format!("writing {}", path.display()))?;
        Ok(RowSpill {
            path,
            file: Some(BufWriter::new(file)),
            rows: 0,
            inputs: study.inputs().len(),
            outputs: study.output_names().len(),
            texts: Vec::new(),
            text_index: HashMap::new(),
            row: Vec::new(),
        })
    }

    /// Append the next row (rows come in case order).
    pub fn push(&mut self, row: &Row) -> anyhow::Result<()> {
        let b = &mut self.row;
        b.clear();
        b.push(STATUSES.iter().position(|s| *s == row.status).expect("a status") as u8);
        for v in &row.inputs {
            match v {
                InputValue::Number(x) => {
                    b.push(0);
                    b.extend(x.to_le_bytes());
                }
                InputValue::Text(t) => {
                    let next = self.texts.len() as u32;
                    let k = *self.text_index.entry(t.clone()).or_insert(next);
                    if k == next {
                        self.texts.push(t.clone());
                    }
                    b.push(1);
                    b.extend(k.to_le_bytes());
                }
                InputValue::Bool(x) => b.extend([2, u8::from(*x)]),
            }
        }
        for y in &row.outputs {
            b.extend(y.unwrap_or(f64::NAN).to_le_bytes());
        }
        self.rows += 1;
        let f = self.file.as_mut().expect("open until dropped");
        f.write_all(b)
            .with_context(|| format!("writing {}", self.path.display()))
    }

    fn read_all(&mut self, visit: &mut dyn FnMut(&Row)) -> std::io::Result<()> {
        let f = self.file.as_mut().expect("open until dropped");
        f.flush()?;
        let mut r = BufReader::with_capacity(1 << 16, f.get_mut());
        r.rewind()?;
        let mut row = Row {
            case: 0,
            inputs: Vec::new(),
            outputs: Vec::new(),
            status: Status::Ok,
            message: String::new(),
        };
        let mut byte = [0u8; 1];
        let mut word = [0u8; 4];
        let mut num = [0u8; 8];
        for case in 0..self.rows {
            row.case = case;
            r.read_exact(&mut byte)?;
            row.status = STATUSES[usize::from(byte[0])];
            row.inputs.clear();
            for _ in 0..self.inputs {
                r.read_exact(&mut byte)?;
                row.inputs.push(match byte[0] {
                    0 => {
                        r.read_exact(&mut num)?;
                        InputValue::Number(f64::from_le_bytes(num))
                    }
                    1 => {
                        r.read_exact(&mut word)?;
                        InputValue::Text(self.texts[u32::from_le_bytes(word) as usize].clone())
                    }
                    _ => {
                        r.read_exact(&mut byte)?;
                        InputValue::Bool(byte[0] == 1)
                    }
                });
            }
            row.outputs.clear();
            for _ in 0..self.outputs {
                r.read_exact(&mut num)?;
                let y = f64::from_le_bytes(num);
                row.outputs.push((!y.is_nan()).then_some(y));
            }
            visit(&row);
        }
        // The next rows are appended at the end.
        r.seek(std::io::SeekFrom::End(0))?;
        Ok(())
    }
}

impl Replay for RowSpill {
    fn replay(&mut self, visit: &mut dyn FnMut(&Row)) -> Result<(), StudyError> {
        let path = self.path.display().to_string();
        self.read_all(visit)
            .map_err(|e| StudyError::Sink(format!("reading {path}: {e}")))
    }
}

impl Drop for RowSpill {
    fn drop(&mut self) {
        drop(self.file.take());
        let _ = fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use overturn_study::{BaseFiles, StudyFile};

    #[test]
    fn rows_come_back_as_written_and_the_file_goes() {
        let file = StudyFile::from_toml_str(
            r#"
schema = "overturn.study.v1"
name = "spill"
tractor = "t.toml"
analysis = "static"
[[vary]]
key = "tractor:a"
values = [1.5, 2.5]
[[output]]
path = "x"
[[output]]
path = "y"
"#,
        )
        .unwrap();
        let base = BaseFiles {
            tractor: "a = 1.0\n".into(),
            ..Default::default()
        };
        let study = Study::new(file, base).unwrap();
        let values = [
            InputValue::Number(-0.0),
            InputValue::Text("soft".into()),
            InputValue::Bool(true),
            InputValue::Text("soft".into()),
        ];
        let rows: Vec<Row> = values
            .iter()
            .enumerate()
            .map(|(i, v)| Row {
                case: i as u64,
                inputs: vec![v.clone()],
                outputs: vec![Some(i as f64 * 0.1), (i % 2 == 0).then_some(f64::MAX)],
                status: STATUSES[i % 3],
                message: String::new(),
            })
            .collect();
        let dir = overturn_testkit::TempDir::new("spill");
        let mut spill = RowSpill::create(&dir, &study).unwrap();
        let path = spill.path.clone();
        spill.push(&rows[0]).unwrap();
        spill.push(&rows[1]).unwrap();
        // Read back, then appended to, then read back again: every bit kept.
        let mut back = Vec::new();
        spill.replay(&mut |r| back.push(r.clone())).unwrap();
        assert_eq!(back, rows[..2]);
        spill.push(&rows[2]).unwrap();
        spill.push(&rows[3]).unwrap();
        back.clear();
        spill.replay(&mut |r| back.push(r.clone())).unwrap();
        assert_eq!(back, rows);
        assert_eq!(back[0].inputs[0], InputValue::Number(-0.0));
        assert!(matches!(back[0].inputs[0], InputValue::Number(x) if x.is_sign_negative()));
        drop(spill);
        assert!(!path.exists(), "the spill file is removed");
    }
}
