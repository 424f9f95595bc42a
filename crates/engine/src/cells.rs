//! The cell list: a square grid of cells at least one diameter wide, the head of each cell's
//! intrusive doubly linked list (the links live in the particles, so a neighbour scan touches
//! one cache line per particle), and neighbourhood arithmetic. Cell crossings are events: a
//! particle changes cell by exactly one step, never by re-binning its position.

/// Sentinel for "no particle".
pub const NONE: u32 = u32::MAX;

/// Direction of a cell crossing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dir {
    /// +x.
    East,
    /// −x.
    West,
    /// +y.
    North,
    /// −y.
    South,
}

impl Dir {
    /// Its code in a checkpoint.
    pub fn code(self) -> u32 {
        match self {
            Dir::East => 0,
            Dir::West => 1,
            Dir::North => 2,
            Dir::South => 3,
        }
    }

    /// From a checkpoint's code; an unknown code is refused, not mapped to a direction.
    pub fn from_code(c: u32) -> Option<Dir> {
        match c {
            0 => Some(Dir::East),
            1 => Some(Dir::West),
            2 => Some(Dir::North),
            3 => Some(Dir::South),
            _ => None,
        }
    }

    /// Offsets (dx, dy) of the three cells that join the 3×3 neighbourhood after a step in
    /// this direction.
    pub fn new_neighbours(self) -> [(isize, isize); 3] {
        match self {
            Dir::East => [(1, -1), (1, 0), (1, 1)],
            Dir::West => [(-1, -1), (-1, 0), (-1, 1)],
            Dir::North => [(-1, 1), (0, 1), (1, 1)],
            Dir::South => [(-1, -1), (0, -1), (1, -1)],
        }
    }
}

/// The grid and the heads of its linked lists.
#[derive(Debug, Clone)]
pub struct CellGrid {
    /// Cells per side.
    pub m: usize,
    /// Lower-left corner (both coordinates).
    pub origin: f64,
    /// Cell width.
    pub width: f64,
    /// Periodic side length, when the box is periodic.
    pub periodic: Option<f64>,
    /// First particle of each cell (plus one always-empty sentinel cell at index m²).
    pub head: Vec<u32>,
}

impl CellGrid {
    /// A grid of `m`×`m` cells covering [origin, origin + m·width)².
    pub fn new(m: usize, origin: f64, width: f64, periodic: Option<f64>) -> CellGrid {
        CellGrid { m, origin, width, periodic, head: vec![NONE; m * m + 1] }
    }

    /// The cell at offset (dx, dy) ∈ {−1, 0, 1}² from `c`: wrapped when periodic, the
    /// always-empty sentinel m² when off the grid. Computed, not tabulated, so that a huge
    /// sparse grid costs only its head array.
    #[inline]
    pub fn neighbour(&self, c: usize, dx: isize, dy: isize) -> usize {
        let m = self.m as isize;
        let (cx, cy) = ((c % self.m) as isize + dx, (c / self.m) as isize + dy);
        if self.periodic.is_some() {
            (cy.rem_euclid(m) * m + cx.rem_euclid(m)) as usize
        } else if cx < 0 || cy < 0 || cx >= m || cy >= m {
            self.m * self.m
        } else {
            (cy * m + cx) as usize
        }
    }

    /// The three coordinates along one axis of the neighbourhood of coordinate `c`
    /// (c − 1, c, c + 1; `usize::MAX` where a non-periodic grid ends), each with the periodic image offset to add to a position in cell
    /// coordinate `c` so that plain differences to disks in each neighbour are minimum images.
    #[inline]
    pub fn span_shifted(&self, c: usize) -> [(usize, f64); 3] {
        let m = self.m;
        match self.periodic {
            Some(l) => [
                if c == 0 { (m - 1, l) } else { (c - 1, 0.0) },
                (c, 0.0),
                if c + 1 == m { (0, -l) } else { (c + 1, 0.0) },
            ],
            None => [
                (if c == 0 { usize::MAX } else { c - 1 }, 0.0),
                (c, 0.0),
                (if c + 1 == m { usize::MAX } else { c + 1 }, 0.0),
            ],
        }
    }

    /// Cell containing a position (used only at set-up; afterwards cells change by events).
    pub fn locate(&self, x: [f64; 2]) -> usize {
        // Truncation, not `floor`: they differ only below 0, which the clamp maps to 0 either
        // way (and `floor` is a libm call on the portable target).
        let f = |v: f64| (((v - self.origin) / self.width) as isize).clamp(0, self.m as isize - 1) as usize;
        f(x[1]) * self.m + f(x[0])
    }

    /// Cell index of (cx, cy).
    #[inline]
    pub fn coords_to_cell(&self, cx: usize, cy: usize) -> usize {
        cy * self.m + cx
    }

    /// (cx, cy) of a cell.
    #[inline]
    pub fn coords(&self, c: usize) -> (usize, usize) {
        (c % self.m, c / self.m)
    }

    /// Lower and upper bounds of a cell along x and y.
    #[inline]
    pub fn bounds(&self, c: usize) -> ([f64; 2], [f64; 2]) {
        let (cx, cy) = self.coords(c);
        let lo = [self.origin + cx as f64 * self.width, self.origin + cy as f64 * self.width];
        (lo, [lo[0] + self.width, lo[1] + self.width])
    }

    /// Lower bounds of cell (cx, cy) along x and y.
    #[inline]
    pub fn lower(&self, cx: usize, cy: usize) -> [f64; 2] {
        [self.origin + cx as f64 * self.width, self.origin + cy as f64 * self.width]
    }

    /// The cell coordinates one step from (cx, cy) in direction `dir`, and the periodic shift
    /// of the position (±L along the axis when wrapping, else 0). None when leaving a
    /// non-periodic grid.
    #[inline]
    pub fn step(&self, cx: usize, cy: usize, dir: Dir) -> Option<(usize, usize, [f64; 2])> {
        let m = self.m;
        let l = self.periodic.unwrap_or(0.0);
        let (nx, ny, shift, wrapped) = match dir {
            Dir::East if cx + 1 < m => (cx + 1, cy, [0.0, 0.0], false),
            Dir::East => (0, cy, [-l, 0.0], true),
            Dir::West if cx > 0 => (cx - 1, cy, [0.0, 0.0], false),
            Dir::West => (m - 1, cy, [l, 0.0], true),
            Dir::North if cy + 1 < m => (cx, cy + 1, [0.0, 0.0], false),
            Dir::North => (cx, 0, [0.0, -l], true),
            Dir::South if cy > 0 => (cx, cy - 1, [0.0, 0.0], false),
            Dir::South => (cx, m - 1, [0.0, l], true),
        };
        if wrapped && self.periodic.is_none() {
            return None;
        }
        Some((nx, ny, shift))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periodic_step_wraps_with_shift() {
        let g = CellGrid::new(4, 0.0, 2.5, Some(10.0));
        assert_eq!(g.step(3, 0, Dir::East), Some((0, 0, [-10.0, 0.0])));
        assert_eq!(g.step(0, 0, Dir::South), Some((0, 3, [0.0, 10.0])));
        let h = CellGrid::new(4, 0.0, 2.5, None);
        assert_eq!(h.step(3, 0, Dir::East), None);
        assert_eq!(h.span_shifted(0), [(usize::MAX, 0.0), (0, 0.0), (1, 0.0)]);
        assert_eq!(g.span_shifted(3), [(2, 0.0), (3, 0.0), (0, -10.0)]);
        // Every cell of a periodic 4×4 grid has 9 distinct neighbours.
        for c in 0..16 {
            let mut v: Vec<usize> = (-1..=1)
                .flat_map(|dy| (-1..=1).map(move |dx| (dx, dy)))
                .map(|(dx, dy)| g.neighbour(c, dx, dy))
                .collect();
            v.sort();
            v.dedup();
            assert_eq!(v.len(), 9);
        }
    }

    /// `locate` (truncation, then the clamp) bins every position as `floor` would.
    #[test]
    fn locate_bins_as_floor() {
        let g = CellGrid::new(7, -3.0, 1.5, None);
        let floor = |v: f64| (((v + 3.0) / 1.5).floor() as isize).clamp(0, 6) as usize;
        for k in 0..=4000 {
            let (x, y) = (-5.0 + 16.0 * k as f64 / 4000.0, 9.0 - 14.0 * ((k * 7919) % 4001) as f64 / 4000.0);
            assert_eq!(g.locate([x, y]), floor(y) * 7 + floor(x), "at ({x}, {y})");
        }
        assert_eq!(g.locate([f64::NAN, -0.0]), floor(-0.0) * 7 + floor(f64::NAN));
    }
}
