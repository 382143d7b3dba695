//! Froude similarity of a 1:n scale model (docs/methods.md §7): at equal
//! gravity and equal materials, a model whose lengths are 1/n of the full
//! size moves through the full-size motion in dimensionless form when its
//! times are 1/√n, its masses and forces 1/n³ and its energies 1/n⁴. A
//! scenario given at full size (a 3 m bank, the OECD side energy) becomes the
//! model's by these factors.

/// The factors between full size and a 1:n model, both ways.
///
/// ```
/// use overturn_model::Froude;
/// let f = Froude::new(4.0);
/// assert_eq!(f.length(3.0), 0.75);
/// assert_eq!(f.time(2.0), 1.0);
/// assert_eq!(f.full_size_energy(1.0), 256.0);
/// assert_eq!(f.full_size_mass(1.0), 64.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Froude {
    n: f64,
}

impl Froude {
    /// The scale 1:`n`.
    pub fn new(n: f64) -> Froude {
        Froude { n }
    }

    /// A full-size length, m, at the model's scale: 1/n.
    pub fn length(&self, x: f64) -> f64 {
        x / self.n
    }

    /// A full-size time, s: 1/√n.
    pub fn time(&self, x: f64) -> f64 {
        x / self.n.sqrt()
    }

    /// A full-size speed, m/s: 1/√n.
    pub fn speed(&self, x: f64) -> f64 {
        x / self.n.sqrt()
    }

    /// A full-size angular rate, rad/s: √n.
    pub fn rate(&self, x: f64) -> f64 {
        x * self.n.sqrt()
    }

    /// The model's length, m, at full size: n.
    pub fn full_size_length(&self, x: f64) -> f64 {
        x * self.n
    }

    /// The model's mass, kg, at full size: n³.
    pub fn full_size_mass(&self, x: f64) -> f64 {
        x * self.n.powi(3)
    }

    /// The model's speed at full size: √n.
    pub fn full_size_speed(&self, x: f64) -> f64 {
        x * self.n.sqrt()
    }

    /// The model's angular rate at full size: 1/√n.
    pub fn full_size_rate(&self, x: f64) -> f64 {
        x / self.n.sqrt()
    }

    /// The model's energy, J, at full size: n⁴.
    pub fn full_size_energy(&self, x: f64) -> f64 {
        x * self.n.powi(4)
    }
}
