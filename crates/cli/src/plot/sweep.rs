//! `figures/sweep.{png,svg}`: the covertness trade-off. Left, cooperation efficiency η against
//! ε; middle, Eve's divergence D(P₀‖P₁) over the transmitting slices (mean and largest) against
//! ε with the bound 2ε² (the paper's Fig. 3, right); right, the share of covert slices. One line
//! per method, mean ± 95 % confidence interval over seeds. ε is on a log axis, and so is D.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use uwsim::acoustics::covert::kl_limit;

use super::{FAMILY, axis_number, both_with, legend, range};

/// One method's points on one panel: (x, mean, 95 % half-width), sorted by x (ε here, the
/// training budget in the sample-efficiency figure).
#[derive(Debug, Clone)]
pub struct SweepSeries {
    /// The method's name, in the legend.
    pub name: String,
    /// The line's colour ([`super::method_colour`] of the method, where one method has one line).
    pub colour: RGBColor,
    /// The points.
    pub points: Vec<(f64, f64, f64)>,
}

impl SweepSeries {
    /// The series of samples over seeds, one (x, samples) pair per point: each x's mean with a
    /// Student-t 95 % half-width, sorted by x.
    pub fn over_seeds(
        name: String,
        colour: RGBColor,
        samples: impl IntoIterator<Item = (f64, Vec<f64>)>,
    ) -> Self {
        let mut points: Vec<(f64, f64, f64)> = samples
            .into_iter()
            .map(|(x, ys)| {
                let (m, h) = hrl::stats::mean_ci95_t(&ys);
                (x, m, h)
            })
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self {
            name,
            colour,
            points,
        }
    }
}

/// A panel's logarithmic x axis: its description and the range shown when the series have
/// fewer than two distinct x values.
#[derive(Debug, Clone, Copy)]
pub struct LogAxis {
    /// The axis's description.
    pub desc: &'static str,
    /// The range when the series give none.
    pub fallback: (f64, f64),
    /// How many tick labels to ask for.
    pub labels: usize,
}

/// The ε axis of the sweep figure.
const EPSILON: LogAxis = LogAxis {
    desc: "covertness parameter ε",
    fallback: (0.005, 0.2),
    labels: 4,
};

/// The x range of a panel: the series' x values widened by 30 % on the log scale (the axis's
/// fallback when there are fewer than two).
fn log_range(series: &[SweepSeries], axis: LogAxis) -> (f64, f64) {
    let xs = || series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let lo = xs().fold(f64::INFINITY, f64::min);
    let hi = xs().fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() && hi > lo {
        (lo / 1.3, hi * 1.3)
    } else {
        axis.fallback
    }
}

/// One panel over `axis`; `bounds` are the metric's own limits (a share lies in [0, 1]), at
/// which the intervals' bars are cut.
pub(super) fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axis: LogAxis,
    title: &str,
    y_desc: &str,
    series: &[SweepSeries],
    legend_at: SeriesLabelPosition,
    bounds: (f64, f64),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing {title}: {e:?}");
    let ys: Vec<f64> = series
        .iter()
        .flat_map(|s| s.points.iter().flat_map(|p| bar(p, bounds)))
        .collect();
    let (lo, hi) = log_range(series, axis);
    let (y_lo, y_hi) = range(&ys);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FAMILY, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d((lo..hi).log_scale(), y_lo..y_hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(axis.desc)
        .x_labels(axis.labels)
        .y_desc(y_desc)
        .x_label_formatter(&|x| format!("{x}"))
        .y_label_formatter(&axis_number(y_lo, y_hi))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()
        .map_err(err)?;
    for s in series {
        let colour = s.colour;
        chart
            .draw_series(LineSeries::new(
                s.points.iter().map(|p| (p.0, p.1)),
                colour.stroke_width(2),
            ))
            .map_err(err)?
            .label(s.name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        for p in &s.points {
            // The interval as a vertical bar with short caps (caps ±4 % of x on the log axis).
            let (e, m) = (p.0, p.1);
            let [low, high] = bar(p, bounds);
            let (l, r) = (e / 1.04, e * 1.04);
            for seg in [
                vec![(e, low), (e, high)],
                vec![(l, low), (r, low)],
                vec![(l, high), (r, high)],
            ] {
                chart
                    .draw_series(LineSeries::new(seg, colour.stroke_width(1)))
                    .map_err(err)?;
            }
            chart
                .draw_series(std::iter::once(Circle::new((e, m), 3, colour.filled())))
                .map_err(err)?;
        }
    }
    legend(&mut chart, legend_at)?;
    Ok(())
}

/// The ends of a point's interval bar (mean ± half-width), cut at `bounds`.
fn bar(&(_, mean, half): &(f64, f64, f64), (lo, hi): (f64, f64)) -> [f64; 2] {
    [(mean - half).max(lo), (mean + half).min(hi)]
}

/// The series of the sweep figure, each one line per method.
#[derive(Debug, Clone, Copy)]
pub struct SweepPanels<'a> {
    /// Cooperation efficiency η, 1/s.
    pub efficiency: &'a [SweepSeries],
    /// Eve's mean D over the transmitting slices, nats.
    pub kl_mean: &'a [SweepSeries],
    /// Eve's largest D over them, nats.
    pub kl_max: &'a [SweepSeries],
    /// The share of covert slices.
    pub covertness: &'a [SweepSeries],
}

/// The divergence axis's range: a factor 1.5 beyond the positive values of the series and of
/// the bound at the ends of the ε axis (`bounds`); 1e-6 to 1 when there are none.
fn divergence_range(mean: &[SweepSeries], max: &[SweepSeries], bounds: [f64; 2]) -> (f64, f64) {
    let ys: Vec<f64> = mean
        .iter()
        .chain(max)
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .chain(bounds)
        .filter(|y| *y > 0.0)
        .collect();
    let y_lo = ys.iter().copied().fold(f64::INFINITY, f64::min) / 1.5;
    let y_hi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max) * 1.5;
    if y_lo.is_finite() && y_hi > y_lo {
        (y_lo, y_hi)
    } else {
        (1e-6, 1.0)
    }
}

/// The divergence panel: every method's mean D (thick) and largest D (thin, triangles) against
/// ε, and the covert bound 2ε² (black), both axes logarithmic.
fn divergence_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    mean: &[SweepSeries],
    max: &[SweepSeries],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing the divergence: {e:?}");
    let (lo, hi) = log_range(mean, EPSILON);
    let bound = kl_limit;
    let (y_lo, y_hi) = divergence_range(mean, max, [bound(lo), bound(hi)]);
    let mut chart = ChartBuilder::on(area)
        .caption("Eve's divergence", (FAMILY, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d((lo..hi).log_scale(), (y_lo..y_hi).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("covertness parameter ε")
        .x_labels(4)
        .y_desc("D(P0‖P1) over transmitting slices (nats)")
        .x_label_formatter(&|x| format!("{x}"))
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()
        .map_err(err)?;
    let curve: Vec<(f64, f64)> = (0..=40)
        .map(|i| lo * (hi / lo).powf(i as f64 / 40.0))
        .map(|e| (e, bound(e)))
        .collect();
    chart
        .draw_series(LineSeries::new(curve, BLACK.stroke_width(2)))
        .map_err(err)?
        .label("bound 2ε²")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    for (series, largest) in [(mean, false), (max, true)] {
        for s in series {
            let colour = s.colour;
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter(|p| p.1 > 0.0)
                .map(|p| (p.0, p.1))
                .collect();
            let width = if largest { 1 } else { 2 };
            let line = chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(width)))
                .map_err(err)?;
            if !largest {
                line.label(format!("{} (mean; thin: largest)", s.name))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
            }
            chart
                .draw_series(pts.into_iter().map(|p| {
                    if largest {
                        TriangleMarker::new(p, 4, colour.filled()).into_dyn()
                    } else {
                        Circle::new(p, 3, colour.filled()).into_dyn()
                    }
                }))
                .map_err(err)?;
        }
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    Ok(())
}

/// Writes `stem.{png,svg}` with the efficiency, divergence and covertness panels.
pub fn sweep(stem: &Path, series: SweepPanels) -> Result<()> {
    fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: SweepPanels) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (eff, cov) = (s.efficiency, s.covertness);
        let panels = root.split_evenly((1, 3));
        divergence_panel(&panels[1], s.kl_mean, s.kl_max)?;
        let (upper, lower) = (
            SeriesLabelPosition::UpperLeft,
            SeriesLabelPosition::LowerRight,
        );
        let positive = (0.0, f64::INFINITY);
        panel(
            &panels[0],
            EPSILON,
            "Cooperation efficiency",
            "η (1/s)",
            eff,
            upper,
            positive,
        )?;
        panel(
            &panels[2],
            EPSILON,
            "Covertness",
            "share of covert slices",
            cov,
            lower,
            (0.0, 1.0),
        )
    }
    both_with(stem, (2100, 540), |r| draw(r, series), |r| draw(r, series))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_writes_both_files() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("sweep");
        let s = vec![SweepSeries {
            name: "hmappo".into(),
            colour: crate::plot::method_colour("hmappo"),
            points: vec![(0.01, 1e-4, 1e-5), (0.1, 3e-4, 2e-5)],
        }];
        let panels = SweepPanels {
            efficiency: &s,
            kl_mean: &s,
            kl_max: &s,
            covertness: &s,
        };
        sweep(&stem, panels).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("hmappo") && svg.contains("Covertness"));
        assert!(svg.contains("divergence") && svg.contains("2ε²"));
    }
}
