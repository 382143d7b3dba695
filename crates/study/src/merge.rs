//! Joining stored chunks into the study's rows in case order: all at once in
//! memory ([`merge_owned_chunks`]), or streamed ([`rows_in_case_order`]) so that
//! a study of any size is written holding only the chunks that overlap the
//! current case.

use std::cmp::Reverse;
use std::collections::{BTreeMap, BTreeSet, BinaryHeap, HashSet};

use crate::design::Study;
use crate::error::{Problem, StudyError};
use crate::run::{Chunk, Row, ShardSpec, CHUNK_CASES};

/// A stored chunk's name: its shard and its number within the shard. The cases
/// it holds follow from these ([`ShardSpec::chunk_cases`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ChunkId {
    /// The shard that computed it.
    pub shard: ShardSpec,
    /// Its number within the shard.
    pub ordinal: u64,
}

impl ChunkId {
    /// The id of a chunk.
    pub fn of(chunk: &Chunk) -> ChunkId {
        ChunkId {
            shard: chunk.shard,
            ordinal: chunk.ordinal,
        }
    }

    /// Its first case index.
    fn first_case(&self) -> u64 {
        self.shard.index + self.ordinal * CHUNK_CASES * self.shard.count
    }
}

/// Join chunks (of one run, of shards, of resumed runs) into the study's rows,
/// in case order. Checks that every chunk comes from this study and that every
/// case is present exactly once; the error says which are missing or repeated.
pub fn merge_chunks<'a>(study: &Study, chunks: impl IntoIterator<Item = &'a Chunk>) -> Result<Vec<Row>, StudyError> {
    merge_owned_chunks(study, chunks.into_iter().cloned())
}

/// [`merge_chunks`] taking the chunks by value: their rows are moved, not
/// copied (a large study's rows are in memory once).
pub fn merge_owned_chunks(study: &Study, chunks: impl IntoIterator<Item = Chunk>) -> Result<Vec<Row>, StudyError> {
    let total = study.case_count();
    let mut rows: Vec<Row> = Vec::new();
    let mut ids = Vec::new();
    for c in chunks {
        check_chunk(study, &c)?;
        ids.push(ChunkId::of(&c));
        rows.extend(c.rows);
    }
    rows.sort_by_key(|r| r.case);
    let mut missing: Vec<(u64, u64)> = Vec::new();
    let mut repeated = Vec::new();
    let mut next = 0u64;
    for r in &rows {
        if r.case >= total {
            return Err(StudyError::invalid(
                "case",
                r.case,
                format!("is beyond the study's {total} cases"),
            ));
        }
        if r.case < next {
            repeated.push(r.case);
            continue;
        }
        if r.case > next {
            missing.push((next, r.case - 1));
        }
        next = r.case + 1;
    }
    if next < total {
        missing.push((next, total - 1));
    }
    coverage(total, &missing, repeated, &ids)?;
    Ok(rows)
}

/// Check, from the chunks' ids alone, that they hold every case of the study
/// exactly once (and no chunk beyond the study): the same errors as
/// [`merge_chunks`], before any chunk is read.
pub fn check_coverage(study: &Study, ids: &[ChunkId]) -> Result<(), StudyError> {
    let total = study.case_count();
    let words = usize::try_from(total.div_ceil(64)).map_err(|_| too_many(total))?;
    let mut seen = Vec::new();
    seen.try_reserve_exact(words).map_err(|_| too_many(total))?;
    seen.resize(words, 0u64);
    let mut repeated = Vec::new();
    for id in ids {
        if id.ordinal >= id.shard.chunk_count(total) {
            return Err(StudyError::invalid(
                format!("chunk {} of shard {}", id.ordinal, id.shard),
                id.ordinal,
                format!(
                    "is beyond the shard's {} chunks of the study's {total} cases",
                    id.shard.chunk_count(total)
                ),
            ));
        }
        for c in id.shard.chunk_cases(total, id.ordinal) {
            let (w, b) = ((c / 64) as usize, c % 64);
            if seen[w] & (1 << b) != 0 {
                repeated.push(c);
            }
            seen[w] |= 1 << b;
        }
    }
    let mut missing: Vec<(u64, u64)> = Vec::new();
    let mut c = 0;
    while c < total {
        let (w, b) = ((c / 64) as usize, c % 64);
        if seen[w] == u64::MAX && b == 0 && c + 64 <= total {
            c += 64;
            continue;
        }
        if seen[w] & (1 << b) == 0 {
            match missing.last_mut() {
                Some(last) if last.1 + 1 == c => last.1 = c,
                _ => missing.push((c, c)),
            }
        }
        c += 1;
    }
    repeated.sort_unstable();
    coverage(total, &missing, repeated, ids)
}

/// Call `visit` with every row of the study in case order. `ids` must cover
/// every case exactly once ([`check_coverage`] says so before anything is
/// read); `load` reads a chunk, and is called once per chunk, in the order of
/// the chunks' first cases, so that only the chunks overlapping the current
/// case are held (one per shard). Each loaded chunk is checked to come from
/// this study and to hold exactly the cases its id names.
pub fn rows_in_case_order(
    study: &Study,
    ids: &[ChunkId],
    mut load: impl FnMut(ChunkId) -> Result<Chunk, StudyError>,
    mut visit: impl FnMut(Row) -> Result<(), StudyError>,
) -> Result<(), StudyError> {
    check_coverage(study, ids)?;
    let total = study.case_count();
    let mut pending: Vec<ChunkId> = ids.to_vec();
    pending.sort_by_key(|id| Reverse(id.first_case()));
    // Loaded chunks, each as its remaining rows; the heap orders them by their next case.
    let mut open: Vec<Option<std::iter::Peekable<std::vec::IntoIter<Row>>>> = Vec::new();
    let mut heap: BinaryHeap<Reverse<(u64, usize)>> = BinaryHeap::new();
    for case in 0..total {
        if pending.last().is_some_and(|id| id.first_case() == case) {
            let id = pending.pop().expect("checked");
            let chunk = load(id)?;
            check_chunk(study, &chunk)?;
            if ChunkId::of(&chunk) != id
                || !chunk
                    .rows
                    .iter()
                    .map(|r| r.case)
                    .eq(id.shard.chunk_cases(total, id.ordinal))
            {
                return Err(StudyError::invalid(
                    format!("chunk {} of shard {}", id.ordinal, id.shard),
                    format!("{} rows", chunk.rows.len()),
                    "does not hold the cases its name says (a damaged or renamed chunk file): run its shard again",
                ));
            }
            let slot = open.iter().position(Option::is_none).unwrap_or_else(|| {
                open.push(None);
                open.len() - 1
            });
            open[slot] = Some(chunk.rows.into_iter().peekable());
            heap.push(Reverse((case, slot)));
        }
        // Coverage was checked, and each chunk holds its own cases: the next row is this case's.
        let next = heap.pop().map(|Reverse(n)| n);
        let Some((rows, row)) = next.filter(|(c, _)| *c == case).and_then(|(_, slot)| {
            let rows = open[slot].as_mut()?;
            rows.next().map(|row| ((slot, rows), row))
        }) else {
            return Err(StudyError::Sink(format!(
                "case {case}: no chunk holds it, though every case is covered"
            )));
        };
        let (slot, rows) = rows;
        match rows.peek().map(|r| r.case) {
            Some(c) => heap.push(Reverse((c, slot))),
            None => open[slot] = None,
        }
        visit(row)?;
    }
    Ok(())
}

/// A chunk of this study (its hash) whose rows have this study's inputs and
/// outputs, so that the tables can index them.
fn check_chunk(study: &Study, c: &Chunk) -> Result<(), StudyError> {
    let name = || format!("chunk {} of shard {}", c.ordinal, c.shard);
    if c.study_hash != study.hash() {
        return Err(StudyError::invalid(
            name(),
            &c.study_hash,
            format!("comes from another study (this study's hash is {})", study.hash()),
        ));
    }
    let (n_in, n_out) = (study.inputs().len(), study.output_names().len());
    if let Some(r) = c
        .rows
        .iter()
        .find(|r| r.inputs.len() != n_in || r.outputs.len() != n_out)
    {
        return Err(StudyError::invalid(
            name(),
            format!(
                "case {}: {} inputs, {} outputs",
                r.case,
                r.inputs.len(),
                r.outputs.len()
            ),
            format!(
                "must have the study's {n_in} inputs and {n_out} outputs (a damaged chunk file): run its shard again"
            ),
        ));
    }
    Ok(())
}

fn too_many(total: u64) -> StudyError {
    StudyError::invalid("cases", total, "are too many to check in this machine's memory")
}

/// The error for cases present more than once or missing, if any; `ids` are
/// the chunks given, whose shards the message names where it can.
fn coverage(total: u64, missing: &[(u64, u64)], mut repeated: Vec<u64>, ids: &[ChunkId]) -> Result<(), StudyError> {
    let shards: BTreeSet<ShardSpec> = ids.iter().map(|id| id.shard).collect();
    if !repeated.is_empty() {
        repeated.dedup();
        let cases = ranges(&repeated.iter().map(|&c| (c, c)).collect::<Vec<_>>());
        let problem = Problem::new(
            "cases",
            &cases,
            "are present more than once: each case must come from exactly one shard",
        );
        let mut seen = HashSet::new();
        let twice: BTreeSet<ShardSpec> = ids.iter().filter(|id| !seen.insert(**id)).map(|id| id.shard).collect();
        let splits: BTreeSet<u64> = shards.iter().map(|s| s.count).collect();
        let message = if !twice.is_empty() {
            format!(
                "the chunks {} are given more than once: cases {cases} are present more than once; give each shard's \
                 chunks once (not also a copy of its directory)",
                describe_shards(&twice)
            )
        } else if splits.len() > 1 {
            format!(
                "cases {cases} are present more than once: they come from chunks {}, whose cases overlap: \
                 merge the chunks of one split (every shard I/N of one N, or one unsharded run)",
                describe_shards(&shards)
            )
        } else {
            problem.to_string()
        };
        return Err(StudyError::Coverage { message, problem });
    }
    if !missing.is_empty() {
        let n: u64 = missing.iter().map(|(a, b)| b - a + 1).sum();
        let problem = Problem::new(
            "cases",
            ranges(missing),
            format!("{n} of {total} cases are missing: run the missing shards or resume"),
        );
        let message = match whole_shards(total, missing, &shards).as_deref() {
            Some([one]) => format!(
                "shard {one} (cases {}) is missing ({n} of {total} cases): run it (`--shard {one}`) and merge it with the others",
                first_cases(missing)
            ),
            Some(several) => format!(
                "shards {} (cases {}) are missing ({n} of {total} cases): run them (`--shard I/{}`) and merge them with the others",
                list(&several.iter().map(ToString::to_string).collect::<Vec<_>>()),
                first_cases(missing),
                several[0].count
            ),
            None => problem.to_string(),
        };
        return Err(StudyError::Coverage { message, problem });
    }
    Ok(())
}

/// The shards, all of one split (`I/N`, N > 1) of those given, whose cases
/// are exactly the `missing` ones, if there are such.
fn whole_shards(total: u64, missing: &[(u64, u64)], given: &BTreeSet<ShardSpec>) -> Option<Vec<ShardSpec>> {
    let counts: BTreeSet<u64> = given.iter().map(|s| s.count).filter(|&n| n > 1).collect();
    counts.into_iter().find_map(|count| {
        let mut per_shard: BTreeMap<u64, u64> = BTreeMap::new();
        for &(a, b) in missing {
            for c in a..=b {
                *per_shard.entry(c % count).or_default() += 1;
            }
        }
        let shards: Vec<ShardSpec> = per_shard.keys().map(|&index| ShardSpec { index, count }).collect();
        per_shard
            .iter()
            .zip(&shards)
            .all(|((_, &n), s)| n == s.case_count(total))
            .then_some(shards)
    })
}

/// The first three of the cases, then `…` if there are more: `2, 5, 8, …`.
fn first_cases(r: &[(u64, u64)]) -> String {
    let cases: Vec<u64> = r.iter().flat_map(|&(a, b)| a..=b).take(4).collect();
    let mut parts: Vec<String> = cases.iter().take(3).map(u64::to_string).collect();
    if cases.len() > 3 {
        parts.push("…".into());
    }
    parts.join(", ")
}

/// The shards, grouped by split, in words: `of shard 0/2 and of the unsharded
/// run`, `of shards 0/3 and 1/3`, `of shards 0/8, 1/8, 2/8, … (5 of 8)`.
pub fn describe_shards(shards: &BTreeSet<ShardSpec>) -> String {
    let mut splits: BTreeMap<u64, Vec<ShardSpec>> = BTreeMap::new();
    for s in shards {
        splits.entry(s.count).or_default().push(*s);
    }
    // The unsharded run last: "of shard 0/2 and of the unsharded run".
    let mut parts: Vec<String> = splits
        .iter()
        .filter(|(&n, _)| n > 1)
        .map(|(&n, s)| {
            let names: Vec<String> = s.iter().map(ToString::to_string).collect();
            match names.len() {
                1 => format!("of shard {}", names[0]),
                k if k <= 4 => format!("of shards {}", list(&names)),
                k => format!("of shards {}, … ({k} of {n})", names[..3].join(", ")),
            }
        })
        .collect();
    if splits.contains_key(&1) {
        parts.push("of the unsharded run".into());
    }
    parts.join(" and ")
}

/// `a`, `a and b`, `a, b and c`.
fn list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

fn ranges(r: &[(u64, u64)]) -> String {
    let mut parts: Vec<String> = r
        .iter()
        .take(10)
        .map(|&(a, b)| if a == b { a.to_string() } else { format!("{a}–{b}") })
        .collect();
    if r.len() > 10 {
        parts.push(format!("… ({} ranges in all)", r.len()));
    }
    parts.join(", ")
}
