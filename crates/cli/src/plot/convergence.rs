//! `figures/convergence.{png,svg}`: the high- and low-level reward per episode with a moving
//! average.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FAMILY, both_with, legend, method_colour, range};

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

/// `figures/convergence.{png,svg}`: the high- and low-level reward per episode.
pub fn convergence(stem: &Path, high: &[f64], low: &[f64]) -> Result<()> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        high: &[f64],
        low: &[f64],
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let panels = root.split_evenly((1, 2));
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
    both_with(
        stem,
        (1400, 520),
        |r| draw(r, high, low),
        |r| draw(r, high, low),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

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
        convergence(&stem, &ys, &ys).unwrap();
        assert!(std::fs::metadata(stem.with_extension("png")).unwrap().len() > 1000);
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("episode") && svg.contains("moving average"));
    }
}
