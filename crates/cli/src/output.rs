//! Common output options and the one place where files are written.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use overturn_report::Artifact;
use serde::Serialize;

/// Output format on standard output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Readable text.
    Text,
    /// JSON with a `schema` key.
    Json,
}

/// Options shared by every subcommand.
#[derive(Debug, Clone, clap::Args)]
pub struct OutputArgs {
    /// Output format on standard output.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Directory for the curves (CSV, units in the header), plots (SVG) and pages (HTML).
    /// Created if missing; files are written whole or not at all.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Marker for errors that come from writing outputs (exit code 1).
#[derive(Debug)]
pub struct OutputError;

impl std::fmt::Display for OutputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("cannot write the output")
    }
}

impl std::error::Error for OutputError {}

/// Exit code for an error: 1 for output failures, 2 for everything else
/// (invalid input, numerical failure).
pub fn exit_code(e: &anyhow::Error) -> u8 {
    // `.context(OutputError)` wraps the marker: the chain holds anyhow's
    // wrapper, not the marker itself, but `downcast_ref` sees the context.
    if e.downcast_ref::<OutputError>().is_some() || e.chain().any(|c| c.is::<OutputError>()) {
        1
    } else {
        2
    }
}

/// Print a command's document (`--format`) and, with `--out`, write its files
/// and the JSON document beside them, as `NAME.json` for schema
/// `overturn.NAME.v1`. `text` runs only for text output, `artifacts` only with `--out`.
pub fn emit_document<D: Serialize>(
    doc: &D,
    schema: &str,
    text: impl FnOnce(&D) -> String,
    artifacts: impl FnOnce() -> Vec<Artifact>,
    args: &OutputArgs,
) -> anyhow::Result<()> {
    let json = overturn_report::document(schema, doc);
    let mut written = 0;
    if let Some(dir) = &args.out {
        let mut files = artifacts();
        files.push(Artifact::new(format!("{}.json", document_name(schema)), json.clone()));
        write_artifacts(dir, &files).context(OutputError)?;
        written = files.len();
    }
    let mut out = match args.format {
        Format::Text => text(doc),
        Format::Json => json,
    };
    if let (Some(dir), Format::Text) = (&args.out, args.format) {
        out.push_str(&format!("wrote {written} file(s) to {}\n", dir.display()));
    }
    print_stdout(&out)
}

/// Write to standard output. A failed or short write (a full disk, a file-size
/// limit) is an output error, exit 1; a closed pipe (`| head`) only ends the
/// output, as it does for other command-line tools.
pub fn print_stdout(text: &str) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    match stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(anyhow::Error::new(e)
            .context("writing to standard output")
            .context(OutputError)),
        _ => Ok(()),
    }
}

/// `NAME` of the schema `overturn.NAME.v1`.
fn document_name(schema: &str) -> &str {
    schema
        .strip_prefix("overturn.")
        .map_or("result", |r| r.rsplit_once('.').map_or(r, |(n, _)| n))
}

/// Write every artifact under `dir` as one set: each file is written whole
/// into a staging folder inside `dir` first, and only when all of them are
/// written are they renamed into place, in the given order (callers put the
/// JSON document last, so it is the last file to change). A failure while
/// staging leaves `dir` as it was. Staging folders and temporary files left
/// by runs that were killed are removed first.
pub fn write_artifacts(dir: &Path, artifacts: &[Artifact]) -> anyhow::Result<()> {
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    remove_stale_temporaries(dir);
    // A rename onto a folder is the one failure left once the set is staged:
    // refuse it before anything changes.
    if let Some(a) = artifacts.iter().find(|a| dir.join(&a.path).is_dir()) {
        bail!(
            "writing {}: a folder of that name is in the way",
            dir.join(&a.path).display()
        );
    }
    let staging = dir.join(format!("{STAGING_PREFIX}{}", std::process::id()));
    let staged = stage(&staging, artifacts);
    let placed = staged.and_then(|()| {
        for a in artifacts {
            let path = dir.join(&a.path);
            if let Some(parent) = path.parent() {
                fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
            }
            fs::rename(staging.join(&a.path), &path).with_context(|| format!("writing {}", path.display()))?;
        }
        Ok(())
    });
    let _ = fs::remove_dir_all(&staging);
    placed
}

/// Name of the staging folder inside an output folder, followed by the process id.
const STAGING_PREFIX: &str = ".overturn-staging.";

fn stage(staging: &Path, artifacts: &[Artifact]) -> anyhow::Result<()> {
    for a in artifacts {
        let path = staging.join(&a.path);
        let parent = path.parent().unwrap_or(staging);
        fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
        let result = fs::File::create(&path).and_then(|mut f| {
            f.write_all(a.contents.as_bytes())?;
            f.sync_all()
        });
        result.with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// Remove the staging folders and temporary files (`.NAME.PID.tmp`) in `dir`
/// that belong to processes no longer running. Best effort: a folder that
/// cannot be listed or cleaned is left as it is.
pub fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let (pid, is_dir) = if let Some(pid) = name.strip_prefix(STAGING_PREFIX) {
            (pid.to_string(), true)
        } else if let Some(pid) = name
            .strip_prefix('.')
            .and_then(|n| n.strip_suffix(".tmp"))
            .and_then(|n| n.rsplit_once('.'))
            .map(|(_, pid)| pid)
        {
            (pid.to_string(), false)
        } else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else { continue };
        if pid == std::process::id() || process_may_be_running(pid, &entry) {
            continue;
        }
        let _ = if is_dir {
            fs::remove_dir_all(entry.path())
        } else {
            fs::remove_file(entry.path())
        };
    }
}

/// Whether the process that made `entry` may still be writing it: where
/// `/proc` lists processes, whether `pid` is among them; elsewhere, whether
/// the entry changed within the last hour.
fn process_may_be_running(pid: u32, entry: &fs::DirEntry) -> bool {
    let proc = Path::new("/proc");
    if proc.join("self").exists() {
        return proc.join(pid.to_string()).exists();
    }
    entry
        .metadata()
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok())
        .is_none_or(|age| age < std::time::Duration::from_secs(3600))
}

/// Write a file whole or not at all.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write(bytes)?;
    f.commit()
}

/// A file written as its bytes come, into a temporary (`.NAME.PID.tmp`) that
/// [`AtomicFile::commit`] renames into place: whole or not at all, however
/// large. Dropped uncommitted (an error on the way), it leaves nothing.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<std::io::BufWriter<fs::File>>,
}

impl AtomicFile {
    /// Start writing `path`.
    pub fn create(path: &Path) -> anyhow::Result<AtomicFile> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        let file = fs::File::create(&tmp).with_context(|| format!("writing {}", path.display()))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp,
            file: Some(std::io::BufWriter::new(file)),
        })
    }

    /// Append bytes.
    pub fn write(&mut self, bytes: &[u8]) -> anyhow::Result<()> {
        let f = self.file.as_mut().expect("an open file until commit");
        f.write_all(bytes)
            .with_context(|| format!("writing {}", self.path.display()))
    }

    /// Flush, sync and rename into place.
    pub fn commit(mut self) -> anyhow::Result<()> {
        let f = self.file.take().expect("an open file until commit");
        let result = (|| -> std::io::Result<()> {
            let f = f.into_inner().map_err(|e| e.into_error())?;
            f.sync_all()?;
            fs::rename(&self.tmp, &self.path)
        })();
        result.with_context(|| format!("writing {}", self.path.display()))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        // Committed: the temporary was renamed and this finds nothing.
        drop(self.file.take());
        let _ = fs::remove_file(&self.tmp);
    }
}
