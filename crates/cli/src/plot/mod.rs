//! The paper's figures, as PNG and SVG: labelled axes with units, legends, one colour per method
//! everywhere. The PNG text uses the bundled DejaVu Sans font (a fresh machine may have none).

use std::path::Path;

mod budget;
mod charge;
mod convergence;
mod eval_curves;
mod radar;
mod scenarios;
mod sweep;
mod tradeoff;
mod trajectories;

pub use budget::budget;
pub use charge::{ChargePanel, charge, panels as charge_panels};
pub use convergence::convergence;
pub use eval_curves::{CurvePanel, RunCurve, eval_curves};
pub use radar::{RadarMethod, radar};
pub use scenarios::scenarios;
use std::sync::Once;
pub use sweep::{SweepPanels, SweepSeries, sweep};
pub use tradeoff::{TradeoffAt, TradeoffSeries, tradeoff};
pub use trajectories::{World, trajectories};

use anyhow::{Result, anyhow};
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

/// The bundled font (DejaVu Sans; licence in `crates/cli/assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// The font family every figure uses.
pub const FAMILY: &str = "sans-serif";

fn register_font() {
    REGISTER.call_once(|| {
        // The bytes are a valid TrueType font, checked by the plot tests.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// The colour of a method, the same in every figure.
pub fn method_colour(name: &str) -> RGBColor {
    match name {
        n if n.starts_with("hmappo") => RGBColor(0, 114, 178),
        "maddpg" => RGBColor(213, 94, 0),
        "random" => RGBColor(128, 128, 128),
        "heuristic" => RGBColor(0, 158, 115),
        n if n.starts_with("oracle") => RGBColor(230, 159, 0),
        _ => RGBColor(204, 121, 167),
    }
}

/// The label formatter of an axis over `lo..hi`: scientific notation below 0.01 (η is of order
/// 1e-3), otherwise as many decimals as a tick spacing of a tenth of the range needs, at least
/// three (so that a covertness axis from 0.998 to 1 reads 0.9985, 0.9990, …). In scientific
/// notation the mantissa gets the digits that spacing needs too, at least one (an η axis from
/// 2.3e-3 to 2.8e-3 reads 2.35e-3, 2.40e-3, …).
pub fn axis_number(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let step = ((hi - lo) / 10.0).abs().max(1e-12);
    let decimals = (-step.log10()).ceil().clamp(3.0, 8.0) as usize;
    let magnitude = lo.abs().max(hi.abs()).max(1e-300).log10().floor();
    let mantissa = (magnitude - step.log10().floor()).clamp(1.0, 4.0) as usize;
    move |y: &f64| {
        if y.abs() >= 0.01 || *y == 0.0 {
            format!("{y:.decimals$}")
        } else {
            format!("{y:.mantissa$e}")
        }
    }
}

/// The range of `ys` padded by 5 % (0..1 when empty).
pub fn range(ys: &[f64]) -> (f64, f64) {
    let lo = ys.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// Draws the series labels of `chart` (every figure's legend: a framed box at `position`).
pub fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .label_font((FAMILY, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(|e| anyhow!("drawing a legend: {e:?}"))
}

/// A panel of a figure whose panels stand side by side ([`row_of_panels`]).
pub trait Panel {
    /// Draws the panel on `area`.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// Writes `stem.{png,svg}` with one panel per entry of `panels`, side by side, each `size.0`
/// pixels wide and `size.1` high.
pub fn row_of_panels<P: Panel>(stem: &Path, panels: &[P], size: (u32, u32)) -> Result<()> {
    fn draw<DB: DrawingBackend, P: Panel>(root: &DrawingArea<DB, Shift>, panels: &[P]) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (area, p) in areas.iter().zip(panels) {
            p.draw(area)?;
        }
        Ok(())
    }
    let width = size.0 * panels.len().max(1) as u32;
    both_with(
        stem,
        (width, size.1),
        |r| draw(r, panels),
        |r| draw(r, panels),
    )
}

/// Writes `stem.png` and `stem.svg` of `size` pixels, drawn by one closure per backend
/// (closures cannot be generic).
pub fn both_with(
    stem: &Path,
    size: (u32, u32),
    png: impl Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<()>,
    svg: impl Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<()>,
) -> Result<()> {
    register_font();
    if let Some(dir) = stem.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let png_path = stem.with_extension("png");
    {
        let root = BitMapBackend::new(&png_path, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| anyhow!("{}: {e}", png_path.display()))?;
        png(&root)?;
        root.present()
            .map_err(|e| anyhow!("{}: {e}", png_path.display()))?;
    }
    let svg_path = stem.with_extension("svg");
    let root = SVGBackend::new(&svg_path, size).into_drawing_area();
    root.fill(&WHITE)
        .map_err(|e| anyhow!("{}: {e}", svg_path.display()))?;
    svg(&root)?;
    root.present()
        .map_err(|e| anyhow!("{}: {e}", svg_path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::axis_number;

    #[test]
    fn axis_labels_have_the_decimals_their_range_needs() {
        let wide = axis_number(0.0, 1.0);
        assert_eq!(
            (wide(&0.5), wide(&0.0025)),
            ("0.500".into(), "2.5e-3".into())
        );
        let eta = axis_number(2.3e-3, 2.8e-3);
        assert_eq!(
            (eta(&2.35e-3), eta(&2.4e-3)),
            ("2.35e-3".into(), "2.40e-3".into())
        );
        let narrow = axis_number(0.998, 1.0);
        assert_eq!(
            (narrow(&0.9985), narrow(&1.0)),
            ("0.9985".into(), "1.0000".into())
        );
    }

    use super::*;

    #[test]
    fn the_bundled_font_is_valid() {
        assert!(plotters::style::register_font("test-font", FontStyle::Normal, FONT).is_ok());
    }
}
