//! Figures (PNG and SVG) drawn with plotters: snapshots to scale, profiles with error bars,
//! the centre-of-mass PDF against its Gaussian, the autocorrelation against its fit.
//! Text uses the embedded DejaVu Sans (assets/, Bitstream Vera licence), so figures need no
//! system fonts.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// A failed figure.
#[derive(Debug, thiserror::Error)]
#[error("figure {path}: {what}")]
pub struct PlotError {
    /// Output file.
    pub path: String,
    /// What went wrong.
    pub what: String,
}

fn register_font() {
    REGISTER.call_once(|| {
        // Registration fails only if the bytes are not a font; they are compiled in.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Something that can draw itself on any plotters backend.
pub trait Figure {
    /// Draws onto `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Draws one figure as `stem.png` and `stem.svg` in `dir`, each written to a temporary name
/// first and renamed into place.
pub fn both(dir: &Path, stem: &str, size: (u32, u32), fig: &impl Figure) -> Result<(), PlotError> {
    register_font();
    let err = |p: &Path, what: String| PlotError { path: p.display().to_string(), what };
    let png = dir.join(format!("{stem}.png"));
    let tmp_png = dir.join(format!(".{stem}.tmp.png"));
    {
        let root = BitMapBackend::new(&tmp_png, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&png, e.to_string()))?;
        fig.draw(&root).map_err(|e| err(&png, e))?;
        root.present().map_err(|e| err(&png, e.to_string()))?;
    }
    std::fs::rename(&tmp_png, &png).map_err(|e| err(&png, e.to_string()))?;
    let svg = dir.join(format!("{stem}.svg"));
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&svg, e.to_string()))?;
        fig.draw(&root).map_err(|e| err(&svg, e))?;
        root.present().map_err(|e| err(&svg, e.to_string()))?;
    }
    crate::io::atomic::write(&svg, text.as_bytes()).map_err(|e| err(&svg, e.to_string()))?;
    Ok(())
}

/// The smallest and largest finite values, widened by `pad` on each side: an axis range.
/// (±∞, the empty range, when there is no finite value.)
pub fn padded_range(values: impl IntoIterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    (lo - pad, hi + pad)
}

/// An x–y chart as a figure.
pub struct XyFigure<'a> {
    /// Axes.
    pub axes: Axes<'a>,
    /// Series.
    pub series: Vec<Series<'a>>,
    /// Horizontal reference lines (y values) drawn dashed-grey.
    pub hlines: Vec<f64>,
    /// Where the legend goes.
    pub legend: Legend,
}

/// Position of a chart's legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Legend {
    /// Middle right.
    MiddleRight,
    /// Upper left.
    UpperLeft,
    /// Upper right.
    UpperRight,
    /// Lower left.
    LowerLeft,
    /// Lower right.
    LowerRight,
    /// No legend.
    Hidden,
}

impl Figure for XyFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        xy_chart(root, &self.axes, &self.series, &self.hlines, self.legend)
    }
}

/// A figure with a smaller one drawn over part of it (e.g. k_max(ln Λ) inside k(f)).
pub struct InsetFigure<A, B> {
    /// The main figure.
    pub main: A,
    /// The inset.
    pub inset: B,
    /// Where the inset goes, as fractions of the main area: (left, top, width, height).
    pub at: (f64, f64, f64, f64),
}

impl<A: Figure, B: Figure> Figure for InsetFigure<A, B> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        self.main.draw(root)?;
        let (w, h) = root.dim_in_pixel();
        let (l, t, fw, fh) = self.at;
        let sub = root
            .clone()
            .shrink(((l * w as f64) as u32, (t * h as f64) as u32), ((fw * w as f64) as u32, (fh * h as f64) as u32));
        sub.fill(&WHITE).map_err(|e| e.to_string())?;
        self.inset.draw(&sub)?;
        // A frame around the inset.
        let (sw, sh) = sub.dim_in_pixel();
        sub.draw(&Rectangle::new([(0, 0), (sw as i32 - 1, sh as i32 - 1)], BLACK.stroke_width(1)))
            .map_err(|e| e.to_string())
    }
}

/// Figures of one kind side by side in a row.
pub struct Panels<F> {
    /// The panels, left to right.
    pub panels: Vec<F>,
}

impl<F: Figure> Figure for Panels<F> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        for (p, a) in self.panels.iter().zip(&areas) {
            p.draw(a)?;
        }
        Ok(())
    }
}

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
    /// Its side.
    pub inset_side: f64,
}

impl Figure for SnapshotFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        snapshot(root, self.title, self.x, self.radius, self.diameter, self.inset_at, self.inset_side)
    }
}

/// A series of points with symmetric error bars.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// x values.
    pub x: &'a [f64],
    /// y values.
    pub y: &'a [f64],
    /// y errors (empty for none).
    pub err: &'a [f64],
    /// Colour.
    pub color: RGBColor,
    /// How the series is drawn.
    pub style: Style,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Points, with error bars when given.
    Points,
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
}

/// Axis ranges and labels of an x–y chart.
pub struct Axes<'a> {
    /// Title.
    pub title: &'a str,
    /// x label.
    pub x_label: &'a str,
    /// y label.
    pub y_label: &'a str,
    /// x range.
    pub x: (f64, f64),
    /// y range.
    pub y: (f64, f64),
}

/// Draws an x–y chart of several series (points with error bars or lines) on any backend.
pub fn xy_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    axes: &Axes,
    series: &[Series],
    hlines: &[f64],
    legend: Legend,
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(root)
        .caption(axes.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(axes.x.0..axes.x.1, axes.y.0..axes.y.1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(axes.x_label)
        .y_desc(axes.y_label)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    for &h in hlines {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(axes.x.0, h), (axes.x.1, h)],
                6,
                4,
                RGBColor(120, 120, 120).stroke_width(1),
            ))
            .map_err(|e| e.to_string())?;
    }
    for s in series {
        let color = s.color;
        let pts: Vec<(f64, f64)> =
            s.x.iter().zip(s.y).filter(|(a, b)| a.is_finite() && b.is_finite()).map(|(a, b)| (*a, *b)).collect();
        if s.style == Style::Line {
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        } else if s.style == Style::Dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 7, y)], color.stroke_width(2)));
        } else {
            if !s.err.is_empty() {
                let bars: Vec<(f64, f64, f64)> =
                    s.x.iter()
                        .zip(s.y)
                        .zip(s.err)
                        .filter(|((a, b), e)| a.is_finite() && b.is_finite() && e.is_finite())
                        .map(|((a, b), e)| (*a, *b - *e, *b + *e))
                        .collect();
                chart
                    .draw_series(
                        bars.into_iter()
                            .map(|(x, lo, hi)| ErrorBar::new_vertical(x, lo, 0.5 * (lo + hi), hi, color.filled(), 5)),
                    )
                    .map_err(|e| e.to_string())?;
            }
            chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled())))
                .map_err(|e| e.to_string())?
                .label(s.label)
                .legend(move |(x, y)| Circle::new((x + 9, y), 4, color.filled()));
        }
    }
    let position = match legend {
        Legend::Hidden => return Ok(()),
        Legend::MiddleRight => SeriesLabelPosition::MiddleRight,
        Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        Legend::UpperRight => SeriesLabelPosition::UpperRight,
        Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
        Legend::LowerRight => SeriesLabelPosition::LowerRight,
    };
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws disks to scale inside the circle of radius `radius`, with an inset magnifying a
/// square of side `inset_side` centred at `inset_at` (e.g. on the cluster edge).
pub fn snapshot<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x: &[[f64; 2]],
    radius: f64,
    diameter: f64,
    inset_at: [f64; 2],
    inset_side: f64,
) -> Result<(), String> {
    let (w, h) = root.dim_in_pixel();
    let side = w.min(h) as f64;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(10)
        .build_cartesian_2d(-radius..radius, -radius..radius)
        .map_err(|e| e.to_string())?;
    let px_per_unit = (side - 60.0) / (2.0 * radius);
    let disk_px = ((0.5 * diameter * px_per_unit).round() as i32).max(1);
    chart
        .draw_series(std::iter::once(Circle::new((0.0, 0.0), (radius * px_per_unit) as i32, BLACK.stroke_width(2))))
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(x.iter().map(|p| Circle::new((p[0], p[1]), disk_px, RGBColor(30, 80, 160).filled())))
        .map_err(|e| e.to_string())?;
    let half = 0.5 * inset_side;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(inset_at[0] - half, inset_at[1] - half), (inset_at[0] + half, inset_at[1] + half)],
            RED.stroke_width(2),
        )))
        .map_err(|e| e.to_string())?;
    // Inset in the lower-right corner, a third of the figure wide.
    let iw = (w as f64 * 0.34) as u32;
    let inset = root.margin(h - iw - 8, 8, w - iw - 8, 8);
    inset.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut ic = ChartBuilder::on(&inset)
        .build_cartesian_2d(inset_at[0] - half..inset_at[0] + half, inset_at[1] - half..inset_at[1] + half)
        .map_err(|e| e.to_string())?;
    let ipx = iw as f64 / inset_side;
    let r_in = ((0.5 * diameter * ipx).round() as i32).max(1);
    ic.draw_series(
        x.iter()
            .filter(|p| (p[0] - inset_at[0]).abs() < half + diameter && (p[1] - inset_at[1]).abs() < half + diameter)
            .map(|p| Circle::new((p[0], p[1]), r_in, RGBColor(30, 80, 160).filled())),
    )
    .map_err(|e| e.to_string())?;
    inset
        .draw(&Rectangle::new([(0, 0), (iw as i32 - 1, iw as i32 - 1)], RED.stroke_width(2)))
        .map_err(|e| e.to_string())?;
    Ok(())
}
