//! A tractor file with one top-level entry read again (`TractorFile::with_entry`,
//! how a study re-reads the blocks it edits) equals the whole file parsed with
//! that entry replaced, on every example tractor and every entry.

use overturn_model::TractorFile;

const TRACTORS: [&str; 8] = [
    include_str!("../../../examples/reference_4wd.toml"),
    include_str!("../../../examples/tracked_miniature_1to11.toml"),
    include_str!("../../../examples/fiat_666dt.toml"),
    include_str!("../../../examples/daeho_rt135_1to20.toml"),
    include_str!("../../../examples/reference_4wd_rops.toml"),
    include_str!("../../../examples/rigid_box.toml"),
    include_str!("../../../examples/narrow_track_4wd.toml"),
    include_str!("../../../examples/daeho_rt135.toml"),
];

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
