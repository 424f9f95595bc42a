//! GSD output: a trajectory in the HOOMD schema of the GSD file layer 2.0 (glotzerlab's
//! General Simulation Data, https://gsd.readthedocs.io: `file-layer.rst` and
//! `schema-hoomd.rst`), the format `gsd.hoomd`, freud, OVITO and HOOMD-blue read.
//!
//! No maintained Rust implementation of GSD exists, so the file is written to the
//! specification. Every frame's chunks have sizes known from N alone, so the whole layout —
//! header, name list, index, data — is computed before the first byte and the file is
//! streamed in one pass.

use super::snapshot::{Frame, Header};
use std::io::Write;

/// `gsd_header.magic`.
const MAGIC: u64 = 0x65DF_65DF_65DF_65DF;
/// File layer 2.0 (`0xaaaabbbb` ⇒ aaaa.bbbb).
const GSD_VERSION: u32 = 2 << 16;
/// HOOMD schema 1.4.
const SCHEMA_VERSION: u32 = (1 << 16) | 4;
const HEADER_LEN: u64 = 256;
const ENTRY_LEN: u64 = 32;
const NAME_SEGMENT: usize = 64;

/// `gsd_type` values of the file layer.
#[derive(Clone, Copy)]
enum Type {
    U8 = 1,
    U32 = 3,
    U64 = 4,
    I8 = 5,
    F32 = 9,
    F64 = 10,
}

impl Type {
    fn size(self) -> u64 {
        match self {
            Type::U8 | Type::I8 => 1,
            Type::U32 | Type::F32 => 4,
            Type::U64 | Type::F64 => 8,
        }
    }
}

/// The particle type's name (`particles/types`): one type, all disks.
const TYPE_NAME: &[u8] = b"disk\0";

/// The chunks, in name-id order: (name, type, rows N, columns M, written in every frame or in
/// frame 0 only). A chunk absent from a later frame takes frame 0's value (HOOMD schema).
fn chunks(n: u64) -> [(&'static str, Type, u64, u32, bool); 9] {
    [
        ("configuration/step", Type::U64, 1, 1, true),
        ("configuration/dimensions", Type::U8, 1, 1, false),
        ("configuration/box", Type::F32, 6, 1, false),
        ("particles/N", Type::U32, 1, 1, false),
        ("particles/types", Type::I8, 1, TYPE_NAME.len() as u32, false),
        ("particles/diameter", Type::F32, n, 1, false),
        ("particles/position", Type::F32, n, 3, true),
        ("particles/velocity", Type::F32, n, 3, true),
        ("log/time", Type::F64, 1, 1, true),
    ]
}

/// Streams GSD frames: [`GsdWriter::start`] writes the header, name list and the index of all
/// `frames` frames; then exactly that many [`GsdWriter::frame`] calls write the data.
pub struct GsdWriter {
    n: u64,
    header: Header,
}

impl GsdWriter {
    /// The box of the HOOMD schema, centred on the origin (`[Lx, Ly, Lz, xy, xz, yz]`; Lz = 0
    /// for a 2D system): the periodic square, or the square 2R wide that holds the circle.
    fn box_side(h: &Header) -> f32 {
        if h.periodic { h.size as f32 } else { (2.0 * h.size) as f32 }
    }

    /// The shift from granclust's coordinates to the centred box: −L/2 for the periodic
    /// square `[0, L)²`, none for the circle (already centred).
    fn shift(h: &Header) -> f64 {
        if h.periodic { -0.5 * h.size } else { 0.0 }
    }

    /// Writes the header, the name list and the index for `frames` frames.
    pub fn start(out: &mut impl Write, header: &Header, frames: usize) -> std::io::Result<GsdWriter> {
        let n = header.n;
        let table = chunks(n);
        let mut names: Vec<u8> = Vec::new();
        for (name, ..) in &table {
            names.extend_from_slice(name.as_bytes());
            names.push(0);
        }
        // The list ends at the first name that starts with 0; the block is allocated in
        // segments of 64 bytes (`GSD_NAME_SIZE`), which `namelist_allocated_entries` counts.
        names.push(0);
        names.resize(names.len().div_ceil(NAME_SEGMENT) * NAME_SEGMENT, 0);
        let per_frame0 = table.len() as u64;
        let per_frame = table.iter().filter(|c| c.4).count() as u64;
        let entries = if frames == 0 { 0 } else { per_frame0 + per_frame * (frames as u64 - 1) };
        let namelist_at = HEADER_LEN;
        let index_at = namelist_at + names.len() as u64;
        let mut data_at = index_at + entries.max(1) * ENTRY_LEN;

        let mut h = Vec::with_capacity(HEADER_LEN as usize);
        h.extend_from_slice(&MAGIC.to_le_bytes());
        h.extend_from_slice(&index_at.to_le_bytes());
        h.extend_from_slice(&entries.max(1).to_le_bytes());
        h.extend_from_slice(&namelist_at.to_le_bytes());
        h.extend_from_slice(&((names.len() / NAME_SEGMENT) as u64).to_le_bytes());
        h.extend_from_slice(&SCHEMA_VERSION.to_le_bytes());
        h.extend_from_slice(&GSD_VERSION.to_le_bytes());
        let mut fixed = |s: &str| {
            let mut b = [0u8; 64];
            b[..s.len()].copy_from_slice(s.as_bytes());
            h.extend_from_slice(&b);
        };
        fixed(concat!("granclust ", env!("CARGO_PKG_VERSION")));
        fixed("hoomd");
        h.resize(HEADER_LEN as usize, 0);
        out.write_all(&h)?;
        out.write_all(&names)?;

        // The index, sorted by frame and then by name id (file layer 2.0).
        let mut index = Vec::with_capacity((entries.max(1) * ENTRY_LEN) as usize);
        for frame in 0..frames as u64 {
            for (id, &(_, ty, rows, cols, every)) in table.iter().enumerate() {
                if frame > 0 && !every {
                    continue;
                }
                index.extend_from_slice(&frame.to_le_bytes());
                index.extend_from_slice(&rows.to_le_bytes());
                index.extend_from_slice(&(data_at as i64).to_le_bytes());
                index.extend_from_slice(&cols.to_le_bytes());
                index.extend_from_slice(&(id as u16).to_le_bytes());
                index.push(ty as u8);
                index.push(0);
                data_at += rows * cols as u64 * ty.size();
            }
        }
        // An empty file still holds one (unused, zero) index entry: location 0 ends the list.
        index.resize((entries.max(1) * ENTRY_LEN) as usize, 0);
        out.write_all(&index)?;
        Ok(GsdWriter { n, header: *header })
    }

    /// Writes one frame's data: `index` is its position in `snapshots.bin` (the schema's
    /// `configuration/step`), `first` true for the file's first frame.
    pub fn frame(&self, out: &mut impl Write, f: &Frame, index: usize, first: bool) -> std::io::Result<()> {
        let h = &self.header;
        let s = Self::shift(h);
        out.write_all(&(index as u64).to_le_bytes())?;
        if first {
            out.write_all(&[2u8])?;
            let l = Self::box_side(h);
            for v in [l, l, 0.0, 0.0, 0.0, 0.0f32] {
                out.write_all(&v.to_le_bytes())?;
            }
            out.write_all(&(self.n as u32).to_le_bytes())?;
            out.write_all(TYPE_NAME)?;
            let d = (h.diameter as f32).to_le_bytes();
            for _ in 0..self.n {
                out.write_all(&d)?;
            }
        }
        let mut buf = Vec::with_capacity(12 * self.n as usize);
        for x in &f.x {
            for v in [x[0] + s, x[1] + s, 0.0] {
                buf.extend_from_slice(&(v as f32).to_le_bytes());
            }
        }
        out.write_all(&buf)?;
        buf.clear();
        for v in &f.v {
            for c in [v[0], v[1], 0.0] {
                buf.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.write_all(&buf)?;
        out.write_all(&f.time.to_le_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(n: u64) -> Header {
        Header { precision: 4, n, diameter: 1.0, periodic: false, size: 10.0, run_tag: 0 }
    }

    /// The layout computed up front is the one written: the last index entry's data ends
    /// exactly at the end of the file.
    #[test]
    fn index_locations_match_the_bytes_written() {
        let h = header(3);
        let f = Frame { time: 1.5, x: vec![[0.0, 1.0]; 3], v: vec![[2.0, 3.0]; 3] };
        let mut out = Vec::new();
        let w = GsdWriter::start(&mut out, &h, 2).unwrap();
        w.frame(&mut out, &f, 0, true).unwrap();
        w.frame(&mut out, &f, 5, false).unwrap();
        let u64_at = |at: usize| u64::from_le_bytes(out[at..at + 8].try_into().unwrap());
        assert_eq!(u64_at(0), MAGIC);
        let (index_at, entries) = (u64_at(8) as usize, u64_at(16) as usize);
        assert_eq!(entries, 9 + 4);
        let last = index_at + (entries - 1) * 32;
        let (rows, loc) = (u64_at(last + 8), u64_at(last + 16));
        let cols = u32::from_le_bytes(out[last + 24..last + 28].try_into().unwrap()) as u64;
        assert_eq!(out[last + 30], Type::F64 as u8);
        assert_eq!(loc + rows * cols * 8, out.len() as u64);
        // The second frame's step is the snapshot index.
        let second_step = u64_at(index_at + 9 * 32 + 16) as usize;
        assert_eq!(u64_at(second_step), 5);
    }
}
