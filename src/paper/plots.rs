//! The paper's Figs 5-12 redrawn from the co-simulated traces, as PNG files (plotters' bitmap
//! backend).
//!
//! Text goes through plotters' `ab_glyph` feature with a TrueType font read at run time from
//! Debian's fonts-dejavu-core, so the binary needs no fontconfig or freetype library. Traces are
//! decimated to two points (min and max) per pixel column before drawing: 30 001 points per case
//! become about 2 000, and no spike narrower than a pixel disappears.

use crate::master::closed_loop::Trace;
use crate::paper::CaseResult;
use fmu_controller::params::ControlCase;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, register_font};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The font every figure's text is drawn with.
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
/// The Debian package that installs [`FONT_PATH`].
pub const FONT_PACKAGE: &str = "fonts-dejavu-core";

/// The files [`write_figures`] writes, with their titles: the paper's captions. The text of the
/// paper carries no caption for Figs 6 and 7; theirs are taken from the sentence that introduces
/// them ("Figures 5 and 6 show the results of the displacement and its error ... Figure 7 shows
/// the control input").
pub const FIGURES: [(&str, &str); 8] = [
    (
        "fig05_displacement.png",
        "Fig. 5. Distance variations (solid line) for the reference trajectory (dotted line)",
    ),
    ("fig06_error.png", "Fig. 6. Displacement error e = x - xd"),
    ("fig07_control_input.png", "Fig. 7. Control input u"),
    (
        "fig08_friction.png",
        "Fig. 8. Friction variations (solid line) and estimates of the friction (dotted line)",
    ),
    (
        "fig09_friction_error.png",
        "Fig. 9. The friction estimate errors",
    ),
    (
        "fig10_normal_force.png",
        "Fig. 10. Variations of the normal force (dotted line) and its estimates \
         (θ₁ est.: dashed line, θ₂ est.: solid line)",
    ),
    (
        "fig11_mass.png",
        "Fig. 11. Variations of mass and its estimates",
    ),
    (
        "fig12_irms.png",
        "Fig. 12. Variations of integration of RMS error",
    ),
];

const WIDTH: u32 = 1400;
const PANEL_HEIGHT: u32 = 330;
const SMALL_PANEL_HEIGHT: u32 = 230;
const TITLE_HEIGHT: u32 = 50;
/// Room right of each plot for its legend, so that the legend never hides data.
const LEGEND_WIDTH: u32 = 270;
/// About the width of a plot area in pixels: the number of decimation buckets.
const PLOT_COLUMNS: usize = 1000;
/// A case whose largest |y| is below this share of the largest case's goes into a zoom panel,
/// where it would otherwise be a flat line under the large ones.
const ZOOM_RATIO: f64 = 0.25;

/// Colour of each case I-V (index case - 1): distinct also in greyscale order.
const CASE_COLORS: [RGBColor; 5] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(148, 103, 189),
    RGBColor(214, 39, 40),
];

/// How a line is drawn: the paper tells its signals apart by solid, dashed and dotted lines.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stroke {
    Solid,
    Dashed,
    Dotted,
}

/// One line of a panel, already decimated.
struct Series {
    label: String,
    color: RGBColor,
    stroke: Stroke,
    points: Vec<(f64, f64)>,
}

/// One plot: lines sharing the axes, plus the signals left out because they never change
/// (named in the legend only).
struct Panel {
    title: Option<String>,
    y_label: String,
    series: Vec<Series>,
    constants: Vec<Constant>,
}

/// A signal of one case that is constant over the run.
struct Constant {
    name: String,
    value: f64,
    case: ControlCase,
}

impl Panel {
    fn new(title: Option<String>, y_label: &str, series: Vec<Series>) -> Panel {
        Panel {
            title,
            y_label: y_label.into(),
            series,
            constants: Vec::new(),
        }
    }

    /// Legend notes for the constants: one per signal and value, naming its cases.
    fn notes(&self) -> Vec<String> {
        let mut groups: Vec<(&str, f64, Vec<&str>)> = Vec::new();
        for c in &self.constants {
            match groups.iter_mut().find(|g| g.0 == c.name && g.1 == c.value) {
                Some(g) => g.2.push(c.case.roman()),
                None => groups.push((&c.name, c.value, vec![c.case.roman()])),
            }
        }
        groups
            .into_iter()
            .map(|(name, value, cases)| format!("{}: {name} = {value} (fixed)", cases.join(", ")))
            .collect()
    }
}

struct Figure {
    file: &'static str,
    caption: &'static str,
    panels: Vec<Panel>,
    panel_height: u32,
    /// One y range for all panels, so that one case's panel compares with another's at a glance.
    shared_y: bool,
}

/// Writes Figs 5-12 (see [`FIGURES`]) into `out`; returns the files written.
pub fn write_figures(out: &Path, results: &[CaseResult]) -> Result<Vec<PathBuf>, String> {
    if results.is_empty() {
        return Err("no results to plot".into());
    }
    load_font()?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let figures = [
        fig05(results),
        fig06(results),
        fig07(results),
        fig08(results),
        fig09(results),
        fig10(results),
        fig11(results),
        fig12(results),
    ];
    figures.iter().map(|f| render(out, f)).collect()
}

/// Registers DejaVu Sans as plotters' "sans-serif", once per process.
fn load_font() -> Result<(), String> {
    static LOADED: OnceLock<Result<(), String>> = OnceLock::new();
    LOADED
        .get_or_init(|| {
            register_font(
                "sans-serif",
                FontStyle::Normal,
                read_font(Path::new(FONT_PATH))?,
            )
            .map_err(|_| format!("{FONT_PATH} is not a TrueType font plotters can read"))
        })
        .clone()
}

/// The bytes of the font file at `path`, for the life of the process.
fn read_font(path: &Path) -> Result<&'static [u8], String> {
    let bytes = std::fs::read(path).map_err(|e| {
        format!(
            "cannot read the plot font {} ({e}): install the Debian package {FONT_PACKAGE} \
             (scripts/setup.sh does)",
            path.display()
        )
    })?;
    // plotters keeps a registered font for the life of the process and wants it 'static: this
    // one buffer (about 750 kB, read once) is deliberately leaked.
    Ok(Box::leak(bytes.into_boxed_slice()))
}

/// Indices of the points that keep the shape of `y` when drawn `buckets` columns wide: the first
/// and last point, and in each of `buckets` consecutive runs of samples its minimum and maximum,
/// in sample order. Non-finite samples are never chosen. All indices when there are few points.
pub fn decimate(y: &[f64], buckets: usize) -> Vec<usize> {
    let n = y.len();
    if n <= 2 * buckets.max(1) {
        return (0..n).filter(|&i| y[i].is_finite()).collect();
    }
    let mut keep = vec![0];
    for b in 0..buckets {
        let (lo, hi) = (b * n / buckets, (b + 1) * n / buckets);
        let finite = (lo..hi).filter(|&i| y[i].is_finite());
        let Some(imin) = finite.clone().min_by(|&i, &j| y[i].total_cmp(&y[j])) else {
            continue;
        };
        let imax = finite
            .max_by(|&i, &j| y[i].total_cmp(&y[j]))
            .unwrap_or(imin);
        for i in [imin.min(imax), imin.max(imax)] {
            if keep.last() != Some(&i) {
                keep.push(i);
            }
        }
    }
    if keep.last() != Some(&(n - 1)) {
        keep.push(n - 1);
    }
    keep.retain(|&i| y[i].is_finite());
    keep
}

/// `column` of `trace` against t, decimated for drawing.
fn points(trace: &Trace, column: &str) -> Vec<(f64, f64)> {
    let t: Vec<f64> = trace.column("t").collect();
    let y: Vec<f64> = trace.column(column).collect();
    decimate(&y, PLOT_COLUMNS)
        .into_iter()
        .filter(|&i| t[i].is_finite())
        .map(|i| (t[i], y[i]))
        .collect()
}

/// The value of `column` if it never changes over the run (an estimate this case does not adapt).
fn constant_value(trace: &Trace, column: &str) -> Option<f64> {
    let mut values = trace.column(column);
    let first = values.next()?;
    values
        .all(|v| (v - first).abs() <= 1e-12 * first.abs().max(1.0))
        .then_some(first)
}

fn case_color(case: ControlCase) -> RGBColor {
    CASE_COLORS[case as usize]
}

fn case_series(r: &CaseResult, column: &str, stroke: Stroke, label: String) -> Series {
    Series {
        label,
        color: case_color(r.case),
        stroke,
        points: points(&r.trace, column),
    }
}

/// A plant signal that is the same in every case (reference, true M, true theta): black, dotted.
fn truth_series(r: &CaseResult, column: &str, label: &str) -> Series {
    Series {
        label: label.into(),
        color: BLACK,
        stroke: Stroke::Dotted,
        points: points(&r.trace, column),
    }
}

/// Largest |y| of a series (0 for an empty one).
fn extent(s: &Series) -> f64 {
    s.points.iter().fold(0.0, |m, p| m.max(p.1.abs()))
}

/// One panel with every case, and below it, if some cases are much smaller than the largest, a
/// second panel with only those at their own scale.
fn overlay_with_zoom(results: &[CaseResult], column: &str, y_label: &str) -> Vec<Panel> {
    let all: Vec<Series> = results
        .iter()
        .map(|r| case_series(r, column, Stroke::Solid, r.case.to_string()))
        .collect();
    let largest = all.iter().map(extent).fold(0.0, f64::max);
    let (small, zoomed): (Vec<Series>, Vec<&str>) = results
        .iter()
        .zip(&all)
        .filter(|(_, s)| extent(s) < ZOOM_RATIO * largest)
        .map(|(r, _)| {
            let s = case_series(r, column, Stroke::Solid, r.case.to_string());
            (s, r.case.roman())
        })
        .unzip();
    if small.is_empty() || small.len() == all.len() {
        return vec![Panel::new(None, y_label, all)];
    }
    vec![
        Panel::new(Some("all cases".into()), y_label, all),
        Panel::new(
            Some(format!("zoom on case(s) {}", zoomed.join(", "))),
            y_label,
            small,
        ),
    ]
}

/// One panel per case with `columns` (column, stroke, legend suffix) of that case.
fn per_case(results: &[CaseResult], y_label: &str, columns: &[(&str, Stroke, &str)]) -> Vec<Panel> {
    results
        .iter()
        .map(|r| {
            let title = format!("case {}", r.case.to_string());
            let mut panel = Panel::new(Some(title), y_label, Vec::new());
            for &(column, stroke, name) in columns {
                push_unless_constant(&mut panel, r, column, stroke, name);
            }
            panel
        })
        .collect()
}

/// Adds `column` of `r` to `panel`, or, if it is constant over the run, only a legend note:
/// five identical flat lines (unadapted estimates) would hide each other and the truth.
fn push_unless_constant(
    panel: &mut Panel,
    r: &CaseResult,
    column: &str,
    stroke: Stroke,
    name: &str,
) {
    match constant_value(&r.trace, column) {
        Some(value) => panel.constants.push(Constant {
            name: name.into(),
            value,
            case: r.case,
        }),
        None => panel.series.push(case_series(
            r,
            column,
            stroke,
            format!("{}: {name}", r.case.roman()),
        )),
    }
}

fn figure(index: usize, panels: Vec<Panel>, panel_height: u32) -> Figure {
    Figure {
        file: FIGURES[index].0,
        caption: FIGURES[index].1,
        shared_y: false,
        panels,
        panel_height,
    }
}

/// A figure of one panel per case ([`per_case`]) on a common y range.
fn per_case_figure(index: usize, panels: Vec<Panel>) -> Figure {
    Figure {
        shared_y: true,
        ..figure(index, panels, SMALL_PANEL_HEIGHT)
    }
}

fn fig05(results: &[CaseResult]) -> Figure {
    let mut series: Vec<Series> = results
        .iter()
        .map(|r| case_series(r, "x", Stroke::Solid, r.case.to_string()))
        .collect();
    series.push(truth_series(&results[0], "xd", "xd (reference)"));
    let panel = Panel::new(None, "displacement x [m]", series);
    figure(0, vec![panel], PANEL_HEIGHT * 2)
}

fn fig06(results: &[CaseResult]) -> Figure {
    let panels = overlay_with_zoom(results, "e", "error e [m]");
    figure(1, panels, PANEL_HEIGHT)
}

fn fig07(results: &[CaseResult]) -> Figure {
    let panels = per_case(results, "u [N]", &[("u", Stroke::Solid, "u")]);
    per_case_figure(2, panels)
}

fn fig08(results: &[CaseResult]) -> Figure {
    let columns = [
        ("F", Stroke::Solid, "F"),
        ("F_hat", Stroke::Dotted, "F_hat"),
    ];
    let mut panels = per_case(results, "friction [N]", &columns);
    // The estimate is drawn over the friction in black so that the two can be told apart.
    for panel in &mut panels {
        let dotted = panel
            .series
            .iter_mut()
            .filter(|s| s.stroke == Stroke::Dotted);
        dotted.for_each(|s| s.color = BLACK);
    }
    per_case_figure(3, panels)
}

fn fig09(results: &[CaseResult]) -> Figure {
    let columns = [("F_err", Stroke::Solid, "F - F_hat")];
    per_case_figure(4, per_case(results, "F - F_hat [N]", &columns))
}

fn fig10(results: &[CaseResult]) -> Figure {
    // theta = M0/M and theta2_hat estimates 1/M: with M0 = 1 kg both read on one axis.
    let truth = truth_series(&results[0], "theta", "θ = M0/M (plant)");
    let mut panel = Panel::new(None, "θ [-], θ₂ est. [1/kg]", vec![truth]);
    for r in results {
        push_unless_constant(&mut panel, r, "theta1_hat", Stroke::Dashed, "θ₁ est.");
        push_unless_constant(&mut panel, r, "theta2_hat", Stroke::Solid, "θ₂ est.");
    }
    figure(5, vec![panel], PANEL_HEIGHT * 2)
}

fn fig11(results: &[CaseResult]) -> Figure {
    let truth = truth_series(&results[0], "M", "M (plant)");
    let mut panel = Panel::new(None, "mass M [kg]", vec![truth]);
    for r in results {
        push_unless_constant(&mut panel, r, "M_hat", Stroke::Solid, "M est.");
    }
    figure(6, vec![panel], PANEL_HEIGHT * 2)
}

fn fig12(results: &[CaseResult]) -> Figure {
    let panels = overlay_with_zoom(results, "irms", "IRMS sqrt(∫e²dt / t) [m]");
    figure(7, panels, PANEL_HEIGHT)
}

/// (min, max) of t over every series of every panel.
fn x_range(fig: &Figure) -> (f64, f64) {
    let ts = fig
        .panels
        .iter()
        .flat_map(|p| &p.series)
        .flat_map(|s| s.points.iter().map(|p| p.0));
    padded(ts, 0.0)
}

/// (min, max) of `values`, widened by `pad` of the span on each side; a span of zero (a flat line)
/// is widened to +-10% of the value so that the line sits inside the frame.
fn padded(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let d = (0.1 * lo.abs()).max(1e-9);
        return (lo - d, hi + d);
    }
    (lo - pad * span, hi + pad * span)
}

fn render(out: &Path, fig: &Figure) -> Result<PathBuf, String> {
    let path = out.join(fig.file);
    draw_figure(&path, fig).map_err(|e| format!("cannot draw {}: {e}", path.display()))?;
    Ok(path)
}

fn draw_figure(path: &Path, fig: &Figure) -> DrawResult {
    let height = TITLE_HEIGHT + fig.panel_height * fig.panels.len() as u32;
    let root = BitMapBackend::new(path, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let body = root.titled(fig.caption, ("sans-serif", 22))?;
    let x = x_range(fig);
    let shared = fig.shared_y.then(|| y_range(&fig.panels));
    let areas = body.split_evenly((fig.panels.len(), 1));
    for (i, (area, panel)) in areas.iter().zip(&fig.panels).enumerate() {
        let y = shared.unwrap_or_else(|| y_range([panel]));
        draw_panel(area, panel, x, y, i + 1 == fig.panels.len())?;
    }
    root.present()
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
type DrawResult =
    Result<(), DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

/// (min, max) of y over `panels`, with a margin.
fn y_range<'a>(panels: impl IntoIterator<Item = &'a Panel>) -> (f64, f64) {
    let ys = panels
        .into_iter()
        .flat_map(|p| &p.series)
        .flat_map(|s| s.points.iter().map(|p| p.1));
    padded(ys, 0.05)
}

fn draw_panel(
    area: &Area,
    panel: &Panel,
    x: (f64, f64),
    y: (f64, f64),
    bottom: bool,
) -> DrawResult {
    // The legend gets its own strip right of the plot, so it never hides data.
    let (plot_area, legend_area) = area.split_horizontally(WIDTH - LEGEND_WIDTH);
    let mut builder = ChartBuilder::on(&plot_area);
    builder
        .margin(8)
        .x_label_area_size(if bottom { 45 } else { 28 })
        .y_label_area_size(90);
    if let Some(title) = &panel.title {
        builder.caption(title, ("sans-serif", 17));
    }
    let mut chart = builder.build_cartesian_2d(x.0..x.1, y.0..y.1)?;
    let decimals = tick_decimals(y.1 - y.0);
    let y_format = |v: &f64| tick_label(*v, decimals);
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(panel.y_label.as_str())
        .y_label_formatter(&y_format)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(200, 200, 200));
    if bottom {
        mesh.x_desc("time t [s]");
    }
    mesh.draw()?;
    // Dotted lines (references, true values, estimates over their signal) go on top: their gaps
    // let the lines below show through, while a solid line on top would hide them.
    let (dotted, others): (Vec<&Series>, Vec<&Series>) = panel
        .series
        .iter()
        .partition(|s| s.stroke == Stroke::Dotted);
    for s in others.into_iter().chain(dotted) {
        draw_series(&mut chart, s)?;
    }
    let top = if panel.title.is_some() { 34 } else { 12 };
    draw_legend(&legend_area, panel, top)
}

/// Decimals that tell apart ticks about a tenth of `span` apart.
fn tick_decimals(span: f64) -> usize {
    let step = span / 10.0;
    if step.is_finite() && step > 0.0 {
        (-step.log10()).ceil().clamp(0.0, 12.0) as usize
    } else {
        1
    }
}

/// A tick label with `decimals` decimals, and "0" for zero (never "-0.00" for a tick that lands
/// a rounding error below it).
fn tick_label(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s
    }
}

/// Dash and gap length in pixels of a stroke (None: solid).
fn dash(stroke: Stroke) -> Option<(f64, f64)> {
    match stroke {
        Stroke::Solid => None,
        Stroke::Dashed => Some((10.0, 6.0)),
        Stroke::Dotted => Some((2.0, 5.0)),
    }
}

/// The straight pieces that draw the polyline `px` (pixels) with a dash pattern (on, off), or
/// all its segments for a solid line. Each piece is drawn on its own: plotters joins the segments
/// of one thick path with miters, and where a min/max-decimated trace reverses within a pixel
/// column those miters spike far out of the plot.
pub fn pieces(px: &[(f64, f64)], pattern: Option<(f64, f64)>) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    let mut on = true;
    let mut left = pattern.map_or(f64::INFINITY, |p| p.0);
    for w in px.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut d = (b.0 - a.0).hypot(b.1 - a.1);
        while d > 1e-9 {
            let step = d.min(left);
            let f = step / d;
            let m = (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
            if on {
                out.push([a, m]);
            }
            (a, d, left) = (m, d - step, left - step);
            if let Some((p_on, p_off)) = pattern.filter(|_| left <= 1e-9) {
                on = !on;
                left = if on { p_on } else { p_off };
            }
        }
    }
    out
}

/// Draws `px` (pixels relative to `area`) in `style` with `stroke`'s dash pattern.
fn draw_polyline(area: &Area, px: &[(f64, f64)], stroke: Stroke, style: ShapeStyle) -> DrawResult {
    let round = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    for [a, b] in pieces(px, dash(stroke)) {
        area.draw(&PathElement::new(vec![round(a), round(b)], style))?;
    }
    Ok(())
}

fn draw_series(chart: &mut Chart, s: &Series) -> DrawResult {
    let plot = chart.plotting_area();
    let (x0, y0) = plot.get_base_pixel();
    let px: Vec<(f64, f64)> = s
        .points
        .iter()
        .map(|p| {
            let (x, y) = plot.map_coordinate(p);
            (f64::from(x - x0), f64::from(y - y0))
        })
        .collect();
    draw_polyline(
        &plot.strip_coord_spec(),
        &px,
        s.stroke,
        s.color.stroke_width(2),
    )
}

/// One line per series (a sample of its stroke and its label), then the notes in grey.
fn draw_legend(area: &Area, panel: &Panel, top: i32) -> DrawResult {
    const ROW: i32 = 20;
    const GLYPH: i32 = 30;
    let font = ("sans-serif", 14).into_font();
    let mut y = top;
    for s in &panel.series {
        let style = s.color.stroke_width(2);
        let line = [(8.0, f64::from(y)), (f64::from(8 + GLYPH), f64::from(y))];
        draw_polyline(area, &line, s.stroke, style)?;
        let text = font.color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(s.label.as_str(), (16 + GLYPH, y), text))?;
        y += ROW;
    }
    let grey = font
        .color(&RGBColor(90, 90, 90))
        .pos(Pos::new(HPos::Left, VPos::Center));
    for note in &panel.notes() {
        area.draw(&Text::new(note.as_str(), (8, y), grey.clone()))?;
        y += ROW;
    }
    Ok(())
}

/// Synthetic results for the tests of this module and of the report.
#[cfg(test)]
pub(crate) mod testdata {
    use crate::master::closed_loop::{COLUMNS, Summary, Trace, col};
    use crate::paper::{CaseResult, Deviation};
    use fmu_controller::params::ControlCase;

    /// A made-up run of `case` over [0, t_end] at step h whose error is `scale` sin(t): all
    /// columns filled, estimates adapted only in the cases that adapt them.
    pub fn result(case: i32, scale: f64, h: f64, t_end: f64) -> CaseResult {
        let n = (t_end / h).round() as usize;
        let mut trace = Trace::default();
        let (mut e2, mut e_prev) = (0.0, 0.0);
        for k in 0..=n {
            let t = k as f64 * h;
            let mut row = [0.0; COLUMNS.len()];
            let e = scale * t.sin();
            if k > 0 {
                e2 += 0.5 * (e * e + e_prev * e_prev) * h;
            }
            e_prev = e;
            let m = if t < 0.5 * t_end { 1.0 } else { 2.0 };
            let friction = (3.0 * t).cos().signum();
            let f_hat = if case > 1 { 0.9 * friction } else { 0.0 };
            let theta1 = if case >= 3 {
                1.0 / (1.0 + 0.1 * t)
            } else {
                1.0
            };
            let theta2 = if case == 5 {
                1.0 / (1.0 + 0.05 * t)
            } else {
                1.0
            };
            let m_hat = match case {
                4 => 1.0 / theta1,
                5 => 1.0 / theta2,
                _ => 1.0,
            };
            for (name, v) in [
                ("t", t),
                ("xd", 1.0 - t.cos()),
                ("x", 1.0 - t.cos() + e),
                ("e", e),
                ("u", friction + e),
                ("F", friction),
                ("F_hat", f_hat),
                ("F_err", friction - f_hat),
                ("theta", 1.0 / m),
                ("theta1_hat", theta1),
                ("theta2_hat", theta2),
                ("M", m),
                ("M_hat", m_hat),
                ("irms", if k > 0 { (e2 / t).sqrt() } else { e.abs() }),
            ] {
                row[col(name)] = v;
            }
            trace.rows.push(row);
        }
        let summary = Summary::of(&trace);
        CaseResult {
            case: ControlCase::from_index(i64::from(case)).expect("a case 1-5"),
            deviation: Deviation {
                irms30_continuous: summary.irms30 * 1.001,
                irms30_rel: -0.001 / 1.001,
                max_abs_dx: 1e-5 * f64::from(case),
                max_abs_de: 1e-5 * f64::from(case),
            },
            trace,
            summary,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_endpoints_extrema_and_single_sample_spikes() {
        let n = 30_001;
        let mut y: Vec<f64> = (0..n).map(|i| (i as f64 * 1e-3).sin()).collect();
        y[12_345] = 50.0; // a one-sample spike up
        y[23_456] = -40.0; // and one down
        let keep = decimate(&y, 1000);
        assert!(keep.len() <= 2 * 1000 + 2, "{} points", keep.len());
        assert_eq!(keep.first(), Some(&0));
        assert_eq!(keep.last(), Some(&(n - 1)));
        assert!(keep.contains(&12_345) && keep.contains(&23_456));
        assert!(
            keep.windows(2).all(|w| w[0] < w[1]),
            "indices in sample order"
        );
        // Every bucket's own min and max are there: the envelope is the same at any pixel.
        for b in 0..1000 {
            let (lo, hi) = (b * n / 1000, (b + 1) * n / 1000);
            let kept: Vec<f64> = keep
                .iter()
                .filter(|&&i| (lo..hi).contains(&i))
                .map(|&i| y[i])
                .collect();
            let max = y[lo..hi].iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let min = y[lo..hi].iter().copied().fold(f64::INFINITY, f64::min);
            assert!(kept.contains(&max) && kept.contains(&min), "bucket {b}");
        }
    }

    #[test]
    fn short_traces_are_kept_whole_and_non_finite_samples_dropped() {
        let y = [1.0, f64::NAN, 3.0, 2.0];
        assert_eq!(decimate(&y, 10), vec![0, 2, 3]);
        let mut long = vec![0.0; 1000];
        long[500] = f64::INFINITY;
        long[501] = 1.0;
        let keep = decimate(&long, 10);
        assert!(!keep.contains(&500) && keep.contains(&501));
        assert_eq!(decimate(&[], 10), Vec::<usize>::new());
    }

    #[test]
    fn solid_pieces_are_the_segments_and_dashes_cover_their_share() {
        let line = [(0.0, 0.0), (30.0, 0.0), (30.0, 40.0)];
        assert_eq!(
            pieces(&line, None),
            vec![[(0.0, 0.0), (30.0, 0.0)], [(30.0, 0.0), (30.0, 40.0)]]
        );
        let dashed = pieces(&line, Some((4.0, 6.0)));
        let length: f64 = dashed
            .iter()
            .map(|[a, b]| (b.0 - a.0).hypot(b.1 - a.1))
            .sum();
        // 70 px at 4 on, 6 off: seven whole dashes.
        assert!((length - 28.0).abs() < 1e-9, "{length}");
        for [a, b] in dashed {
            let on_path = |p: (f64, f64)| p.1 == 0.0 || p.0 == 30.0;
            assert!(on_path(a) && on_path(b));
        }
    }

    #[test]
    fn tick_labels_have_enough_decimals_and_no_negative_zero() {
        assert_eq!(tick_decimals(0.85), 2);
        assert_eq!(tick_decimals(8.0), 1);
        assert_eq!(tick_decimals(300.0), 0);
        assert_eq!(tick_label(-1e-17, 2), "0");
        assert_eq!(tick_label(-0.1, 2), "-0.10");
        assert_eq!(tick_label(4.0, 0), "4");
    }

    #[test]
    fn a_missing_font_names_the_package_to_install() {
        let e = read_font(Path::new("/nonexistent/DejaVuSans.ttf")).unwrap_err();
        assert!(
            e.contains("fonts-dejavu-core") && e.contains("/nonexistent/DejaVuSans.ttf"),
            "{e}"
        );
    }

    #[test]
    fn a_flat_line_gets_a_range_around_it() {
        let (lo, hi) = padded([1.0, 1.0].into_iter(), 0.05);
        assert!(lo < 1.0 && hi > 1.0);
        assert_eq!(padded(std::iter::empty(), 0.05), (0.0, 1.0));
        let (lo, hi) = padded([0.0, 10.0].into_iter(), 0.05);
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
    }

    #[test]
    fn constant_estimates_become_one_note_per_value() {
        let results: Vec<CaseResult> = (1..=5)
            .map(|c| testdata::result(c, 0.1, 0.1, 4.0))
            .collect();
        let fig = fig11(&results);
        let panel = &fig.panels[0];
        // M (plant) plus the cases that estimate the mass (IV, V).
        assert_eq!(panel.series.len(), 3);
        assert_eq!(
            panel.notes(),
            vec!["I, II, III: M est. = 1 (fixed)".to_owned()]
        );
    }

    #[test]
    fn small_cases_get_a_zoom_panel() {
        let results: Vec<CaseResult> = [(1, 1.0), (2, 0.5), (5, 0.01)]
            .iter()
            .map(|&(c, s)| testdata::result(c, s, 0.1, 4.0))
            .collect();
        let fig = fig06(&results);
        assert_eq!(fig.panels.len(), 2);
        assert_eq!(fig.panels[1].series.len(), 1);
        assert_eq!(fig.panels[1].title.as_deref(), Some("zoom on case(s) V"));
        let alike: Vec<CaseResult> = (1..=2)
            .map(|c| testdata::result(c, 1.0, 0.1, 4.0))
            .collect();
        assert_eq!(fig06(&alike).panels.len(), 1);
    }

    /// Width and height from a PNG's signature and IHDR chunk, if it is one.
    fn png_size(bytes: &[u8]) -> Option<(u32, u32)> {
        let signature = b"\x89PNG\r\n\x1a\n";
        if bytes.len() < 33 || &bytes[..8] != signature || &bytes[12..16] != b"IHDR" {
            return None;
        }
        let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
        Some((be(16), be(20)))
    }

    #[test]
    fn write_figures_writes_every_figure_as_png() {
        if !Path::new(FONT_PATH).exists() {
            println!("skipped: {FONT_PATH} is missing (install {FONT_PACKAGE})");
            return;
        }
        let results: Vec<CaseResult> = (1..=5)
            .map(|c| testdata::result(c, 0.3 / f64::from(c * c), 0.01, 3.0))
            .collect();
        let out = std::env::temp_dir().join(format!("lugre-plots-{}", std::process::id()));
        let files = write_figures(&out, &results).expect("figures");
        assert_eq!(files.len(), FIGURES.len());
        for (file, (name, _)) in files.iter().zip(FIGURES) {
            assert_eq!(file.file_name().and_then(|n| n.to_str()), Some(name));
            let bytes = std::fs::read(file).expect("written");
            let (w, h) = png_size(&bytes).unwrap_or_else(|| panic!("{name} is not a PNG"));
            assert_eq!(w, WIDTH);
            assert!(h > TITLE_HEIGHT, "{name}: {h} px high");
            assert!(bytes.ends_with(b"IEND\xaeB`\x82"), "{name} is truncated");
        }
        std::fs::remove_dir_all(&out).expect("clean up");
    }
}
