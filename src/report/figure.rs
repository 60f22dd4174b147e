//! Figures: a plain description (panels, axes with units, series with styles and legend
//! labels) rendered by plotters to SVG and to PNG from the same code.
//!
//! Text is drawn with the vendored DejaVu Sans (`assets/DejaVuSans.ttf`, registered once as
//! `sans-serif` for the ab_glyph text renderer), so the PNGs look the same on every machine
//! and need no system fonts.

/// Pixel coordinates (plotters-backend's `BackendCoord`).
type BackendCoord = (i32, i32);
use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static FONT_REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();

/// Register the vendored font as `sans-serif` (once per process; later calls are free).
pub fn register_font() -> Result<(), String> {
    FONT_REGISTERED
        .get_or_init(|| {
            plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
                .map_err(|_| "assets/DejaVuSans.ttf is not a valid font".to_string())
        })
        .clone()
}

/// Colour-blind-safe palette (Okabe & Ito, "Color universal design", 2008), black first.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// Grey for reference curves.
pub const GREY: RGBColor = RGBColor(120, 120, 120);

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Marker {
    /// A circle.
    Circle,
    /// A square.
    Square,
    /// A triangle pointing up.
    TriangleUp,
    /// A triangle pointing down.
    TriangleDown,
    /// A diamond.
    Diamond,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A polyline of `width` pixels, solid or dashed.
    Line {
        /// Line width, pixels.
        width: u32,
        /// Dashed or solid.
        dashed: bool,
    },
    /// Markers only; `size` is the half-width in pixels.
    Markers {
        /// Marker shape.
        marker: Marker,
        /// Filled or outlined.
        filled: bool,
        /// Half-width, pixels.
        size: i32,
    },
    /// A thin polyline through markers.
    LineMarkers {
        /// Line width, pixels.
        width: u32,
        /// Marker shape.
        marker: Marker,
        /// Filled or outlined markers.
        filled: bool,
        /// Marker half-width, pixels.
        size: i32,
    },
}

/// One data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry; `None` keeps it out of the legend.
    pub label: Option<String>,
    /// Colour of line and markers.
    pub color: RGBColor,
    /// How the series is drawn.
    pub style: Style,
    /// Data points `(x, y)` in axis units.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A series with a legend entry.
    pub fn new(
        label: impl Into<String>,
        color: RGBColor,
        style: Style,
        points: Vec<(f64, f64)>,
    ) -> Self {
        Series {
            label: Some(label.into()),
            color,
            style,
            points,
        }
    }
}

/// An axis: label with the unit, and the range (`None`: from the data, padded by 4 %).
#[derive(Debug, Clone)]
pub struct Axis {
    /// Axis label, with the unit.
    pub label: String,
    /// Axis range `(min, max)` in axis units; `None`: from the data.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// An axis with `label` and `range`.
    pub fn new(label: impl Into<String>, range: Option<(f64, f64)>) -> Self {
        Axis {
            label: label.into(),
            range,
        }
    }
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegendAt {
    /// Upper right corner.
    UpperRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower right corner.
    LowerRight,
    /// Lower left corner.
    LowerLeft,
    /// Middle of the right edge.
    MiddleRight,
}

/// One chart.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// The data series, drawn in order.
    pub series: Vec<Series>,
    /// Where the legend goes.
    pub legend: LegendAt,
}

/// A figure: panels stacked in a grid of `columns`, written as `<stem>.svg` and `<stem>.png`.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File name without extension; the figure is written as `<stem>.svg` and `<stem>.png`.
    pub stem: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Number of panel columns.
    pub columns: usize,
    /// Size of one panel, pixels.
    pub panel_size: (u32, u32),
}

/// The I/O error inside a bitmap backend's error, which prints only its nested debug form
/// (`... ImageError(IoError(Custom { kind: Other, error: "No space left on device (os error
/// 28)" }))`): the quoted message when there is one, else the whole text.
fn io_reason(text: &str) -> String {
    ["error: \"", "message: \""]
        .iter()
        .find_map(|k| {
            let rest = &text[text.find(k)? + k.len()..];
            Some(rest[..rest.find('"')?].to_string())
        })
        .unwrap_or_else(|| text.to_string())
}

impl Figure {
    /// Total size in pixels.
    pub fn size(&self) -> (u32, u32) {
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        (
            self.panel_size.0 * cols as u32,
            self.panel_size.1 * rows as u32,
        )
    }

    /// Write `<stem>.svg` and `<stem>.png` into `dir` (each atomically); returns the names.
    pub fn write(&self, dir: &Path) -> Result<Vec<String>, String> {
        register_font()?;
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let size = self.size();
        let svg_name = format!("{}.svg", self.stem);
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            self.render(&root)?;
            root.present().map_err(|e| e.to_string())?;
        }
        let svg_path = dir.join(&svg_name);
        crate::output::write_atomic(&svg_path, svg.as_bytes())
            .map_err(|e| format!("{}: {e}", svg_path.display()))?;

        // The PNG is encoded into its temporary file by the bitmap backend (whose format
        // follows the name's extension), then synced and renamed as every other result file
        // (crate::output): a failed write leaves the PNG under its final name as it was.
        let png_name = format!("{}.png", self.stem);
        let png_path = dir.join(&png_name);
        let tmp = dir.join(format!(".{}.tmp{}.png", self.stem, std::process::id()));
        let drawn = (|| {
            let root = BitMapBackend::new(&tmp, size).into_drawing_area();
            self.render(&root)?;
            root.present().map_err(|e| io_reason(&e.to_string()))
        })();
        let synced = drawn.and_then(|_| {
            std::fs::File::open(&tmp)
                .and_then(|f| f.sync_all())
                .map_err(|e| e.to_string())
        });
        let moved =
            synced.and_then(|_| std::fs::rename(&tmp, &png_path).map_err(|e| e.to_string()));
        if let Err(e) = moved {
            let bytes = std::fs::metadata(&tmp).map(|m| m.len()).unwrap_or(0);
            let _ = std::fs::remove_file(&tmp);
            return Err(format!(
                "{}: {e} after writing {bytes} bytes of the PNG; the file is left as it was \
                 (the SVG {svg_name} is the new figure)",
                png_path.display()
            ));
        }
        Ok(vec![svg_name, png_name])
    }

    fn render<'a, DB: DrawingBackend + 'a>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let areas = root.split_evenly((rows, cols));
        for (p, a) in self.panels.iter().zip(&areas) {
            draw_panel(a, p)?;
        }
        Ok(())
    }
}

/// Tick labels with as many decimals as the range needs (about ten ticks), and no "-0".
fn tick_format(span: f64) -> impl Fn(&f64) -> String {
    let decimals = if span > 0.0 && span.is_finite() {
        (-(span / 10.0).log10().floor()).max(0.0) as usize
    } else {
        1
    };
    move |v: &f64| {
        let v = if v.abs() < 1e-9 * span { 0.0 } else { *v };
        format!("{v:.decimals$}")
    }
}

fn data_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-300 {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - d, hi + d);
    }
    let pad = 0.04 * (hi - lo);
    (lo - pad, hi + pad)
}

/// A marker element anchored at a coordinate (data coordinates in a chart, pixels in a
/// legend), drawn directly with the backend's primitives.
struct MarkerElem<C> {
    at: C,
    shape: Marker,
    filled: bool,
    size: i32,
    color: RGBColor,
}

impl<'b, C> PointCollection<'b, C> for &'b MarkerElem<C> {
    type Point = &'b C;
    type IntoIter = std::iter::Once<&'b C>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<C, DB: DrawingBackend> Drawable<DB> for MarkerElem<C> {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _parent_dim: (u32, u32),
    ) -> Result<(), plotters_backend::DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else {
            return Ok(());
        };
        let s = self.size;
        let style = ShapeStyle {
            color: self.color.to_rgba(),
            filled: self.filled,
            stroke_width: 2,
        };
        let pts: Vec<BackendCoord> = match self.shape {
            Marker::Circle => {
                return backend.draw_circle((x, y), s.max(1) as u32, &style, self.filled)
            }
            Marker::Square => vec![(-s, -s), (s, -s), (s, s), (-s, s)],
            Marker::TriangleUp => vec![(0, -s - 1), (s + 1, s), (-s - 1, s)],
            Marker::TriangleDown => vec![(0, s + 1), (s + 1, -s), (-s - 1, -s)],
            Marker::Diamond => vec![(0, -s - 1), (s + 1, 0), (0, s + 1), (-s - 1, 0)],
        };
        let mut pts: Vec<BackendCoord> = pts.into_iter().map(|(dx, dy)| (x + dx, y + dy)).collect();
        if self.filled {
            backend.fill_polygon(pts, &style)
        } else {
            pts.push(pts[0]);
            backend.draw_path(pts, &style)
        }
    }
}

fn marker_at<C>(at: C, shape: Marker, filled: bool, size: i32, color: RGBColor) -> MarkerElem<C> {
    MarkerElem {
        at,
        shape,
        filled,
        size,
        color,
    }
}

/// The legend sample of a series: a short line (solid or dashed), a marker, or both.
struct LegendElem {
    at: BackendCoord,
    style: Style,
    color: RGBColor,
}

impl<'b> PointCollection<'b, BackendCoord> for &'b LegendElem {
    type Point = &'b BackendCoord;
    type IntoIter = std::iter::Once<&'b BackendCoord>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<DB: DrawingBackend> Drawable<DB> for LegendElem {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        dim: (u32, u32),
    ) -> Result<(), plotters_backend::DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else {
            return Ok(());
        };
        let ls = |width: u32| ShapeStyle {
            color: self.color.to_rgba(),
            filled: false,
            stroke_width: width,
        };
        match self.style {
            Style::Line {
                width,
                dashed: true,
            } => {
                backend.draw_line((x, y), (x + 8, y), &ls(width))?;
                backend.draw_line((x + 13, y), (x + 21, y), &ls(width))
            }
            Style::Line {
                width,
                dashed: false,
            } => backend.draw_line((x, y), (x + 21, y), &ls(width)),
            Style::Markers {
                marker,
                filled,
                size,
            } => marker_at((x + 10, y), marker, filled, size, self.color).draw(
                std::iter::once((x + 10, y)),
                backend,
                dim,
            ),
            Style::LineMarkers {
                width,
                marker,
                filled,
                size,
            } => {
                backend.draw_line((x, y), (x + 21, y), &ls(width))?;
                marker_at((x + 10, y), marker, filled, size, self.color).draw(
                    std::iter::once((x + 10, y)),
                    backend,
                    dim,
                )
            }
        }
    }
}

fn draw_panel<'a, DB: DrawingBackend + 'a>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (x0, x1) = p
        .x
        .range
        .unwrap_or_else(|| data_range(p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0))));
    let (y0, y1) = p
        .y
        .range
        .unwrap_or_else(|| data_range(p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1))));
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 19))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let (fx, fy) = (tick_format(x1 - x0), tick_format(y1 - y0));
    chart
        .configure_mesh()
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_desc(p.x.label.as_str())
        .y_desc(p.y.label.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(err)?;
    let inside = |&(x, y): &(f64, f64)| {
        x.is_finite() && y.is_finite() && x >= x0 && x <= x1 && y >= y0 && y <= y1
    };
    // Lines are clamped to the plotting range so that a curve leaving it runs along the edge
    // instead of being drawn over the axes.
    let clamp = |&(x, y): &(f64, f64)| (x.clamp(x0, x1), y.clamp(y0, y1));
    let mut any_label = false;
    for s in &p.series {
        let color = s.color;
        let line = |w: u32| ShapeStyle {
            color: color.to_rgba(),
            filled: false,
            stroke_width: w,
        };
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|q| q.0.is_finite() && q.1.is_finite())
            .map(clamp)
            .collect();
        let anno = match s.style {
            Style::Line {
                width,
                dashed: false,
            } => Some(
                chart
                    .draw_series(LineSeries::new(pts, line(width)))
                    .map_err(err)?,
            ),
            Style::Line {
                width,
                dashed: true,
            } => Some(
                chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, line(width)))
                    .map_err(err)?,
            ),
            Style::Markers {
                marker,
                filled,
                size,
            } => Some(
                chart
                    .draw_series(
                        s.points
                            .iter()
                            .filter(|q| inside(q))
                            .map(|&q| marker_at(q, marker, filled, size, color)),
                    )
                    .map_err(err)?,
            ),
            Style::LineMarkers {
                width,
                marker,
                filled,
                size,
            } => {
                chart
                    .draw_series(LineSeries::new(pts, line(width)))
                    .map_err(err)?;
                Some(
                    chart
                        .draw_series(
                            s.points
                                .iter()
                                .filter(|q| inside(q))
                                .map(|&q| marker_at(q, marker, filled, size, color)),
                        )
                        .map_err(err)?,
                )
            }
        };
        if let (Some(a), Some(label)) = (anno, &s.label) {
            any_label = true;
            let st = s.style;
            a.label(label.as_str()).legend(move |at| LegendElem {
                at,
                style: st,
                color,
            });
        }
    }
    if any_label {
        let pos = match p.legend {
            LegendAt::UpperRight => SeriesLabelPosition::UpperRight,
            LegendAt::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendAt::LowerRight => SeriesLabelPosition::LowerRight,
            LegendAt::LowerLeft => SeriesLabelPosition::LowerLeft,
            LegendAt::MiddleRight => SeriesLabelPosition::MiddleRight,
        };
        chart
            .configure_series_labels()
            .position(pos)
            .margin(8)
            .legend_area_size(26)
            .background_style(WHITE.mix(0.88))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every style renders to SVG with its legend text and axis labels, through the same code
    /// as the PNG.
    #[test]
    fn renders_every_style() {
        let pts: Vec<(f64, f64)> = (0..10).map(|i| (i as f64, (i * i) as f64)).collect();
        let mut series = Vec::new();
        for (k, st) in [
            Style::Line {
                width: 2,
                dashed: false,
            },
            Style::Line {
                width: 1,
                dashed: true,
            },
            Style::Markers {
                marker: Marker::TriangleDown,
                filled: false,
                size: 4,
            },
            Style::LineMarkers {
                width: 1,
                marker: Marker::Square,
                filled: true,
                size: 3,
            },
        ]
        .into_iter()
        .enumerate()
        {
            series.push(Series::new(format!("s{k}"), PALETTE[k], st, pts.clone()));
        }
        let fig = Figure {
            stem: "t".into(),
            panels: vec![Panel {
                title: "T".into(),
                x: Axis::new("time (ms)", None),
                y: Axis::new("velocity (m/s)", Some((0.0, 50.0))),
                series,
                legend: LegendAt::UpperLeft,
            }],
            columns: 1,
            panel_size: (400, 300),
        };
        let dir = tempfile::tempdir().unwrap();
        let names = fig.write(dir.path()).unwrap();
        assert_eq!(names, vec!["t.svg", "t.png"]);
        let svg = std::fs::read_to_string(dir.path().join("t.svg")).unwrap();
        for s in ["s0", "s1", "s2", "s3", "time (ms)", "velocity (m/s)"] {
            assert!(svg.contains(s), "{s} missing from the SVG");
        }
        let png = std::fs::read(dir.path().join("t.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}
