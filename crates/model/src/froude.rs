//! Froude similarity of a 1:n scale model (docs/methods.md §7): at equal
//! gravity and equal materials, a model whose lengths are 1/n of the full
//! size moves through the full-size motion in dimensionless form when its
//! times are 1/√n, its masses and forces 1/n³ and its energies 1/n⁴. A
//! scenario given at full size (a 3 m bank, the OECD side energy) becomes the
//! model's by these factors.

/// The factors from full size to a 1:n model.
///
/// ```
/// use overturn_model::Froude;
/// let f = Froude::new(4.0);
/// assert_eq!(f.length(3.0), 0.75);
/// assert_eq!(f.time(2.0), 1.0);
/// assert_eq!(f.energy(256.0), 1.0);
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

    /// The denominator n.
    pub fn n(&self) -> f64 {
        self.n
    }

    /// A full-size length, m, at the model's scale.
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

    /// A full-size mass, kg, or force, N: 1/n³.
    pub fn force(&self, x: f64) -> f64 {
        x / self.n.powi(3)
    }

    /// A full-size energy, J: 1/n⁴.
    pub fn energy(&self, x: f64) -> f64 {
        x / self.n.powi(4)
    }

    /// The model's energy, J, at full size: n⁴.
    pub fn full_size_energy(&self, x: f64) -> f64 {
        x * self.n.powi(4)
    }
}
