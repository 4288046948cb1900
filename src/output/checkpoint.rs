//! Checkpoints: the full state of a run, bit for bit, so that `repose run --resume DIR`
//! continues it exactly. A checkpoint is text metadata (`key value` lines) followed by
//! named arrays of little-endian f64 (`name length` and the raw bytes), and a last line
//! `checksum H`, H the FNV-1a hash (16 hex digits) of every byte before it: a checkpoint cut
//! short or changed by even one byte is refused, never resumed from. (Version 1 files,
//! without the checksum, are still read.)

use std::io::{self, Write};
use std::path::Path;

const MAGIC: &str = "REPOSE CHECKPOINT 2";
const MAGIC_1: &str = "REPOSE CHECKPOINT 1";
/// `checksum ` + 16 hex digits + newline.
const CHECKSUM_LINE: usize = 9 + 16 + 1;

/// The content of a checkpoint file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Checkpoint {
    /// `key value` pairs, in order (a key may repeat).
    pub meta: Vec<(String, String)>,
    pub arrays: Vec<(String, Vec<f64>)>,
}

impl Checkpoint {
    /// The first value of `key`.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.meta
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Every value of `key`.
    pub fn all(&self, key: &str) -> Vec<&str> {
        self.meta
            .iter()
            .filter(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
            .collect()
    }

    /// The array `name`.
    pub fn array(&self, name: &str) -> Result<&[f64], String> {
        self.arrays
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
            .ok_or_else(|| format!("the checkpoint has no array `{name}`"))
    }

    /// Writes the checkpoint.
    pub fn write(&self, w: &mut dyn Write) -> io::Result<()> {
        let mut b: Vec<u8> = Vec::new();
        writeln!(b, "{MAGIC}")?;
        for (k, v) in &self.meta {
            writeln!(b, "{k} {v}")?;
        }
        writeln!(b, "arrays {}", self.arrays.len())?;
        for (name, values) in &self.arrays {
            writeln!(b, "{name} {}", values.len())?;
            b.reserve(8 * values.len());
            for v in values {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        let sum = fnv(&b);
        writeln!(b, "checksum {sum:016x}")?;
        w.write_all(&b)
    }

    /// Reads a checkpoint file; errors name the file and what is wrong.
    pub fn load(path: &Path) -> Result<Checkpoint, String> {
        let file = path.display();
        let bytes =
            std::fs::read(path).map_err(|e| format!("{file}: cannot read the checkpoint: {e}"))?;
        Self::parse(&bytes).map_err(|e| format!("{file}: {e}"))
    }

    /// Parses checkpoint bytes.
    pub fn parse(bytes: &[u8]) -> Result<Checkpoint, String> {
        let bytes = if bytes.starts_with(MAGIC.as_bytes()) {
            let body = bytes
                .len()
                .checked_sub(CHECKSUM_LINE)
                .map(|n| bytes.split_at(n))
                .filter(|(_, tail)| tail.starts_with(b"checksum ") && tail.ends_with(b"\n"))
                .ok_or("truncated: expected the checksum line at the end")?;
            let (body, tail) = body;
            let written = std::str::from_utf8(&tail[9..25])
                .ok()
                .and_then(|h| u64::from_str_radix(h, 16).ok())
                .ok_or("expected a checksum of 16 hex digits")?;
            if fnv(body) != written {
                return Err(
                    "damaged: its checksum does not match its content (a file cut \
                            short or changed); rerun the run from its scene"
                        .into(),
                );
            }
            body
        } else {
            bytes
        };
        let mut pos = 0;
        let line = |pos: &mut usize, what: &str| -> Result<String, String> {
            let rest = &bytes[(*pos).min(bytes.len())..];
            let end = rest
                .iter()
                .position(|&b| b == b'\n')
                .ok_or_else(|| format!("truncated: expected {what}"))?;
            *pos += end + 1;
            String::from_utf8(rest[..end].to_vec()).map_err(|_| format!("expected {what}"))
        };
        let header = line(&mut pos, "the header")?;
        if header != MAGIC && header != MAGIC_1 {
            return Err(format!("not a checkpoint (expected `{MAGIC}`)"));
        }
        let mut c = Checkpoint::default();
        let n = loop {
            let l = line(&mut pos, "metadata")?;
            let (k, v) = l.split_once(' ').unwrap_or((&l, ""));
            if k == "arrays" {
                break v
                    .parse::<usize>()
                    .map_err(|_| format!("expected a number of arrays, found `{v}`"))?;
            }
            c.meta.push((k.to_string(), v.to_string()));
        };
        for _ in 0..n {
            let l = line(&mut pos, "an array header")?;
            let (name, len) = l
                .split_once(' ')
                .and_then(|(n, l)| Some((n.to_string(), l.parse::<usize>().ok()?)))
                .ok_or_else(|| format!("expected `name length`, found `{l}`"))?;
            let size = len
                .checked_mul(8)
                .filter(|s| pos + s <= bytes.len())
                .ok_or_else(|| format!("truncated in array `{name}` ({len} values)"))?;
            let values = bytes[pos..pos + size]
                .chunks_exact(8)
                .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
                .collect();
            pos += size;
            c.arrays.push((name, values));
        }
        if pos != bytes.len() {
            return Err("unexpected bytes after the last array".into());
        }
        Ok(c)
    }
}

/// FNV-1a of some text (to tell whether a scene file changed since its checkpoint).
pub fn fingerprint(text: &str) -> u64 {
    fnv(text.as_bytes())
}

/// FNV-1a, 64 bits: any single changed byte changes it (each step is a bijection).
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    })
}
