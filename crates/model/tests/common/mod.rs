//! What the model's integration tests share.

/// The example tractor files, reference 4WD first.
pub const TRACTORS: [&str; 8] = [
    include_str!("../../../../examples/reference_4wd.toml"),
    include_str!("../../../../examples/tracked_miniature_1to11.toml"),
    include_str!("../../../../examples/fiat_666dt.toml"),
    include_str!("../../../../examples/daeho_rt135_1to20.toml"),
    include_str!("../../../../examples/reference_4wd_rops.toml"),
    include_str!("../../../../examples/rigid_box.toml"),
    include_str!("../../../../examples/narrow_track_4wd.toml"),
    include_str!("../../../../examples/daeho_rt135.toml"),
];
