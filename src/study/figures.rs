//! Figures of `repose reproduce`, drawn with plotters as PNG and SVG side by side: line
//! charts (profiles, positions over time) and maps of a per-cell field (2D tests), with a
//! colour bar. Text uses the Ubuntu font embedded by `epaint_default_fonts` (no system fonts
//! needed). Both are drawn into memory (plotters' RGB buffer, encoded as PNG by the `image`
//! crate the visualiser uses too; the SVG as a string) and written atomically: a figure
//! that fails to draw leaves no half-written file.

use std::error::Error;
use std::path::{Path, PathBuf};

use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// One curve of a line chart.
#[derive(Clone, Debug)]
pub struct Series {
    /// The legend: model and correction, e.g. "RP45-J, t = 0.5 s".
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Index into the palette.
    pub colour: usize,
    pub dashed: bool,
}

/// A line chart.
#[derive(Clone, Debug)]
pub struct Chart {
    pub title: String,
    /// Axis labels with units, e.g. "X (m)".
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Axis ranges; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
}

/// A map of one field on a grid of cell centres.
#[derive(Clone, Debug)]
pub struct Map {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// What the colour shows, with its unit, e.g. "H (m)".
    pub value_label: String,
    pub nx: usize,
    pub ny: usize,
    /// Extent of the cells: ((x_min, x_max), (y_min, y_max)).
    pub extent: ((f64, f64), (f64, f64)),
    /// `values[j * nx + i]`; NaN or ≤ `blank_below` is left white.
    pub values: Vec<f64>,
    pub blank_below: f64,
    /// Part of the extent to draw (default all).
    pub window: Option<((f64, f64), (f64, f64))>,
}

const PALETTE: [RGBColor; 9] = [
    RGBColor(0, 90, 181),
    RGBColor(220, 50, 32),
    RGBColor(0, 150, 70),
    RGBColor(150, 60, 170),
    RGBColor(230, 140, 0),
    RGBColor(0, 0, 0),
    RGBColor(0, 170, 200),
    RGBColor(140, 90, 40),
    RGBColor(130, 130, 130),
];

fn fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

type Res = Result<(), Box<dyn Error>>;

/// Writes `stem.png` and `stem.svg`; returns their paths.
pub fn write_chart(stem: &Path, c: &Chart) -> Result<Vec<PathBuf>, String> {
    write_both(stem, (900, 540), &|root| draw_chart(root, c), &|root| {
        draw_chart(root, c)
    })
}

/// Draws a figure of `size` pixels into memory with `bitmap` and `vector` (the same
/// drawing on plotters' two backends) and writes `stem.png` and `stem.svg` atomically.
fn write_both(
    stem: &Path,
    size: (u32, u32),
    bitmap: &dyn Fn(DrawingArea<BitMapBackend<'_>, Shift>) -> Res,
    vector: &dyn Fn(DrawingArea<SVGBackend<'_>, Shift>) -> Res,
) -> Result<Vec<PathBuf>, String> {
    fonts();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    bitmap(BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area())
        .map_err(|e| format!("{}: {e}", png.display()))?;
    let image = image::RgbImage::from_raw(size.0, size.1, rgb)
        .ok_or_else(|| format!("{}: the drawing has the wrong size", png.display()))?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| format!("{}: {e}", png.display()))?;
    let mut text = String::new();
    vector(SVGBackend::with_string(&mut text, size).into_drawing_area())
        .map_err(|e| format!("{}: {e}", svg.display()))?;
    for (path, data) in [(&png, bytes.get_ref().as_slice()), (&svg, text.as_bytes())] {
        crate::output::write_atomic(path, |w| w.write_all(data))
            .map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
    }
    Ok(vec![png, svg])
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo.is_nan() || hi.is_nan() || lo >= hi {
        return (lo - 0.5, lo + 0.5);
    }
    let pad = 0.04 * (hi - lo);
    (lo - pad, hi + pad)
}

fn draw_chart<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, c: &Chart) -> Res
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let xr = c
        .x_range
        .unwrap_or_else(|| range(c.series.iter().flat_map(|s| s.points.iter().map(|p| p.0))));
    let yr = c.y_range.unwrap_or_else(|| {
        range(c.series.iter().flat_map(|s| {
            s.points
                .iter()
                .filter(|p| p.0 >= xr.0 && p.0 <= xr.1)
                .map(|p| p.1)
        }))
    });
    let mut chart = axes(&root, &c.title, xr, yr)?;
    labelled(&mut chart, &c.x_label, &c.y_label)
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for s in &c.series {
        let colour = PALETTE[s.colour % PALETTE.len()];
        let style = colour.stroke_width(2);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0 >= xr.0 && p.0 <= xr.1)
            .collect();
        let legend = move |(x, y): (i32, i32)| {
            PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2))
        };
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, style))?
                .label(&s.label)
                .legend(legend);
        } else {
            chart
                .draw_series(LineSeries::new(pts, style))?
                .label(&s.label)
                .legend(legend);
        }
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()?;
    Ok(())
}

/// The axes of a chart or a map over the ranges `x`, `y`, under its title, in the figures'
/// margins.
fn axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<Axes<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    ChartBuilder::on(area)
        .caption(title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
}

type Axes<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The mesh of `chart` with its axis labels in the figures' type sizes; the caller chooses
/// its lines and draws it.
fn labelled<'a, 'b, DB: DrawingBackend>(
    chart: &'b mut Axes<'a, DB>,
    x_label: &str,
    y_label: &str,
) -> MeshStyle<'a, 'b, RangedCoordf64, RangedCoordf64, DB> {
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17));
    mesh
}

/// The colour of `f` in [0, 1] on the sequential map the visualiser draws thickness and
/// speed with (viridis, `output::colormap`).
fn heat(f: f64) -> RGBColor {
    let [r, g, b] = crate::output::colormap::sequential(f);
    RGBColor(r, g, b)
}

/// Writes `stem.png` and `stem.svg` of a map (blocks of cells averaged to at most 240 × 160).
pub fn write_map(stem: &Path, m: &Map) -> Result<Vec<PathBuf>, String> {
    write_both(stem, (900, 620), &|root| draw_map(root, m), &|root| {
        draw_map(root, m)
    })
}

fn draw_map<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, m: &Map) -> Res
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let ((x0, x1), (y0, y1)) = m.extent;
    let ((wx0, wx1), (wy0, wy1)) = m.window.unwrap_or(m.extent);
    let (dx, dy) = ((x1 - x0) / m.nx as f64, (y1 - y0) / m.ny as f64);
    let (i0, i1) = (
        ((wx0 - x0) / dx).floor().max(0.0) as usize,
        (((wx1 - x0) / dx).ceil() as usize).min(m.nx),
    );
    let (j0, j1) = (
        ((wy0 - y0) / dy).floor().max(0.0) as usize,
        (((wy1 - y0) / dy).ceil() as usize).min(m.ny),
    );
    let (bx, by) = (
        (i1 - i0).div_ceil(240).max(1),
        (j1 - j0).div_ceil(160).max(1),
    );
    let vmax = m
        .values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let (areas, bar) = root.split_horizontally(790);
    let mut chart = axes(&areas, &m.title, (wx0, wx1), (wy0, wy1))?;
    labelled(&mut chart, &m.x_label, &m.y_label)
        .disable_mesh()
        .draw()?;
    let mut rects = Vec::new();
    for jb in (j0..j1).step_by(by) {
        for ib in (i0..i1).step_by(bx) {
            let (mut sum, mut n) = (0.0, 0);
            for j in jb..(jb + by).min(j1) {
                for i in ib..(ib + bx).min(i1) {
                    let v = m.values[j * m.nx + i];
                    if v.is_finite() {
                        sum += v;
                        n += 1;
                    }
                }
            }
            let v = if n > 0 { sum / n as f64 } else { f64::NAN };
            if v.is_finite() && v > m.blank_below {
                let xa = x0 + ib as f64 * dx;
                let ya = y0 + jb as f64 * dy;
                rects.push(Rectangle::new(
                    [(xa, ya), (xa + bx as f64 * dx, ya + by as f64 * dy)],
                    heat(v / vmax.max(f64::MIN_POSITIVE)).filled(),
                ));
            }
        }
    }
    chart.draw_series(rects)?;
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(50)
        .margin_bottom(62)
        .margin_right(8)
        .y_label_area_size(54)
        .caption(&m.value_label, ("sans-serif", 15))
        .build_cartesian_2d(0.0..1.0, 0.0..vmax.max(f64::MIN_POSITIVE))?;
    cb.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .label_style(("sans-serif", 13))
        .draw()?;
    cb.draw_series((0..100).map(|k| {
        let (a, b) = (k as f64 / 100.0 * vmax, (k + 1) as f64 / 100.0 * vmax);
        Rectangle::new([(0.0, a), (1.0, b)], heat(k as f64 / 99.0).filled())
    }))?;
    root.present()?;
    Ok(())
}
