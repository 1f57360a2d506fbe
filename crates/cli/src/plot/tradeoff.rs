//! `figures/tradeoff.{png,svg}`: the model's trade-off. Left, cooperation efficiency η against the
//! team size k, one line per ε (mean ± 95 % interval over episodes), with the heuristic (×) and
//! the oracle (▲) drawn at their mean team size; right, covertness against k, the same way.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::{FAMILY, axis_number, both_with, legend, range};

/// One policy's point: (mean team size, η mean, η 95 % half-width, covertness mean).
pub type TradeoffAt = (f64, f64, f64, f64);

/// The points of one ε.
#[derive(Debug, Clone, Default)]
pub struct TradeoffSeries {
    /// ε of the series.
    pub epsilon: f64,
    /// team-1 … team-N, in order.
    pub teams: Vec<TradeoffAt>,
    /// The plain heuristic.
    pub heuristic: Option<TradeoffAt>,
    /// The oracle.
    pub oracle: Option<TradeoffAt>,
}

/// Colours of the ε lines (Okabe–Ito, then repeating).
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
];

/// Which quantity a panel shows.
#[derive(Clone, Copy)]
enum Panel {
    Efficiency,
    Covertness,
}

impl Panel {
    fn value(self, at: &TradeoffAt) -> (f64, f64) {
        match self {
            Self::Efficiency => (at.1, at.2),
            Self::Covertness => (at.3, 0.0),
        }
    }
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    which: Panel,
    series: &[TradeoffSeries],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (title, y_desc) = match which {
        Panel::Efficiency => ("Cooperation efficiency", "η (1/s)"),
        Panel::Covertness => ("Covertness", "share of covert slices"),
    };
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing {title}: {e:?}");
    let all = || {
        series.iter().flat_map(|s| {
            s.teams
                .iter()
                .chain(s.heuristic.iter())
                .chain(s.oracle.iter())
        })
    };
    let ys: Vec<f64> = all()
        .flat_map(|a| {
            let (m, h) = which.value(a);
            [m - h, m + h]
        })
        .collect();
    let k_max = series.iter().map(|s| s.teams.len()).max().unwrap_or(1) as f64;
    let (y_lo, y_hi) = range(&ys);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FAMILY, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(0.5..k_max + 0.5, y_lo..y_hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("team size k (AUVs)")
        .x_labels(k_max as usize + 1)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc(y_desc)
        .y_label_formatter(&axis_number(y_lo, y_hi))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()
        .map_err(err)?;
    for (i, s) in series.iter().enumerate() {
        draw_epsilon(&mut chart, which, PALETTE[i % PALETTE.len()], s)?;
    }
    marker_legend(&mut chart)?;
    let at = match which {
        Panel::Efficiency => SeriesLabelPosition::UpperLeft,
        Panel::Covertness => SeriesLabelPosition::LowerLeft,
    };
    legend(&mut chart, at)
}

/// The chart of one panel: team size against η or covertness.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One ε's line over the team sizes (with 95 % bars), its heuristic (×) and its oracle (▲).
fn draw_epsilon<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    which: Panel,
    colour: RGBColor,
    s: &TradeoffSeries,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing ε = {}: {e:?}", s.epsilon);
    let line: Vec<(f64, f64)> = s
        .teams
        .iter()
        .enumerate()
        .map(|(k, a)| ((k + 1) as f64, which.value(a).0))
        .collect();
    chart
        .draw_series(LineSeries::new(line, colour.stroke_width(2)))
        .map_err(err)?
        .label(format!("ε = {}", s.epsilon))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    for (k, a) in s.teams.iter().enumerate() {
        let (m, h) = which.value(a);
        let x = (k + 1) as f64;
        chart
            .draw_series(LineSeries::new(
                vec![(x, m - h), (x, m + h)],
                colour.stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Circle::new((x, m), 3, colour.filled())))
            .map_err(err)?;
    }
    if let Some(a) = s.heuristic {
        let p = (a.0, which.value(&a).0);
        chart
            .draw_series(std::iter::once(Cross::new(p, 6, colour.stroke_width(2))))
            .map_err(err)?;
    }
    if let Some(a) = s.oracle {
        let p = (a.0, which.value(&a).0);
        chart
            .draw_series(std::iter::once(TriangleMarker::new(p, 7, colour.filled())))
            .map_err(err)?;
    }
    Ok(())
}

/// Legend entries for the two markers, in black.
fn marker_legend<DB: DrawingBackend>(chart: &mut Chart<'_, DB>) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing the legend: {e:?}");
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
        .map_err(err)?
        .label("heuristic, at its mean team size")
        .legend(|(x, y)| Cross::new((x + 10, y), 6, BLACK.stroke_width(2)));
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
        .map_err(err)?
        .label("oracle, at its mean team size")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 7, BLACK.filled()));
    Ok(())
}

/// Writes `stem.{png,svg}`: η and covertness against the team size, one line per ε.
pub fn tradeoff(stem: &Path, title: &str, series: &[TradeoffSeries]) -> Result<()> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        series: &[TradeoffSeries],
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let root = root
            .titled(title, (FAMILY, 18))
            .map_err(|e| anyhow!("drawing the title: {e:?}"))?;
        let panels = root.split_evenly((1, 2));
        panel(&panels[0], Panel::Efficiency, series)?;
        panel(&panels[1], Panel::Covertness, series)
    }
    both_with(
        stem,
        (1400, 560),
        |r| draw(r, title, series),
        |r| draw(r, title, series),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tradeoff_writes_both_files() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("tradeoff");
        let s = vec![TradeoffSeries {
            epsilon: 0.02,
            teams: vec![(1.0, 1e-3, 1e-4, 1.0), (2.0, 2e-3, 1e-4, 0.99)],
            heuristic: Some((2.0, 2e-3, 1e-4, 0.99)),
            oracle: Some((1.4, 2.5e-3, 1e-4, 1.0)),
        }];
        tradeoff(&stem, "test", &s).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("ε = 0.02") && svg.contains("oracle"));
        assert!(stem.with_extension("png").exists());
    }
}
