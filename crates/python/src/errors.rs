//! Rust errors as the package's exceptions (defined in `overturn/_errors.py`):
//! `InputError(ValueError)` with `key`, `value` and `constraint`,
//! `AnalysisError(RuntimeError)` for a failed analysis, `InternalError` for a
//! panic. Nothing panics across the boundary: every entry point runs its Rust
//! code under [`guard`].

use std::panic::{catch_unwind, AssertUnwindSafe};

use overturn_analysis::input::{InputError, ReadError};
use overturn_analysis::AnalysisError;
use overturn_model::{ModelError, Problem};
use pyo3::prelude::*;

fn exception<'py, A: pyo3::call::PyCallArgs<'py>>(py: Python<'py>, class: &str, args: A) -> PyErr {
    let made = py
        .import("overturn._errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.call1(args));
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// `overturn.InputError` with the message and, where known, the problem's parts.
pub fn input_error(py: Python<'_>, message: impl Into<String>, p: Option<&Problem>) -> PyErr {
    let message = message.into();
    match p {
        Some(p) => exception(
            py,
            "InputError",
            (message, p.key.clone(), p.value.clone(), p.constraint.clone()),
        ),
        None => exception(py, "InputError", (message, py.None(), py.None(), py.None())),
    }
}

/// `overturn.InputError` for one problem, its message the problem's.
pub fn problem(py: Python<'_>, p: &Problem) -> PyErr {
    input_error(py, p.to_string(), Some(p))
}

/// An invalid file: the message as the command line gives it (the name, what
/// was invalid, then the problems), the first problem's parts as attributes.
pub fn model_error(py: Python<'_>, context: &str, e: &ModelError) -> PyErr {
    let message = format!("{context}\n{e}");
    match e {
        ModelError::Parse(text) => input_error(py, message, parse_problem(text).as_ref()),
        ModelError::Invalid(p) => input_error(py, message, p.first()),
    }
}

/// [`model_error`] of an input file's problems.
pub fn input_file_error(py: Python<'_>, e: &InputError) -> PyErr {
    model_error(py, &e.context, &e.error)
}

/// A configuration that could not be read: the reader's own error, or the file's problems.
pub fn read_error(py: Python<'_>, e: ReadError<PyErr>) -> PyErr {
    match e {
        ReadError::Read(e) => e,
        ReadError::Invalid(e) => input_file_error(py, &e),
    }
}

/// The key, value and constraint of a parse error's message (`FILE, line N,
/// key `K`: CONSTRAINT` then the line itself, as the model's parser writes it).
pub fn parse_problem(text: &str) -> Option<Problem> {
    // A required key left out: that key, not the one the parser stood at.
    if let Some((_, rest)) = text.split_once("missing key `") {
        let (key, _) = rest.split_once('`')?;
        return Some(Problem::new(key, "(missing)", "is required"));
    }
    let (_, rest) = text.split_once("key `")?;
    let (key, rest) = rest.split_once('`')?;
    let mut lines = rest.lines();
    let constraint = lines.next()?.trim_start_matches(':').trim().to_string();
    let value = lines
        .next()
        .and_then(|l| l.split_once('=').map(|(_, v)| v.trim().to_string()))
        .unwrap_or_else(|| "(as written)".into());
    Some(Problem::new(key, value, constraint))
}

/// `overturn.AnalysisError`: the analysis failed (numerical failure, missing data).
pub fn analysis_failed(py: Python<'_>, message: String) -> PyErr {
    exception(py, "AnalysisError", (message,))
}

/// `overturn.InternalError`: a bug (a panic) with its message.
pub fn internal(py: Python<'_>, message: String) -> PyErr {
    exception(py, "InternalError", (message,))
}

/// An analysis's error: invalid input (options, scenario, or a value a library
/// refuses) is an `InputError` with the key, the value and the constraint;
/// anything else an `AnalysisError`.
pub fn analysis_error(py: Python<'_>, e: &AnalysisError) -> PyErr {
    let message = format!("{e:#}");
    if let Some(p) = e.problem() {
        return input_error(py, message, Some(&p));
    }
    if e.is_invalid_input() {
        // A scenario file's parse error: its key, as for a tractor file.
        return input_error(py, message.clone(), parse_problem(&message).as_ref());
    }
    if let AnalysisError::Failed(b) = e {
        if let Some(overturn_stability::StabilityError::MissingData { key, needed_for }) = b.downcast_ref() {
            let p = Problem::new(key, "(missing)", format!("is needed for {needed_for}"));
            return input_error(py, message, Some(&p));
        }
    }
    analysis_failed(py, message)
}

/// The message of a panic's payload.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

/// Run Rust code; a panic becomes `overturn.InternalError`.
pub fn guard<T>(py: Python<'_>, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(internal(
            py,
            format!("internal error (please report it): {}", panic_message(&*payload)),
        )),
    }
}
