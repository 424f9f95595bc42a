//! Figures (PNG and SVG) drawn with plotters: snapshots to scale, profiles with error bars,
//! the centre-of-mass PDF against its Gaussian, the autocorrelation against its fit.
//! Text uses the embedded DejaVu Sans (assets/, Bitstream Vera licence), so figures need no
//! system fonts.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub use crate::error::PlotError;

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

mod frame;
mod snapshot;
pub use frame::{Container, FramePicture};
pub use snapshot::SnapshotFigure;

/// Draws `fig` on white into `buf`, an RGB8 image of `size` (3 bytes per pixel, rows from the
/// top): the pixels a PNG of the figure holds, for movies.
pub fn render_rgb(buf: &mut [u8], size: (u32, u32), fig: &impl Figure) -> Result<(), String> {
    register_font();
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    fig.draw(&root)?;
    root.present().map_err(|e| e.to_string())
}

/// Encodes an RGB8 image as PNG bytes.
pub fn png_bytes(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, String> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| e.to_string())?;
    Ok(out)
}

/// Draws one figure as a single PNG or SVG file (by its extension), written atomically.
pub fn one(path: &Path, size: (u32, u32), fig: &impl Figure) -> Result<(), PlotError> {
    let err = |what: String| PlotError { path: path.display().to_string(), what };
    let bytes = match path.extension().and_then(|e| e.to_str()) {
        Some("png") => {
            let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
            render_rgb(&mut buf, size, fig).map_err(err)?;
            png_bytes(&buf, size).map_err(err)?
        }
        Some("svg") => {
            register_font();
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
                fig.draw(&root).map_err(err)?;
                root.present().map_err(|e| err(e.to_string()))?;
            }
            text.into_bytes()
        }
        _ => return Err(err("the file name must end in .png or .svg".into())),
    };
    crate::io::atomic::write(path, &bytes).map_err(|e| err(e.to_string()))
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

/// The circular wall of radius `r_px` pixels about `centre`, 2 px wide, on a white ground: a
/// ring of two filled circles (black at r + 1, white at r − 1). A filled circle is rasterised
/// span by span and stays round; a stroked one is drawn with notches at its four extremes.
pub fn wall_ring(centre: (f64, f64), r_px: i32) -> [Circle<(f64, f64), i32>; 2] {
    [Circle::new(centre, r_px + 1, BLACK.filled()), Circle::new(centre, r_px - 1, WHITE.filled())]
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
    /// Vertical reference lines (x values) drawn dashed-grey, e.g. the ends of a window.
    pub vlines: Vec<f64>,
    /// A logarithmic x axis (for ranges that span decades, such as N).
    pub log_x: bool,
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
    /// Outside the plotting area, in a band below the chart, so it can never cover data.
    Below,
    /// No legend.
    Hidden,
}

impl Figure for XyFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        xy_chart(root, self)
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
    /// Open points, with error bars when given: values whose bars are not reliable.
    Hollow,
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
}

/// Radius in pixels of an open point (a filled one is 3).
const HOLLOW_RADIUS: i32 = 4;

/// A range plotters can draw: `r` when its ends are finite and apart (and positive on a log
/// axis: the low end is clamped to the smallest positive f64 when drawn); one value widened to ±0.5 (×/÷ 2 on a log axis); otherwise the unit range.
fn drawable_range(r: (f64, f64), log: bool) -> (f64, f64) {
    let finite = r.0.is_finite() && r.1.is_finite() && (!log || r.0.max(r.1) > 0.0);
    match (finite, r.0 == r.1) {
        (true, false) => r,
        (true, true) if log => (r.0 / 2.0, r.0 * 2.0),
        (true, true) => (r.0 - 0.5, r.0 + 0.5),
        (false, _) if log => (1.0, 10.0),
        (false, _) => (0.0, 1.0),
    }
}

/// Axis ranges and labels of an x–y chart.
#[derive(Clone, Copy)]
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

/// A tick label: integers without a decimal point ("500", not "500.0"), other values with
/// the fewest digits that represent the tick, and scientific notation for very large or very
/// small magnitudes.
pub fn tick_label(v: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.1e}").replace(".0e", "e");
    }
    if (v - v.round()).abs() < 1e-9 * a.max(1.0) {
        return format!("{}", v.round() as i64);
    }
    for digits in 1..=6 {
        let s = format!("{v:.digits$}");
        if (s.parse::<f64>().unwrap_or(f64::NAN) - v).abs() <= 1e-9 * a {
            return s;
        }
    }
    format!("{v:.6}")
}

/// Splits a series into runs of finite points, so a line is not drawn across a gap (NaN).
fn finite_runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = vec![vec![]];
    for (a, b) in x.iter().zip(y) {
        if a.is_finite() && b.is_finite() {
            runs.last_mut().expect("never empty").push((*a, *b));
        } else if !runs.last().expect("never empty").is_empty() {
            runs.push(vec![]);
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// Draws an x–y chart of several series (points with error bars or lines) on any backend,
/// with a linear or a logarithmic x axis.
pub fn xy_chart<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &XyFigure) -> Result<(), String> {
    // A range with nothing to span (no finite data: ±∞ from `padded_range`, or one value)
    // would send plotters' tick search into an endless loop: draw a unit range instead.
    let (x, y) = (drawable_range(fig.axes.x, fig.log_x), drawable_range(fig.axes.y, false));
    let axes = &Axes { x, y, ..fig.axes };
    let (w, h) = root.dim_in_pixel();
    // A legend below the chart gets a band of its own, so it never covers data.
    let shown: Vec<&str> = fig.series.iter().filter(|s| !finite_runs(s.x, s.y).is_empty()).map(|s| s.label).collect();
    let columns = legend_columns(&shown, w);
    let legend_rows = if fig.legend == Legend::Below { (shown.len() as u32).div_ceil(columns) } else { 0 };
    let (area, legend_area) = if legend_rows > 0 {
        let (a, b) = root.split_vertically(h.saturating_sub(12 + 22 * legend_rows));
        (a, Some(b))
    } else {
        (root.clone(), None)
    };
    let (_, ah) = area.dim_in_pixel();
    // Fewer ticks on small panels (insets), so their labels do not crowd.
    let x_ticks = (w / 110).clamp(3, 10) as usize;
    let y_ticks = (ah / 60).clamp(3, 10) as usize;
    let small = ah < 320;
    let mut builder = ChartBuilder::on(&area);
    builder
        .caption(axes.title, ("sans-serif", if small { 16 } else { 22 }))
        .margin(if small { 6 } else { 12 })
        .x_label_area_size(if small { 38 } else { 45 })
        .y_label_area_size(if small { 55 } else { 70 });
    let font = ("sans-serif", if small { 13 } else { 15 });
    macro_rules! mesh_and_body {
        ($chart:expr) => {{
            let mut chart = $chart.map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(axes.x_label)
                .y_desc(axes.y_label)
                .x_labels(x_ticks)
                .y_labels(y_ticks)
                .x_label_formatter(&|v| tick_label(*v))
                .y_label_formatter(&|v| tick_label(*v))
                .label_style(font)
                .draw()
                .map_err(|e| e.to_string())?;
            chart_body(&mut chart, fig, axes, legend_area.as_ref().map(|a| (a, columns)))
        }};
    }
    if fig.log_x {
        let lo = axes.x.0.max(f64::MIN_POSITIVE);
        mesh_and_body!(builder.build_cartesian_2d((lo..axes.x.1).log_scale(), axes.y.0..axes.y.1))
    } else {
        mesh_and_body!(builder.build_cartesian_2d(axes.x.0..axes.x.1, axes.y.0..axes.y.1))
    }
}

/// Reference lines, series and legend of [`xy_chart`], for either kind of x axis.
fn chart_body<'a, DB: DrawingBackend + 'a, X: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    fig: &XyFigure,
    axes: &Axes,
    legend_band: Option<(&DrawingArea<DB, Shift>, u32)>,
) -> Result<(), String> {
    let grey = RGBColor(120, 120, 120).stroke_width(1);
    let inside = |v: f64, r: (f64, f64)| v >= r.0.min(r.1) && v <= r.0.max(r.1);
    for &y in fig.hlines.iter().filter(|&&y| inside(y, axes.y)) {
        chart
            .draw_series(DashedLineSeries::new(vec![(axes.x.0, y), (axes.x.1, y)], 6, 4, grey))
            .map_err(|e| e.to_string())?;
    }
    for &x in fig.vlines.iter().filter(|&&x| inside(x, axes.x)) {
        chart
            .draw_series(DashedLineSeries::new(vec![(x, axes.y.0), (x, axes.y.1)], 6, 4, grey))
            .map_err(|e| e.to_string())?;
    }
    let inline = !matches!(fig.legend, Legend::Below | Legend::Hidden);
    let mut below: Vec<(&str, RGBColor, Style)> = vec![];
    for s in &fig.series {
        let color = s.color;
        let runs = finite_runs(s.x, s.y);
        if runs.is_empty() {
            continue;
        }
        below.push((s.label, color, s.style));
        match s.style {
            Style::Line | Style::Dashed => {
                for (k, pts) in runs.into_iter().enumerate() {
                    let drawn = if s.style == Style::Line {
                        chart.draw_series(LineSeries::new(pts, color.stroke_width(2)))
                    } else {
                        chart.draw_series(DashedLineSeries::new(pts, 8, 5, color.stroke_width(2)))
                    }
                    .map_err(|e| e.to_string())?;
                    if k == 0 && inline {
                        let dash = if s.style == Style::Line { 18 } else { 7 };
                        drawn
                            .label(s.label)
                            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + dash, y)], color.stroke_width(2)));
                    }
                }
            }
            Style::Points | Style::Hollow => {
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
                            bars.into_iter().map(|(x, lo, hi)| {
                                ErrorBar::new_vertical(x, lo, 0.5 * (lo + hi), hi, color.filled(), 5)
                            }),
                        )
                        .map_err(|e| e.to_string())?;
                }
                let pts: Vec<(f64, f64)> = runs.into_iter().flatten().collect();
                let (mark, size) = if s.style == Style::Hollow {
                    // Open: a white disk under a ring, so that the error bar behind it does not
                    // fill it in.
                    chart
                        .draw_series(pts.iter().map(|&p| Circle::new(p, HOLLOW_RADIUS, WHITE.filled())))
                        .map_err(|e| e.to_string())?;
                    (color.stroke_width(2), HOLLOW_RADIUS)
                } else {
                    (color.filled(), 3)
                };
                let drawn = chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, size, mark)))
                    .map_err(|e| e.to_string())?;
                if inline {
                    drawn.label(s.label).legend(move |(x, y)| Circle::new((x + 9, y), 4, mark));
                }
            }
        }
    }
    let position = match fig.legend {
        Legend::Hidden => return Ok(()),
        Legend::Below => {
            let (area, columns) = legend_band.expect("split off with the band");
            return legend_below(area, &below, columns);
        }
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

/// Entries to a row of a legend below a chart `width` pixels wide: two, unless a label would
/// run into the next column (~8 px a character at the legend's 15 px font, after its 26 px
/// mark), then one.
fn legend_columns(labels: &[&str], width: u32) -> u32 {
    let col = (width as i32 - 100) / 2;
    if labels.iter().all(|l| 26 + 8 * l.chars().count() as i32 <= col) { 2 } else { 1 }
}

/// A legend in its own band under the chart, `columns` entries to a row (the
/// [`legend_columns`] that sized the band).
fn legend_below<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[(&str, RGBColor, Style)],
    columns: u32,
) -> Result<(), String> {
    let (w, _) = area.dim_in_pixel();
    let (columns, col) = (columns as i32, (w as i32 - 100) / columns as i32);
    for (k, (label, color, style)) in items.iter().enumerate() {
        let (x, y) = (80 + (k as i32 % columns) * col, 14 + (k as i32 / columns) * 22);
        let c = *color;
        match style {
            Style::Points => area.draw(&Circle::new((x + 9, y), 4, c.filled())),
            Style::Hollow => area.draw(&Circle::new((x + 9, y), HOLLOW_RADIUS, c.stroke_width(2))),
            Style::Line => area.draw(&PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))),
            Style::Dashed => area
                .draw(&PathElement::new(vec![(x, y), (x + 7, y)], c.stroke_width(2)))
                .and_then(|_| area.draw(&PathElement::new(vec![(x + 11, y), (x + 18, y)], c.stroke_width(2)))),
        }
        .map_err(|e| e.to_string())?;
        area.draw(&Text::new(label.to_string(), (x + 26, y - 8), ("sans-serif", 15))).map_err(|e| e.to_string())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_drop_needless_decimals() {
        assert_eq!(tick_label(500.0), "500");
        assert_eq!(tick_label(1000.0), "1000");
        assert_eq!(tick_label(0.25), "0.25");
        assert_eq!(tick_label(0.1 + 0.2), "0.3");
        assert_eq!(tick_label(-2.0), "-2");
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(2.5e7), "2.5e7");
        assert_eq!(tick_label(1e-5), "1e-5");
    }

    #[test]
    fn a_range_without_data_is_drawn_as_a_unit_range() {
        let none = padded_range([f64::NAN, f64::NEG_INFINITY], 0.5);
        assert_eq!(none, (f64::INFINITY, f64::NEG_INFINITY));
        assert_eq!(drawable_range(none, false), (0.0, 1.0));
        assert_eq!(drawable_range(none, true), (1.0, 10.0));
        assert_eq!(drawable_range((2.0, 2.0), false), (1.5, 2.5));
        assert_eq!(drawable_range((2.0, 2.0), true), (1.0, 4.0));
        assert_eq!(drawable_range((0.0, 5.0), true), (0.0, 5.0));
        assert_eq!(drawable_range((-2.0, -1.0), true), (1.0, 10.0));
        assert_eq!(drawable_range((-1.0, 3.0), false), (-1.0, 3.0));
        // A chart of series with no finite point draws (it hung in plotters' tick search).
        let dir = tempfile::tempdir().unwrap();
        let fig = XyFigure {
            axes: Axes { title: "empty", x_label: "x", y_label: "y", x: (0.0, 1.0), y: none },
            series: vec![Series {
                label: "s",
                x: &[0.5],
                y: &[f64::NAN],
                err: &[],
                color: RGBColor(0, 0, 0),
                style: Style::Points,
            }],
            hlines: vec![],
            vlines: vec![],
            log_x: false,
            legend: Legend::UpperRight,
        };
        both(dir.path(), "empty", (300, 200), &fig).unwrap();
        assert!(dir.path().join("empty.png").exists() && dir.path().join("empty.svg").exists());
    }

    #[test]
    fn lines_break_at_gaps() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let y = [1.0, f64::NAN, 2.0, 3.0, f64::NAN];
        assert_eq!(finite_runs(&x, &y), vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }
}
