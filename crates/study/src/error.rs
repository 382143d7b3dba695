//! Errors of a study: every problem names the key, the value and the constraint.

pub use overturn_model::Problem;

/// Error of reading, checking, running or merging a study.
///
/// Every variant but [`StudyError::Sink`] is the user's input and is reported
/// before any case runs (the command line exits 2 for them).
#[derive(Debug, Clone, thiserror::Error)]
pub enum StudyError {
    /// A file is not valid TOML or JSON, or a key has the wrong type, is unknown or missing.
    #[error("{0}")]
    Parse(String),
    /// The study parsed but breaks one or more constraints.
    #[error("{}", format_problems(.0))]
    Invalid(Vec<Problem>),
    /// The chunk store failed (the command line's files); the message says why.
    #[error("{0}")]
    Sink(String),
    /// The chunks do not hold every case of the study exactly once: the
    /// message says which cases, of which shards, and what to do; the problem
    /// is the same as key, value and constraint.
    #[error("{message}")]
    Coverage {
        /// The message in words.
        message: String,
        /// The cases, as key, value and constraint.
        problem: Problem,
    },
}

impl StudyError {
    /// A single-problem error.
    pub fn invalid(key: impl Into<String>, value: impl std::fmt::Display, constraint: impl Into<String>) -> Self {
        StudyError::Invalid(vec![Problem::new(key, value, constraint)])
    }

    /// The validation problems (empty for the other variants).
    pub fn problems(&self) -> &[Problem] {
        match self {
            StudyError::Invalid(p) => p,
            StudyError::Coverage { problem, .. } => std::slice::from_ref(problem),
            _ => &[],
        }
    }
}

impl From<Problem> for StudyError {
    fn from(p: Problem) -> Self {
        StudyError::Invalid(vec![p])
    }
}

impl From<overturn_model::ModelError> for StudyError {
    fn from(e: overturn_model::ModelError) -> Self {
        match e {
            overturn_model::ModelError::Parse(m) => StudyError::Parse(m),
            overturn_model::ModelError::Invalid(p) => StudyError::Invalid(p),
        }
    }
}

fn format_problems(problems: &[Problem]) -> String {
    problems.iter().map(|p| p.to_string()).collect::<Vec<_>>().join("\n")
}

/// Collects problems so that one check reports all of them.
#[derive(Debug, Default)]
pub(crate) struct Problems(pub Vec<Problem>);

impl Problems {
    pub fn push(&mut self, key: impl Into<String>, value: impl std::fmt::Display, constraint: impl Into<String>) {
        self.0.push(Problem::new(key, value, constraint));
    }

    pub fn add(&mut self, p: Problem) {
        self.0.push(p);
    }

    pub fn finish(self) -> Result<(), StudyError> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(StudyError::Invalid(self.0))
        }
    }
}
