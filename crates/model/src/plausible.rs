//! The physical ranges a tractor file must lie in, defined once.
//!
//! `overturn` is built for tractors from 1:50 scale models to the heaviest
//! forestry machines. Values outside these ranges are not tractors: they are
//! typing errors (a mass in tonnes, a length in millimetres) or probes, and a
//! simulation of them would run for hours or diverge, so validation refuses
//! them with the range and its reason. `docs/files.md` lists them.

/// A closed range with its unit and the reason for its ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Smallest accepted value.
    pub lo: f64,
    /// Largest accepted value.
    pub hi: f64,
    /// Unit of `lo` and `hi` ("kg", "m", "" for a ratio).
    pub unit: &'static str,
    /// Why the ends are where they are.
    pub why: &'static str,
}

impl Range {
    /// Whether `v` lies inside (a NaN does not).
    pub fn contains(&self, v: f64) -> bool {
        (self.lo..=self.hi).contains(&v)
    }

    /// The range of a quantity that is this range's share of `base` (in `unit`).
    pub fn of(&self, base: f64, unit: &'static str) -> Range {
        Range {
            lo: self.lo * base,
            hi: self.hi * base,
            unit,
            why: self.why,
        }
    }

    /// The constraint as a message says it.
    pub fn constraint(&self) -> String {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!("must lie between {} and {}{unit} ({})", self.lo, self.hi, self.why)
    }
}

/// `mass.total_kg`.
pub const MASS: Range = Range {
    lo: 0.005,
    hi: 60_000.0,
    unit: "kg",
    why: "a 1:50 model of a 1 t tractor weighs 8 g; no tractor or forestry machine with its ballast reaches 60 t",
};

/// `envelope.length_m`, `width_m`, `height_m`.
pub const ENVELOPE: Range = Range {
    lo: 0.01,
    hi: 25.0,
    unit: "m",
    why: "from a 1:50 model of a compact tractor to the longest articulated machines",
};

/// The mass over the envelope's box volume.
pub const MEAN_DENSITY: Range = Range {
    lo: 1.0,
    hi: 11_340.0,
    unit: "kg/m³",
    why: "the mass over the envelope's volume lies between the density of air and that of lead",
};

/// Each running-gear length (tyre radius and width, track, wheelbase, gauge,
/// shoe width, contact length, sprocket and idler heights) as a share of the
/// envelope's largest dimension.
pub const GEAR_SHARE_OF_SIZE: Range = Range {
    lo: 0.005,
    hi: 1.0,
    unit: "of the envelope's largest dimension",
    why: "the narrowest tyre of a 1:50 model is 5 % of its length, ten times the lower end; smaller parts make contacts stiffer than any step resolves",
};

/// Each radius of gyration `sqrt(I/m)` of a given inertia as a share of the
/// envelope's diagonal across that axis (`sqrt(W² + H²)` about x,
/// `sqrt(L² + H²)` about y, `sqrt(L² + W²)` about z). The upper end is a
/// bound of geometry: no mass inside the box lies farther than the diagonal
/// from an axis through a CoG inside it. The lower end: a uniform box has
/// 0.29, the example tractors 0.19 to 0.25, generated light models 0.04; a
/// tenth of a tractor's is a point mass.
pub const GYRATION_SHARE_OF_DIAGONAL: Range = Range {
    lo: 0.02,
    hi: 1.0,
    unit: "of the envelope's diagonal across the axis",
    why: "a radius of gyration beyond the diagonal needs mass outside the envelope; one below 2 % is a point mass",
};

/// Gravity, m/s², wherever an analysis takes it as an option.
pub const GRAVITY: Range = Range {
    lo: 0.1,
    hi: 30.0,
    unit: "m/s²",
    why: "from a small moon to three times the Earth's",
};

/// `front_axle.mass_kg` as a share of `mass.total_kg`.
pub const FRONT_AXLE_SHARE: Range = Range {
    lo: 0.005,
    hi: 0.5,
    unit: "of mass.total_kg",
    why: "a front axle assembly weighs 3 to 15 % of a tractor; a lighter one has a roll frequency no step resolves",
};

/// A given contact stiffness's static deflection on level ground, under the
/// heavier wheel's (or track's) share of the weight, as a share of what the
/// contact can deflect: a tyre's section height (0.85 × its width, at most half
/// its radius, as the roll plane's default rim: docs/methods.md §10), a track's
/// lower axle height. A lateral stiffness is read at a side force equal to the
/// load (a friction of 1). Beyond it the rim or the track frame would be on the
/// ground: a stiffness in N/mm or kN/m typed as N/m, and a deflected geometry
/// (docs/methods.md §4, §8) metres below the ground.
pub const STATIC_DEFLECTION_SHARE: Range = Range {
    lo: 0.0,
    hi: 1.0,
    unit: "of the section height (a track: of its lower axle height)",
    why: "a tyre deflects by 10 to 20 % of its section height under its static load; beyond all of it the rim, or a track's frame, is on the ground",
};

/// Every length and coordinate of a weighing file (support spacing, tracks,
/// wheel radii, support and lifting points, horizontal distances), m, in
/// magnitude: inside the envelope of the longest machine (`ENVELOPE`, read
/// here so that the two cannot part).
pub const WEIGHING_LENGTH: Range = Range {
    lo: 0.0,
    hi: ENVELOPE.hi,
    unit: ENVELOPE.unit,
    why: "every length of a weighing lies within the tractor's envelope, no longer than the longest machine's: a length in millimetres gives a CoG metres away",
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constraint_names_the_ends_the_unit_and_the_reason() {
        let c = MASS.constraint();
        assert!(c.starts_with("must lie between 0.005 and 60000 kg ("), "{c}");
        assert!(MASS.contains(4700.0) && !MASS.contains(f64::NAN) && !MASS.contains(1e15));
    }

    /// The weighing's lengths end where the envelope does: the number is
    /// `ENVELOPE`'s alone (the reason repeated its 25 m).
    #[test]
    fn weighing_lengths_end_at_the_longest_envelope() {
        assert_eq!((WEIGHING_LENGTH.hi, WEIGHING_LENGTH.unit), (ENVELOPE.hi, ENVELOPE.unit));
        let c = WEIGHING_LENGTH.constraint();
        assert_eq!(c.matches(&format!("{}", ENVELOPE.hi)).count(), 1, "{c}");
    }
}
