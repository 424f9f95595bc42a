//! The checkpoint file's envelope: magic, format version, the writing crate's version, an
//! opaque payload and a CRC-32 over all of it. Written atomically (write, fsync, rename), so
//! the previous checkpoint stays intact until the new one is complete. Only the format version
//! decides whether a checkpoint can be read: a patch release resumes what its predecessor
//! wrote; the writing version is recorded for the record.

use super::atomic;
use crate::error::FormatError;
use std::path::Path;

/// First bytes of a checkpoint.
pub const MAGIC: &[u8; 8] = b"GRANCKPT";
/// Layout version of the envelope and payload (1: granclust 0.1.0, whose run loop stored fixed
/// counters; 2: one saved state per observer). Bumped only when the layout changes.
pub const FORMAT_VERSION: u32 = 2;

/// Writes `payload` as a checkpoint at `path`.
pub fn write(path: &Path, payload: &[u8]) -> Result<(), FormatError> {
    let version = env!("CARGO_PKG_VERSION").as_bytes();
    let mut buf = Vec::with_capacity(payload.len() + 64);
    buf.extend_from_slice(MAGIC);
    buf.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    buf.extend_from_slice(&(version.len() as u32).to_le_bytes());
    buf.extend_from_slice(version);
    buf.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    buf.extend_from_slice(payload);
    let crc = crc32fast::hash(&buf);
    buf.extend_from_slice(&crc.to_le_bytes());
    atomic::write(path, &buf)
}

/// Reads a checkpoint's payload, refusing a damaged file or another format version.
pub fn read(path: &Path) -> Result<Vec<u8>, FormatError> {
    let bad = |what: String| FormatError::Corrupt { path: path.to_path_buf(), what };
    let data = std::fs::read(path).map_err(|source| FormatError::Io { path: path.to_path_buf(), error: source })?;
    if data.len() < MAGIC.len() || &data[..MAGIC.len()] != MAGIC {
        return Err(bad("not a granclust checkpoint (no GRANCKPT header)".into()));
    }
    if data.len() < 8 + 4 + 4 + 8 + 4 {
        return Err(bad(format!("truncated checkpoint ({} bytes)", data.len())));
    }
    let (body, tail) = data.split_at(data.len() - 4);
    let stored = u32::from_le_bytes(tail.try_into().expect("4 bytes"));
    if crc32fast::hash(body) != stored {
        return Err(bad(
            "damaged checkpoint (CRC-32 mismatch: truncated or corrupted); it cannot be resumed: start the run afresh with --force (without --resume)"
                .into(),
        ));
    }
    let format = u32::from_le_bytes(body[8..12].try_into().expect("4 bytes"));
    if format != FORMAT_VERSION {
        return Err(bad(format!(
            "checkpoint format version {format}; this granclust reads version {FORMAT_VERSION}: resume it with the \
             granclust that wrote it, or start the run afresh with --force"
        )));
    }
    let vlen = u32::from_le_bytes(body[12..16].try_into().expect("4 bytes")) as usize;
    let rest = &body[16..];
    if rest.len() < vlen + 8 {
        return Err(bad("damaged checkpoint (header lengths disagree)".into()));
    }
    let plen = u64::from_le_bytes(rest[vlen..vlen + 8].try_into().expect("8 bytes")) as usize;
    let payload = &rest[vlen + 8..];
    if payload.len() != plen {
        return Err(bad("damaged checkpoint (payload length disagrees)".into()));
    }
    Ok(payload.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_truncated_corrupted_foreign_and_other_versions() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let p = dir.join("c.bin");
        write(&p, b"payload bytes").unwrap();
        assert_eq!(read(&p).unwrap(), b"payload bytes");
        let good = std::fs::read(&p).unwrap();
        // Truncated anywhere.
        for cut in [3, 20, good.len() - 1] {
            std::fs::write(&p, &good[..cut]).unwrap();
            let e = read(&p).unwrap_err().to_string();
            assert!(e.contains("truncated") || e.contains("damaged") || e.contains("not a granclust"), "{cut}: {e}");
        }
        // One flipped bit in the payload.
        let mut bad = good.clone();
        let k = good.len() - 8;
        bad[k] ^= 1;
        std::fs::write(&p, &bad).unwrap();
        assert!(read(&p).unwrap_err().to_string().contains("CRC-32 mismatch"));
        // Another file entirely.
        std::fs::write(&p, b"time,com_x\n").unwrap();
        assert!(read(&p).unwrap_err().to_string().contains("not a granclust checkpoint"));
        // Another crate version with the same format: read (a patch release resumes it).
        let envelope = |format: u32, version: &[u8]| {
            let mut other = Vec::new();
            other.extend_from_slice(MAGIC);
            other.extend_from_slice(&format.to_le_bytes());
            other.extend_from_slice(&(version.len() as u32).to_le_bytes());
            other.extend_from_slice(version);
            other.extend_from_slice(&3u64.to_le_bytes());
            other.extend_from_slice(b"abc");
            let crc = crc32fast::hash(&other);
            other.extend_from_slice(&crc.to_le_bytes());
            other
        };
        std::fs::write(&p, envelope(FORMAT_VERSION, b"0.1.9")).unwrap();
        assert_eq!(read(&p).unwrap(), b"abc");
        // Another format version, with a valid checksum: refused, naming both versions.
        std::fs::write(&p, envelope(1, b"0.1.0")).unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(e.contains("checkpoint format version 1; this granclust reads version 2"), "{e}");
    }
}
