//! A tractor from the text of its files, as every front end reads it: a
//! tractor file or a configuration file (told apart by `schema`), a
//! configuration's tractor file named relative to it, the loads at the
//! positions chosen, and a weighing record. The front end reads the files
//! (this crate opens none): [`configuration`] asks it for the tractor file a
//! configuration names.

use std::path::{Path, PathBuf};

use overturn_model::configuration::is_configuration;
use overturn_model::error::parse_toml_schema;
use overturn_model::file::{CONFIGURATION_SCHEMA, TRACTOR_SCHEMA};
use overturn_model::{Configuration, ModelError, Problem, Tractor, TractorFile, WeighingRecord};

/// An input file's problems with what a front end says before them:
/// `reference_4wd.toml: invalid tractor file`, then each problem (key, value,
/// constraint) on a line of its own.
#[derive(Debug, Clone)]
pub struct InputError {
    /// The file and what is wrong with it (`NAME: invalid configuration file`).
    pub context: String,
    /// The problems, each naming the key, the value and the constraint.
    pub error: ModelError,
}

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}\n{}", self.context, self.error)
    }
}

impl std::error::Error for InputError {}

/// Why [`configuration`] gave no configuration: the front end could not read
/// a file (its own error), or a file is invalid.
#[derive(Debug)]
pub enum ReadError<E> {
    /// The front end's reader failed.
    Read(E),
    /// A file is invalid.
    Invalid(InputError),
}

fn invalid(name: &str, what: &str) -> impl Fn(ModelError) -> InputError {
    let context = format!("{name}: {what}");
    move |error| InputError {
        context: context.clone(),
        error,
    }
}

/// The configuration of a tractor file's text (the bare tractor and the file's
/// loads); `name` names the file in messages.
pub fn tractor_file(text: &str, name: &str) -> Result<Configuration, InputError> {
    let invalid = invalid(name, "invalid tractor file");
    // Another file's schema is told first: its keys are not a tractor file's,
    // and "unknown key `tractor`" would not say what the file is.
    if let Some(schema) = other_schema(text) {
        let hint = if schema == CONFIGURATION_SCHEMA {
            " (this is a configuration file: read it from its file, which names its tractor file)"
        } else {
            " (the file is of another format)"
        };
        return Err(invalid(ModelError::invalid(
            "schema",
            format!("{schema:?}"),
            format!("must be \"{TRACTOR_SCHEMA}\"{hint}"),
        )));
    }
    let file: TractorFile = parse_toml_schema(text, name, TRACTOR_SCHEMA).map_err(&invalid)?;
    Configuration::from_tractor_file(&file).map_err(invalid)
}

/// The `schema` of a TOML text where it is a string other than a tractor file's.
fn other_schema(text: &str) -> Option<String> {
    let table = text.parse::<toml::Table>().ok()?;
    let schema = table.get("schema")?.as_str()?;
    (schema != TRACTOR_SCHEMA).then(|| schema.to_string())
}

/// The configuration of the file at `path` with the text `text`: a tractor
/// file, or a configuration file whose `tractor` (relative to `path`) the
/// front end's `read` gives as text, `None` where no such file exists.
pub fn configuration<E>(
    path: &Path,
    text: &str,
    read: impl FnOnce(&Path) -> Result<Option<String>, E>,
) -> Result<Configuration, ReadError<E>> {
    let name = path.display().to_string();
    if !is_configuration(text) {
        return tractor_file(text, &name).map_err(ReadError::Invalid);
    }
    let invalid = invalid(&name, "invalid configuration file");
    let file = Configuration::parse(text, &name).map_err(|e| ReadError::Invalid(invalid(e)))?;
    let tractor_path = tractor_path(path, &file.tractor);
    let Some(tractor_text) = read(&tractor_path).map_err(ReadError::Read)? else {
        return Err(ReadError::Invalid(invalid(ModelError::invalid(
            "tractor",
            format!("{:?}", file.tractor),
            format!(
                "must name a tractor file relative to the configuration file: {} does not exist",
                tractor_path.display()
            ),
        ))));
    };
    let base = tractor_file(&tractor_text, &tractor_path.display().to_string()).map_err(ReadError::Invalid)?;
    base.with_file(&file).map_err(|e| ReadError::Invalid(invalid(e)))
}

/// The path of the tractor file that a configuration file at `path` names
/// (`tractor = "..."`, relative to the configuration file).
fn tractor_path(path: &Path, tractor: &str) -> PathBuf {
    path.parent().unwrap_or(Path::new("")).join(tractor)
}

/// The tractor of `conf` (read from the file `name`) with its loads at
/// `positions` (`LOAD=POSITION` or `POSITION`); `key` is the front end's name
/// of the positions (`--position`, `positions`), used for the model's
/// `position` in the problems.
pub fn tractor(conf: &Configuration, positions: &[String], name: &str, key: &str) -> Result<Tractor, InputError> {
    let renamed = |e: ModelError| match e {
        ModelError::Invalid(v) => ModelError::Invalid(
            v.into_iter()
                .map(|p| Problem {
                    key: if p.key == "position" { key.into() } else { p.key },
                    ..p
                })
                .collect(),
        ),
        e => e,
    };
    let chosen = conf
        .choose(positions)
        .map_err(|e| invalid(name, &format!("invalid {key}"))(renamed(e)))?;
    conf.tractor(&chosen)
        .map_err(|e| invalid(name, "the loads cannot be carried")(renamed(e)))
}

/// A weighing record from its file's text; `name` names the file in messages.
pub fn weighing(text: &str, name: &str) -> Result<WeighingRecord, InputError> {
    WeighingRecord::from_toml_str(text, name).map_err(invalid(name, "invalid weighing file"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example(name: &str) -> String {
        overturn_testkit::example_text(name)
    }

    #[test]
    fn another_files_schema_is_told_before_its_keys() {
        let e = tractor_file(&example("reference_4wd_front_loader.toml"), "c.toml").unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("`schema` = \"overturn.configuration.v1\"") && m.contains("configuration file"),
            "{m}"
        );
        assert!(!m.contains("unknown key"), "{m}");
        let e = tractor_file("schema = \"overturn.study.v1\"\ntractor = \"t.toml\"\n", "s.toml").unwrap_err();
        assert!(e.to_string().contains("must be \"overturn.tractor.v1\""), "{e}");
    }

    #[test]
    fn a_configuration_reads_the_tractor_file_it_names_relative_to_itself() {
        let text = example("reference_4wd_front_loader.toml");
        let mut asked = None;
        let conf = configuration(Path::new("examples/reference_4wd_front_loader.toml"), &text, |p| {
            asked = Some(p.to_path_buf());
            Ok::<_, ()>(Some(example("reference_4wd.toml")))
        })
        .unwrap();
        assert_eq!(asked.unwrap(), Path::new("examples/reference_4wd.toml"));
        let t = tractor(&conf, &["raised".into()], "front loader", "--position").unwrap();
        assert!(t.name.contains("front loader"), "{}", t.name);
    }

    #[test]
    fn a_missing_tractor_file_a_bad_position_and_a_read_error_are_told_apart() {
        let text = example("reference_4wd_front_loader.toml");
        let path = Path::new("c.toml");
        match configuration(path, &text, |_| Ok::<_, ()>(None)) {
            Err(ReadError::Invalid(e)) => {
                assert_eq!(e.context, "c.toml: invalid configuration file");
                let p = &e.error.problems()[0];
                assert_eq!(p.key, "tractor");
                assert!(p.constraint.contains("reference_4wd.toml does not exist"), "{p}");
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            configuration(path, &text, |_| Err("unreadable")),
            Err(ReadError::Read("unreadable"))
        ));
        let conf = tractor_file(&example("reference_4wd.toml"), "t.toml").unwrap();
        let e = tractor(&conf, &["raised".into()], "t.toml", "positions").unwrap_err();
        assert_eq!(e.context, "t.toml: invalid positions");
        assert_eq!(e.error.problems()[0].key, "positions");
    }
}
