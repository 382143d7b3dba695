//! A temporary directory for one test, removed when the test ends.

use std::ffi::OsStr;
use std::ops::Deref;
use std::path::{Path, PathBuf};

/// The environment variable that keeps the test directories.
const KEEP_VAR: &str = "OVERTURN_KEEP_TEST_DIRS";

/// A fresh, empty directory `overturn-test-{name}-{process id}` in the system's
/// temporary directory, removed with everything in it when the guard is
/// dropped: at the end of the test, and also when the test fails (the panic
/// unwinds through the guard).
///
/// Set `OVERTURN_KEEP_TEST_DIRS` (to anything but the empty string) to keep
/// the directories for a look after the run; the guard then names each one
/// it keeps on the standard error.
///
/// The guard dereferences to the directory's [`Path`]: keep it in a variable
/// for as long as the directory is used (`let dir = TempDir::new("x");`), as
/// `TempDir::new("x").join("f")` removes the directory at the end of that
/// statement.
#[derive(Debug)]
#[must_use = "the directory is removed when the guard is dropped"]
pub struct TempDir {
    path: PathBuf,
}

impl TempDir {
    /// Create the directory, emptying one of the same name left by a process
    /// of the same id (panics naming the directory: test use only).
    pub fn new(name: &str) -> TempDir {
        let path = std::env::temp_dir().join(format!("overturn-test-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).unwrap_or_else(|e| panic!("{}: cannot create it ({e})", path.display()));
        TempDir { path }
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Whether a value of `OVERTURN_KEEP_TEST_DIRS` asks to keep the directories.
fn keeps(value: Option<&OsStr>) -> bool {
    value.is_some_and(|v| !v.is_empty())
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if keeps(std::env::var_os(KEEP_VAR).as_deref()) {
            eprintln!("{KEEP_VAR}: kept {}", self.path.display());
        } else {
            // A directory that cannot be removed must not turn a pass into a
            // failure, nor a failure into an abort (a panic while unwinding).
            let _ = std::fs::remove_dir_all(&self.path);
        }
    }
}

impl Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether this run keeps the directories (then the tests check that they stay).
    fn kept() -> bool {
        keeps(std::env::var_os(KEEP_VAR).as_deref())
    }

    #[test]
    fn the_directory_goes_with_the_guard() {
        let dir = TempDir::new("guard-drop");
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(dir.join("sub").join("f.txt"), "x").unwrap();
        let path = dir.path().to_path_buf();
        assert!(path.is_dir());
        drop(dir);
        assert_eq!(path.exists(), kept(), "{}", path.display());
    }

    #[test]
    fn the_directory_goes_when_the_test_fails() {
        let path = std::env::temp_dir().join(format!("overturn-test-guard-panic-{}", std::process::id()));
        let failed = std::panic::catch_unwind(|| {
            let dir = TempDir::new("guard-panic");
            std::fs::write(dir.join("f.txt"), "x").unwrap();
            panic!("a failing test");
        });
        assert!(failed.is_err());
        assert_eq!(path.exists(), kept(), "{}", path.display());
    }

    #[test]
    fn a_set_variable_keeps_the_directory() {
        assert!(!keeps(None));
        assert!(!keeps(Some(OsStr::new(""))));
        assert!(keeps(Some(OsStr::new("1"))));
    }
}
