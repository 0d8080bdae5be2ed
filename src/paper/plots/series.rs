//! What a figure is made of (lines, panels, figures), the decimation of traces into lines, and
//! the axis ranges that fit them.

use crate::master::closed_loop::Trace;
use fmu_controller::params::ControlCase;
use plotters::style::RGBColor;

/// About the width of a plot area in pixels: the number of decimation buckets.
const PLOT_COLUMNS: usize = 1000;

/// How a line is drawn: the paper tells its signals apart by solid, dashed and dotted lines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Stroke {
    Solid,
    Dashed,
    Dotted,
}

/// One line of a panel, already decimated.
pub(super) struct Series {
    pub(super) label: String,
    pub(super) color: RGBColor,
    pub(super) stroke: Stroke,
    pub(super) points: Vec<(f64, f64)>,
}

/// One plot: lines sharing the axes, plus the signals left out because they never change
/// (named in the legend only).
pub(super) struct Panel {
    pub(super) title: Option<String>,
    pub(super) y_label: String,
    pub(super) series: Vec<Series>,
    pub(super) constants: Vec<Constant>,
}

/// A signal of one case that is constant over the run.
pub(super) struct Constant {
    pub(super) name: String,
    pub(super) value: f64,
    pub(super) case: ControlCase,
}

impl Panel {
    pub(super) fn new(title: Option<String>, y_label: &str, series: Vec<Series>) -> Panel {
        Panel {
            title,
            y_label: y_label.into(),
            series,
            constants: Vec::new(),
        }
    }

    /// Legend notes for the constants: one per signal and value, naming its cases.
    pub(super) fn notes(&self) -> Vec<String> {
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

/// One PNG file: its caption over its panels, stacked top to bottom.
pub(super) struct Figure {
    pub(super) file: &'static str,
    pub(super) caption: &'static str,
    pub(super) panels: Vec<Panel>,
    pub(super) panel_height: u32,
    /// One y range for all panels, so that one case's panel compares with another's at a glance.
    pub(super) shared_y: bool,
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
pub(super) fn points(trace: &Trace, column: &str) -> Vec<(f64, f64)> {
    let t: Vec<f64> = trace.column("t").collect();
    let y: Vec<f64> = trace.column(column).collect();
    decimate(&y, PLOT_COLUMNS)
        .into_iter()
        .filter(|&i| t[i].is_finite())
        .map(|i| (t[i], y[i]))
        .collect()
}

/// The value of `column` if it never changes over the run (an estimate this case does not adapt).
pub(super) fn constant_value(trace: &Trace, column: &str) -> Option<f64> {
    let mut values = trace.column(column);
    let first = values.next()?;
    values
        .all(|v| (v - first).abs() <= 1e-12 * first.abs().max(1.0))
        .then_some(first)
}

/// Largest |y| of a series (0 for an empty one).
pub(super) fn extent(s: &Series) -> f64 {
    s.points.iter().fold(0.0, |m, p| m.max(p.1.abs()))
}

/// (min, max) of t over every series of every panel.
pub(super) fn x_range(fig: &Figure) -> (f64, f64) {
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

/// (min, max) of y over `panels`, with a margin.
pub(super) fn y_range<'a>(panels: impl IntoIterator<Item = &'a Panel>) -> (f64, f64) {
    let ys = panels
        .into_iter()
        .flat_map(|p| &p.series)
        .flat_map(|s| s.points.iter().map(|p| p.1));
    padded(ys, 0.05)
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
    fn a_flat_line_gets_a_range_around_it() {
        let (lo, hi) = padded([1.0, 1.0].into_iter(), 0.05);
        assert!(lo < 1.0 && hi > 1.0);
        assert_eq!(padded(std::iter::empty(), 0.05), (0.0, 1.0));
        let (lo, hi) = padded([0.0, 10.0].into_iter(), 0.05);
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
    }
}
