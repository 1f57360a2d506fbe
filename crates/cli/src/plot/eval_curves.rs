//! `docs/figures/eval-curves.{png,svg}`: every run's evaluation curve, one panel per block of
//! results. Each run evaluates on episodes of its own, so a point is the run's η over the
//! heuristic's η on the same episodes (1: the heuristic), which puts the runs on one scale.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FAMILY, Panel, axis_number, legend, method_colour, range, row_of_panels};
use crate::eval_curve::EvalPoint;

/// One run's curve: its learner's name (`hmappo`, `maddpg`; the colour) and its points.
#[derive(Debug, Clone)]
pub struct RunCurve {
    /// The learner, which picks the colour; the first run of each learner names it in the legend.
    pub learner: String,
    /// The run's evaluations, in episode order.
    pub points: Vec<EvalPoint>,
}

/// One panel: its title and its runs.
#[derive(Debug, Clone)]
pub struct CurvePanel {
    /// The panel's title.
    pub title: String,
    /// Its runs.
    pub runs: Vec<RunCurve>,
}

fn share(p: &EvalPoint) -> f64 {
    p.efficiency.mean / p.heuristic.mean
}

fn panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &CurvePanel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing {}: {e:?}", panel.title);
    let points = || panel.runs.iter().flat_map(|r| r.points.iter());
    let ys: Vec<f64> = points().map(share).chain([1.0]).collect();
    let (lo, hi) = range(&ys);
    let last = points().map(|p| p.episode).fold(1.0, f64::max);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FAMILY, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..last, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("training episode")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc("η over the heuristic's η on the same episodes")
        .y_label_formatter(&axis_number(lo, hi))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()
        .map_err(err)?;
    let heuristic = method_colour("heuristic");
    chart
        .draw_series(LineSeries::new(
            [(0.0, 1.0), (last, 1.0)],
            heuristic.stroke_width(2),
        ))
        .map_err(err)?
        .label("heuristic")
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], heuristic.stroke_width(2))
        });
    let mut named: Vec<&str> = Vec::new();
    for run in &panel.runs {
        let colour = method_colour(&run.learner);
        let line = chart
            .draw_series(LineSeries::new(
                run.points.iter().map(|p| (p.episode, share(p))),
                colour.stroke_width(2),
            ))
            .map_err(err)?;
        if !named.contains(&run.learner.as_str()) {
            named.push(&run.learner);
            line.label(run.learner.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        }
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    Ok(())
}

impl Panel for CurvePanel {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        panel(area, self)
    }
}

/// Writes `stem.{png,svg}` with one panel per entry of `panels`, side by side.
pub fn eval_curves(stem: &Path, panels: &[CurvePanel]) -> Result<()> {
    row_of_panels(stem, panels, (700, 520))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::Estimate;

    #[test]
    fn every_run_is_drawn_with_its_learner_named_once() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("curves");
        let at = |episode: f64, eta: f64| EvalPoint {
            episode,
            efficiency: Estimate {
                mean: eta,
                ci95: 0.0,
            },
            heuristic: Estimate {
                mean: 2e-3,
                ci95: 0.0,
            },
            covertness: 1.0,
        };
        let run = |learner: &str| RunCurve {
            learner: learner.into(),
            points: vec![at(100.0, 1e-3), at(200.0, 2.2e-3)],
        };
        let panels = [CurvePanel {
            title: "block".into(),
            runs: vec![run("hmappo"), run("hmappo"), run("maddpg")],
        }];
        eval_curves(&stem, &panels).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert_eq!(
            svg.matches("hmappo").count(),
            1,
            "one legend entry per learner"
        );
        assert!(svg.contains("maddpg") && svg.contains("block"));
    }
}
