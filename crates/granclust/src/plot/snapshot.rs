//! Snapshot figures: disks to scale inside the circular wall, with a magnified square shown in
//! a panel of its own beside the container (never over it).
//!
//! Geometry: the container panel is a square whose chart maps data onto pixels with one scale
//! for x and y, read back from the chart's own mapping. The scale is chosen so that a disk's
//! radius is a whole number of pixels (d/2 · px_per_unit ∈ ℕ), so the drawn disks have their
//! true diameter; only where a disk would be smaller than a pixel within the size limit are
//! they drawn one pixel wide, and the caption says so.

use super::Figure;
use plotters::coord::Shift;
use plotters::prelude::*;

/// A snapshot to scale as a figure.
pub struct SnapshotFigure<'a> {
    /// Title.
    pub title: &'a str,
    /// Positions.
    pub x: &'a [[f64; 2]],
    /// Circle radius.
    pub radius: f64,
    /// Disk diameter.
    pub diameter: f64,
    /// Centre of the magnified square.
    pub inset_at: [f64; 2],
    /// Its side (at most R/2, so the panel always magnifies).
    pub inset_side: f64,
    /// About how many pixels wide the container should be.
    pub target_px: u32,
}

/// Pixel layout of a snapshot figure, a pure function of the figure's numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Layout {
    /// Half-width of the data window: R plus a little room for the wall's stroke.
    half: f64,
    /// Side of the container's square plotting area in pixels.
    side: u32,
    /// Pixels per data unit in the container.
    px_per_unit: f64,
    /// Disk radius in the container, in pixels.
    disk_px: i32,
    /// Whether `disk_px` is the disks' true radius.
    to_scale: bool,
    /// Side of the magnified panel's square.
    inset_px: u32,
    /// Disk radius in the magnified panel, in pixels.
    inset_disk_px: i32,
    /// Gap between the container and the magnified panel: wide enough that a magnified disk
    /// cut by the frame (drawn whole, then masked) never reaches the container.
    gap: u32,
}

const TITLE_PX: u32 = 44;
const MARGIN: u32 = 12;
/// The container is never drawn larger than this.
const MAX_SIDE: u32 = 2400;

/// A square data window drawn at a whole-pixel disk radius: the scale every snapshot picture
/// (figure, movie frame) shares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Scale {
    /// Half-width of the data window.
    pub half: f64,
    /// Side of the square plotting area in pixels.
    pub side: u32,
    /// Pixels per data unit.
    pub px_per_unit: f64,
    /// Disk radius in pixels.
    pub disk_px: i32,
    /// Whether `disk_px` is the disks' true radius.
    pub to_scale: bool,
}

/// The scale for a window of half-width about `half` holding disks of `diameter`, about
/// `target_px` pixels wide: the disk radius is a whole number of pixels and the window is
/// fitted to whole pixels, so disks have their true size. Where the disks would be under a
/// pixel, or the side over [`MAX_SIDE`], the window is drawn `target_px` wide with the disks at
/// the nearest whole radius (at least one pixel), and `to_scale` is false.
pub(super) fn scale(half: f64, diameter: f64, target_px: u32) -> Scale {
    let target = target_px.max(100) as f64;
    // Pixel width of the window is side − 1 (plotters maps [a, b] onto [0, side − 1]).
    let r_px = (0.5 * diameter * target / (2.0 * half)).round().max(1.0);
    let px_per_unit = 2.0 * r_px / diameter;
    let side = (2.0 * half * px_per_unit).round() + 1.0;
    if side <= MAX_SIDE as f64 {
        // The window shrinks by under half a pixel so that its side − 1 pixels span it at
        // exactly px_per_unit (R = 36 at 10 px per unit was 0.05 % off, a pixel at the wall).
        Scale {
            half: (side - 1.0) / (2.0 * px_per_unit),
            side: side as u32,
            px_per_unit,
            disk_px: r_px as i32,
            to_scale: true,
        }
    } else {
        let side = target.round();
        Scale {
            half,
            side: side as u32,
            px_per_unit: (side - 1.0) / (2.0 * half),
            disk_px: r_px as i32,
            to_scale: false,
        }
    }
}

impl SnapshotFigure<'_> {
    fn layout(&self) -> Layout {
        let Scale { half, side, px_per_unit, disk_px, to_scale } =
            scale(self.radius + 0.02 * self.radius.max(self.diameter), self.diameter, self.target_px);
        let inset_px = ((side as f64 * 0.5) as u32).max(120);
        let inset_disk_px = ((0.5 * self.diameter * (inset_px - 1) as f64 / self.inset_side()).round() as i32).max(1);
        Layout {
            half,
            side,
            px_per_unit,
            disk_px,
            to_scale,
            inset_px,
            inset_disk_px,
            gap: (2 * inset_disk_px as u32 + 8).max(40),
        }
    }

    /// The magnified square's side: as asked, but at most half the radius.
    fn inset_side(&self) -> f64 {
        self.inset_side.min(0.5 * self.radius)
    }

    /// The figure's size in pixels: the container square and the magnified panel beside it.
    pub fn size(&self) -> (u32, u32) {
        let l = self.layout();
        (MARGIN + l.side + l.gap + l.inset_px + MARGIN, TITLE_PX + l.side + MARGIN)
    }

    /// Pixels per data unit in the container (the figure's own scale; tests read it back).
    pub fn px_per_unit(&self) -> f64 {
        self.layout().px_per_unit
    }
}

impl Figure for SnapshotFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let l = self.layout();
        let (w, h) = self.size();
        let (rw, rh) = root.dim_in_pixel();
        // Centre the figure in a larger area (a panel of a row); never scale it.
        let area = root.margin((rh.saturating_sub(h)) / 2, 0, (rw.saturating_sub(w)) / 2, 0);
        let inset_side = self.inset_side();
        let magnification = (l.inset_px as f64 / inset_side) / l.px_per_unit;
        let note = if l.to_scale {
            String::new()
        } else {
            format!(" (disks drawn 1 px; true diameter {:.2} px)", self.diameter * l.px_per_unit)
        };
        area.draw(&Text::new(format!("{}{note}", self.title), (MARGIN as i32, 10), ("sans-serif", 22))).map_err(e)?;
        let blue = RGBColor(30, 80, 160);
        // The container.
        let panel = area.margin(TITLE_PX, 0, MARGIN, 0).shrink((0, 0), (l.side, l.side));
        let mut chart =
            ChartBuilder::on(&panel).build_cartesian_2d(-l.half..l.half, -l.half..l.half).map_err(|e| e.to_string())?;
        // The scale read back from the chart: one pixel per 1/px_per_unit in x and in y.
        let (x0, y0) = chart.backend_coord(&(0.0, 0.0));
        let (xr, _) = chart.backend_coord(&(self.radius, 0.0));
        let (_, yr) = chart.backend_coord(&(0.0, self.radius));
        let (sx, sy) = ((xr - x0) as f64 / self.radius, (y0 - yr) as f64 / self.radius);
        // Backend coordinates are whole pixels: the read-back may be one pixel short over R.
        let tol = 1.5 / self.radius;
        if (sx - l.px_per_unit).abs() > tol || (sy - l.px_per_unit).abs() > tol {
            return Err(format!("snapshot scale {sx}×{sy} px per unit, expected {}", l.px_per_unit));
        }
        let wall_px = (self.radius * l.px_per_unit).round() as i32;
        chart.draw_series(super::wall_ring((0.0, 0.0), wall_px)).map_err(e)?;
        chart.draw_series(self.x.iter().map(|p| Circle::new((p[0], p[1]), l.disk_px, blue.filled()))).map_err(e)?;
        let half = 0.5 * inset_side;
        let [ax, ay] = self.inset_at;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(ax - half, ay - half), (ax + half, ay + half)],
                RED.stroke_width(2),
            )))
            .map_err(e)?;
        // The magnified square, in its own panel beside the container, clipped to its frame.
        let top = TITLE_PX + (l.side - l.inset_px) / 2;
        let left = MARGIN + l.side + l.gap;
        let column = area.margin(TITLE_PX, 0, MARGIN + l.side, 0);
        let frame = area.margin(top, 0, left, 0).shrink((0, 0), (l.inset_px, l.inset_px));
        let mut ic = ChartBuilder::on(&frame)
            .build_cartesian_2d(ax - half..ax + half, ay - half..ay + half)
            .map_err(|e| e.to_string())?;
        let r_in = l.inset_disk_px;
        ic.draw_series(
            self.x
                .iter()
                .filter(|p| {
                    (p[0] - ax).abs() < half + 0.5 * self.diameter && (p[1] - ay).abs() < half + 0.5 * self.diameter
                })
                .map(|p| Circle::new((p[0], p[1]), r_in, blue.filled())),
        )
        .map_err(e)?;
        // Clip: paint over whatever spilled past the frame, inside the panel's own column.
        let (cw, ch) = column.dim_in_pixel();
        let (fx, fy) = ((left - MARGIN - l.side) as i32, (top - TITLE_PX) as i32);
        let (fw, fh) = (l.inset_px as i32, l.inset_px as i32);
        for r in [
            [(0, 0), (cw as i32, fy)],
            [(0, fy + fh), (cw as i32, ch as i32)],
            [(0, fy), (fx, fy + fh)],
            [(fx + fw, fy), (cw as i32, fy + fh)],
        ] {
            column.draw(&Rectangle::new(r, WHITE.filled())).map_err(e)?;
        }
        frame.draw(&Rectangle::new([(0, 0), (fw - 1, fh - 1)], RED.stroke_width(2))).map_err(e)?;
        column
            .draw(&Text::new(
                format!("red square magnified ×{magnification:.0} ({:.0} d wide)", inset_side / self.diameter),
                (fx, fy - 22),
                ("sans-serif", 15),
            ))
            .map_err(e)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fig(radius: f64, target: u32) -> SnapshotFigure<'static> {
        SnapshotFigure {
            title: "t",
            x: &[],
            radius,
            diameter: 1.0,
            inset_at: [0.0, 0.0],
            inset_side: 14.0,
            target_px: target,
        }
    }

    #[test]
    fn disks_have_a_whole_pixel_radius_at_their_true_size() {
        for (r, target) in [(100.0, 800), (20.0, 800), (100.0, 560), (3.0, 800), (1.0, 400)] {
            let l = fig(r, target).layout();
            assert!(l.to_scale, "R = {r}");
            assert_eq!(0.5 * 1.0 * l.px_per_unit, l.disk_px as f64, "R = {r}");
            assert!(l.side <= MAX_SIDE && l.side as f64 > 0.6 * target as f64, "R = {r}: side {}", l.side);
        }
        // R = 1000 d at 800 px: a disk would be 0.4 px wide; drawn 1 px, and said so.
        let l = fig(1000.0, 800).layout();
        assert!(!l.to_scale && l.disk_px == 1 && l.side == 800);
    }

    /// The wall is a round ring of even width: in every 1° of arc its ink (darkness summed,
    /// per pixel of arc) is within 20 % of its mean, and its darkness-weighted radius (opposite
    /// degrees averaged, so the centre's pixel offset cancels) within 0.25 px of the mean. The
    /// stroked circle this replaced failed both (0.40 px; −22 %): straight runs joined by
    /// one-pixel steps, notches at the four extremes; the filled ring measures 0.12 px, ±12 %.
    #[test]
    fn the_wall_is_drawn_round() {
        super::super::register_font();
        let f = fig(100.0, 800);
        let l = f.layout();
        let (w, h) = f.size();
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            f.draw(&root).unwrap();
        }
        // The wall's centre and radius as drawn: the chart's origin is the panel's centre.
        let (cx, cy, ring) = ((MARGIN + l.side / 2) as f64, (TITLE_PX + l.side / 2) as f64, 100.0 * l.px_per_unit);
        // Every pixel within 8 px of R, its darkness (0 white, 1 black) into its 1° bin: the ink
        // (pixels of black per pixel of arc) and its darkness-weighted radius.
        let (mut ink, mut moment) = ([0.0f64; 360], [0.0f64; 360]);
        for y in TITLE_PX..h {
            for x in 0..w {
                let (dx, dy) = (x as f64 + 0.5 - cx, cy - (y as f64 + 0.5));
                let r = dx.hypot(dy);
                let i = ((y * w + x) * 3) as usize;
                let d = 1.0 - buf[i..i + 3].iter().map(|&v| v as f64).sum::<f64>() / 765.0;
                if (r - ring).abs() < 8.0 && d > 0.0 {
                    let b = (dy.atan2(dx).to_degrees().rem_euclid(360.0) as usize).min(359);
                    ink[b] += d;
                    moment[b] += d * r;
                }
            }
        }
        let arc = ring * 1f64.to_radians();
        let width: Vec<f64> = ink.iter().map(|i| i / arc).collect();
        let radius: Vec<f64> = ink.iter().zip(&moment).map(|(i, m)| m / i).collect();
        let mean_r = radius.iter().sum::<f64>() / 360.0;
        // Opposite bins: the centre's pixel offset cancels in their sum.
        let off = (0..180).map(|b| ((radius[b] + radius[b + 180]) / 2.0 - mean_r).abs()).fold(0.0, f64::max);
        let mean = width.iter().sum::<f64>() / 360.0;
        let (lo, hi) = width.iter().fold((f64::MAX, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(lo > 0.8 * mean && hi < 1.2 * mean, "the wall is {lo:.2} to {hi:.2} px wide about {mean:.2}");
        assert!(off <= 0.25, "the wall's middle {off:.2} px off round");
    }

    /// Every radius from 5 to 120 d (half-d steps) draws at the scale its layout promises:
    /// the chart's own mapping, read back, is px_per_unit within the one-pixel quantisation.
    /// R = 36 at 10 px per unit failed before the window was fitted to whole pixels.
    #[test]
    fn every_radius_draws_at_its_own_scale() {
        for k in 10..=240 {
            let r = 0.5 * k as f64;
            let f = fig(r, 800);
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, f.size()).into_drawing_area();
                f.draw(&root).unwrap_or_else(|e| panic!("R = {r}: {e}"));
            }
            assert!(svg.contains("<circle"), "R = {r}");
        }
    }
}
