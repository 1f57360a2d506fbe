//! `figures/budget.{png,svg}`: the sample-efficiency curve. Left, each learner's cooperation
//! efficiency η as a share of the heuristic's on the same evaluation episodes, against its
//! training budget; right, the training's wall time against the budget. One line per learner
//! (and config), mean ± 95 % confidence interval over seeds; the budget is on a log axis.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::sweep::{LogAxis, SweepSeries, panel};
use super::{both_with, method_colour};
use crate::tables::budget::{Budgets, Cell};

/// The training budget's axis.
const BUDGET: LogAxis = LogAxis {
    desc: "training episodes",
    fallback: (1000.0, 30_000.0),
    labels: 12,
};

/// The series of the sample-efficiency figure, one line per learner.
#[derive(Debug, Clone, Copy)]
struct BudgetPanels<'a> {
    /// η as a share of the heuristic's.
    share: &'a [SweepSeries],
    /// The training's wall time, minutes.
    train_min: &'a [SweepSeries],
}

/// A learner's colour for its first config; its further configs take the colours of
/// [`FURTHER`] in turn.
fn line_colour(learner: &str, index: usize) -> RGBColor {
    match index {
        0 => method_colour(learner),
        i => FURTHER[(i - 1) % FURTHER.len()],
    }
}

/// The colours of a learner's second, third, … config: sky blue, black and yellow of the
/// Okabe–Ito palette the figures draw on, none of them a method's own colour.
const FURTHER: [RGBColor; 3] = [
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// One line per (config, learner) of `budgets`: per budget, the mean over seeds of `value`'s
/// samples with a Student-t 95 % interval (budgets without samples left out).
fn lines(budgets: &Budgets, value: impl Fn(&Cell) -> Vec<f64>) -> Vec<SweepSeries> {
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    budgets
        .iter()
        .map(|((config, learner), cells)| {
            let index = seen.entry(learner).or_default();
            let colour = line_colour(learner, *index);
            *index += 1;
            let samples = cells
                .iter()
                .map(|(&budget, c)| (budget as f64, value(c)))
                .filter(|(_, ys)| !ys.is_empty());
            SweepSeries::over_seeds(format!("{learner} ({config})"), colour, samples)
        })
        .collect()
}

/// Writes `stem.{png,svg}` with the share and wall-time panels of `budgets`.
pub fn budget(stem: &Path, budgets: &Budgets) -> Result<()> {
    let share = lines(budgets, |c| c.share.clone());
    let train_min = lines(budgets, |c| c.train_s.iter().map(|t| t / 60.0).collect());
    let series = BudgetPanels {
        share: &share,
        train_min: &train_min,
    };
    fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: BudgetPanels) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let panels = root.split_evenly((1, 2));
        panel(
            &panels[0],
            BUDGET,
            "Cooperation efficiency against the budget",
            "η as a share of the heuristic's",
            s.share,
            SeriesLabelPosition::LowerRight,
            (0.0, f64::INFINITY),
        )?;
        panel(
            &panels[1],
            BUDGET,
            "Training time",
            "wall time (min)",
            s.train_min,
            SeriesLabelPosition::UpperLeft,
            (0.0, f64::INFINITY),
        )
    }
    both_with(stem, (1500, 540), |r| draw(r, series), |r| draw(r, series))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budget_writes_both_files() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("budget");
        let cell = |share: f64| Cell {
            share: vec![share, share + 0.02],
            train_s: vec![60.0, 66.0],
            ..Cell::default()
        };
        let per_budget = BTreeMap::from([(2000, cell(0.7)), (20000, cell(0.75))]);
        let budgets = Budgets::from([(("paper-scratch".into(), "hmappo".into()), per_budget)]);
        budget(&stem, &budgets).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("hmappo (paper-scratch)") && svg.contains("training episodes"));
    }
}
