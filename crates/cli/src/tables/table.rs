//! Markdown tables and the number formats of the results pages.

/// A Markdown table: a header row and body rows of cells.
#[derive(Debug, Clone, Default)]
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column titles.
    pub fn new(header: &[&str]) -> Self {
        Self {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row (as many cells as the header has titles).
    pub fn row(&mut self, cells: Vec<String>) {
        debug_assert_eq!(cells.len(), self.header.len());
        self.rows.push(cells);
    }

    /// The table as Markdown, one line per row, ending in a newline.
    pub fn markdown(&self) -> String {
        let line = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
        let mut out = line(&self.header);
        out += &line(&vec!["---".to_string(); self.header.len()]);
        for r in &self.rows {
            out += &line(r);
        }
        out
    }
}

impl Table {
    /// The table as plain text for a terminal: each column padded to its widest cell, two
    /// spaces between columns, the first left-aligned and the others right-aligned.
    pub fn text(&self) -> String {
        let width = |c: &str| c.chars().count();
        let mut widths: Vec<usize> = self.header.iter().map(|h| width(h)).collect();
        for r in &self.rows {
            for (w, c) in widths.iter_mut().zip(r) {
                *w = (*w).max(width(c));
            }
        }
        let line = |cells: &[String]| {
            let padded: Vec<String> = cells
                .iter()
                .zip(&widths)
                .enumerate()
                .map(|(i, (c, &w))| {
                    let pad = " ".repeat(w - width(c));
                    if i == 0 {
                        format!("{c}{pad}")
                    } else {
                        format!("{pad}{c}")
                    }
                })
                .collect();
            format!("{}\n", padded.join("  ").trim_end())
        };
        let mut out = line(&self.header);
        for r in &self.rows {
            out += &line(r);
        }
        out
    }
}

/// The power of ten of `x`'s leading digit (0 for 0).
fn exponent(x: f64) -> i32 {
    if x == 0.0 || !x.is_finite() {
        0
    } else {
        x.abs().log10().floor() as i32
    }
}

/// `x` in scientific notation with `digits` decimals: `2.59e-3`.
pub fn sci(x: f64, digits: usize) -> String {
    let e = exponent(x);
    format!("{:.digits$}e{e}", x / 10f64.powi(e))
}

/// A mean and its interval half-width in the mean's power of ten: `2.59e-3 ± 0.02e-3`.
pub fn sci_pm(mean: f64, ci: f64, digits: usize) -> String {
    let e = exponent(mean);
    let scale = 10f64.powi(e);
    if ci.is_finite() {
        format!(
            "{:.digits$}e{e} ± {:.digits$}e{e}",
            mean / scale,
            ci / scale
        )
    } else {
        sci(mean, digits)
    }
}

/// A mean and its interval half-width with `digits` decimals: `0.973 ± 0.004`; an interval
/// that rounds to nothing is written `± 0`.
pub fn fixed_pm(mean: f64, ci: f64, digits: usize) -> String {
    if !ci.is_finite() {
        return format!("{mean:.digits$}");
    }
    let half = format!("{ci:.digits$}");
    if half.trim_start_matches(['0', '.']).is_empty() {
        format!("{mean:.digits$} ± 0")
    } else {
        format!("{mean:.digits$} ± {half}")
    }
}

/// `x` as a percentage with one decimal: `102.2 %`.
pub fn percent(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_tables_align_their_columns() {
        let mut t = Table::new(&["method", "η"]);
        t.row(vec!["heuristic".into(), "2.61 ± 0.02".into()]);
        t.row(vec!["oracle".into(), "2.6 ± 0".into()]);
        assert_eq!(
            t.text(),
            "method               η\nheuristic  2.61 ± 0.02\noracle         2.6 ± 0\n"
        );
    }

    #[test]
    fn formats() {
        assert_eq!(sci(2.596e-3, 2), "2.60e-3");
        assert_eq!(sci_pm(2.59e-3, 0.02e-3, 2), "2.59e-3 ± 0.02e-3");
        assert_eq!(sci_pm(2.59e-3, f64::NAN, 2), "2.59e-3");
        assert_eq!(fixed_pm(0.9731, 0.0042, 3), "0.973 ± 0.004");
        assert_eq!(fixed_pm(1.0, 0.0, 4), "1.0000 ± 0");
        assert_eq!(percent(1.0222), "102.2 %");
        let mut t = Table::new(&["a", "b"]);
        t.row(vec!["1".into(), "2".into()]);
        assert_eq!(t.markdown(), "| a | b |\n| --- | --- |\n| 1 | 2 |\n");
    }
}
