//! `figures/radar.{png,svg}`: the paper's radar comparison. Each axis is one metric, scaled by
//! the best method's mean on it (the best method reaches the rim); whiskers along each axis show
//! the 95 % confidence interval.

use std::f64::consts::PI;
use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{FAMILY, both_with, legend, method_colour};

/// One method's (mean, 95 % half-width) on each axis.
#[derive(Debug, Clone)]
pub struct RadarMethod {
    /// The method's name (`hmappo`, `maddpg`, `random`, `heuristic`, …).
    pub name: String,
    /// Per axis, in the order of the axis labels.
    pub values: Vec<(f64, f64)>,
}

/// Angle of axis `i` of `n`, starting at the top and going clockwise.
fn angle(i: usize, n: usize) -> f64 {
    PI / 2.0 - 2.0 * PI * i as f64 / n as f64
}

fn point(r: f64, i: usize, n: usize) -> (f64, f64) {
    let a = angle(i, n);
    (r * a.cos(), r * a.sin())
}

/// Each method's values divided by the largest mean on that axis (0 when all are 0).
fn scaled(methods: &[RadarMethod], axes: usize) -> Vec<Vec<(f64, f64)>> {
    let best: Vec<f64> = (0..axes)
        .map(|i| methods.iter().map(|m| m.values[i].0).fold(0.0, f64::max))
        .collect();
    methods
        .iter()
        .map(|m| {
            (0..axes)
                .map(|i| {
                    let b = best[i];
                    let (mean, ci) = m.values[i];
                    if b > 0.0 {
                        (mean / b, ci / b)
                    } else {
                        (0.0, 0.0)
                    }
                })
                .collect()
        })
        .collect()
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    axes: &[&str],
    methods: &[RadarMethod],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing the radar: {e:?}");
    let n = axes.len();
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FAMILY, 22))
        .margin(20)
        .build_cartesian_2d(-2.0f64..2.0, -1.3f64..1.3)
        .map_err(err)?;
    let grey = RGBColor(190, 190, 190);
    for ring in [0.25, 0.5, 0.75, 1.0] {
        let pts: Vec<(f64, f64)> = (0..=n).map(|i| point(ring, i % n, n)).collect();
        chart.draw_series(LineSeries::new(pts, grey)).map_err(err)?;
    }
    for (i, label) in axes.iter().enumerate() {
        chart
            .draw_series(LineSeries::new(vec![(0.0, 0.0), point(1.0, i, n)], grey))
            .map_err(err)?;
        let (x, y) = point(1.18, i, n);
        let style = TextStyle::from((FAMILY, 16).into_font()).pos(Pos::new(
            if x.abs() < 1e-6 {
                HPos::Center
            } else if x > 0.0 {
                HPos::Left
            } else {
                HPos::Right
            },
            VPos::Center,
        ));
        chart
            .draw_series(std::iter::once(Text::new(label.to_string(), (x, y), style)))
            .map_err(err)?;
    }
    for (m, vals) in methods.iter().zip(scaled(methods, n)) {
        let colour = method_colour(&m.name);
        let pts: Vec<(f64, f64)> = (0..=n).map(|i| point(vals[i % n].0, i % n, n)).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(pts.clone(), colour.mix(0.12))))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
            .map_err(err)?
            .label(m.name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        for (i, &(r, ci)) in vals.iter().enumerate() {
            let whisker = vec![point((r - ci).max(0.0), i, n), point(r + ci, i, n)];
            chart
                .draw_series(LineSeries::new(whisker, colour.stroke_width(1)))
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(Circle::new(
                    point(r, i, n),
                    3,
                    colour.filled(),
                )))
                .map_err(err)?;
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

/// Writes `stem.{png,svg}`: `methods` on the axes `axes` (each value a mean and its 95 %
/// half-width), each axis scaled by its best mean.
pub fn radar(stem: &Path, title: &str, axes: &[&str], methods: &[RadarMethod]) -> Result<()> {
    both_with(
        stem,
        (1000, 720),
        |r| draw(r, title, axes, methods),
        |r| draw(r, title, axes, methods),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_are_scaled_by_the_best_method() {
        let m = |name: &str, v: Vec<(f64, f64)>| RadarMethod {
            name: name.into(),
            values: v,
        };
        let s = scaled(
            &[
                m("a", vec![(2.0, 0.2), (0.0, 0.0)]),
                m("b", vec![(4.0, 0.4), (0.0, 0.0)]),
            ],
            2,
        );
        assert_eq!(s[0], vec![(0.5, 0.05), (0.0, 0.0)]);
        assert_eq!(s[1], vec![(1.0, 0.1), (0.0, 0.0)]);
    }

    #[test]
    fn radar_writes_both_files_with_labels() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("radar");
        let methods = vec![RadarMethod {
            name: "hmappo".into(),
            values: vec![(1.0, 0.1); 4],
        }];
        radar(&stem, "t", &["a", "b", "c", "efficiency"], &methods).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("efficiency") && svg.contains("hmappo"));
        assert!(std::fs::metadata(stem.with_extension("png")).unwrap().len() > 1000);
    }
}
