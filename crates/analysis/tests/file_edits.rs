//! A study's cases made on the parsed base file (`Study::edit_file`, the
//! case runner's `case_document`) give the rows that its edited trees give
//! (`CaseRunner::document`): the same status, message and outputs bit for
//! bit, invalid cases included, for key edits of every block, added masses,
//! integers of the file, options and configurations.

use overturn_analysis::cases::CaseRunner;
use overturn_study::{BaseFiles, MemorySink, NoProgress, Row, ShardSpec, Status, Study, StudyFile};

fn study(tractor: &str, configuration: Option<&str>, body: &str) -> Study {
    let file = StudyFile::from_toml_str(&format!(
        "schema = \"overturn.study.v1\"\nname = \"t\"\ntractor = \"t.toml\"\nanalysis = \"static\"\n{body}\n\
         [[output]]\npath = \"sides.right.general.overturn_deg\"\n\
         [[output]]\npath = \"sides.left.general.first_lift_deg\"\n"
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let base = BaseFiles {
        tractor: tractor.to_string(),
        configuration: configuration.map(str::to_string),
        ..Default::default()
    };
    Study::new(file, base).unwrap_or_else(|e| panic!("{e}"))
}

fn rows(chunks: &[overturn_study::Chunk]) -> Vec<Row> {
    chunks.iter().flat_map(|c| c.rows.clone()).collect()
}

/// The rows made on the parsed file and from the trees; `fast`: the study's
/// tractor edits are all made on the parsed file.
fn compare(s: &Study, fast: bool) -> Vec<Row> {
    let base: overturn_model::TractorFile = s.base_tractor().clone().try_into().unwrap();
    assert_eq!(s.file_edits(&base).is_some(), fast);
    let runner = CaseRunner::new(s, "").unwrap_or_else(|e| panic!("{e}"));
    let mut on_file = MemorySink::default();
    overturn_study::run_analysis(s, ShardSpec::ALL, &runner, &mut on_file, &NoProgress).unwrap();
    let trees_runner = CaseRunner::new(s, "").unwrap();
    let mut on_trees = MemorySink::default();
    overturn_study::run(
        s,
        ShardSpec::ALL,
        |c| trees_runner.document(c),
        &mut on_trees,
        &NoProgress,
    )
    .unwrap();
    let (a, b) = (rows(&on_file.chunks), rows(&on_trees.chunks));
    assert_eq!(a.len() as u64, s.case_count());
    for (a, b) in a.iter().zip(&b) {
        // Debug writes every f64 so that it reads back exactly.
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
    }
    a
}

fn statuses(rows: &[Row]) -> Vec<Status> {
    let mut s: Vec<Status> = rows.iter().map(|r| r.status).collect();
    s.dedup();
    s.sort_by_key(|s| s.name());
    s.dedup();
    s
}

fn example(name: &str) -> String {
    overturn_testkit::example_text(name)
}

#[test]
fn key_edits_on_the_parsed_file_are_the_trees_edits() {
    let r4 = example("reference_4wd.toml");
    for (tractor, body) in [
        // The CoG height, widely enough that some cases leave the envelope.
        (&r4, "samples = 60\nseed = 2\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = { mean = 0.95, std = 1.0 }"),
        (&r4, "samples = 40\nseed = 3\n[[vary]]\nkey = \"tractor:wheels.rear_track_m\"\nuniform = { min = 0.2, max = 2.6 }"),
        (
            &r4,
            "samples = 20\nseed = 4\n[[vary]]\nkey = \"tractor:wheels.front_tyre.radius_m\"\nvalues = [-0.1, 0.3, 0.6, 0.9]\n\
             [[vary]]\nkey = \"tractor:front_axle.oscillation_limit_deg\"\nuniform = { min = -5.0, max = 60.0 }",
        ),
        (
            &r4,
            "samples = 20\nseed = 5\n[[vary]]\nkey = \"tractor:mass.total_kg\"\nrelative = true\nnormal = { mean = 1.0, std = 0.6 }\n\
             [[vary]]\nkey = \"tractor:envelope.width_m\"\nvalues = [1.0, 2.345]",
        ),
        (
            &example("tracked_miniature_1to11.toml"),
            "samples = 30\nseed = 6\n[[vary]]\nkey = \"tractor:tracks.gauge_m\"\nuniform = { min = -0.05, max = 0.4 }",
        ),
        (
            &example("daeho_rt135.toml"),
            "samples = 30\nseed = 7\n[[vary]]\nkey = \"tractor:parts[1].mass_kg\"\nuniform = { min = -20.0, max = 400.0 }",
        ),
    ] {
        let s = study(tractor, None, body);
        let rows = compare(&s, true);
        assert!(statuses(&rows).contains(&Status::Invalid), "{body}: {:?}", statuses(&rows));
        assert!(statuses(&rows).contains(&Status::Ok), "{body}");
    }
}

#[test]
fn added_masses_on_the_parsed_file_are_the_trees_edits() {
    let masses = "values = [-1.0e5, -3000.0, -100.0, 0.0, 250.0, 3000.0, 1.0e9]";
    for (tractor, body) in [
        (
            example("reference_4wd.toml"),
            format!("[[vary]]\nadd_mass = {{ at_m = [-1.0, 0.3, 1.2], rear_wheels = true }}\n{masses}"),
        ),
        // A tractor built from parts gains a part; a negative mass is refused.
        (
            example("daeho_rt135.toml"),
            format!("[[vary]]\nadd_mass = {{ at_m = [-0.3, 0.05, 0.4] }}\n{masses}"),
        ),
        // Key edits first, then the mass on the case's CoG.
        (
            example("narrow_track_4wd.toml"),
            format!(
                "samples = 5\nseed = 8\n[[vary]]\nkey = \"tractor:mass.cog_m[1]\"\nuniform = {{ min = -0.3, max = 0.3 }}\n\
                 [[vary]]\nadd_mass = {{ at_m = [-1.0, -0.2, 1.0] }}\n{masses}"
            ),
        ),
    ] {
        let s = study(&tractor, None, &body);
        let rows = compare(&s, true);
        assert_eq!(statuses(&rows), [Status::Invalid, Status::Ok], "{body}");
    }
}

#[test]
fn integers_options_and_configurations_on_the_parsed_file_are_the_trees_edits() {
    // An integer of the file stays one: a fraction for it is an invalid case.
    let integers = example("reference_4wd.toml")
        .replace("total_kg = 4720.0", "total_kg = 4720")
        .replace("rear_track_m = 1.90", "rear_track_m = 2");
    let s = study(
        &integers,
        None,
        "[[vary]]\nkey = \"tractor:wheels.rear_track_m\"\nvalues = [2.0, 1.9, -0.0, 1.0e16]\n\
         [[vary]]\nkey = \"tractor:mass.total_kg\"\nvalues = [4720.0, 4000.5]",
    );
    let rows = compare(&s, true);
    assert!(rows.iter().any(|r| r.message.contains("must be a whole number")));
    // An option beside a key of the file.
    let s = study(
        &example("reference_4wd.toml"),
        None,
        "[[vary]]\nkey = \"option:max_slope_deg\"\nvalues = [20.0, 89.0]\n\
         [[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.5, 0.95, 1.5]",
    );
    compare(&s, true);
    // A configuration: its tree edited as before, the tractor file's on the parsed file.
    let s = study(
        &example("reference_4wd.toml"),
        Some(&example("reference_4wd_front_loader.toml")),
        "[[vary]]\nkey = \"configuration:load[0].mass_kg\"\nvalues = [-10.0, 600.0, 1400.0]\n\
         [[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.9, 1.0]",
    );
    compare(&s, true);
    // A load's position is a string: every case edits the trees.
    let loads = format!(
        "{}\n[[load]]\nname = \"b\"\nkind = \"front_implement\"\nmass_kg = 500.0\ncog_m = [3.0, 0.0, 0.9]\n\
         carried_by = \"rear_body\"\npositions = {{ up = [2.9, 0.0, 2.0], down = [3.0, 0.0, 0.5] }}\n",
        example("reference_4wd.toml")
    );
    let s = study(
        &loads,
        None,
        "[[vary]]\nkey = \"tractor:load[0].position\"\nvalues = [\"up\", \"down\"]",
    );
    compare(&s, false);
}
