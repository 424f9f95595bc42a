//! One frame of a run as a picture (a movie frame, `granclust snapshot`): disks to scale in
//! their container, the centre of mass marked with an optional trail of its recent path, the
//! time and N in the corners.
//!
//! The scale is the snapshot figure's ([`super::snapshot`]): a whole-pixel disk radius, the
//! window fitted to whole pixels. The picture's width and height are even, as H.264's 4:2:0
//! chroma needs, so movie frames are these pixels and nothing resized.

use super::Figure;
use super::snapshot::{Scale, scale};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The container a frame shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Container {
    /// The circle of this radius centred at the origin.
    Circle(f64),
    /// The periodic square [0, side)².
    Square(f64),
}

/// A frame to draw.
pub struct FramePicture<'a> {
    /// Positions.
    pub x: &'a [[f64; 2]],
    /// The container.
    pub container: Container,
    /// Disk diameter.
    pub diameter: f64,
    /// Simulated time of the frame.
    pub time: f64,
    /// The centre of mass, marked with a red cross (`None`: not marked).
    pub com: Option<[f64; 2]>,
    /// The centre of mass at earlier times, oldest first, drawn as a red line ending at `com`.
    pub trail: &'a [[f64; 2]],
    /// About how many pixels wide the container should be.
    pub target_px: u32,
}

/// Room around the container, in pixels.
const MARGIN: u32 = 8;
/// Disk colour (as in the snapshot figure).
pub const DISK: RGBColor = RGBColor(30, 80, 160);
/// Centre-of-mass colour.
pub const COM: RGBColor = RGBColor(210, 30, 30);

impl FramePicture<'_> {
    /// The data window's centre and the scale.
    fn layout(&self) -> ([f64; 2], Scale) {
        let (c, extent) = match self.container {
            Container::Circle(r) => ([0.0, 0.0], r),
            Container::Square(l) => ([0.5 * l, 0.5 * l], 0.5 * l),
        };
        (c, scale(extent + 0.02 * extent.max(self.diameter), self.diameter, self.target_px))
    }

    /// Width and height in pixels (both even).
    pub fn size(&self) -> (u32, u32) {
        let side = self.layout().1.side + 2 * MARGIN;
        let even = side + side % 2;
        (even, even)
    }

    /// Pixels per data unit.
    pub fn px_per_unit(&self) -> f64 {
        self.layout().1.px_per_unit
    }

    /// Whether the disks are drawn at their true size.
    pub fn to_scale(&self) -> bool {
        self.layout().1.to_scale
    }

    /// The pixel (column, row from the top) a data point falls on, as the chart maps it
    /// (plotters maps the window [c − h, c + h] onto pixels 0 … side − 1 of the plotting area,
    /// y upwards). Tests use it to find disks and the centre of mass in decoded frames.
    pub fn pixel_of(&self, p: [f64; 2]) -> (f64, f64) {
        let (c, s) = self.layout();
        let k = s.px_per_unit;
        (MARGIN as f64 + (p[0] - (c[0] - s.half)) * k, MARGIN as f64 + ((c[1] + s.half) - p[1]) * k)
    }
}

impl Figure for FramePicture<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let (c, s) = self.layout();
        let panel = root.margin(MARGIN, 0, MARGIN, 0).shrink((0, 0), (s.side, s.side));
        let (lo, hi) = ([c[0] - s.half, c[1] - s.half], [c[0] + s.half, c[1] + s.half]);
        let mut chart =
            ChartBuilder::on(&panel).build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1]).map_err(|e| e.to_string())?;
        let wall = BLACK.stroke_width(2);
        match self.container {
            Container::Circle(r) => {
                let r_px = (r * s.px_per_unit).round() as i32;
                chart.draw_series(super::wall_ring((0.0, 0.0), r_px)).map_err(e)?;
            }
            Container::Square(l) => {
                chart.draw_series(std::iter::once(Rectangle::new([(0.0, 0.0), (l, l)], wall))).map_err(e)?;
            }
        }
        chart.draw_series(self.x.iter().map(|p| Circle::new((p[0], p[1]), s.disk_px, DISK.filled()))).map_err(e)?;
        if let Some(com) = self.com {
            if !self.trail.is_empty() {
                let path: Vec<(f64, f64)> = self.trail.iter().chain([&com]).map(|p| (p[0], p[1])).collect();
                chart.draw_series(std::iter::once(PathElement::new(path, COM.mix(0.8).stroke_width(2)))).map_err(e)?;
            }
            let arm = (3 * s.disk_px).max(6);
            chart.draw_series(std::iter::once(Cross::new((com[0], com[1]), arm, COM.stroke_width(3)))).map_err(e)?;
        }
        let text = ("sans-serif", (s.side as f64 * 0.03).clamp(12.0, 40.0));
        root.draw(&Text::new(format!("t = {:.1}", self.time), (MARGIN as i32 + 4, MARGIN as i32 + 2), text))
            .map_err(e)?;
        let n = format!("N = {}", self.x.len());
        let (w, _) = root.dim_in_pixel();
        let width = root.estimate_text_size(&n, &text.into_text_style(root)).map_err(e)?.0;
        root.draw(&Text::new(n, (w as i32 - MARGIN as i32 - 4 - width as i32, MARGIN as i32 + 2), text)).map_err(e)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Draws `pic` into an RGB buffer.
    fn rgb(pic: &FramePicture) -> (Vec<u8>, (u32, u32)) {
        let size = pic.size();
        let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
        super::super::render_rgb(&mut buf, size, pic).unwrap();
        (buf, size)
    }

    #[test]
    fn frames_are_even_and_disks_land_where_pixel_of_says() {
        // Three disks at known places in a circle of R = 20 d: each is a blue patch of the
        // disk's true radius centred on pixel_of(x) (within a pixel), and the image is even.
        let x = [[0.0, 0.0], [12.0, -5.0], [-7.5, 9.25]];
        for target in [300, 301, 640] {
            let pic = FramePicture {
                x: &x,
                container: Container::Circle(20.0),
                diameter: 1.0,
                time: 12.5,
                com: None,
                trail: &[],
                target_px: target,
            };
            let (buf, (w, h)) = rgb(&pic);
            assert!(w % 2 == 0 && h % 2 == 0, "{w}×{h}");
            assert!(pic.to_scale());
            let r_px = 0.5 * pic.px_per_unit();
            for p in x {
                let (cx, cy) = pic.pixel_of(p);
                let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
                for row in (cy - 2.0 * r_px) as u32..(cy + 2.0 * r_px) as u32 {
                    for col in (cx - 2.0 * r_px) as u32..(cx + 2.0 * r_px) as u32 {
                        let i = 3 * (row * w + col) as usize;
                        if buf[i..i + 3] == [DISK.0, DISK.1, DISK.2] {
                            (sx, sy, n) = (sx + col as f64, sy + row as f64, n + 1.0);
                        }
                    }
                }
                assert!((sx / n - cx).abs() < 1.0 && (sy / n - cy).abs() < 1.0, "{p:?}: {} {}", sx / n, sy / n);
                // The patch's area is π r² within the rasterisation of its edge (2πr pixels).
                let area = std::f64::consts::PI * r_px * r_px;
                assert!((n - area).abs() < 2.0 * std::f64::consts::PI * r_px, "{p:?}: {n} px, π r² = {area}");
            }
        }
    }

    #[test]
    fn the_centre_of_mass_is_a_red_cross_at_its_pixel() {
        let x = [[5.0, 5.0]];
        let trail = [[10.0, 10.0], [15.0, 18.0]];
        let pic = FramePicture {
            x: &x,
            container: Container::Square(30.0),
            diameter: 1.0,
            time: 0.0,
            com: Some([20.0, 22.0]),
            trail: &trail,
            target_px: 400,
        };
        let (buf, (w, _)) = rgb(&pic);
        let (cx, cy) = pic.pixel_of([20.0, 22.0]);
        let i = 3 * (cy.round() as u32 * w + cx.round() as u32) as usize;
        assert_eq!(buf[i..i + 3], [COM.0, COM.1, COM.2], "the cross's centre at ({cx}, {cy})");
    }
}
