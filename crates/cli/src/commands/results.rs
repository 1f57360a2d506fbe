//! `hmappo results`: writes `docs/RESULTS.md`, the README's headline table and the evaluation
//! curves' figure (`figures/eval-curves` beside the page) from the documents in `docs/results/`;
//! with `--check`, writes nothing and fails when the page or the table differs.

use anyhow::{Context, Result, bail};

use crate::args::ResultsArgs;
use crate::results::{draw_figures, headline, results_page, splice_headline};

/// Runs `hmappo results`.
pub fn run(args: &ResultsArgs) -> Result<()> {
    let page = results_page(&args.results)?;
    let readme_now = std::fs::read_to_string(&args.readme)
        .with_context(|| format!("cannot read {}", args.readme.display()))?;
    let readme = splice_headline(&readme_now, &headline(&args.results)?)?;
    let page_now = std::fs::read_to_string(&args.page).unwrap_or_default();
    if args.check {
        let stale: Vec<String> = [
            (&args.page, page_now == page),
            (&args.readme, readme_now == readme),
        ]
        .iter()
        .filter(|(_, same)| !same)
        .map(|(p, _)| p.display().to_string())
        .collect();
        if !stale.is_empty() {
            bail!(
                "out of date: {} (not what `hmappo results` makes of {}); run `hmappo results` and commit",
                stale.join(" and "),
                args.results.display()
            );
        }
        eprintln!(
            "{} and {} are up to date",
            args.page.display(),
            args.readme.display()
        );
        return Ok(());
    }
    std::fs::write(&args.page, page)
        .with_context(|| format!("cannot write {}", args.page.display()))?;
    let figures = args
        .page
        .parent()
        .unwrap_or(std::path::Path::new("."))
        .join("figures");
    draw_figures(&args.results, &figures)?;
    std::fs::write(&args.readme, readme)
        .with_context(|| format!("cannot write {}", args.readme.display()))?;
    eprintln!(
        "wrote {} and the headline table of {}",
        args.page.display(),
        args.readme.display()
    );
    Ok(())
}
