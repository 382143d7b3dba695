//! A parsed tractor file edited in place: the number at a key path
//! (`mass.cog_m[2]`, `wheels.rear_tyre.radius_m`, `parts[1].mass_kg`) and a
//! top-level entry put back as another file has it. A study edits the parsed
//! base file this way instead of its TOML tree and parsing again
//! (docs/studies.md, "The command"); a path these do not reach is `None`,
//! and the caller edits the tree.

use crate::file::*;

/// One step of a key path: a table's key or an array's index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step<'a> {
    /// A table's key.
    Key(&'a str),
    /// An array's index, from 0.
    Index(usize),
}

/// The next step as a key.
fn key<'a>(p: &mut dyn Iterator<Item = Step<'a>>) -> Option<&'a str> {
    match p.next()? {
        Step::Key(k) => Some(k),
        Step::Index(_) => None,
    }
}

/// The next step as an index.
fn index(p: &mut dyn Iterator<Item = Step<'_>>) -> Option<usize> {
    match p.next()? {
        Step::Index(i) => Some(i),
        Step::Key(_) => None,
    }
}

/// An element of a fixed-length array.
fn element<'f, const N: usize>(
    a: Option<&'f mut [f64; N]>,
    p: &mut dyn Iterator<Item = Step<'_>>,
) -> Option<&'f mut f64> {
    let i = index(p)?;
    a?.get_mut(i)
}

impl TractorFile {
    /// The number the file holds at `path`, where it is a number of the file
    /// (an `f64` the file gives: an absent optional value is `None`, as are
    /// strings, booleans, tables, arrays and the `[rollplane]` block). Writing
    /// `x` there gives the file that parsing its tree with a float `x` at
    /// `path` gives, since each such number is read as written
    /// (`crates/model/tests/file_entries.rs` checks every one of the examples).
    pub fn number_mut<'a>(&mut self, path: impl IntoIterator<Item = Step<'a>>) -> Option<&mut f64> {
        let mut p = path.into_iter();
        let p: &mut dyn Iterator<Item = Step<'a>> = &mut p;
        let leaf = match key(p)? {
            "mass" => self.mass.number_mut(p),
            "envelope" => self.envelope.number_mut(p),
            "wheels" => self.wheels.as_mut()?.number_mut(p),
            "tracks" => self.tracks.as_mut()?.number_mut(p),
            "front_axle" => self.front_axle.as_mut()?.number_mut(p),
            "parts" => {
                let i = index(p)?;
                self.parts.get_mut(i)?.number_mut(p)
            }
            "load" => {
                let i = index(p)?;
                self.loads.get_mut(i)?.number_mut(p)
            }
            "hitch_load" => {
                let i = index(p)?;
                let h = self.hitch_loads.get_mut(i)?;
                match key(p)? {
                    "point_m" => element(Some(&mut h.point_m), p),
                    "force_n" => Some(&mut h.force_n),
                    _ => None,
                }
            }
            "measured" => self.measured.as_mut()?.number_mut(p),
            "scale_model" => match key(p)? {
                "ratio" => Some(&mut self.scale_model.as_mut()?.ratio),
                _ => None,
            },
            _ => None,
        }?;
        // The path ends at the number.
        p.next().is_none().then_some(leaf)
    }

    /// Put the top-level entry `key` back as `base` has it (`false` where
    /// `key` is not an entry of a tractor file).
    pub fn restore_entry(&mut self, key: &str, base: &TractorFile) -> bool {
        match key {
            "schema" => self.schema.clone_from(&base.schema),
            "name" => self.name.clone_from(&base.name),
            "kind" => self.kind = base.kind,
            "source" => self.source.clone_from(&base.source),
            "mass" => self.mass.clone_from(&base.mass),
            "envelope" => self.envelope.clone_from(&base.envelope),
            "wheels" => self.wheels.clone_from(&base.wheels),
            "tracks" => self.tracks.clone_from(&base.tracks),
            "front_axle" => self.front_axle.clone_from(&base.front_axle),
            "parts" => self.parts.clone_from(&base.parts),
            "measured" => self.measured.clone_from(&base.measured),
            "rollplane" => self.rollplane.clone_from(&base.rollplane),
            "load" => self.loads.clone_from(&base.loads),
            "hitch_load" => self.hitch_loads.clone_from(&base.hitch_loads),
            "scale_model" => self.scale_model.clone_from(&base.scale_model),
            _ => return false,
        }
        true
    }
}

impl MassBlock {
    fn number_mut(&mut self, p: &mut dyn Iterator<Item = Step<'_>>) -> Option<&mut f64> {
        match key(p)? {
            "total_kg" => Some(&mut self.total_kg),
            "cog_m" => element(self.cog_m.as_mut(), p),
            "front_axle_load_kg" => self.front_axle_load_kg.as_mut(),
            "rear_axle_load_kg" => self.rear_axle_load_kg.as_mut(),
            "cog_height_m" => self.cog_height_m.as_mut(),
            "cog_lateral_m" => self.cog_lateral_m.as_mut(),
            "permissible_total_kg" => self.permissible_total_kg.as_mut(),
            "permissible_front_axle_load_kg" => self.permissible_front_axle_load_kg.as_mut(),
            "permissible_rear_axle_load_kg" => self.permissible_rear_axle_load_kg.as_mut(),
            "inertia_kg_m2" => element(self.inertia_kg_m2.as_mut(), p),
            "inertia_products_kg_m2" => element(self.inertia_products_kg_m2.as_mut(), p),
            _ => None,
        }
    }
}

impl EnvelopeBlock {
    fn number_mut(&mut self, p: &mut dyn Iterator<Item = Step<'_>>) -> Option<&mut f64> {
        match key(p)? {
            "length_m" => Some(&mut self.length_m),
            "width_m" => Some(&mut self.width_m),
            "height_m" => Some(&mut self.height_m),
            "rear_overhang_m" => self.rear_overhang_m.as_mut(),
            _ => None,
        }
    }
}

impl WheelsBlock {
    fn number_mut(&mut self, p: &mut dyn Iterator<Item = Step<'_>>) -> Option<&mut f64> {
        match key(p)? {
            "wheelbase_m" => Some(&mut self.wheelbase_m),
            "front_track_m" => Some(&mut self.front_track_m),
            "rear_track_m" => Some(&mut self.rear_track_m),
            "front_tyre" => self.front_tyre.number_mut(p),
            "rear_tyre" => self.rear_tyre.number_mut(p),
            "rear_wheels_mass_kg" => self.rear_wheels_mass_kg.as_mut(),
            "max_steer_angle_deg" => self.max_steer_angle_deg.as_mut(),
            _ => None,
        }
    }
}

impl TyreBlock {
    fn number_mut(&mut self, p: &mut dyn Iterator<Item = Step<'_>>) -> Option<&mut f64> {
        match key(p)? {
            "radius_m" => Some(&mut self.radius_m),
            "width_m" => Some(&mut self.width_m),
            "vertical_stiffness_n_per_m" => self.vertical_stiffness_n_per_m.as_mut(),
            "vertical_damping_n_s_per_m" => self.vertical_damping_n_s_per_m.as_mut(),
            "lateral_stiffness_n_per_m" => self.lateral_stiffness_n_per_m.as_mut(),
            "friction" => self.friction.as_mut(),
            "cornering_stiffness_per_rad" => self.cornering_stiffness_per_rad.as_mut(),
            "rolling_radius_m" => self.rolling_radius_m.as_mut(),
            "load_capacity_kg" => self.load_capacity_kg.as_mut(),
            "load_capacity_speed_km_h" => self.load_capacity_speed_km_h.as_mut(),
            _ => None,
        }
    }
}

impl TracksBlock {
    fn number_mut(&mut self, p: &mut dyn Iterator<Item = Step<'_>>) -> Option<&mut f64> {
        match key(p)? {
            "gauge_m" => Some(&mut self.gauge_m),
            "contact_length_m" => Some(&mut self.contact_length_m),
            "shoe_width_m" => Some(&mut self.shoe_width_m),
            "sprocket_height_m" => Some(&mut self.sprocket_height_m),
            "idler_height_m" => Some(&mut self.idler_height_m),
            "stiffness_n_per_m2" => self.stiffness_n_per_m2.as_mut(),
            "damping_n_s_per_m2" => self.damping_n_s_per_m2.as_mut(),
            "friction" => self.friction.as_mut(),
            _ => None,
        }
    }
}

impl FrontAxleBlock {
    fn number_mut(&mut self, p: &mut dyn Iterator<Item = Step<'_>>) -> Option<&mut f64> {
        match key(p)? {
            "pivot_height_m" => Some(&mut self.pivot_height_m),
            "oscillation_limit_deg" => Some(&mut self.oscillation_limit_deg),
            "mass_kg" => Some(&mut self.mass_kg),
            "cog_m" => element(Some(&mut self.cog_m), p),
            "pivot_x_m" => self.pivot_x_m.as_mut(),
            _ => None,
        }
    }
}

impl PartBlock {
    /// A point part: what a `[[parts]]` entry of `name`, `shape = "point"`,
    /// `centre_m` and `mass_kg` alone reads as (a study's added mass).
    pub fn point(name: String, centre_m: [f64; 3], mass_kg: f64) -> PartBlock {
        PartBlock {
            name,
            shape: PartShape::Point,
            centre_m: Some(centre_m),
            size_m: None,
            radius_m: None,
            length_m: None,
            axis: None,
            mass_kg: Some(mass_kg),
            material: None,
            density_kg_m3: None,
            infill: None,
            ballast: false,
        }
    }

    fn number_mut(&mut self, p: &mut dyn Iterator<Item = Step<'_>>) -> Option<&mut f64> {
        match key(p)? {
            "centre_m" => element(self.centre_m.as_mut(), p),
            "size_m" => element(self.size_m.as_mut(), p),
            "radius_m" => self.radius_m.as_mut(),
            "length_m" => self.length_m.as_mut(),
            "mass_kg" => self.mass_kg.as_mut(),
            "density_kg_m3" => self.density_kg_m3.as_mut(),
            "infill" => self.infill.as_mut(),
            _ => None,
        }
    }
}

impl LoadBlock {
    fn number_mut(&mut self, p: &mut dyn Iterator<Item = Step<'_>>) -> Option<&mut f64> {
        match key(p)? {
            "mass_kg" => Some(&mut self.mass_kg),
            "cog_m" => element(Some(&mut self.cog_m), p),
            "inertia_kg_m2" => element(self.inertia_kg_m2.as_mut(), p),
            "size_m" => element(self.size_m.as_mut(), p),
            "positions" => {
                let name = key(p)?;
                element(self.positions.get_mut(name), p)
            }
            _ => None,
        }
    }
}

impl MeasuredBlock {
    fn number_mut(&mut self, p: &mut dyn Iterator<Item = Step<'_>>) -> Option<&mut f64> {
        match key(p)? {
            "static_sidelong_falling_angle_deg" => self.static_sidelong_falling_angle_deg.as_mut(),
            "static_sidelong_falling_angle_std_deg" => self.static_sidelong_falling_angle_std_deg.as_mut(),
            "upslope_rear_lift_angle_deg" => self.upslope_rear_lift_angle_deg.as_mut(),
            "upslope_front_lift_angle_deg" => self.upslope_front_lift_angle_deg.as_mut(),
            "front_axle_load_fraction" => self.front_axle_load_fraction.as_mut(),
            "front_axle_load_n" => self.front_axle_load_n.as_mut(),
            "rear_axle_load_n" => self.rear_axle_load_n.as_mut(),
            "minimum_turning_radius_m" => self.minimum_turning_radius_m.as_mut(),
            "reference_simulation_falling_angle_deg" => self.reference_simulation_falling_angle_deg.as_mut(),
            "reference_simulation_turning_radius_m" => self.reference_simulation_turning_radius_m.as_mut(),
            _ => None,
        }
    }
}
