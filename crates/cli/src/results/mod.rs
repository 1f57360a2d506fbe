//! The results pages, generated: `docs/RESULTS.md` and the README's headline table, made from
//! the documents in `docs/results/` that `hmappo eval`, `sweep` and `tradeoff` wrote, each
//! table with the command that made its document. `hmappo results` writes them;
//! `hmappo results --check` fails when the committed pages differ from what it would write.

mod budget;
mod large_fleets;
mod long_horizon;
mod sections;
mod studies;

use std::path::Path;

use anyhow::{Result, bail};

pub use sections::headline;

/// The README's lines between these two markers are the headline table.
pub const HEADLINE_START: &str =
    "<!-- results:headline (made by `hmappo results`; edit docs/results/, not this) -->";
/// The end marker of the README's headline table.
pub const HEADLINE_END: &str = "<!-- /results:headline -->";

/// The whole of `docs/RESULTS.md` from the documents in `results`.
pub fn results_page(results: &Path) -> Result<String> {
    let mut page = String::from(sections::INTRO);
    for b in &sections::BLOCKS {
        page += &sections::block(results, b)?;
    }
    page += &sections::curves_figure();
    page += &sections::levels(results)?;
    page += &studies::tradeoff(results)?;
    page += &studies::sweep(results)?;
    page += &studies::scenarios(results)?;
    page += &long_horizon::long_horizon(results)?;
    page += &large_fleets::large_fleets(results)?;
    page += &budget::budget(results)?;
    Ok(page)
}

/// Draws the page's generated figures into `figures`: `eval-curves.{png,svg}`,
/// `scenarios.{png,svg}`, `long-horizon-charge.{png,svg}` and `budget.{png,svg}`.
pub fn draw_figures(results: &Path, figures: &Path) -> Result<()> {
    crate::plot::eval_curves(
        &figures.join("eval-curves"),
        &sections::curve_panels(results)?,
    )?;
    crate::plot::scenarios(
        &figures.join("scenarios"),
        &crate::tables::comparison::read(&results.join(studies::SCENARIOS))?,
    )?;
    let charge = crate::tables::charge::read(&results.join(long_horizon::CHARGE))?;
    crate::plot::charge(
        &figures.join(long_horizon::FIGURE),
        &crate::plot::charge_panels(&charge),
    )?;
    let rows = crate::tables::documents::read_sweep(&results.join(budget::BUDGET))?;
    crate::plot::budget(
        &figures.join("budget"),
        &crate::tables::budget::cells(&rows)?,
    )
}

/// `readme` with the text between its headline markers replaced by `table`.
pub fn splice_headline(readme: &str, table: &str) -> Result<String> {
    let (Some(start), Some(end)) = (readme.find(HEADLINE_START), readme.find(HEADLINE_END)) else {
        bail!(
            "README: the markers of the headline table are missing ({HEADLINE_START} … {HEADLINE_END})"
        );
    };
    if end < start {
        bail!("README: the headline table's end marker comes before its start");
    }
    let body_start = start + HEADLINE_START.len();
    Ok(format!(
        "{}\n{}{}",
        &readme[..body_start],
        table,
        &readme[end..]
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splicing_replaces_only_what_lies_between_the_markers() {
        let readme = format!("a\n{HEADLINE_START}\nold\n{HEADLINE_END}\nb\n");
        let new = splice_headline(&readme, "new\n").unwrap();
        assert_eq!(
            new,
            format!("a\n{HEADLINE_START}\nnew\n{HEADLINE_END}\nb\n")
        );
        assert_eq!(splice_headline(&new, "new\n").unwrap(), new);
        assert!(splice_headline("no markers", "x").is_err());
    }
}
