//! A case's edits made to the parsed base tractor file instead of its TOML
//! tree (docs/studies.md, "The command"): a number at a key path of the file
//! and an added mass, the two edits of most studies. Where a case's edit on
//! the tree would be refused, or would write other than the number (an
//! integer of the file given a fraction), the edit is not made here, and the
//! case's trees ([`Study::case_entries`]) give its file or its message.

use overturn_model::file::PartBlock;
use overturn_model::file_edit::Step;
use overturn_model::TractorFile;

use super::{added_mass, added_part_name, Case, CaseTrees, Edit, InputValue, Study, Target};
use crate::paths::{locate, Segment, Slot};

/// How a study's cases edit the parsed base tractor file ([`Study::file_edits`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FileEdits {
    /// The study's hash: the edits of another study are not made.
    study_hash: String,
    /// Per input: the base file writes an integer at its key (the tree's edit
    /// keeps it one: a whole number, else the case is refused).
    integer: Vec<bool>,
    /// The top-level entries of the tractor file that the edits touch.
    entries: Vec<String>,
}

impl FileEdits {
    /// The tractor file's top-level entries the study's edits touch, in the
    /// file's order: a case's file is the base file with these edited.
    pub fn entries(&self) -> &[String] {
        &self.entries
    }
}

fn step(s: &Segment) -> Step<'_> {
    match s {
        Segment::Key(k) => Step::Key(k),
        Segment::Index(i) => Step::Index(*i),
    }
}

impl Study {
    /// Whether this study's cases can be made on `base`, the base tractor
    /// file parsed: every tractor edit is a number of the file
    /// (`TractorFile::number_mut`) or an added mass. `None` where one is not
    /// (a string, a `[rollplane]` value): its cases edit the trees.
    pub fn file_edits(&self, base: &TractorFile) -> Option<FileEdits> {
        let mut probe = base.clone();
        let mut integer = Vec::with_capacity(self.inputs.len());
        for x in &self.inputs {
            let is_integer = match &x.edit {
                Edit::Set {
                    target: Target::Tractor,
                    path,
                } => {
                    probe.number_mut(path.iter().map(step))?;
                    let mut tree = self.tractor.clone();
                    matches!(
                        locate(&mut tree, path, &x.key, "tractor file"),
                        Ok(Slot::Present(toml::Value::Integer(_)))
                    )
                }
                _ => false,
            };
            integer.push(is_integer);
        }
        let base_tree = self.tractor.as_table().expect("a TOML file is a table");
        Some(FileEdits {
            study_hash: self.hash.clone(),
            integer,
            entries: base_tree.keys().filter(|k| self.edits_entry(k)).cloned().collect(),
        })
    }

    /// Case `case` made to `file`, the base file whose entries
    /// [`FileEdits::entries`] are as the base file has them, and to copies of
    /// the other trees, which it returns (the tractor's tree empty): the file
    /// that parsing [`Study::case_entries`]' tractor tree gives, bit for bit.
    /// `None` where the trees' edit would be refused or would write other than
    /// the case's number, or `edits` are another study's; `file` may then be
    /// partly edited.
    pub fn edit_file(&self, edits: &FileEdits, case: &Case, file: &mut TractorFile) -> Option<CaseTrees> {
        if edits.study_hash != self.hash {
            return None;
        }
        let mut t = CaseTrees {
            tractor: toml::Value::Table(toml::Table::new()),
            configuration: self.configuration.clone(),
            scenario: self.scenario.clone(),
            options: self.options.clone(),
        };
        self.apply_edits(
            case,
            None,
            t.configuration.as_mut(),
            t.scenario.as_mut(),
            &mut t.options,
        )
        .ok()?;
        // Key edits first, in input order, then the added masses (`Study::apply`).
        for ((x, v), &integer) in self.inputs.iter().zip(&case.values).zip(&edits.integer) {
            if let Edit::Set {
                target: Target::Tractor,
                path,
            } = &x.edit
            {
                let InputValue::Number(v) = *v else {
                    return None;
                };
                // What the tree's edit writes: an integer stays one (`set`).
                let v = match integer {
                    false => v,
                    true if v.fract() == 0.0 && v.abs() < 9.0e15 => v as i64 as f64,
                    true => return None,
                };
                *file.number_mut(path.iter().map(step))? = v;
            }
        }
        for (x, v) in self.inputs.iter().zip(&case.values) {
            if let Edit::AddMass { at, rear_wheels } = &x.edit {
                add_mass(file, v.as_f64()?, *at, *rear_wheels, &x.name)?;
            }
        }
        Some(t)
    }
}

/// `add_mass` of the tree made to the parsed file; `None` where the tree's
/// edit refuses the mass.
fn add_mass(file: &mut TractorFile, m: f64, p: [f64; 3], rear_wheels: bool, name: &str) -> Option<()> {
    let mass = &mut file.mass;
    let added = added_mass(
        m,
        p,
        name,
        !file.parts.is_empty(),
        (mass.total_kg, mass.cog_m?),
        (mass.inertia_kg_m2, mass.inertia_products_kg_m2),
    )
    .ok()?;
    let Some(added) = added else {
        return Some(());
    };
    if let Some((i1, prod1)) = added.inertia {
        mass.inertia_kg_m2 = Some(i1);
        if prod1.is_some() {
            mass.inertia_products_kg_m2 = prod1;
        }
    }
    mass.total_kg = added.total;
    mass.cog_m = Some(added.cog);
    if !file.parts.is_empty() {
        file.parts.push(PartBlock::point(added_part_name(name), p, m));
    }
    if rear_wheels {
        let w = file.wheels.as_mut()?;
        w.rear_wheels_mass_kg = Some(w.rear_wheels_mass_kg.unwrap_or(0.0) + m);
    }
    Some(())
}
