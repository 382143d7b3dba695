//! A number written into the parsed file (`TractorFile::number_mut`, how a
//! study edits most cases) gives the file that parsing the tree with that
//! number gives, bit for bit, at every number of every example tractor (and
//! of a tractor with loads and hitch loads); `restore_entry` puts an entry
//! back as the base has it.

use overturn_model::file_edit::Step;
use overturn_model::TractorFile;

mod common;
use common::TRACTORS;

/// The reference 4WD with a load that has positions and a hitch load.
const LOADS: &str = "\n[[load]]\nname = \"loader\"\nkind = \"front_implement\"\nmass_kg = 800.0\n\
    cog_m = [3.0, 0.0, 0.9]\nsize_m = [1.0, 2.0, 1.0]\ninertia_kg_m2 = [100.0, 120.0, 140.0]\n\
    carried_by = \"rear_body\"\npositions = { raised = [2.9, 0.0, 2.8], lowered = [3.1, 0.0, 0.8] }\n\
    [[hitch_load]]\nname = \"trailer\"\npoint_m = [-0.6, 0.0, 0.5]\nforce_n = 5000.0\n";

#[derive(Debug, Clone)]
enum Owned {
    Key(String),
    Index(usize),
}

fn steps(path: &[Owned]) -> impl Iterator<Item = Step<'_>> {
    path.iter().map(|s| match s {
        Owned::Key(k) => Step::Key(k),
        Owned::Index(i) => Step::Index(*i),
    })
}

/// Every number of a tree (floats and integers) with its path.
fn numbers(v: &toml::Value, at: &mut Vec<Owned>, out: &mut Vec<(Vec<Owned>, toml::Value)>) {
    match v {
        toml::Value::Float(_) | toml::Value::Integer(_) => out.push((at.clone(), v.clone())),
        toml::Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| {
            at.push(Owned::Index(i));
            numbers(x, at, out);
            at.pop();
        }),
        toml::Value::Table(t) => t.iter().for_each(|(k, x)| {
            at.push(Owned::Key(k.clone()));
            numbers(x, at, out);
            at.pop();
        }),
        _ => {}
    }
}

fn slot<'a>(v: &'a mut toml::Value, path: &[Owned]) -> &'a mut toml::Value {
    path.iter().fold(v, |v, s| match s {
        Owned::Key(k) => &mut v.as_table_mut().unwrap()[k],
        Owned::Index(i) => &mut v.as_array_mut().unwrap()[*i],
    })
}

fn parse(tree: &toml::Value) -> TractorFile {
    tree.clone().try_into().unwrap()
}

#[test]
fn a_number_written_into_the_parsed_file_is_the_tree_parsed_with_it() {
    let with_loads = format!("{}{LOADS}", TRACTORS[0]);
    let texts = TRACTORS.iter().copied().chain([with_loads.as_str()]);
    let (mut covered, mut left) = (0, Vec::new());
    for text in texts {
        let tree: toml::Value = toml::from_str(text).unwrap();
        let base = parse(&tree);
        let mut leaves = Vec::new();
        numbers(&tree, &mut Vec::new(), &mut leaves);
        for (path, value) in leaves {
            let x = value.as_float().unwrap_or_else(|| value.as_integer().unwrap() as f64);
            if base.clone().number_mut(steps(&path)).is_none() {
                left.push(format!("{path:?}"));
                continue;
            }
            covered += 1;
            for v in [x * 1.01 + 0.37, -0.0, 0.0, -2.5, 1e300, f64::NAN, f64::INFINITY, 5e-324] {
                let mut edited = tree.clone();
                *slot(&mut edited, &path) = toml::Value::Float(v);
                let mut file = base.clone();
                *file.number_mut(steps(&path)).unwrap() = v;
                assert_eq!(format!("{:?}", parse(&edited)), format!("{file:?}"), "{path:?} = {v}");
            }
        }
    }
    // Every number of every file but the roll-plane block's characteristics.
    assert!(covered > 300, "{covered}");
    assert!(left.iter().all(|p| p.starts_with("[Key(\"rollplane\")")), "{left:?}");
}

#[test]
fn paths_that_reach_no_number_are_none() {
    let mut f = parse(&toml::from_str(&format!("{}{LOADS}", TRACTORS[0])).unwrap());
    let k = Step::Key;
    for path in [
        vec![k("mass")],
        vec![k("mass"), k("cog_m")],
        vec![k("mass"), k("cog_m"), Step::Index(3)],
        vec![k("mass"), k("total_kg"), Step::Index(0)],
        vec![k("mass"), k("no_such_key")],
        vec![k("name")],
        vec![k("kind")],
        vec![k("tracks"), k("gauge_m")],
        vec![k("load"), Step::Index(1), k("mass_kg")],
        vec![k("load"), Step::Index(0), k("position")],
        vec![k("load"), Step::Index(0), k("positions"), k("nowhere"), Step::Index(0)],
        vec![Step::Index(0)],
    ] {
        assert!(f.number_mut(path.iter().copied()).is_none(), "{path:?}");
    }
    assert!(f
        .number_mut([k("load"), Step::Index(0), k("positions"), k("raised"), Step::Index(2)])
        .is_some());
}

#[test]
fn an_entry_restored_is_the_bases() {
    let base = parse(&toml::from_str(TRACTORS[7]).unwrap());
    let mut f = base.clone();
    *f.number_mut([Step::Key("mass"), Step::Key("total_kg")]).unwrap() = 1.0;
    f.parts.truncate(1);
    for key in ["mass", "parts"] {
        assert!(f.restore_entry(key, &base));
    }
    assert_eq!(format!("{f:?}"), format!("{base:?}"));
    assert!(!f.restore_entry("no_such_entry", &base));
}

/// A file whose `[mass]` and `[[parts]]` are edited, checked with the other
/// tables' checks made once (`Tractor::from_file_with`, a study's cases that
/// edit only those), gives the tractor or the problems of checking it whole.
#[test]
fn the_mass_and_parts_checked_alone_are_the_file_checked_whole() {
    use overturn_model::{MasslessTables, Tractor};
    let with_loads = format!("{}{LOADS}", TRACTORS[0]);
    let (mut compared, mut refused) = (0, 0);
    let mut messages = String::new();
    for text in TRACTORS.iter().copied().chain([with_loads.as_str()]) {
        let tree: toml::Value = toml::from_str(text).unwrap();
        let base = parse(&tree);
        let massless = MasslessTables::of(&base).expect("the examples are valid");
        let mut leaves = Vec::new();
        numbers(&tree, &mut Vec::new(), &mut leaves);
        let edited = leaves
            .into_iter()
            .filter(|(p, _)| matches!(&p[0], Owned::Key(k) if k == "mass" || k == "parts"));
        for (path, value) in edited {
            let x = value.as_float().unwrap_or_else(|| value.as_integer().unwrap() as f64);
            for v in [x, x * 1.2, x * 0.5, x + 0.4, -x, 0.0, 1e9, f64::NAN] {
                let mut f = base.clone();
                *f.number_mut(steps(&path)).unwrap() = v;
                let whole = Tractor::from_file(&f).map_err(|e| e.to_string());
                let alone = Tractor::from_file_with(&f, &massless).map_err(|e| e.to_string());
                assert_eq!(format!("{whole:?}"), format!("{alone:?}"), "{path:?} = {v}");
                if let Err(e) = &whole {
                    messages += e;
                }
                compared += 1;
                refused += usize::from(whole.is_err());
            }
        }
        // A point part added (a study's `add_mass` on a tractor of parts).
        if !base.parts.is_empty() {
            let mut f = base.clone();
            f.parts.push(overturn_model::file::PartBlock::point(
                "p".into(),
                [-0.2, 0.1, 0.5],
                30.0,
            ));
            f.mass.total_kg += 30.0;
            let whole = Tractor::from_file(&f).map_err(|e| e.to_string());
            let alone = Tractor::from_file_with(&f, &massless).map_err(|e| e.to_string());
            assert_eq!(format!("{whole:?}"), format!("{alone:?}"));
        }
    }
    assert!(
        compared > 300 && refused > 50 && refused < compared,
        "{compared} {refused}"
    );
    // The standing check's refusals are among them (its polygons are the
    // base file's, `MasslessTables`): the CoG off the support polygon, the
    // rear body's CoG off its triangle.
    for told in [
        "the CoG lies outside the support polygon",
        "the rear body's CoG lies outside the triangle",
    ] {
        assert!(messages.contains(told), "{told}");
    }
}
