//! The analyses by name: the one list that the study file's `analysis` key,
//! the analysis runner (`overturn-analysis`) and the front ends share.

use serde::Deserialize;

/// An analysis a study or a front end can run, named as its subcommand
/// (`overturn static`, ...; a study file's `analysis = "static"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Analysis {
    /// `overturn static`.
    Static,
    /// `overturn turn`.
    Turn,
    /// `overturn backward`.
    Backward,
    /// `overturn scale`.
    Scale,
    /// `overturn tilt`.
    Tilt,
    /// `overturn drive`.
    Drive,
    /// `overturn handling` (a scenario).
    Handling,
    /// `overturn impact` (a scenario).
    Impact,
}

impl Analysis {
    /// Every analysis, in the order of the command's help.
    pub const ALL: [Analysis; 8] = [
        Analysis::Static,
        Analysis::Turn,
        Analysis::Backward,
        Analysis::Scale,
        Analysis::Tilt,
        Analysis::Drive,
        Analysis::Handling,
        Analysis::Impact,
    ];

    /// The subcommand's name (the study file's spelling).
    pub fn name(self) -> &'static str {
        match self {
            Analysis::Static => "static",
            Analysis::Turn => "turn",
            Analysis::Backward => "backward",
            Analysis::Scale => "scale",
            Analysis::Tilt => "tilt",
            Analysis::Drive => "drive",
            Analysis::Handling => "handling",
            Analysis::Impact => "impact",
        }
    }

    /// The analysis of a subcommand name.
    pub fn from_name(name: &str) -> Option<Analysis> {
        Analysis::ALL.into_iter().find(|a| a.name() == name)
    }

    /// Every name, comma-separated, for a constraint ("must be one of ...").
    pub fn names() -> String {
        Analysis::ALL.map(Analysis::name).join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_match_the_study_file_spelling() {
        for a in Analysis::ALL {
            assert_eq!(Analysis::from_name(a.name()), Some(a));
            #[derive(Deserialize)]
            struct File {
                analysis: Analysis,
            }
            let f: File = toml::from_str(&format!("analysis = \"{}\"", a.name())).unwrap();
            assert_eq!(f.analysis, a);
        }
        assert_eq!(Analysis::from_name("Static"), None);
        assert_eq!(
            Analysis::names(),
            "static, turn, backward, scale, tilt, drive, handling, impact"
        );
    }
}
