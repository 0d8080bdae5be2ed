//! Figs 5-12: which signals of which cases each figure shows, and how they are grouped into
//! panels.

use super::series::{Constant, Figure, Panel, Series, Stroke, constant_value, extent, points};
use crate::paper::results::CaseResult;
use fmu_controller::params::ControlCase;
use plotters::style::{BLACK, RGBColor};

/// The files `write_figures` (the module above) writes, with their titles: the paper's captions. The text of the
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

const PANEL_HEIGHT: u32 = 330;
const SMALL_PANEL_HEIGHT: u32 = 230;
/// A case whose largest |y| is below this share of the largest case's goes into a zoom panel,
/// where it would otherwise be a flat line under the large ones.
const ZOOM_RATIO: f64 = 0.25;

/// Colour of each case I-VI (index case - 1): distinct also in greyscale order.
const CASE_COLORS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(148, 103, 189),
    RGBColor(214, 39, 40),
    RGBColor(204, 121, 167),
];

/// Figs 5-12 of `results`, in the order of [`FIGURES`].
pub(super) fn all(results: &[CaseResult]) -> [Figure; 8] {
    [
        fig05(results),
        fig06(results),
        fig07(results),
        fig08(results),
        fig09(results),
        fig10(results),
        fig11(results),
        fig12(results),
    ]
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
            let title = format!("case {}", r.case);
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
    let mut panels = vec![panel];
    // Case VI's estimate follows the true mass closely: its own panel shows it against M.
    if let Some(vi) = results
        .iter()
        .find(|r| r.case == ControlCase::MassFrictionEstimator)
    {
        let title = format!("case {}: estimate against the true mass", vi.case);
        let series = vec![
            truth_series(vi, "M", "M (plant)"),
            case_series(vi, "M_hat", Stroke::Solid, "VI: M est.".into()),
        ];
        panels.push(Panel::new(Some(title), "mass M [kg]", series));
    }
    let height = if panels.len() > 1 {
        PANEL_HEIGHT
    } else {
        PANEL_HEIGHT * 2
    };
    figure(6, panels, height)
}

fn fig12(results: &[CaseResult]) -> Figure {
    let panels = overlay_with_zoom(results, "irms", "IRMS sqrt(∫e²dt / t) [m]");
    figure(7, panels, PANEL_HEIGHT)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::testdata;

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
}
