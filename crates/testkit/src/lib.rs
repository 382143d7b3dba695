//! Reference tractors, analytic cases and tolerance assertions shared by the
//! tests and benchmarks of `overturn`.

pub mod alloc_count;
mod temp_dir;

pub use temp_dir::TempDir;

use std::path::{Path, PathBuf};

/// The rigid symmetric box tractor of `examples/rigid_box.toml`.
pub const RIGID_BOX: &str = include_str!("../../../examples/rigid_box.toml");
/// The reference 4WD tractor with a pivoting front axle.
pub const REFERENCE_4WD: &str = include_str!("../../../examples/reference_4wd.toml");
/// The narrow-track 4WD tractor with a pivoting front axle.
pub const NARROW_TRACK_4WD: &str = include_str!("../../../examples/narrow_track_4wd.toml");
/// The 1:11 tracked miniature of Yang et al. 2024.
pub const TRACKED_MINIATURE: &str = include_str!("../../../examples/tracked_miniature_1to11.toml");
/// The FIAT 666DT of the Nigeria thesis.
pub const FIAT_666DT: &str = include_str!("../../../examples/fiat_666dt.toml");

/// The repository's `examples/` folder.
pub fn examples_dir() -> PathBuf {
    // crates/testkit → the repository root.
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("crates/testkit sits two levels down")
        .join("examples")
}

/// The path of one file in `examples/`.
pub fn example_path(name: &str) -> PathBuf {
    examples_dir().join(name)
}

/// The text of one file in `examples/` (panics naming the file: test use only).
pub fn example_text(name: &str) -> String {
    let p = example_path(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The example rigid box (1000 kg on 200 kN/m tyres, track 1.6 m) with its
/// CoG at `cog_m`; at `TIPPING_BOX_COG` its own tyres tip it over on level
/// ground (test use only).
pub fn rigid_box_with_cog(cog_m: [f64; 3]) -> String {
    let text = example_text("rigid_box.toml");
    let at = "cog_m = [1.0, 0.0, 0.8]";
    assert!(text.contains(at), "rigid_box.toml: no `{at}`");
    text.replace(at, &format!("cog_m = {cog_m:?}"))
}

/// A CoG 1 cm inside the rigid box's left wheels and 1.8 m high: the left
/// tyres carry 99 % of the weight and sink 24 mm more than the right, which
/// moves the CoG about 27 mm to the left, past its 10 mm margin.
pub const TIPPING_BOX_COG: [f64; 3] = [1.0, 0.79, 1.8];

/// Parse and validate one example tractor, `example_tractor("reference_4wd.toml")`
/// (panics with the validation message: test use only).
pub fn example_tractor(name: &str) -> overturn_model::Tractor {
    overturn_model::Tractor::from_toml_str(&example_text(name), name).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Parse one of the reference texts (panics with the validation message: test use only).
pub fn tractor(text: &str) -> overturn_model::Tractor {
    overturn_model::Tractor::from_toml_str(text, "reference tractor").unwrap_or_else(|e| panic!("{e}"))
}

/// The hillside example's ground (25° down to x = 22.66 m, then level) on
/// 16,000 points 5 mm apart with a gentle random walk on it (up to ±0.5 mm a
/// step, within ±5 cm; a fixed linear congruential sequence): a long terrain
/// for the roll plane's lookups. Points (x, z), m.
pub fn long_hillside_points() -> Vec<[f64; 2]> {
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut z = 0.0;
    (0..16_000)
        .map(|k| {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            z += ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.001;
            let x = -10.0 + f64::from(k) * 0.005;
            let base = -x.clamp(-10.0, 22.6577) * 25f64.to_radians().tan();
            [x, base + f64::clamp(z, -0.05, 0.05)]
        })
        .collect()
}

/// Assert `|actual − expected| <= tol`, with the reason for the tolerance in the message.
#[track_caller]
pub fn assert_close(actual: f64, expected: f64, tol: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: got {actual:.12}, expected {expected:.12}, |diff| = {:.3e} > tol {tol:.3e}",
        (actual - expected).abs()
    );
}
