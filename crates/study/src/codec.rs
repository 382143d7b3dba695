//! A chunk's bytes: the binary form a chunk store keeps.
//!
//! A study writes every case twice (the chunk, then the tables read from the
//! chunks), so the chunk's form is on every case's path: as JSON it cost more
//! than the validation of the case's tractor. This form is a fixed sequence of
//! little-endian fields, every number the `f64` bit for bit:
//!
//! ```text
//! magic "OVTCHUNK", version u32 = 1
//! study_hash: str; shard index u64, shard count u64, ordinal u64
//! rows u64, then per row:
//!   case u64
//!   inputs u32, each: 0 + f64 | 1 + str | 2 + u8 (false 0, true 1)
//!   outputs u32, each: 0 (missing) | 1 + f64
//!   status u8 (ok 0, invalid 1, failed 2), message: str
//! check u64: FNV-1a (64 bits) of every byte before it
//! str = length u32 + UTF-8 bytes
//! ```
//!
//! A file whose check does not match (a byte changed on the disk), that ends
//! early, has bytes left over, or holds a shard, a tag, a status or text that
//! is none of these is refused. The rows' widths are checked against the
//! study where the chunks are read (`merge`).

use crate::design::InputValue;
use crate::run::{Chunk, Row, ShardSpec, Status};

const MAGIC: &[u8; 8] = b"OVTCHUNK";
const VERSION: u32 = 1;

impl Chunk {
    /// The chunk's bytes (module docs for the layout).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer(Vec::with_capacity(64 + self.rows.len() * 48));
        w.0.extend_from_slice(MAGIC);
        w.u32(VERSION);
        w.str(&self.study_hash);
        w.u64(self.shard.index);
        w.u64(self.shard.count);
        w.u64(self.ordinal);
        w.u64(self.rows.len() as u64);
        for r in &self.rows {
            w.u64(r.case);
            w.u32(r.inputs.len() as u32);
            for v in &r.inputs {
                match v {
                    InputValue::Number(x) => {
                        w.u8(0);
                        w.f64(*x);
                    }
                    InputValue::Text(s) => {
                        w.u8(1);
                        w.str(s);
                    }
                    InputValue::Bool(b) => {
                        w.u8(2);
                        w.u8(u8::from(*b));
                    }
                }
            }
            w.u32(r.outputs.len() as u32);
            for o in &r.outputs {
                match o {
                    None => w.u8(0),
                    Some(x) => {
                        w.u8(1);
                        w.f64(*x);
                    }
                }
            }
            w.u8(match r.status {
                Status::Ok => 0,
                Status::Invalid => 1,
                Status::Failed => 2,
            });
            w.str(&r.message);
        }
        let check = fnv1a(&w.0);
        w.u64(check);
        w.0
    }

    /// A chunk from its bytes ([`Chunk::to_bytes`]); the error says what is wrong.
    pub fn from_bytes(bytes: &[u8]) -> Result<Chunk, String> {
        if bytes.get(..MAGIC.len()) != Some(MAGIC) {
            return Err("no OVTCHUNK header at its start".into());
        }
        let version = Reader { bytes, at: 8 }.u32()?;
        if version != VERSION {
            return Err(format!(
                "chunk format version {version}: this build reads version {VERSION}"
            ));
        }
        let Some(body_len) = bytes.len().checked_sub(8).filter(|&n| n >= 12) else {
            return Err("ends before its check".into());
        };
        let (body, check) = bytes.split_at(body_len);
        if fnv1a(body).to_le_bytes() != check {
            return Err("its check does not match its bytes".into());
        }
        let mut r = Reader { bytes: body, at: 12 };
        let study_hash = r.str()?;
        let shard = ShardSpec {
            index: r.u64()?,
            count: r.u64()?,
        };
        if shard.count == 0 || shard.index >= shard.count {
            return Err(format!("shard {shard}: not a shard (I/N with I < N)"));
        }
        let ordinal = r.u64()?;
        let n = r.u64()?;
        // Every row takes at least 21 bytes: a count beyond that is a damaged file,
        // not a reason to reserve memory.
        if n > (body.len() as u64) / 21 {
            return Err(format!("{n} rows do not fit in {} bytes", body.len()));
        }
        let mut rows = Vec::with_capacity(n as usize);
        for _ in 0..n {
            let case = r.u64()?;
            let n_in = r.u32()? as usize;
            let mut inputs = Vec::with_capacity(n_in.min(r.left() / 2));
            for _ in 0..n_in {
                inputs.push(match r.u8()? {
                    0 => InputValue::Number(r.f64()?),
                    1 => InputValue::Text(r.str()?),
                    2 => match r.u8()? {
                        0 => InputValue::Bool(false),
                        1 => InputValue::Bool(true),
                        b => return Err(format!("case {case}: boolean byte {b}")),
                    },
                    t => return Err(format!("case {case}: input tag {t}")),
                });
            }
            let n_out = r.u32()? as usize;
            let mut outputs = Vec::with_capacity(n_out.min(r.left()));
            for _ in 0..n_out {
                outputs.push(match r.u8()? {
                    0 => None,
                    1 => Some(r.f64()?),
                    t => return Err(format!("case {case}: output tag {t}")),
                });
            }
            let status = match r.u8()? {
                0 => Status::Ok,
                1 => Status::Invalid,
                2 => Status::Failed,
                s => return Err(format!("case {case}: status byte {s}")),
            };
            let message = r.str()?;
            rows.push(Row {
                case,
                inputs,
                outputs,
                status,
                message,
            });
        }
        if r.left() != 0 {
            return Err(format!("{} bytes after the last row", r.left()));
        }
        Ok(Chunk {
            study_hash,
            shard,
            ordinal,
            rows,
        })
    }
}

/// Several chunks in one buffer (a shard's, sent from a cluster worker):
/// each chunk's bytes after their length (u64).
pub fn chunks_to_bytes(chunks: &[Chunk]) -> Vec<u8> {
    let mut out = Vec::new();
    for c in chunks {
        let b = c.to_bytes();
        out.extend_from_slice(&(b.len() as u64).to_le_bytes());
        out.extend_from_slice(&b);
    }
    out
}

/// The chunks of [`chunks_to_bytes`].
pub fn chunks_from_bytes(bytes: &[u8]) -> Result<Vec<Chunk>, String> {
    let mut r = Reader { bytes, at: 0 };
    let mut out = Vec::new();
    while r.left() > 0 {
        let n = r.u64()?;
        let n = usize::try_from(n).map_err(|_| format!("a chunk of {n} bytes"))?;
        out.push(Chunk::from_bytes(r.take(n)?)?);
    }
    Ok(out)
}

/// FNV-1a, 64 bits: a damaged byte anywhere changes it.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    fn str(&mut self, s: &str) {
        self.u32(s.len() as u32);
        self.0.extend_from_slice(s.as_bytes());
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn left(&self) -> usize {
        self.bytes.len() - self.at
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if n > self.left() {
            return Err(format!(
                "ends early: {n} bytes wanted at byte {}, {} left",
                self.at,
                self.left()
            ));
        }
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self) -> Result<u64, String> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(a))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.u32()? as usize;
        let at = self.at;
        let b = self.take(n)?;
        std::str::from_utf8(b)
            .map(str::to_string)
            .map_err(|_| format!("text at byte {at} is not UTF-8"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Chunk {
        let row = |case, inputs, outputs, status, message: &str| Row {
            case,
            inputs,
            outputs,
            status,
            message: message.into(),
        };
        Chunk {
            study_hash: "ab12".repeat(16),
            shard: ShardSpec { index: 2, count: 5 },
            ordinal: 7,
            rows: vec![
                row(
                    2,
                    vec![
                        InputValue::Number(0.95),
                        InputValue::Text("clay, wet".into()),
                        InputValue::Bool(true),
                    ],
                    vec![Some(41.987), None, Some(-0.0)],
                    Status::Ok,
                    "",
                ),
                row(
                    7,
                    vec![
                        InputValue::Number(f64::MIN_POSITIVE / 4.0),
                        InputValue::Text(String::new()),
                        InputValue::Bool(false),
                    ],
                    vec![None, None, None],
                    Status::Invalid,
                    "mass.cog_m = [1.2, 0.9, 0.95]: must lie inside the support — «ü»",
                ),
                row(12, vec![], vec![Some(1e300)], Status::Failed, "the analysis panicked"),
            ],
        }
    }

    #[test]
    fn a_chunk_comes_back_bit_for_bit() {
        let c = sample();
        let back = Chunk::from_bytes(&c.to_bytes()).unwrap();
        assert_eq!(back, c);
        // Signed zero and subnormals: equal as numbers is not enough.
        let bits = |c: &Chunk| -> Vec<u64> {
            c.rows
                .iter()
                .flat_map(|r| {
                    r.inputs
                        .iter()
                        .filter_map(InputValue::as_f64)
                        .chain(r.outputs.iter().flatten().copied())
                })
                .map(f64::to_bits)
                .collect()
        };
        assert_eq!(bits(&back), bits(&c));
        let empty = Chunk { rows: vec![], ..c };
        assert_eq!(Chunk::from_bytes(&empty.to_bytes()).unwrap(), empty);
        let list = vec![sample(), empty.clone(), sample()];
        let bytes = chunks_to_bytes(&list);
        assert_eq!(chunks_from_bytes(&bytes).unwrap(), list);
        assert!(chunks_from_bytes(&bytes[..bytes.len() - 1]).is_err());
        assert_eq!(chunks_from_bytes(&[]).unwrap(), vec![]);
    }

    /// `bytes` with its check made to match again: the structural checks
    /// behind the check, reached.
    fn resealed(mut bytes: Vec<u8>) -> Vec<u8> {
        let n = bytes.len() - 8;
        let check = fnv1a(&bytes[..n]);
        bytes[n..].copy_from_slice(&check.to_le_bytes());
        bytes
    }

    #[test]
    fn a_damaged_chunk_is_refused() {
        let bytes = sample().to_bytes();
        let refused = |b: &[u8], why: &str| {
            let e = Chunk::from_bytes(b).map(|_| ()).expect_err(why);
            assert!(e.contains(why), "{e} (wanted: {why})");
        };
        // Every truncation, every byte changed.
        for n in 0..bytes.len() {
            assert!(Chunk::from_bytes(&bytes[..n]).is_err(), "truncated to {n} bytes");
            let mut b = bytes.clone();
            b[n] ^= 0x10;
            assert!(Chunk::from_bytes(&b).is_err(), "byte {n} changed");
        }
        let mut other = bytes.clone();
        other[0] = b'X';
        refused(&other, "header");
        let mut version = bytes.clone();
        version[8] = 9;
        refused(&version, "version 9");
        refused(&resealed([&bytes[..], &[0; 8][..]].concat()), "after the last row");
        let mut flipped = bytes.clone();
        flipped[40] ^= 1;
        refused(&flipped, "check does not match");
        // Behind a matching check: the shard, the row count, each tag and text.
        let (count_at, rows_at) = (8 + 4 + 68 + 8, 8 + 4 + 68 + 24);
        let text_at = bytes.windows(9).position(|w| w == b"clay, wet").unwrap();
        let (number_tag, bool_byte) = (text_at - 14, text_at + 10);
        let output_tag = bool_byte + 5;
        let status = output_tag + 19;
        let set = |at: usize, v: &[u8]| {
            let mut b = bytes.clone();
            b[at..at + v.len()].copy_from_slice(v);
            resealed(b)
        };
        refused(&set(count_at, &0u64.to_le_bytes()), "not a shard");
        refused(&set(count_at, &2u64.to_le_bytes()), "not a shard");
        refused(&set(rows_at, &u64::MAX.to_le_bytes()), "do not fit");
        refused(&set(number_tag, &[9]), "input tag 9");
        refused(&set(bool_byte, &[7]), "boolean byte 7");
        refused(&set(output_tag, &[3]), "output tag 3");
        refused(&set(status, &[5]), "status byte 5");
        refused(&set(text_at, &[0xff]), "not UTF-8");
        // The offsets are the sample's: unchanged, they read back.
        assert_eq!(Chunk::from_bytes(&set(status, &[0])).unwrap(), sample());
    }
}
