//! `figures/charge.{png,svg}` (`docs/figures/long-horizon-charge` in the results): what the
//! fleet's batteries hold over the slots of an episode, a share of their charge at its start,
//! one panel per scenario and one line per method (the mean over the evaluation episodes, then
//! over seeds, with the seeds' 95 % interval as bars). A rule that rations keeps charge for the
//! last tasks; the myopic oracle empties the fleet early.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::sweep::SweepSeries;
use super::{FAMILY, Panel, legend, method_colour, row_of_panels};
use crate::tables::charge::{ChargeRow, curve};
use crate::tables::long_horizon::by_fleet_size;

/// One panel: a scenario's title and its methods' curves (x: the slot, 0 the episode's start).
#[derive(Debug, Clone)]
pub struct ChargePanel {
    /// The panel's title.
    pub title: String,
    /// One line per method.
    pub series: Vec<SweepSeries>,
}

fn panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &ChargePanel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing {}: {e:?}", p.title);
    let last = p
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|q| q.0))
        .fold(1.0, f64::max);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FAMILY, 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..last, 0f64..1.02)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("slot (task) of the episode")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc("fleet's charge (share of the start)")
        .y_label_formatter(&|y| format!("{y:.1}"))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()
        .map_err(err)?;
    for s in &p.series {
        let colour = s.colour;
        chart
            .draw_series(LineSeries::new(
                s.points.iter().map(|q| (q.0, q.1)),
                colour.stroke_width(2),
            ))
            .map_err(err)?
            .label(s.name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        let bars = s
            .points
            .iter()
            .filter(|q| q.2.is_finite() && q.2 > 0.0)
            .map(|&(x, m, h)| PathElement::new(vec![(x, m - h), (x, m + h)], colour));
        chart.draw_series(bars).map_err(err)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// The methods the figure draws, by their `charge.csv` name, with their legend names.
pub const METHODS: [(&str, &str); 5] = [
    ("hmappo", "H-MAPPO"),
    ("rationed", "rationing rule"),
    ("heuristic", "heuristic"),
    ("oracle", "myopic oracle"),
    ("oracle-greedy", "myopic oracle (greedy search)"),
];

/// One panel per scenario of `rows` (by fleet size, as the long-horizon table orders them),
/// with a line for each of the methods of `METHODS` the rows have.
pub fn panels(rows: &[ChargeRow]) -> Vec<ChargePanel> {
    by_fleet_size(rows.iter().map(|r| r.scenario.as_str()))
        .into_iter()
        .map(|sc| ChargePanel {
            title: sc.to_string(),
            series: METHODS
                .iter()
                .map(|&(m, name)| (name, m, curve(rows, sc, m)))
                .filter(|(_, _, c)| !c.is_empty())
                .map(|(name, m, c)| SweepSeries::over_seeds(name.into(), method_colour(m), c))
                .collect(),
        })
        .collect()
}

impl Panel for ChargePanel {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        panel(area, self)
    }
}

/// Writes `stem.{png,svg}` with the panels in a row.
pub fn charge(stem: &Path, panels: &[ChargePanel]) -> Result<()> {
    row_of_panels(stem, panels, (560, 500))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_method_of_every_panel_is_drawn() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("charge");
        let line = |name: &str, end: f64| {
            SweepSeries::over_seeds(
                name.into(),
                method_colour(name),
                [
                    (0.0, vec![1.0, 1.0]),
                    (1.0, vec![0.6, 0.7]),
                    (2.0, vec![end]),
                ],
            )
        };
        let panels = [ChargePanel {
            title: "n5-3j-15tasks".into(),
            series: vec![line("hmappo", 0.2), line("oracle", 0.0)],
        }];
        charge(&stem, &panels).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("n5-3j-15tasks") && svg.contains("hmappo") && svg.contains("oracle"));
        assert!(dir.path().join("charge.png").exists());
    }
}
