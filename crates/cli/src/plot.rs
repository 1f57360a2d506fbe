//! The paper's figures, as PNG and SVG: labelled axes with units, legends, one colour per method
//! everywhere. The PNG text uses the bundled DejaVu Sans font (a fresh machine may have none).

use std::path::Path;
use std::sync::Once;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The bundled font (DejaVu Sans; licence in `crates/cli/assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

const FAMILY: &str = "sans-serif";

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
        _ => RGBColor(204, 121, 167),
    }
}

/// Trailing moving average over `window` points.
pub fn moving_average(ys: &[f64], window: usize) -> Vec<f64> {
    let w = window.max(1);
    let mut out = Vec::with_capacity(ys.len());
    let mut sum = 0.0;
    for (i, y) in ys.iter().enumerate() {
        sum += y;
        if i >= w {
            sum -= ys[i - w];
        }
        out.push(sum / (i + 1).min(w) as f64);
    }
    out
}

fn range(ys: &[f64]) -> (f64, f64) {
    let lo = ys.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// One panel: raw values (light) and their moving average (dark) against the episode.
fn reward_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_desc: &str,
    ys: &[f64],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing {title}: {e:?}");
    let (lo, hi) = range(ys);
    let n = ys.len().max(2) as f64;
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FAMILY, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..n, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("episode")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc(y_desc)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()
        .map_err(err)?;
    let colour = method_colour("hmappo");
    chart
        .draw_series(LineSeries::new(
            ys.iter().enumerate().map(|(i, &y)| (i as f64, y)),
            colour.mix(0.25),
        ))
        .map_err(err)?
        .label("per episode")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.mix(0.25)));
    let window = (ys.len() / 20).clamp(1, 100);
    let avg = moving_average(ys, window);
    chart
        .draw_series(LineSeries::new(
            avg.iter().enumerate().map(|(i, &y)| (i as f64, y)),
            colour.stroke_width(2),
        ))
        .map_err(err)?
        .label(format!(
            "moving average ({window} episode{})",
            if window == 1 { "" } else { "s" }
        ))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    chart
        .configure_series_labels()
        .label_font((FAMILY, 15))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// `figures/convergence.{png,svg}`: the high- and low-level reward per episode.
pub fn convergence(stem: &Path, high: &[f64], low: &[f64]) -> Result<()> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        high: &[f64],
        low: &[f64],
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let panels = root.split_evenly((1, 2));
        reward_panel(
            &panels[0],
            "Central AUV (high level)",
            "mean reward per slot",
            high,
        )?;
        reward_panel(
            &panels[1],
            "AUVs (low level)",
            "mean reward per agent-slice",
            low,
        )
    }
    both_with(
        stem,
        (1400, 520),
        |r| draw(r, high, low),
        |r| draw(r, high, low),
    )
}

/// Like [`both`] with one closure per backend (closures cannot be generic).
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
    use super::*;

    #[test]
    fn the_bundled_font_is_valid() {
        assert!(plotters::style::register_font("test-font", FontStyle::Normal, FONT).is_ok());
    }

    #[test]
    fn moving_average_is_trailing() {
        assert_eq!(
            moving_average(&[1.0, 3.0, 5.0, 7.0], 2),
            vec![1.0, 2.0, 4.0, 6.0]
        );
    }

    #[test]
    fn convergence_writes_both_files() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("figures/convergence");
        let ys: Vec<f64> = (0..50).map(|i| (i as f64).sqrt()).collect();
        convergence(&stem, &ys, &ys).unwrap();
        assert!(std::fs::metadata(stem.with_extension("png")).unwrap().len() > 1000);
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("episode") && svg.contains("moving average"));
    }
}
