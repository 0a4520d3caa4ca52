//! Plots of reports: figures of one or more panels written as SVG and PNG with plotters (the
//! text with the bundled DejaVu Sans, `assets/`, so no system fonts are needed).
//!
//! A [`Chart`] is plain data — a title and its [`Panel`]s, each with its axes, curves and
//! labelled reference lines — rendered to either format by the same drawing code. Signals
//! share a panel only when they share a unit ([`Chart::by_unit`]): a y axis is labelled with
//! its one unit. Logarithmic axes (spectra) span whole decades labelled `10⁻²`, with minor
//! ticks at 2…9 (see [`axis`]).

pub mod axis;

use axis::Axis;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// How a curve is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    Line,
    /// Markers at the points as well as the line (sparse data such as Campbell speeds).
    LineMarkers,
    /// A thin dashed grey line: a reference (the undeformed mesh under a mode shape).
    Reference,
    /// Dots at the points, no line (a mesh's nodes).
    Markers,
}

/// One curve of a panel, named in the panel's legend.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub style: Style,
}

/// A reference line labelled where it leaves the panel (a Campbell diagram's 1P, 3P, …):
/// thin, grey, not in the legend, and not widening the panel's ranges.
#[derive(Clone, Debug)]
pub struct Guide {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

/// One set of axes.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Drawn above the panel (empty: none).
    pub title: String,
    /// Axis titles with their units: `t [s]`, `[m/s^2]`.
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub guides: Vec<Guide>,
    pub log_x: bool,
    pub log_y: bool,
    /// The legend to the right of the axes rather than over them (many curves).
    pub legend_outside: bool,
}

/// A figure: a title over panels laid out in `columns` columns.
#[derive(Clone, Debug)]
pub struct Chart {
    pub title: String,
    pub panels: Vec<Panel>,
    pub columns: usize,
}

/// A signal for [`Chart::by_unit`]: its name, unit and samples.
pub struct Trace {
    pub name: String,
    pub unit: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

/// Width of a figure's column \[px\], and the height of a lone panel and of a panel among
/// several \[px\].
const WIDTH: u32 = 900;
const LONE_HEIGHT: u32 = 560;
const PANEL_HEIGHT: u32 = 320;
/// Height of the figure's title band \[px\].
const TITLE_HEIGHT: u32 = 36;
/// Width kept for a legend outside the axes \[px\].
const LEGEND_WIDTH: u32 = 250;
/// Legends with more entries than this hide the plot: the CSV names the curves.
const MAX_LEGEND: usize = 30;

static FONT: std::sync::Once = std::sync::Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The bundled font always parses; without it text is simply not drawn.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, include_bytes!("../../assets/DejaVuSans.ttf"));
    });
}

const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
const GUIDE: RGBColor = RGBColor(110, 110, 110);

type DrawResult = Result<(), String>;

/// The parts of a polyline inside the rectangle `[x0, x1] × [y0, y1]` (in drawing space):
/// each segment clipped by Liang–Barsky; non-finite points break the line.
fn clip(points: &[(f64, f64)], (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    let finish = |current: &mut Vec<(f64, f64)>, pieces: &mut Vec<Vec<(f64, f64)>>| {
        if !current.is_empty() {
            pieces.push(std::mem::take(current));
        }
    };
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
            finish(&mut current, &mut pieces);
            continue;
        }
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for (p, q) in [(-dx, a.0 - x0), (dx, x1 - a.0), (-dy, a.1 - y0), (dy, y1 - a.1)] {
            if p == 0.0 {
                if q < 0.0 {
                    visible = false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t0 > t1 {
            finish(&mut current, &mut pieces);
            continue;
        }
        let pa = (a.0 + t0 * dx, a.1 + t0 * dy);
        let pb = (a.0 + t1 * dx, a.1 + t1 * dy);
        if current.is_empty() || t0 > 0.0 {
            finish(&mut current, &mut pieces);
            current.push(pa);
        }
        current.push(pb);
        if t1 < 1.0 {
            finish(&mut current, &mut pieces);
        }
    }
    finish(&mut current, &mut pieces);
    // A lone point (one sample) is kept as a piece of one point, for its marker.
    if points.len() == 1 && points[0].0.is_finite() && points[0].1.is_finite() && inside(points[0]) {
        pieces.push(vec![points[0]]);
    }
    pieces
}

/// The pieces of a curve inside the panel, in data units.
fn visible(xa: &Axis, ya: &Axis, x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let pts: Vec<(f64, f64)> = x.iter().zip(y).map(|(a, b)| (xa.to_view(*a), ya.to_view(*b))).collect();
    clip(&pts, xa.view(), ya.view())
        .into_iter()
        .map(|piece| piece.into_iter().map(|(a, b)| (xa.from_view(a), ya.from_view(b))).collect())
        .collect()
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> DrawResult {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let xa = Axis::over(p.series.iter().flat_map(|s| s.x.iter().copied()), p.log_x);
    let ya = if p.series.is_empty() {
        Axis::over(p.guides.iter().flat_map(|g| g.y.iter().copied()), p.log_y)
    } else {
        Axis::over(p.series.iter().flat_map(|s| s.y.iter().copied()), p.log_y)
    };
    let mut builder = ChartBuilder::on(area);
    builder.margin(10).x_label_area_size(42).y_label_area_size(74);
    if p.legend_outside {
        builder.margin_right(LEGEND_WIDTH);
    }
    if !p.title.is_empty() {
        builder.caption(&p.title, ("sans-serif", 16));
    }
    let mut chart = builder.build_cartesian_2d(xa, ya).map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .x_label_formatter(&|v: &f64| xa.label(*v))
        .y_label_formatter(&|v: &f64| ya.label(*v))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .bold_line_style(RGBColor(205, 205, 205))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(err)?;
    for g in &p.guides {
        let pieces = visible(&xa, &ya, &g.x, &g.y);
        for piece in &pieces {
            chart.draw_series(LineSeries::new(piece.clone(), GUIDE.stroke_width(1))).map_err(err)?;
        }
        // The label where the line leaves the panel (its last visible point), set inside.
        if let Some(&(x, y)) = pieces.last().and_then(|piece| piece.last()) {
            let (px, py) = chart.backend_coord(&(x, y));
            let style = TextStyle::from(("sans-serif", 12).into_font()).color(&GUIDE);
            let (w, _) = area.estimate_text_size(&g.label, &style).map_err(err)?;
            let at = (px - w as i32 - 3, py + 3);
            area.draw(&Text::new(g.label.clone(), (at.0 - area.get_base_pixel().0, at.1 - area.get_base_pixel().1), style)).map_err(err)?;
        }
    }
    let mut labelled = 0;
    for (k, s) in p.series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let pieces = visible(&xa, &ya, &s.x, &s.y);
        let style = match s.style {
            Style::Reference => RGBColor(150, 150, 150).stroke_width(1),
            _ => colour.stroke_width(2),
        };
        // One legend entry per curve, on its first piece (an empty one if nothing shows).
        let mut first = true;
        let mut pieces_or_empty = pieces.clone();
        if pieces_or_empty.is_empty() {
            pieces_or_empty.push(Vec::new());
        }
        if s.style == Style::Markers {
            pieces_or_empty = vec![Vec::new()];
            let (xr, yr) = (xa.view(), ya.view());
            let inside = s.x.iter().zip(&s.y).map(|(x, y)| (*x, *y)).filter(|(x, y)| {
                let (vx, vy) = (xa.to_view(*x), ya.to_view(*y));
                vx >= xr.0 && vx <= xr.1 && vy >= yr.0 && vy <= yr.1
            });
            chart.draw_series(inside.map(|p| Circle::new(p, 2, colour.filled()))).map_err(err)?;
        }
        for piece in pieces_or_empty {
            let drawn = match s.style {
                Style::Reference => chart.draw_series(DashedLineSeries::new(piece, 6, 4, style)).map_err(err)?,
                Style::Markers => {
                    let drawn = chart.draw_series(LineSeries::new(piece, style)).map_err(err)?;
                    drawn.label(s.name.clone()).legend(move |(x, y)| Circle::new((x + 9, y), 3, colour.filled()));
                    labelled += 1;
                    first = false;
                    continue;
                }
                _ => chart.draw_series(LineSeries::new(piece, style)).map_err(err)?,
            };
            if first {
                first = false;
                labelled += 1;
                drawn.label(s.name.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
            }
        }
        if s.style == Style::LineMarkers {
            for piece in &pieces {
                chart.draw_series(piece.iter().map(|p| Circle::new(*p, 3, colour.filled()))).map_err(err)?;
            }
        }
    }
    if labelled > 0 && labelled <= MAX_LEGEND {
        if p.legend_outside {
            // plotters keeps its legend inside the axes: this one is drawn beside them.
            let (xr, yr) = chart.plotting_area().get_pixel_range();
            let base = area.get_base_pixel();
            let (x0, y0) = (xr.end - base.0 + 14, yr.start - base.1 + 6);
            for (k, s) in p.series.iter().enumerate() {
                let colour = COLOURS[k % COLOURS.len()];
                let y = y0 + 16 * k as i32;
                match s.style {
                    Style::Markers => area.draw(&Circle::new((x0 + 9, y), 3, colour.filled())).map_err(err)?,
                    Style::Reference => area.draw(&PathElement::new(vec![(x0, y), (x0 + 18, y)], RGBColor(150, 150, 150))).map_err(err)?,
                    _ => area.draw(&PathElement::new(vec![(x0, y), (x0 + 18, y)], colour.stroke_width(2))).map_err(err)?,
                }
                if s.style == Style::LineMarkers {
                    area.draw(&Circle::new((x0 + 9, y), 3, colour.filled())).map_err(err)?;
                }
                let style = TextStyle::from(("sans-serif", 12).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
                area.draw(&Text::new(s.name.clone(), (x0 + 24, y), style)).map_err(err)?;
            }
        } else {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .label_font(("sans-serif", 12))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(err)?;
        }
    }
    Ok(())
}

impl Chart {
    /// A figure of one panel.
    pub fn single(title: impl Into<String>, panel: Panel) -> Chart {
        Chart { title: title.into(), panels: vec![panel], columns: 1 }
    }

    /// A figure of the signals over a common x with one panel per unit, in the order the
    /// units first appear: signals of one unit share its axis (labelled `y_label(unit)`),
    /// different units never do.
    pub fn by_unit(
        title: impl Into<String>,
        x_label: &str,
        signals: Vec<Trace>,
        log: (bool, bool),
        y_label: impl Fn(&str) -> String,
    ) -> Chart {
        let mut panels: Vec<(String, Panel)> = Vec::new();
        for s in signals {
            let series = Series { name: s.name, x: s.x, y: s.y, style: Style::Line };
            match panels.iter_mut().find(|(u, _)| *u == s.unit) {
                Some((_, p)) => p.series.push(series),
                None => {
                    let panel = Panel {
                        x_label: x_label.to_string(),
                        y_label: y_label(&s.unit),
                        series: vec![series],
                        log_x: log.0,
                        log_y: log.1,
                        ..Default::default()
                    };
                    panels.push((s.unit, panel));
                }
            }
        }
        Chart { title: title.into(), panels: panels.into_iter().map(|(_, p)| p).collect(), columns: 1 }
    }

    /// The figure's size in pixels.
    fn size(&self) -> (u32, u32) {
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns).max(1) as u32;
        let legend = if self.panels.iter().any(|p| p.legend_outside) { LEGEND_WIDTH } else { 0 };
        let height = if self.panels.len() <= 1 { LONE_HEIGHT } else { PANEL_HEIGHT };
        (WIDTH * columns as u32 + legend, TITLE_HEIGHT + rows * height)
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> DrawResult {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let (title, body) = root.split_vertically(TITLE_HEIGHT);
        title.draw(&Text::new(self.title.clone(), (12, 8), ("sans-serif", 20).into_font())).map_err(err)?;
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns).max(1);
        for (area, panel) in body.split_evenly((rows, columns)).iter().zip(&self.panels) {
            draw_panel(area, panel)?;
        }
        root.present().map_err(err)?;
        Ok(())
    }

    /// The figure as an SVG document.
    pub fn svg(&self) -> Result<String, String> {
        register_font();
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, self.size()).into_drawing_area();
            self.draw(root)?;
        }
        Ok(out)
    }

    /// The figure as a PNG image.
    pub fn png(&self) -> Result<Vec<u8>, String> {
        register_font();
        let (w, h) = self.size();
        let mut rgb = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            self.draw(root)?;
        }
        encode_png(&rgb, w, h)
    }

    /// Writes `stem.svg` and `stem.png`, each whole or not at all; returns their paths.
    pub fn write(&self, batch: &mut super::files::Batch, stem: &Path) -> std::io::Result<Vec<std::path::PathBuf>> {
        let svg = stem.with_extension("svg");
        let png = stem.with_extension("png");
        batch.write(&svg, self.svg().map_err(std::io::Error::other)?.as_bytes())?;
        batch.write(&png, &self.png().map_err(std::io::Error::other)?)?;
        Ok(vec![svg, png])
    }
}

/// A unit as the factor of a product: `(m/s^2)` where the unit is a quotient or a power,
/// so that `(m/s^2)^2/Hz` reads right.
pub fn unit_factor(unit: &str) -> String {
    if unit.contains(['/', '*', '^', ' ']) {
        format!("({unit})")
    } else {
        unit.to_string()
    }
}

/// PNG bytes of an RGB buffer (plotters' own encoder writes only to files).
fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, String> {
    let img = image::RgbImage::from_raw(w, h, rgb.to_vec()).ok_or("the image buffer has the wrong size")?;
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).map_err(|e| e.to_string())?;
    Ok(out.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signal(name: &str, unit: &str, scale: f64) -> Trace {
        Trace { name: name.into(), unit: unit.into(), x: vec![0.0, 1.0, 2.0], y: vec![0.0, scale, 0.5 * scale] }
    }

    /// How many SVG `<text>` elements hold exactly `text`.
    fn texts(svg: &str, text: &str) -> usize {
        svg.split("</text>").filter(|t| t.rsplit('>').next().is_some_and(|c| c.trim() == text)).count()
    }

    #[test]
    fn svg_and_png_are_documents() {
        let c = Chart::by_unit("test", "t [s]", vec![signal("a", "m", 1.0)], (false, false), |u| format!("[{u}]"));
        let s = c.svg().unwrap();
        assert!(s.starts_with("<svg") && s.contains("t [s]"), "{}", &s[..200.min(s.len())]);
        let p = c.png().unwrap();
        assert_eq!(&p[..8], b"\x89PNG\r\n\x1a\n");
    }

    /// Three signals in two units: two panels (one y axis per unit), each with its legend;
    /// the metre signals share one axis.
    #[test]
    fn one_panel_per_unit() {
        let c = Chart::by_unit(
            "report",
            "t [s]",
            vec![signal("x_seat", "m", 1.0), signal("a_seat", "m/s^2", 30.0), signal("x_axle", "m", 0.1)],
            (false, false),
            |u| format!("[{u}]"),
        );
        assert_eq!(c.panels.len(), 2);
        let s = c.svg().unwrap();
        assert_eq!(texts(&s, "[m]"), 1, "one axis in metres");
        assert_eq!(texts(&s, "[m/s^2]"), 1, "one axis in m/s^2");
        assert_eq!(texts(&s, "t [s]"), 2, "an x axis per panel");
        for name in ["x_seat", "a_seat", "x_axle"] {
            assert_eq!(texts(&s, name), 1, "one legend entry for {name}");
        }
    }

    /// A log–log panel is labelled at the decades only.
    #[test]
    fn log_axes_label_decades() {
        let panel = Panel {
            x_label: "f [Hz]".into(),
            y_label: "PSD [m^2/Hz]".into(),
            series: vec![Series { name: "x".into(), x: vec![0.0, 0.5, 5.0, 50.0], y: vec![1.0, 1e-1, 1e-3, 0.0], style: Style::Line }],
            log_x: true,
            log_y: true,
            ..Default::default()
        };
        let s = Chart::single("psd", panel).svg().unwrap();
        for label in ["10⁻¹", "10⁰", "10¹", "10²", "10⁻³", "10⁻²"] {
            assert!(texts(&s, label) >= 1, "{label} missing");
        }
        // No label that is not a decade (plotters' own would read `0.0000001e-7`).
        let re_labels: Vec<&str> = s.split("</text>").filter_map(|t| t.rsplit('>').next()).map(str::trim).collect();
        assert!(re_labels.iter().all(|t| !t.contains("e-")), "{re_labels:?}");
    }

    #[test]
    fn clipping_keeps_the_inside() {
        // A line from inside to beyond the top is cut at the top edge.
        let pieces = clip(&[(0.0, 0.0), (2.0, 4.0)], (0.0, 10.0), (0.0, 2.0));
        assert_eq!(pieces, vec![vec![(0.0, 0.0), (1.0, 2.0)]]);
        // Leaving and coming back gives two pieces; a NaN breaks the line.
        let pieces = clip(&[(0.0, 1.0), (1.0, 3.0), (2.0, 1.0), (3.0, f64::NAN), (4.0, 1.0)], (0.0, 10.0), (0.0, 2.0));
        assert_eq!(pieces.len(), 2);
        assert!(clip(&[(0.0, 5.0), (1.0, 6.0)], (0.0, 10.0), (0.0, 2.0)).is_empty());
    }

    #[test]
    fn guides_are_labelled_not_in_legend() {
        let panel = Panel {
            x_label: "speed [rpm]".into(),
            y_label: "frequency [Hz]".into(),
            series: vec![Series { name: "mode".into(), x: vec![0.0, 10.0], y: vec![0.5, 0.6], style: Style::LineMarkers }],
            guides: vec![Guide { label: "3P".into(), x: vec![0.0, 10.0], y: vec![0.0, 0.5] }],
            ..Default::default()
        };
        let s = Chart::single("campbell", panel).svg().unwrap();
        assert_eq!(texts(&s, "3P"), 1);
        assert_eq!(texts(&s, "mode"), 1);
    }

    #[test]
    fn units_as_factors() {
        assert_eq!(unit_factor("m"), "m");
        assert_eq!(unit_factor("m/s^2"), "(m/s^2)");
    }
}
