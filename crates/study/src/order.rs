//! Exact order statistics of a stream that can be read more than once, in
//! bounded memory: the quantiles of a study of any size without holding its
//! values.
//!
//! Each value is mapped to a 64-bit key that sorts as `f64::total_cmp` does.
//! A pass either counts the values of each target's key window in
//! [`BINS`] bins, which narrows the window to one bin (about 12 bits of key a
//! pass), or, once a window holds at most [`COLLECT`] values, keeps them and
//! sorts them. So a million values need two passes, and no study more than
//! six; the memory is at most `BINS` counts or `COLLECT` values per target.

/// Bins of a counting pass, per window.
pub const BINS: usize = 4096;
/// A window with at most this many values is collected and sorted.
pub const COLLECT: u64 = 1 << 16;

/// `x`'s place in `f64::total_cmp`'s order, as an unsigned key.
fn key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

fn from_key(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

/// The keys `lo..=hi`, with `below` values before them in the order.
#[derive(Debug, Clone)]
struct Window {
    lo: u64,
    hi: u64,
    below: u64,
    count: u64,
    tally: Tally,
}

#[derive(Debug, Clone)]
enum Tally {
    Count(Vec<u64>),
    Keep(Vec<u64>),
}

impl Window {
    fn width(&self) -> u128 {
        u128::from(self.hi - self.lo) + 1
    }

    fn bin(&self, k: u64) -> usize {
        (u128::from(k - self.lo) * BINS as u128 / self.width()) as usize
    }

    /// The first key of bin `b` (the bin of key `lo + d` is ⌊d·BINS/width⌋).
    fn bin_start(&self, b: usize) -> u64 {
        let w = self.width();
        self.lo + ((b as u128 * w).div_ceil(BINS as u128)) as u64
    }

    fn start_pass(&mut self) {
        self.tally = if self.count <= COLLECT {
            Tally::Keep(Vec::with_capacity(self.count as usize))
        } else {
            Tally::Count(vec![0; BINS])
        };
    }
}

/// The values at given ranks (0-based, in `f64::total_cmp`'s order) of a
/// multiset of `n` values read in passes: [`push`](Self::push) every value,
/// then [`end_pass`](Self::end_pass), until [`done`](Self::done).
#[derive(Debug, Clone)]
pub struct RankSelect {
    /// Sorted, distinct ranks, each with its value once found.
    ranks: Vec<(u64, Option<f64>)>,
    /// Disjoint windows in key order.
    windows: Vec<Window>,
}

impl RankSelect {
    /// The selection of `ranks` (each below `n`) among `n` values whose
    /// smallest and largest are `min` and `max`.
    pub fn new(n: u64, min: f64, max: f64, ranks: &[u64]) -> RankSelect {
        let mut r: Vec<u64> = ranks.iter().copied().filter(|&r| r < n).collect();
        r.sort_unstable();
        r.dedup();
        let mut s = RankSelect {
            ranks: r.into_iter().map(|r| (r, None)).collect(),
            windows: Vec::new(),
        };
        if !s.ranks.is_empty() {
            let mut w = Window {
                lo: key(min),
                hi: key(max),
                below: 0,
                count: n,
                tally: Tally::Keep(Vec::new()),
            };
            if w.lo == w.hi {
                s.ranks.iter_mut().for_each(|r| r.1 = Some(min));
            } else {
                w.start_pass();
                s.windows.push(w);
            }
        }
        s
    }

    /// Every rank's value is known.
    pub fn done(&self) -> bool {
        self.windows.is_empty()
    }

    /// One value of the current pass (every value, in any order).
    pub fn push(&mut self, x: f64) {
        let k = key(x);
        let i = self.windows.partition_point(|w| w.hi < k);
        if let Some(w) = self.windows.get_mut(i).filter(|w| w.lo <= k) {
            let b = w.bin(k);
            match &mut w.tally {
                Tally::Count(c) => c[b] += 1,
                Tally::Keep(v) => v.push(k),
            }
        }
    }

    /// The pass is over: narrow each window to the bin of its ranks, or read
    /// the ranks off its sorted values.
    pub fn end_pass(&mut self) {
        let mut next: Vec<Window> = Vec::new();
        for w in std::mem::take(&mut self.windows) {
            let in_w = |r: u64| r >= w.below && r < w.below + w.count;
            match &w.tally {
                Tally::Keep(v) => {
                    let mut v = v.clone();
                    v.sort_unstable();
                    for r in self.ranks.iter_mut().filter(|r| in_w(r.0)) {
                        r.1 = Some(from_key(v[(r.0 - w.below) as usize]));
                    }
                }
                Tally::Count(c) => {
                    let mut before = w.below;
                    for (b, &count) in c.iter().enumerate() {
                        let inside = |r: u64| r >= before && r < before + count;
                        if self.ranks.iter().any(|r| r.1.is_none() && inside(r.0)) {
                            let lo = w.bin_start(b);
                            let hi = if b + 1 == BINS { w.hi } else { w.bin_start(b + 1) - 1 };
                            if lo == hi {
                                for r in self.ranks.iter_mut().filter(|r| inside(r.0)) {
                                    r.1 = Some(from_key(lo));
                                }
                            } else {
                                let mut n = Window {
                                    lo,
                                    hi,
                                    below: before,
                                    count,
                                    tally: Tally::Keep(Vec::new()),
                                };
                                n.start_pass();
                                next.push(n);
                            }
                        }
                        before += count;
                    }
                }
            }
        }
        self.windows = next;
    }

    /// The value at `rank`, once [`done`](Self::done); NaN for a rank that was
    /// not asked for or is not below `n`.
    pub fn value(&self, rank: u64) -> f64 {
        match self.ranks.binary_search_by_key(&rank, |r| r.0) {
            Ok(i) => self.ranks[i].1.unwrap_or(f64::NAN),
            Err(_) => f64::NAN,
        }
    }
}

/// The order statistics that the type-7 quantile at `p` of `n` values
/// interpolates between, and the weight of the upper one (see
/// [`crate::quantile_sorted`]).
pub fn quantile_ranks(n: u64, p: f64) -> (u64, u64, f64) {
    let h = (n.saturating_sub(1)) as f64 * p;
    let lo = (h.floor() as u64).min(n.saturating_sub(1));
    let hi = (lo + 1).min(n.saturating_sub(1));
    (lo, hi, h - lo as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::{RngCore, SeedableRng};

    fn select_all(values: &[f64], ranks: &[u64]) -> (Vec<f64>, usize) {
        let n = values.len() as u64;
        let min = values.iter().copied().min_by(f64::total_cmp).unwrap();
        let max = values.iter().copied().max_by(f64::total_cmp).unwrap();
        let mut s = RankSelect::new(n, min, max, ranks);
        let mut passes = 0;
        while !s.done() {
            values.iter().for_each(|&x| s.push(x));
            s.end_pass();
            passes += 1;
            assert!(passes <= 7, "a selection ends within ⌈64/12⌉ + 1 passes");
        }
        (ranks.iter().map(|&r| s.value(r)).collect(), passes)
    }

    fn check(values: &[f64]) -> usize {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = values.len() as u64;
        let ranks: Vec<u64> = [0, 1, n / 100, n / 4, n / 2, n - n / 4 - 1, n.wrapping_sub(2), n - 1]
            .into_iter()
            .filter(|&r| r < n)
            .collect();
        let (got, passes) = select_all(values, &ranks);
        for (r, g) in ranks.iter().zip(got) {
            // Exact: the same bits as the sorted copy (−0.0 before +0.0).
            assert_eq!(g.to_bits(), sorted[*r as usize].to_bits(), "rank {r} of {n}");
        }
        passes
    }

    #[test]
    fn ranks_equal_the_sorted_copy_bit_for_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        // A smooth distribution, large enough for a counting pass.
        let smooth: Vec<f64> = (0..300_000).map(|_| 40.0 + u()).collect();
        assert_eq!(check(&smooth), 2, "a counting pass, then one that keeps the bin");
        // Few distinct values, each many times: windows that shrink to one key.
        let ties: Vec<f64> = (0..200_000).map(|i| f64::from(i % 3) - 1.0).collect();
        check(&ties);
        // Signed zeros, subnormals, infinities and values over many decades.
        let mut wide: Vec<f64> = (0..100_000)
            .map(|i| match i % 7 {
                0 => -0.0,
                1 => 0.0,
                2 => f64::MIN_POSITIVE / 8.0,
                3 => (u() * 600.0 - 300.0).exp2(),
                4 => -(u() * 40.0).exp2(),
                5 => f64::INFINITY,
                _ => 1.0e300 * u(),
            })
            .collect();
        wide.push(f64::NEG_INFINITY);
        check(&wide);
        // One value, and two.
        check(&[2.5]);
        check(&[3.0, -1.0]);
        // All equal: no pass at all.
        assert_eq!(check(&vec![7.0; 100_000]), 0);
    }

    #[test]
    fn quantile_ranks_are_type_7() {
        assert_eq!(quantile_ranks(4, 0.5), (1, 2, 0.5));
        assert_eq!(quantile_ranks(4, 1.0), (3, 3, 0.0));
        assert_eq!(quantile_ranks(1, 0.3), (0, 0, 0.0));
    }
}
