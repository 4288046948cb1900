//! Checkpoints: the full state of a run, bit for bit, so that `repose run --resume DIR`
//! continues it exactly. A checkpoint is text metadata (`key value` lines) followed by
//! named arrays of little-endian f64 (`name length` and the raw bytes).

use std::io::{self, Write};
use std::path::Path;

const MAGIC: &str = "REPOSE CHECKPOINT 1";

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
        writeln!(w, "{MAGIC}")?;
        for (k, v) in &self.meta {
            writeln!(w, "{k} {v}")?;
        }
        writeln!(w, "arrays {}", self.arrays.len())?;
        for (name, values) in &self.arrays {
            writeln!(w, "{name} {}", values.len())?;
            let mut bytes = Vec::with_capacity(8 * values.len());
            for v in values {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
            w.write_all(&bytes)?;
        }
        Ok(())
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
        if line(&mut pos, "the header")? != MAGIC {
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
    text.bytes().fold(0xcbf29ce484222325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    })
}
