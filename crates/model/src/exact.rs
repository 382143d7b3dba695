//! Fixed-length number arrays in files, read with their length checked.
//!
//! serde reads `[f64; 3]` from a TOML array by taking the first three
//! elements and dropping the rest without a word, so `cog_m = [0.98, 0.0,
//! 0.95, 12345.0]` would be a valid CoG. Every fixed-length array of every
//! file format goes through these functions instead (`#[serde(deserialize_with
//! = "overturn_model::exact::array")]` and its `option`, `rows`,
//! `option_rows` and `map` forms), which refuse any other length, naming the
//! length found and the one expected.

use std::collections::BTreeMap;
use std::fmt;
use std::marker::PhantomData;

use serde::de::{Deserialize, Deserializer, Error, SeqAccess, Visitor};

/// `N` numbers, no more and no fewer.
struct Exact<const N: usize>([f64; N]);

/// Reads `N` numbers; `what` ends the "expected" message.
struct ExactVisitor<const N: usize> {
    what: &'static str,
    length: PhantomData<[f64; N]>,
}

impl<'de, const N: usize> Visitor<'de> for ExactVisitor<N> {
    type Value = Exact<N>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an array of exactly {N} numbers{}", self.what)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Exact<N>, A::Error> {
        let mut out = [0.0; N];
        let mut n = 0;
        // Read to the end, so the count said is the count given.
        while let Some(v) = seq.next_element::<f64>()? {
            if n < N {
                out[n] = v;
            }
            n += 1;
        }
        if n == N {
            Ok(Exact(out))
        } else {
            Err(A::Error::invalid_length(n, &self))
        }
    }
}

impl<'de, const N: usize> Deserialize<'de> for Exact<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_seq(ExactVisitor::<N> {
            what: "",
            length: PhantomData,
        })
    }
}

/// Principal moments of inertia, whose most likely wrong length is six (a
/// full tensor): the message says where the products go.
struct Moments([f64; 3]);

impl<'de> Deserialize<'de> for Moments {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_seq(ExactVisitor::<3> {
            what: " (the principal moments [Ixx, Iyy, Izz]; products of inertia go in `inertia_products_kg_m2`)",
            length: PhantomData,
        })
        .map(|e| Moments(e.0))
    }
}

/// `[f64; N]`.
pub fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    Exact::<N>::deserialize(d).map(|e| e.0)
}

/// `Option<[f64; N]>` (with `#[serde(default)]` for an absent key).
pub fn option<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
    Option::<Exact<N>>::deserialize(d).map(|o| o.map(|e| e.0))
}

/// `Option<[f64; 3]>` of principal moments of inertia.
pub fn moments<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 3]>, D::Error> {
    Option::<Moments>::deserialize(d).map(|o| o.map(|m| m.0))
}

/// `Vec<[f64; N]>`: table rows such as `[time, value]` pairs.
pub fn rows<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Vec<[f64; N]>, D::Error> {
    Vec::<Exact<N>>::deserialize(d).map(|v| v.into_iter().map(|e| e.0).collect())
}

/// `Option<Vec<[f64; N]>>`.
pub fn option_rows<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<Vec<[f64; N]>>, D::Error> {
    Option::<Vec<Exact<N>>>::deserialize(d).map(|o| o.map(|v| v.into_iter().map(|e| e.0).collect()))
}

/// `BTreeMap<String, [f64; N]>`: named points.
pub fn map<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<BTreeMap<String, [f64; N]>, D::Error> {
    BTreeMap::<String, Exact<N>>::deserialize(d).map(|m| m.into_iter().map(|(k, e)| (k, e.0)).collect())
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Sample {
        #[serde(deserialize_with = "super::array")]
        point: [f64; 3],
        #[serde(default, deserialize_with = "super::option")]
        pair: Option<[f64; 2]>,
        #[serde(default, deserialize_with = "super::rows")]
        rows: Vec<[f64; 2]>,
        #[serde(default, deserialize_with = "super::map")]
        named: std::collections::BTreeMap<String, [f64; 3]>,
        #[serde(default, deserialize_with = "super::moments")]
        inertia: Option<[f64; 3]>,
    }

    fn parse(text: &str) -> Result<Sample, String> {
        toml::from_str(text).map_err(|e| e.message().to_string())
    }

    #[test]
    fn exact_lengths_are_read() {
        let s =
            parse("point = [1, 2.5, 3]\npair = [4, 5]\nrows = [[0, 1], [2, 3]]\nnamed = { a = [1, 2, 3] }").unwrap();
        assert_eq!(s.point, [1.0, 2.5, 3.0]);
        assert_eq!(s.pair, Some([4.0, 5.0]));
        assert_eq!(s.rows, vec![[0.0, 1.0], [2.0, 3.0]]);
        assert_eq!(s.named["a"], [1.0, 2.0, 3.0]);
        assert!(parse("point = [1, 2, 3]").unwrap().pair.is_none());
        let s = parse("point = [1, 2, 3]\ninertia = [2400, 6900, 6300]").unwrap();
        assert_eq!(s.inertia, Some([2400.0, 6900.0, 6300.0]));
    }

    #[test]
    fn other_lengths_are_refused_with_both_counts() {
        for (text, found, expected) in [
            ("point = [0.98, 0.0, 0.95, 12345.0]", "4", "3"),
            ("point = [1, 2]", "2", "3"),
            ("point = [1, 2, 3]\npair = [1, 2, 99]", "3", "2"),
            ("point = [1, 2, 3]\nrows = [[0, 1], [2, 3, 4]]", "3", "2"),
            ("point = [1, 2, 3]\nnamed = { a = [1, 2, 3, 4, 5, 6] }", "6", "3"),
        ] {
            let e = parse(text).unwrap_err();
            assert!(
                e.contains(&format!("invalid length {found}")) && e.contains(&format!("exactly {expected} numbers")),
                "{text}: {e}"
            );
        }
        let e = parse("point = [1, 2, 3]\ninertia = [2400, 6900, 6300, 1500, 900, 0]").unwrap_err();
        assert!(
            e.contains("invalid length 6") && e.contains("inertia_products_kg_m2"),
            "{e}"
        );
        let e = parse("point = [0.98, 0.0, 0.95, \"junk\"]").unwrap_err();
        assert!(e.contains("junk"), "{e}");
    }
}
