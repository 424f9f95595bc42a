//! Parsers of the files the granclust deck makes LAMMPS write: the text dump of positions and
//! velocities, and the fix ave/time series.

use crate::error::FormatError;
use std::path::Path;

/// One dump frame: timestep and per-atom (x, y, vx, vy) in id order.
#[derive(Debug, Clone, PartialEq)]
pub struct DumpFrame {
    /// LAMMPS timestep.
    pub step: u64,
    /// Positions.
    pub x: Vec<[f64; 2]>,
    /// Velocities.
    pub v: Vec<[f64; 2]>,
}

fn corrupt(path: &Path, line: usize, what: &str) -> FormatError {
    FormatError::Corrupt { path: path.to_path_buf(), what: format!("line {line}: {what}") }
}

/// Reads a `dump custom ... id x y vx vy` text file (sorted by id). A truncated last frame
/// (LAMMPS killed while writing) is dropped and reported by the flag; anything else malformed
/// is an error naming the line.
pub fn read_dump(path: &Path) -> Result<(Vec<DumpFrame>, bool), FormatError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| FormatError::Io { path: path.to_path_buf(), error: source })?;
    let lines: Vec<&str> = text.lines().collect();
    let mut frames = vec![];
    let mut i = 0;
    while i < lines.len() {
        if lines[i] != "ITEM: TIMESTEP" {
            return Err(corrupt(path, i + 1, "expected `ITEM: TIMESTEP`"));
        }
        // Header: TIMESTEP, step, NUMBER OF ATOMS, n, BOX BOUNDS + 3 lines, ATOMS header.
        if i + 9 > lines.len() {
            return Ok((frames, true));
        }
        let step: u64 = lines[i + 1].trim().parse().map_err(|_| corrupt(path, i + 2, "timestep is not an integer"))?;
        let n: usize = lines[i + 3].trim().parse().map_err(|_| corrupt(path, i + 4, "atom count is not an integer"))?;
        if !lines[i + 8].starts_with("ITEM: ATOMS id x y vx vy") {
            return Err(corrupt(path, i + 9, "expected `ITEM: ATOMS id x y vx vy`"));
        }
        let body = i + 9;
        if body + n > lines.len() {
            return Ok((frames, true));
        }
        let (mut x, mut v) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for (k, l) in lines[body..body + n].iter().enumerate() {
            let f: Vec<f64> = l
                .split_whitespace()
                .map(|s| s.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| corrupt(path, body + k + 1, "not numeric"))?;
            if f.len() != 5 || f[0] as usize != k + 1 || f.iter().any(|v| !v.is_finite()) {
                return Err(corrupt(path, body + k + 1, "expected `id x y vx vy` with ids 1..N in order"));
            }
            x.push([f[1], f[2]]);
            v.push([f[3], f[4]]);
        }
        frames.push(DumpFrame { step, x, v });
        i = body + n;
    }
    Ok((frames, false))
}

/// One row of the series: time, centre of mass, kinetic energy, smallest pair distance,
/// thermostat tally (LAMMPS's cumulative energy change of the reservoir: minus the energy
/// injected into the disks), when the deck has a thermostat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesRow {
    /// LAMMPS timestep.
    pub step: u64,
    /// Time.
    pub time: f64,
    /// Centre of mass.
    pub com: [f64; 2],
    /// Kinetic energy.
    pub kinetic_energy: f64,
    /// Smallest centre distance of any pair within the neighbour cutoff (1e20 if none).
    pub min_distance: f64,
    /// Energy injected by the thermostat so far (0 without one).
    pub injected: f64,
}

/// Reads the fix ave/time series; a partial last line is dropped.
pub fn read_series(path: &Path) -> Result<Vec<SeriesRow>, FormatError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| FormatError::Io { path: path.to_path_buf(), error: source })?;
    let complete = text.ends_with('\n');
    let lines: Vec<&str> = text.lines().collect();
    let mut rows = vec![];
    for (k, l) in lines.iter().enumerate() {
        if l.starts_with('#') || l.trim().is_empty() {
            continue;
        }
        if k + 1 == lines.len() && !complete {
            break;
        }
        let f: Vec<f64> = l
            .split_whitespace()
            .map(|s| s.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| corrupt(path, k + 1, "not numeric"))?;
        if f.len() != 6 && f.len() != 7 {
            return Err(corrupt(path, k + 1, "expected 6 or 7 columns"));
        }
        if !(f[0] >= 0.0 && f[0].fract() == 0.0) {
            return Err(corrupt(path, k + 1, "the timestep is not a whole number ≥ 0"));
        }
        rows.push(SeriesRow {
            step: f[0] as u64,
            time: f[1],
            com: [f[2], f[3]],
            kinetic_energy: f[4],
            min_distance: f[5],
            injected: if f.len() == 7 { -f[6] } else { 0.0 },
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dump_and_series_parse_and_truncation_is_reported() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let frame = |step: u64| {
            format!(
                "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff pp\n-5 5\n-5 5\n-0.5 0.5\nITEM: ATOMS id x y vx vy\n1 0.5 1.5 0.1 0.2\n2 -1 2 -0.3 0.4\n"
            )
        };
        let p = dir.join("dump.txt");
        std::fs::write(&p, frame(0) + &frame(100) + "ITEM: TIMESTEP\n200\nITEM: NUMBER OF ATOMS\n2\n").unwrap();
        let (f, truncated) = read_dump(&p).unwrap();
        assert_eq!(f.len(), 2);
        assert!(truncated);
        assert_eq!(f[1].step, 100);
        assert_eq!(f[1].v[1], [-0.3, 0.4]);
        std::fs::write(&p, frame(0).replace("0.5 1.5", "0.5 garbage")).unwrap();
        assert!(read_dump(&p).unwrap_err().to_string().contains("line 10"));
        let s = dir.join("series.txt");
        std::fs::write(&s, "# header\n# cols\n0 0 0.1 0.2 10 1e20 0\n100 1 0.2 0.3 9 0.99 -2.5\n200 2 0.3").unwrap();
        let rows = read_series(&s).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[1].injected, 2.5);
        assert_eq!(rows[1].step, 100);
    }
}
