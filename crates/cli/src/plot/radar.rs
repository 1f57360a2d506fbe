//! `figures/radar.{png,svg}`: the paper's radar comparison. The methods differ by a few per cent,
//! so each axis spans the methods' own spread: the best mean sits on the rim, the worst at a
//! fifth of the radius, and the axis's end names the values at the centre and at the rim.
//! Whiskers along each axis show the 95 % confidence interval; the legend gives each method's
//! values.

use std::f64::consts::PI;
use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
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

/// Where the worst method sits on every axis, as a share of the radius.
const WORST_AT: f64 = 0.2;

/// The value at the centre and the value at the rim of each axis: the rim is the best mean, and
/// the worst mean sits at [`WORST_AT`] (a spread of 0, a tie, is widened to 0.1 % of the value
/// so that the tied methods all sit on the rim), or nearer the centre where that would put the
/// centre of a non-negative metric below 0.
fn axis_ranges(methods: &[RadarMethod], axes: usize) -> Vec<(f64, f64)> {
    (0..axes)
        .map(|i| {
            let means = methods.iter().map(|m| m.values[i].0);
            let best = means.clone().fold(f64::NEG_INFINITY, f64::max);
            let worst = means.fold(f64::INFINITY, f64::min);
            if !best.is_finite() {
                return (0.0, 1.0);
            }
            let spread = (best - worst).max(1e-3 * best.abs()).max(1e-300);
            let centre = best - spread / (1.0 - WORST_AT);
            // A metric that cannot be negative keeps its centre at 0 or above (a method near 0
            // then sits near the centre).
            let centre = if worst >= 0.0 {
                centre.max(0.0)
            } else {
                centre
            };
            (centre, best)
        })
        .collect()
}

/// Each method's (radius, whisker half-length) on each axis, from the axis ranges.
fn scaled(methods: &[RadarMethod], ranges: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    methods
        .iter()
        .map(|m| {
            ranges
                .iter()
                .zip(&m.values)
                .map(|(&(lo, hi), &(mean, ci))| ((mean - lo) / (hi - lo), ci / (hi - lo)))
                .collect()
        })
        .collect()
}

/// A value as the radar writes it: three significant digits, scientific below 0.01.
fn value(x: f64) -> String {
    if x.abs() < 0.01 && x != 0.0 {
        format!("{x:.2e}")
    } else {
        format!("{x:.4}")
    }
}

/// The radar's chart: the unit disc and room for the axes' labels.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws the radar of `methods` on `axes` into `root`.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    axes: &[&str],
    methods: &[RadarMethod],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FAMILY, 22))
        .margin(20)
        .build_cartesian_2d(-2.0f64..2.0, -1.3f64..1.3)
        .map_err(drawing_error::<DB>)?;
    let ranges = axis_ranges(methods, axes.len());
    draw_grid(&mut chart, axes, &ranges)?;
    for (m, vals) in methods.iter().zip(scaled(methods, &ranges)) {
        draw_method(&mut chart, m, &vals)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

/// A drawing error of the radar, as the command reports it.
fn drawing_error<DB: DrawingBackend>(e: DrawingAreaErrorKind<DB::ErrorType>) -> anyhow::Error
where
    DB::ErrorType: 'static,
{
    anyhow!("drawing the radar: {e:?}")
}

/// The rings, the spokes and each axis's label with the values at its centre and rim.
fn draw_grid<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    axes: &[&str],
    ranges: &[(f64, f64)],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = drawing_error::<DB>;
    let n = axes.len();
    let grey = RGBColor(190, 190, 190);
    for ring in [WORST_AT, 0.6, 1.0] {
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
        let (lo, hi) = ranges[i];
        let span = format!("centre {}, rim {}", value(lo), value(hi));
        let small = style.clone().transform(FontTransform::None);
        let small = TextStyle {
            font: (FAMILY, 13).into_font(),
            ..small
        };
        chart
            .draw_series([
                Text::new(label.to_string(), (x, y + 0.05), style),
                Text::new(span, (x, y - 0.06), small),
            ])
            .map_err(err)?;
    }
    Ok(())
}

/// One method: its polygon at the scaled values `vals` (radius, half-width per axis), its
/// legend entry with the raw values, and its whiskers and points.
fn draw_method<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    m: &RadarMethod,
    vals: &[(f64, f64)],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = drawing_error::<DB>;
    let n = vals.len();
    let colour = method_colour(&m.name);
    let pts: Vec<(f64, f64)> = (0..=n).map(|i| point(vals[i % n].0, i % n, n)).collect();
    chart
        .draw_series(std::iter::once(Polygon::new(pts.clone(), colour.mix(0.12))))
        .map_err(err)?;
    let values: Vec<String> = m.values.iter().map(|v| value(v.0)).collect();
    chart
        .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
        .map_err(err)?
        .label(format!("{}: {}", m.name, values.join(" · ")))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    for (i, &(r, ci)) in vals.iter().enumerate() {
        let whisker = vec![
            point((r - ci).max(0.0), i, n),
            point((r + ci).min(1.15), i, n),
        ];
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
    Ok(())
}

/// Writes `stem.{png,svg}`: `methods` on the axes `axes` (each value a mean and its 95 %
/// half-width), each axis spanning the methods' spread.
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
    fn the_best_method_is_on_the_rim_and_the_worst_at_a_fifth() {
        let m = |name: &str, v: Vec<(f64, f64)>| RadarMethod {
            name: name.into(),
            values: v,
        };
        let methods = [
            m("a", vec![(2.0, 0.2), (1.0, 0.0)]),
            m("b", vec![(4.0, 0.4), (1.0, 0.0)]),
            m("c", vec![(3.0, 0.0), (1.0, 0.0)]),
        ];
        let ranges = axis_ranges(&methods, 2);
        // Spread 2 over 0.8 of the radius: the axis spans 2.5, from 1.5 to 4.
        assert!((ranges[0].0 - 1.5).abs() < 1e-12 && ranges[0].1 == 4.0);
        let s = scaled(&methods, &ranges);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(close(s[0][0].0, 0.2) && close(s[0][0].1, 0.08));
        assert!(close(s[1][0].0, 1.0) && close(s[2][0].0, 0.6));
        // A tie puts every method on the rim.
        assert!(s.iter().all(|v| close(v[1].0, 1.0)));
        // A method near 0 keeps the centre of a non-negative axis at 0.
        let far = [m("a", vec![(0.1, 0.0)]), m("b", vec![(4.0, 0.0)])];
        assert_eq!(axis_ranges(&far, 1), vec![(0.0, 4.0)]);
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
