//! `figures/scenarios.{png,svg}`: the methods compared across the scenarios of a sweep over
//! several configs. Four panels of horizontal bars, one row per scenario and one bar per
//! method: η as a share of the oracle's, the completion ratio, the covert share and the team
//! size, each the mean over the sweep's seeds.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{FAMILY, axis_number, both_with, legend, method_colour};
use crate::tables::comparison::{METHODS, MethodAt, ScenarioAt};

/// One panel: its title, its axis and the figure it reads of each method.
struct Panel {
    title: &'static str,
    x_desc: &'static str,
    value: fn(&MethodAt) -> f64,
}

const PANELS: [Panel; 4] = [
    Panel {
        title: "Cooperation efficiency",
        x_desc: "η / the oracle's η",
        value: |m| m.oracle_share,
    },
    Panel {
        title: "Completion",
        x_desc: "completion ratio",
        value: |m| m.completion,
    },
    Panel {
        title: "Covertness",
        x_desc: "share of covert slices",
        value: |m| m.covertness,
    },
    Panel {
        title: "Team",
        x_desc: "AUVs selected per slot",
        value: |m| m.team,
    },
];

/// The methods that have a finite value on `panel` somewhere, in [`METHODS`] order.
fn methods_on(scenarios: &[ScenarioAt], panel: &Panel) -> Vec<&'static str> {
    METHODS
        .into_iter()
        .filter(|m| {
            scenarios
                .iter()
                .filter_map(|s| s.get(m))
                .any(|v| (panel.value)(v).is_finite())
        })
        .collect()
}

/// Width of the bars of the first panel, px (the other panels share what is left).
const FIRST_BARS_PX: i32 = 430;

/// Room for the longest scenario label left of the first panel's axis, px: about 8.5 px per
/// character of the 15-point labels.
fn names_px(scenarios: &[ScenarioAt]) -> i32 {
    let chars = scenarios
        .iter()
        .map(|s| s.label.chars().count())
        .max()
        .unwrap_or(0);
    24 + (chars as f64 * 8.5).ceil() as i32
}

/// One panel: scenario i's bars fill the band (i, i + 1) of the y axis, top to bottom. The
/// first panel (`names_px` wide room for them) also carries the scenario names and the legend,
/// in room left for it right of the bars.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scenarios: &[ScenarioAt],
    p: &Panel,
    names_px: Option<i32>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing {}: {e:?}", p.title);
    let with_names = names_px.is_some();
    let methods = methods_on(scenarios, p);
    let n = scenarios.len() as f64;
    let x_hi = scenarios
        .iter()
        .flat_map(|s| s.methods.values().map(p.value))
        .filter(|x| x.is_finite())
        .fold(0.0f64, f64::max)
        .max(1e-9)
        * if with_names { 1.4 } else { 1.08 };
    let mut chart = ChartBuilder::on(area)
        .caption(p.title, (FAMILY, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(names_px.unwrap_or(10))
        .build_cartesian_2d(0.0..x_hi, 0.0..n)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(p.x_desc)
        .x_labels(5)
        .x_label_formatter(&axis_number(0.0, x_hi))
        .y_labels(0)
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .disable_y_mesh()
        .draw()
        .map_err(err)?;
    let height = 0.8 / methods.len().max(1) as f64;
    for (j, &m) in methods.iter().enumerate() {
        let colour = method_colour(m);
        let bars: Vec<Rectangle<(f64, f64)>> = scenarios
            .iter()
            .enumerate()
            .filter_map(|(i, s)| s.get(m).map(|v| (i, (p.value)(v))))
            .filter(|(_, x)| x.is_finite())
            .map(|(i, x)| {
                let top = n - i as f64 - 0.1 - j as f64 * height;
                Rectangle::new([(0.0, top - height), (x, top)], colour.filled())
            })
            .collect();
        chart
            .draw_series(bars)
            .map_err(err)?
            .label(m)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], colour.filled()));
    }
    if with_names {
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        names(area, &chart, scenarios).map_err(err)?;
    }
    Ok(())
}

/// Writes each scenario's label left of its band, right-aligned against the y axis.
fn names<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    scenarios: &[ScenarioAt],
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, y0) = area.get_base_pixel();
    let n = scenarios.len() as f64;
    let style = TextStyle::from((FAMILY, 15).into_font()).pos(Pos::new(HPos::Right, VPos::Center));
    for (i, s) in scenarios.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(0.0, n - i as f64 - 0.5));
        area.draw(&Text::new(
            s.label.clone(),
            (px - x0 - 8, py - y0),
            style.clone(),
        ))?;
    }
    Ok(())
}

/// Writes `stem.{png,svg}` comparing every method across `scenarios`.
pub fn scenarios(stem: &Path, scenarios: &[ScenarioAt]) -> Result<()> {
    fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: &[ScenarioAt]) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let label_px = names_px(s);
        let (names, rest) = root.split_horizontally(label_px + FIRST_BARS_PX);
        panel(&names, s, &PANELS[0], Some(label_px))?;
        for (area, p) in rest.split_evenly((1, 3)).iter().zip(&PANELS[1..]) {
            panel(area, s, p, None)?;
        }
        Ok(())
    }
    let height = 160 + 60 * scenarios.len() as u32;
    both_with(
        stem,
        (2200, height),
        |r| draw(r, scenarios),
        |r| draw(r, scenarios),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::Estimate;

    #[test]
    fn scenarios_writes_both_files() {
        let at = |share| MethodAt {
            efficiency: Estimate {
                mean: 1e-3,
                ci95: 1e-4,
            },
            oracle_share: share,
            completion: 0.9,
            covertness: 1.0,
            team: 3.0,
            charge_left: 0.5,
            seeds: 3,
        };
        let s: Vec<ScenarioAt> = ["n3-eve-central", "n12-eve-far"]
            .into_iter()
            .map(|label| ScenarioAt {
                label: label.into(),
                methods: [("hmappo", at(0.97)), ("oracle", at(1.0))].into(),
            })
            .collect();
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("scenarios");
        scenarios(&stem, &s).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("n12-eve-far") && svg.contains("oracle") && svg.contains("Team"));
        assert!(stem.with_extension("png").exists());
    }
}
