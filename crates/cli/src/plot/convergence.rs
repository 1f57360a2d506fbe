//! `figures/convergence.{png,svg}`: the high- and low-level reward per episode with a moving
//! average and, when the run evaluated while it trained, the greedy policy's η on the fixed
//! evaluation episodes with its 95 % band and the heuristic's η on them.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FAMILY, axis_number, both_with, legend, method_colour, range};
use crate::eval_curve::EvalPoint;

/// Trailing moving average over `window` points.
pub fn moving_average(ys: &[f64], window: usize) -> Vec<f64> {
    let w = window.max(1);
    let mut out = Vec::with_capacity(ys.len());
    let mut sum = 0.0;
    for (i, y) in ys.iter().enumerate() {
        sum += y;
        if i >= w {
            sum -= ys[i - w];
        }
        out.push(sum / (i + 1).min(w) as f64);
    }
    out
}

/// One panel: raw values (light) and their moving average (dark) against the episode.
fn reward_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_desc: &str,
    ys: &[f64],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing {title}: {e:?}");
    let (lo, hi) = range(ys);
    let n = ys.len().max(2) as f64;
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FAMILY, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..n, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("episode")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc(y_desc)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()
        .map_err(err)?;
    let colour = method_colour("hmappo");
    chart
        .draw_series(LineSeries::new(
            ys.iter().enumerate().map(|(i, &y)| (i as f64, y)),
            colour.mix(0.25),
        ))
        .map_err(err)?
        .label("per episode")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.mix(0.25)));
    let window = (ys.len() / 20).clamp(1, 100);
    let avg = moving_average(ys, window);
    chart
        .draw_series(LineSeries::new(
            avg.iter().enumerate().map(|(i, &y)| (i as f64, y)),
            colour.stroke_width(2),
        ))
        .map_err(err)?
        .label(format!(
            "moving average ({window} episode{})",
            if window == 1 { "" } else { "s" }
        ))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    Ok(())
}

/// The evaluation panel: the greedy policy's η at each evaluation with its band, and the
/// heuristic's η on the same episodes.
fn eval_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    points: &[EvalPoint],
    episodes: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing the evaluation: {e:?}");
    let mut ys: Vec<f64> = Vec::new();
    for p in points {
        let (e, h) = (p.efficiency, p.heuristic);
        ys.extend([e.mean - e.ci95, e.mean + e.ci95, h.mean]);
    }
    let (lo, hi) = range(&ys);
    let mut chart = ChartBuilder::on(area)
        .caption("Greedy policy on the evaluation episodes", (FAMILY, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(0f64..episodes.max(1.0), lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("episode")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc("cooperation efficiency η (1/s)")
        .y_label_formatter(&axis_number(lo, hi))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()
        .map_err(err)?;
    let colour = method_colour("hmappo");
    let upper = points
        .iter()
        .map(|p| (p.episode, p.efficiency.mean + p.efficiency.ci95));
    let lower = points
        .iter()
        .rev()
        .map(|p| (p.episode, p.efficiency.mean - p.efficiency.ci95));
    chart
        .draw_series(std::iter::once(Polygon::new(
            upper.chain(lower).collect::<Vec<_>>(),
            colour.mix(0.2).filled(),
        )))
        .map_err(err)?
        .label("95 % interval over the episodes")
        .legend(move |(x, y)| {
            Rectangle::new([(x, y - 5), (x + 20, y + 5)], colour.mix(0.2).filled())
        });
    chart
        .draw_series(LineSeries::new(
            points.iter().map(|p| (p.episode, p.efficiency.mean)),
            colour.stroke_width(2),
        ))
        .map_err(err)?
        .label("learner")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    let heuristic = method_colour("heuristic");
    let h = points.first().map_or(0.0, |p| p.heuristic.mean);
    chart
        .draw_series(LineSeries::new(
            [(0.0, h), (episodes, h)],
            heuristic.stroke_width(2),
        ))
        .map_err(err)?
        .label("heuristic")
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], heuristic.stroke_width(2))
        });
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    Ok(())
}

/// `figures/convergence.{png,svg}`: the high- and low-level reward per episode, and the
/// evaluation curve `evals` beside them when there is one.
pub fn convergence(stem: &Path, high: &[f64], low: &[f64], evals: &[EvalPoint]) -> Result<()> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        high: &[f64],
        low: &[f64],
        evals: &[EvalPoint],
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let panels = root.split_evenly((1, if evals.is_empty() { 2 } else { 3 }));
        if let Some(area) = panels.get(2) {
            eval_panel(area, evals, high.len() as f64)?;
        }
        reward_panel(
            &panels[0],
            "Central AUV (high level)",
            "mean reward per slot",
            high,
        )?;
        reward_panel(
            &panels[1],
            "AUVs (low level)",
            "mean reward per agent-slice",
            low,
        )
    }
    let width = if evals.is_empty() { 1400 } else { 2100 };
    both_with(
        stem,
        (width, 520),
        |r| draw(r, high, low, evals),
        |r| draw(r, high, low, evals),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::Estimate;

    #[test]
    fn moving_average_is_trailing() {
        assert_eq!(
            moving_average(&[1.0, 3.0, 5.0, 7.0], 2),
            vec![1.0, 2.0, 4.0, 6.0]
        );
    }

    #[test]
    fn convergence_writes_both_files() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("figures/convergence");
        let ys: Vec<f64> = (0..50).map(|i| (i as f64).sqrt()).collect();
        convergence(&stem, &ys, &ys, &[]).unwrap();
        assert!(std::fs::metadata(stem.with_extension("png")).unwrap().len() > 1000);
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("episode") && svg.contains("moving average"));
        assert!(!svg.contains("Greedy policy"));
        let at = |x: f64| Estimate {
            mean: x,
            ci95: 0.1 * x,
        };
        let evals: Vec<EvalPoint> = (0..5)
            .map(|i| EvalPoint {
                episode: 10.0 * i as f64,
                efficiency: at(1e-3 * (1.0 + i as f64 / 4.0)),
                heuristic: at(1.5e-3),
                covertness: 1.0,
            })
            .collect();
        convergence(&stem, &ys, &ys, &evals).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("Greedy policy") && svg.contains("heuristic"));
    }
}
