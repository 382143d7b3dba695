//! The results of a whole study as columns: what the summary and the plots
//! read, about 8 bytes per case and column (statuses, numbers; no messages),
//! so that a study of millions of cases is summarised in tens of megabytes.

use crate::design::{InputValue, Study};
use crate::run::{Row, Status};

/// One input's values over the cases.
#[derive(Debug, Clone, PartialEq)]
pub enum InputColumn {
    /// Every value is a number.
    Numbers(Vec<f64>),
    /// Some value is text or a boolean: each value's text (numbers as in the
    /// CSV) as an index into `names`, numbered in the order of first appearance.
    Categories {
        /// Per case, the index of its value's text in `names`.
        codes: Vec<u32>,
        /// The distinct texts.
        names: Vec<String>,
    },
}

/// Statuses, inputs and outputs of the cases `0..len()`, in case order.
#[derive(Debug, Clone, PartialEq)]
pub struct Results {
    status: Vec<Status>,
    inputs: Vec<InputColumn>,
    /// Per output, its value per case; NaN where it is missing (a document
    /// never holds a NaN) or the case is not ok.
    outputs: Vec<Vec<f64>>,
}

fn text(v: &InputValue) -> String {
    match v {
        InputValue::Number(x) => x.to_string(),
        InputValue::Text(s) => s.clone(),
        InputValue::Bool(b) => b.to_string(),
    }
}

impl InputColumn {
    fn push(&mut self, v: &InputValue) {
        if let (InputColumn::Numbers(x), InputValue::Number(v)) = (&mut *self, v) {
            x.push(*v);
            return;
        }
        if let InputColumn::Numbers(x) = self {
            // The first value that is not a number: the numbers so far become categories.
            let mut c = InputColumn::Categories {
                codes: Vec::with_capacity(x.capacity()),
                names: Vec::new(),
            };
            for &n in x.iter() {
                c.push(&InputValue::Number(n));
            }
            *self = c;
        }
        if let InputColumn::Categories { codes, names } = self {
            let t = text(v);
            let k = names.iter().position(|n| *n == t).unwrap_or_else(|| {
                names.push(t);
                names.len() - 1
            });
            codes.push(k as u32);
        }
    }

    /// The value of case `i` as a number, if the column is numeric.
    pub fn number(&self, i: usize) -> Option<f64> {
        match self {
            InputColumn::Numbers(x) => Some(x[i]),
            InputColumn::Categories { .. } => None,
        }
    }
}

impl Results {
    /// No cases yet, with room for the study's (up to a million; more grow as they come).
    pub fn new(study: &Study) -> Results {
        let cap = study.case_count().min(1 << 20) as usize;
        Results {
            status: Vec::with_capacity(cap),
            inputs: (0..study.inputs().len())
                .map(|_| InputColumn::Numbers(Vec::with_capacity(cap)))
                .collect(),
            outputs: (0..study.output_names().len())
                .map(|_| Vec::with_capacity(cap))
                .collect(),
        }
    }

    /// The results of rows in case order.
    pub fn from_rows(study: &Study, rows: &[Row]) -> Results {
        let mut r = Results::new(study);
        for row in rows {
            r.push(row);
        }
        r
    }

    /// Append the next case's row (rows come in case order, from 0).
    pub fn push(&mut self, row: &Row) {
        self.status.push(row.status);
        for (c, v) in self.inputs.iter_mut().zip(&row.inputs) {
            c.push(v);
        }
        for (c, v) in self.outputs.iter_mut().zip(&row.outputs) {
            c.push(match (row.status, v) {
                (Status::Ok, Some(x)) => *x,
                _ => f64::NAN,
            });
        }
    }

    /// Number of cases.
    pub fn len(&self) -> usize {
        self.status.len()
    }

    /// No cases.
    pub fn is_empty(&self) -> bool {
        self.status.is_empty()
    }

    /// How case `i` ended.
    pub fn status(&self, i: usize) -> Status {
        self.status[i]
    }

    /// Output `o` of case `i`: `None` where it is missing or the case is not ok.
    pub fn output(&self, o: usize, i: usize) -> Option<f64> {
        let x = self.outputs[o][i];
        (!x.is_nan()).then_some(x)
    }

    /// Output `o` over the cases, NaN where missing or not ok.
    pub fn output_column(&self, o: usize) -> &[f64] {
        &self.outputs[o]
    }

    /// Input `j` over the cases.
    pub fn input_column(&self, j: usize) -> &InputColumn {
        &self.inputs[j]
    }

    /// The input columns and the output columns, given up (for plots, without a copy).
    pub fn into_columns(self) -> (Vec<InputColumn>, Vec<Vec<f64>>) {
        (self.inputs, self.outputs)
    }
}
