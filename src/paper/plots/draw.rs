//! Rendering a [`Figure`] as PNG with plotters' bitmap backend: panels, ticks, dashed lines and
//! legends.

use super::series::{Figure, Panel, Series, Stroke, x_range, y_range};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// Width of every figure [px].
pub(super) const WIDTH: u32 = 1400;
/// Height of the caption strip above the panels [px].
pub(super) const TITLE_HEIGHT: u32 = 50;
/// Room right of each plot for its legend, so that the legend never hides data.
const LEGEND_WIDTH: u32 = 270;

/// Draws `fig` into `out`/its file name; returns the path.
pub(super) fn render(out: &Path, fig: &Figure) -> Result<PathBuf, String> {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
