//! A run's identity and the record of the files it wrote: `run_id` (a hash of everything that
//! determines the output), stamped into `summary.json` and the snapshot header, and `files`
//! (bytes and CRC-32 of each data file) in `summary.json`, so that a reader refuses a directory
//! whose files come from different runs.
//!
//! The id is a digest of the inputs, not a random draw: the same binary, engine, ranks and
//! scene (seed included) write the same bytes (the engine is deterministic), so two runs with
//! one id are interchangeable, and anything that changes the output changes the id. A random
//! id would break "same seed, same scene ⇒ identical files".

use crate::error::Result;
use crate::record::EngineKind;
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// File name of the snapshots inside the run directory.
pub const SNAPSHOTS_FILE: &str = "snapshots.bin";

/// The files of a run that the record covers (those present when it finishes): the raw data,
/// not what `analyze` re-derives from them.
pub const DATA_FILES: &[&str] = &["timeseries.csv", "snapshots.bin", "final_state.bin", "collapse_state.bin"];

/// 64-bit FNV-1a (Fowler, Noll, Vo; IETF draft-eastlake-fnv, §2): offset basis
/// 0xcbf29ce484222325, prime 0x100000001b3.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// The id of a run of `scene` on `engine` with `ranks` MPI ranks by this granclust: 16 hex digits.
pub fn run_id(engine: EngineKind, ranks: u32, scene: &Scene) -> String {
    let scene_json = serde_json::to_string(scene).unwrap_or_default();
    let text = format!("granclust {}\n{engine}\n{ranks}\n{scene_json}", env!("CARGO_PKG_VERSION"));
    format!("{:016x}", fnv1a64(text.as_bytes()))
}

/// The 32 bits of a run id that the snapshot header carries (0: no id).
pub fn tag(run_id: &str) -> u32 {
    u64::from_str_radix(run_id, 16).map_or(0, |v| (v as u32).max(1))
}

/// One data file as the run left it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileRecord {
    /// Its length.
    pub bytes: u64,
    /// CRC-32 (IEEE) of its content, 8 hex digits.
    pub crc32: String,
}

fn record_of(path: &Path) -> std::io::Result<FileRecord> {
    let mut h = crc32fast::Hasher::new();
    let mut f = std::fs::File::open(path)?;
    let mut buf = vec![0u8; 1 << 20];
    let mut bytes = 0u64;
    loop {
        let k = std::io::Read::read(&mut f, &mut buf)?;
        if k == 0 {
            break;
        }
        bytes += k as u64;
        h.update(&buf[..k]);
    }
    Ok(FileRecord { bytes, crc32: format!("{:08x}", h.finalize()) })
}

/// The records of the data files present in `dir`.
pub fn record(dir: &Path) -> Result<BTreeMap<String, FileRecord>> {
    let mut out = BTreeMap::new();
    for name in DATA_FILES {
        let p = dir.join(name);
        if p.is_file() {
            out.insert(name.to_string(), record_of(&p).map_err(|e| crate::err!("{}: {e}", p.display()))?);
        }
    }
    Ok(out)
}

/// Checks that the files of `dir` are the ones `summary.json` recorded (`files`) and that the
/// snapshot header carries its `run_id`; says which file is from another run.
pub fn verify(dir: &Path, run_id: Option<&str>, files: &BTreeMap<String, FileRecord>) -> Result<()> {
    let mixed = |what: String| -> crate::error::Error {
        crate::damaged!(
            "{} mixes runs: {what}; its files cannot be read as one run (rerun it, or use another {})",
            dir.display(),
            crate::error::opt("out")
        )
    };
    for (name, want) in files {
        let p = dir.join(name);
        let have = record_of(&p).map_err(|_| mixed(format!("{name}, which summary.json records, is missing")))?;
        if &have != want {
            return Err(mixed(format!(
                "{name} ({} bytes, CRC-32 {}) is not the file the run of summary.json wrote ({} bytes, CRC-32 {})",
                have.bytes, have.crc32, want.bytes, want.crc32
            )));
        }
    }
    let snaps = dir.join(SNAPSHOTS_FILE);
    if let Some(id) = run_id
        && snaps.is_file()
    {
        let h = crate::io::snapshot::SnapshotReader::open(&snaps)?.header;
        if h.run_tag != 0 && h.run_tag != tag(id) {
            return Err(mixed(format!(
                "snapshots.bin carries run tag {:08x}, summary.json's run_id {id} has tag {:08x}",
                h.run_tag,
                tag(id)
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // draft-eastlake-fnv, Appendix C (FNV-1a, 64 bits).
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn the_id_follows_every_input_that_changes_the_output() {
        let s = Scene::default_scene();
        let id = run_id(EngineKind::Native, 1, &s);
        assert_eq!(id.len(), 16);
        assert_eq!(id, run_id(EngineKind::Native, 1, &s.clone()), "deterministic");
        let mut s2 = s.clone();
        s2.run.seed += 1;
        assert_ne!(id, run_id(EngineKind::Native, 1, &s2), "seed");
        assert_ne!(id, run_id(EngineKind::Lammps, 1, &s), "engine");
        assert_ne!(run_id(EngineKind::Lammps, 1, &s), run_id(EngineKind::Lammps, 2, &s), "ranks");
        assert_ne!(tag(&id), 0);
    }

    #[test]
    fn a_changed_or_missing_file_is_named() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::write(tmp.path().join("timeseries.csv"), "t\n1\n").unwrap();
        let rec = record(tmp.path()).unwrap();
        assert_eq!(rec["timeseries.csv"].bytes, 4);
        // CRC-32 of "t\n1\n" from an independent implementation (Python's zlib.crc32).
        assert_eq!(rec["timeseries.csv"].crc32, "ee0683ad");
        verify(tmp.path(), None, &rec).unwrap();
        std::fs::write(tmp.path().join("timeseries.csv"), "t\n2\n").unwrap();
        let e = verify(tmp.path(), None, &rec).unwrap_err().to_string();
        assert!(e.contains("mixes runs: timeseries.csv (4 bytes"), "{e}");
        std::fs::remove_file(tmp.path().join("timeseries.csv")).unwrap();
        let e = verify(tmp.path(), None, &rec).unwrap_err().to_string();
        assert!(e.contains("timeseries.csv, which summary.json records, is missing"), "{e}");
    }
}
