//! What reads a whole study's rows does so in passes over them, in case order,
//! so that nothing has to hold the rows: the summary's exact quantiles and
//! regression and the plots' histograms each take a few passes with state of
//! a size that does not grow with the number of cases (docs/studies.md).

use crate::error::StudyError;
use crate::run::Row;

/// A reader of the rows that needs one or more passes over them.
pub trait Pass {
    /// Whether it needs (another) pass.
    fn wants_pass(&self) -> bool;
    /// The next row of the current pass (rows come in case order, from 0).
    fn row(&mut self, row: &Row);
    /// The current pass is over.
    fn end_pass(&mut self);
}

/// The rows of a study, read again from the start, in case order.
pub trait Replay {
    /// Every row once, in case order.
    fn replay(&mut self, visit: &mut dyn FnMut(&Row)) -> Result<(), StudyError>;
}

/// Rows held in memory.
impl Replay for &[Row] {
    fn replay(&mut self, visit: &mut dyn FnMut(&Row)) -> Result<(), StudyError> {
        self.iter().for_each(visit);
        Ok(())
    }
}

/// Give each reader the passes it still wants, from `rows`: those that want
/// a pass read it together, and the others wait until all are done.
pub fn finish_passes(rows: &mut dyn Replay, readers: &mut [&mut dyn Pass]) -> Result<(), StudyError> {
    loop {
        let active: Vec<bool> = readers.iter().map(|r| r.wants_pass()).collect();
        if !active.contains(&true) {
            return Ok(());
        }
        rows.replay(&mut |row| {
            for (r, _) in readers.iter_mut().zip(&active).filter(|(_, a)| **a) {
                r.row(row);
            }
        })?;
        for (r, _) in readers.iter_mut().zip(&active).filter(|(_, a)| **a) {
            r.end_pass();
        }
    }
}
