//! A tractor file with one top-level entry read again (`TractorFile::with_entry`,
//! how a study re-reads the blocks it edits) equals the whole file parsed with
//! that entry replaced, on every example tractor and every entry.

use overturn_model::TractorFile;

mod common;
use common::TRACTORS;

fn parse(tree: &toml::Value) -> Result<TractorFile, String> {
    tree.clone()
        .try_into()
        .map_err(|e: toml::de::Error| e.message().to_string())
}

#[test]
fn an_entry_read_again_is_the_whole_file_read_with_it() {
    for text in TRACTORS {
        let tree: toml::Value = toml::from_str(text).unwrap();
        let base = parse(&tree).unwrap();
        for (key, value) in tree.as_table().unwrap() {
            // Unchanged, and with every number in it scaled (a study's edit).
            let mut scaled = value.clone();
            scale(&mut scaled);
            for v in [value.clone(), scaled] {
                let mut whole = tree.clone();
                whole.as_table_mut().unwrap().insert(key.clone(), v.clone());
                let entry = base.clone().with_entry(key, v).expect("a key of the file");
                match (parse(&whole), entry) {
                    (Ok(a), Ok(b)) => assert_eq!(format!("{a:?}"), format!("{b:?}"), "{key}"),
                    (Err(_), Err(_)) => {}
                    (a, b) => panic!("{key}: whole {:?}, entry {:?}", a.is_ok(), b.is_ok()),
                }
            }
        }
        assert!(base
            .clone()
            .with_entry("no_such_block", toml::Value::Integer(1))
            .is_none());
        // A wrong type is an error of the entry, as of the whole file.
        assert!(base.with_entry("mass", toml::Value::Integer(1)).unwrap().is_err());
    }
}

fn scale(v: &mut toml::Value) {
    match v {
        toml::Value::Float(x) => *x *= 1.01,
        toml::Value::Array(a) => a.iter_mut().for_each(scale),
        toml::Value::Table(t) => t.iter_mut().for_each(|(_, v)| scale(v)),
        _ => {}
    }
}
