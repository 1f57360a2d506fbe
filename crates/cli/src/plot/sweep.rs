//! `figures/sweep.{png,svg}`: the covertness trade-off. Left, cooperation efficiency η against
//! ε; right, covertness against ε; one line per method, mean ± 95 % confidence interval over
//! seeds. ε is on a log axis.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FAMILY, axis_number, both_with, legend, method_colour, range};

/// One method's points on one panel: (ε, mean, 95 % half-width), sorted by ε.
#[derive(Debug, Clone)]
pub struct SweepSeries {
    /// The method's name.
    pub name: String,
    /// The points.
    pub points: Vec<(f64, f64, f64)>,
}

/// One panel; `bounds` are the metric's own limits (a share lies in [0, 1]), at which the
/// intervals' bars are cut.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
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
    let eps: Vec<f64> = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .collect();
    let ys: Vec<f64> = series
        .iter()
        .flat_map(|s| s.points.iter().flat_map(|p| bar(p, bounds)))
        .collect();
    let lo = eps.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = eps.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo / 1.3, hi * 1.3)
    } else {
        (0.005, 0.2)
    };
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
        .x_desc("covertness parameter ε")
        .x_labels(4)
        .y_desc(y_desc)
        .x_label_formatter(&|x| format!("{x}"))
        .y_label_formatter(&axis_number(y_lo, y_hi))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()
        .map_err(err)?;
    for s in series {
        let colour = method_colour(&s.name);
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
            // The interval as a vertical bar with short caps (caps ±4 % of ε on the log axis).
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

/// Writes `stem.{png,svg}` with the efficiency and covertness series.
pub fn sweep(stem: &Path, efficiency: &[SweepSeries], covertness: &[SweepSeries]) -> Result<()> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        eff: &[SweepSeries],
        cov: &[SweepSeries],
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let panels = root.split_evenly((1, 2));
        let (upper, lower) = (
            SeriesLabelPosition::UpperLeft,
            SeriesLabelPosition::LowerRight,
        );
        let positive = (0.0, f64::INFINITY);
        panel(
            &panels[0],
            "Cooperation efficiency",
            "η (1/s)",
            eff,
            upper,
            positive,
        )?;
        panel(
            &panels[1],
            "Covertness",
            "share of covert slices",
            cov,
            lower,
            (0.0, 1.0),
        )
    }
    both_with(
        stem,
        (1400, 540),
        |r| draw(r, efficiency, covertness),
        |r| draw(r, efficiency, covertness),
    )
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
            points: vec![(0.01, 1e-4, 1e-5), (0.1, 3e-4, 2e-5)],
        }];
        sweep(&stem, &s, &s).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("hmappo") && svg.contains("Covertness"));
    }
}
