//! A study file with the texts of the files it names: everything a run needs
//! without a file system (the command line's `study.json`, the Python
//! package's bundle). The front end reads the files (this crate opens none).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::design::{BaseFiles, Study};
use crate::error::StudyError;
use crate::file::StudyFile;
use overturn_model::configuration::is_configuration;

/// A study file's text, the texts of the files it names and the study's hash.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyTexts {
    /// [`Study::hash`].
    pub study_hash: String,
    /// The study file's name (as the caller gave it).
    pub study_file: String,
    /// The study file's text.
    pub study_text: String,
    /// The tractor file's path (relative to the study file's folder, joined;
    /// where the study's `tractor` is a configuration file, the tractor file
    /// it names, relative to the configuration's folder).
    pub tractor_name: String,
    /// The tractor file's text.
    pub tractor: String,
    /// The configuration file's path, where the study's `tractor` names one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub configuration_name: Option<String>,
    /// The configuration file's text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub configuration: Option<String>,
    /// The scenario file's path, if the study names one.
    pub scenario_name: Option<String>,
    /// The scenario file's text.
    pub scenario: Option<String>,
    /// The covariance documents' texts, by the name the study file gives.
    pub documents: BTreeMap<String, String>,
}

/// The `key` that [`StudyTexts::read`] gives its reader for the tractor file
/// that the study's configuration file names.
pub const CONFIGURATION_TRACTOR_KEY: &str = "configuration:tractor";

/// The tractor file a configuration file's text names (`tractor = "..."`).
fn configuration_tractor(text: &str) -> Option<String> {
    let t: toml::Table = text.parse().ok()?;
    t.get("tractor")?.as_str().map(str::to_string)
}

/// Why [`StudyTexts::read`] gave no texts: the front end's reader failed, or
/// the study is invalid.
#[derive(Debug)]
pub enum ReadError<E> {
    /// The front end's reader failed.
    Read(E),
    /// The study file (or a file it names) is invalid.
    Study(StudyError),
}

impl StudyTexts {
    /// The texts of the study file `study_file` (its text `text`) and of the
    /// files it names relative to `dir`, each given by the front end's
    /// `read(path, key)` (`key`: the study file's key that names it:
    /// `tractor`, `scenario`, `covariance_from.document`; for the tractor file
    /// that a configuration file names, [`CONFIGURATION_TRACTOR_KEY`]); the
    /// study is built once to check it and give its hash.
    pub fn read<E>(
        study_file: String,
        text: String,
        dir: &Path,
        mut read: impl FnMut(&Path, &str) -> Result<String, E>,
    ) -> Result<StudyTexts, ReadError<E>> {
        let file = StudyFile::from_toml_str(&text).map_err(ReadError::Study)?;
        let named = dir.join(&file.tractor);
        let named_text = read(&named, "tractor").map_err(ReadError::Read)?;
        // A configuration's tractor is the file it names, relative to it.
        let (tractor_path, tractor, configuration_name, configuration) = if is_configuration(&named_text) {
            let inner = configuration_tractor(&named_text).ok_or_else(|| {
                ReadError::Study(StudyError::invalid(
                    "tractor",
                    format!("\"{}\"", file.tractor),
                    "is a configuration file without a `tractor = \"...\"` naming its tractor file",
                ))
            })?;
            let p = named.parent().unwrap_or(Path::new("")).join(inner);
            let text = read(&p, CONFIGURATION_TRACTOR_KEY).map_err(ReadError::Read)?;
            (p, text, Some(named.display().to_string()), Some(named_text))
        } else {
            (named, named_text, None, None)
        };
        let (scenario_name, scenario) = match &file.scenario {
            Some(s) => {
                let p = dir.join(s);
                let text = read(&p, "scenario").map_err(ReadError::Read)?;
                (Some(p.display().to_string()), Some(text))
            }
            None => (None, None),
        };
        let mut documents = BTreeMap::new();
        for d in file.documents() {
            let text = read(&dir.join(d), "covariance_from.document").map_err(ReadError::Read)?;
            documents.insert(d.to_string(), text);
        }
        let mut texts = StudyTexts {
            study_hash: String::new(),
            study_file,
            study_text: text,
            tractor_name: tractor_path.display().to_string(),
            tractor,
            configuration_name,
            configuration,
            scenario_name,
            scenario,
            documents,
        };
        texts.study_hash = texts.study().map_err(ReadError::Study)?.hash().to_string();
        Ok(texts)
    }

    /// The study of these texts.
    pub fn study(&self) -> Result<Study, StudyError> {
        let file = StudyFile::from_toml_str(&self.study_text)?;
        let base = BaseFiles {
            tractor: self.tractor.clone(),
            configuration: self.configuration.clone(),
            scenario: self.scenario.clone(),
            documents: self.documents.clone(),
        };
        Study::new(file, base)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STUDY: &str = "schema = \"overturn.study.v1\"\nname = \"t\"\ntractor = \"t.toml\"\nanalysis = \"static\"\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.8, 0.9]\n[[output]]\nname = \"x\"\npath = \"x\"\n";
    const TRACTOR: &str = "[mass]\ncog_m = [1.0, 0.0, 0.9]\n";

    #[test]
    fn the_files_a_study_names_are_read_relative_to_its_folder_by_the_reader() {
        let mut asked = Vec::new();
        let t = StudyTexts::read("s.toml".into(), STUDY.into(), Path::new("dir"), |p, key| {
            asked.push((p.to_path_buf(), key.to_string()));
            Ok::<_, ()>(TRACTOR.to_string())
        })
        .unwrap();
        assert_eq!(asked, [(Path::new("dir").join("t.toml"), "tractor".to_string())]);
        assert_eq!(t.tractor_name, Path::new("dir").join("t.toml").display().to_string());
        assert_eq!(t.study_hash, t.study().unwrap().hash());
        assert!(matches!(
            StudyTexts::read("s.toml".into(), STUDY.into(), Path::new(""), |_, _| Err("unreadable")),
            Err(ReadError::Read("unreadable"))
        ));
        assert!(matches!(
            StudyTexts::read("s.toml".into(), "schema = 1".into(), Path::new(""), |_, _| Ok::<_, ()>(
                String::new()
            )),
            Err(ReadError::Study(_))
        ));
    }

    /// A configuration file as the study's `tractor`: the tractor file it
    /// names is read relative to the configuration, with its own key.
    #[test]
    fn a_configuration_reads_the_tractor_file_it_names_relative_to_itself() {
        let configuration = "schema = \"overturn.configuration.v1\"\nname = \"c\"\ntractor = \"../t.toml\"\n";
        let study = STUDY.replace("tractor = \"t.toml\"", "tractor = \"confs/c.toml\"");
        let mut asked = Vec::new();
        let t = StudyTexts::read("s.toml".into(), study, Path::new("dir"), |p, key| {
            asked.push((p.to_path_buf(), key.to_string()));
            Ok::<_, ()>(if key == "tractor" { configuration } else { TRACTOR }.to_string())
        })
        .unwrap();
        let conf_path = Path::new("dir").join("confs/c.toml");
        assert_eq!(
            asked,
            [
                (conf_path.clone(), "tractor".to_string()),
                (
                    Path::new("dir").join("confs/../t.toml"),
                    CONFIGURATION_TRACTOR_KEY.to_string()
                )
            ]
        );
        assert_eq!(t.configuration_name, Some(conf_path.display().to_string()));
        assert_eq!(
            (t.configuration.as_deref(), t.tractor.as_str()),
            (Some(configuration), TRACTOR)
        );
        assert_eq!(t.study_hash, t.study().unwrap().hash());
    }
}
