//! `figures/trajectories.{png,svg}`: one evaluation episode. Left, the top view: the
//! eavesdropper, each slot's target area and sub-targets, every AUV's path. Right, each AUV's
//! depth against time. Slices in which the team broke covertness are marked on the transmitting
//! AUVs' positions.

use std::path::Path;

use anyhow::{Result, anyhow};
use hrl::evaluate::SlotTrace;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::{FAMILY, both_with, legend};

/// What the figure shows besides the traces.
#[derive(Debug, Clone, Copy)]
pub struct World {
    /// Box corners, m.
    pub box_min_m: [f64; 3],
    /// Box corners, m.
    pub box_max_m: [f64; 3],
    /// Eavesdropper, m.
    pub eve_m: [f64; 3],
    /// Duration of a slice, s.
    pub slice_s: f64,
}

/// A distinct colour per AUV (cycling after eight).
fn auv_colour(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(230, 159, 0),
        RGBColor(86, 180, 233),
        RGBColor(120, 60, 20),
        RGBColor(60, 60, 60),
    ];
    C[i % C.len()]
}

/// Each AUV's path over the whole episode as (slice index, position).
fn paths(trace: &[SlotTrace]) -> Vec<Vec<(usize, [f64; 3])>> {
    let n = trace.first().map_or(0, |s| s.selected.len());
    let mut out = vec![Vec::new(); n];
    let mut t = 0;
    for slot in trace {
        for (k, positions) in slot.positions.iter().enumerate() {
            for (i, p) in positions.iter().enumerate().take(n) {
                out[i].push((t + k, *p));
            }
        }
        t += slot.positions.len().saturating_sub(1);
    }
    out
}

/// The transmitting AUVs' positions (slice index, position) in slices that were not covert.
fn breaches(trace: &[SlotTrace]) -> Vec<(usize, [f64; 3])> {
    let mut out = Vec::new();
    let mut t = 0;
    for slot in trace {
        for (k, &covert) in slot.covert.iter().enumerate() {
            if covert {
                continue;
            }
            for (i, &sel) in slot.selected.iter().enumerate() {
                if sel {
                    out.push((t + k + 1, slot.positions[k + 1][i]));
                }
            }
        }
        t += slot.positions.len().saturating_sub(1);
    }
    out
}

fn circle(c: [f64; 3], r: f64) -> Vec<(f64, f64)> {
    (0..=48)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 48.0;
            (c[0] + r * a.cos(), c[1] + r * a.sin())
        })
        .collect()
}

fn top_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    trace: &[SlotTrace],
    w: &World,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing the top view: {e:?}");
    let mut chart = ChartBuilder::on(area)
        .caption("Top view", (FAMILY, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            w.box_min_m[0]..w.box_max_m[0],
            w.box_min_m[1]..w.box_max_m[1],
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()
        .map_err(err)?;
    draw_areas(&mut chart, trace)?;
    for (i, path) in paths(trace).iter().enumerate() {
        let colour = auv_colour(i);
        chart
            .draw_series(LineSeries::new(
                path.iter().map(|(_, p)| (p[0], p[1])),
                colour.stroke_width(2),
            ))
            .map_err(err)?
            .label(format!("AUV {}", i + 1))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    let red = RGBColor(200, 0, 0);
    let b = breaches(trace);
    let series = chart
        .draw_series(b.iter().map(|(_, p)| Cross::new((p[0], p[1]), 4, red)))
        .map_err(err)?;
    if !b.is_empty() {
        series
            .label("not covert")
            .legend(move |(x, y)| Cross::new((x + 10, y), 4, red));
    }
    chart
        .draw_series(std::iter::once(TriangleMarker::new(
            (w.eve_m[0], w.eve_m[1]),
            8,
            BLACK.filled(),
        )))
        .map_err(err)?
        .label("eavesdropper")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, BLACK.filled()));
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

/// The slots' target areas (grey rectangles) and sub-target circles, in the top view.
fn draw_areas<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    trace: &[SlotTrace],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing the target areas: {e:?}");
    let grey = RGBColor(150, 150, 150);
    for (s, slot) in trace.iter().enumerate() {
        let [x, y, _, l, wd] = slot.area;
        let rect = Rectangle::new(
            [(x - l / 2.0, y - wd / 2.0), (x + l / 2.0, y + wd / 2.0)],
            grey,
        );
        let series = chart.draw_series(std::iter::once(rect)).map_err(err)?;
        if s == 0 {
            series
                .label("target area")
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], grey));
        }
        for &(c, r) in &slot.subtargets {
            chart
                .draw_series(LineSeries::new(circle(c, r), grey.mix(0.6)))
                .map_err(err)?;
        }
    }
    Ok(())
}

fn depth_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    trace: &[SlotTrace],
    w: &World,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing the depth view: {e:?}");
    let all = paths(trace);
    let t_end = all
        .first()
        .and_then(|p| p.last())
        .map_or(1, |(t, _)| *t)
        .max(1) as f64
        * w.slice_s;
    let mut chart = ChartBuilder::on(area)
        .caption("Depth", (FAMILY, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, w.box_min_m[2]..w.box_max_m[2])
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("z (m)")
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()
        .map_err(err)?;
    for (i, path) in all.iter().enumerate() {
        chart
            .draw_series(LineSeries::new(
                path.iter().map(|(t, p)| (*t as f64 * w.slice_s, p[2])),
                auv_colour(i).stroke_width(2),
            ))
            .map_err(err)?;
    }
    let red = RGBColor(200, 0, 0);
    chart
        .draw_series(
            breaches(trace)
                .iter()
                .map(|(t, p)| Cross::new((*t as f64 * w.slice_s, p[2]), 4, red)),
        )
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            [(0.0, w.eve_m[2]), (t_end, w.eve_m[2])],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?
        .label("eavesdropper depth")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    Ok(())
}

/// Writes `stem.{png,svg}` for the recorded slots `trace` of one episode.
pub fn trajectories(stem: &Path, trace: &[SlotTrace], world: &World) -> Result<()> {
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        trace: &[SlotTrace],
        w: &World,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let panels = root.split_evenly((1, 2));
        top_view(&panels[0], trace, w)?;
        depth_view(&panels[1], trace, w)
    }
    both_with(
        stem,
        (1400, 640),
        |r| draw(r, trace, world),
        |r| draw(r, trace, world),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slot(covert: Vec<bool>) -> SlotTrace {
        SlotTrace {
            area: [0.0, 0.0, -50.0, 40.0, 20.0],
            selected: vec![true, false],
            subtargets: vec![([0.0, 0.0, -50.0], 10.0)],
            positions: (0..=covert.len())
                .map(|k| vec![[k as f64, 0.0, -50.0], [0.0, k as f64, -60.0]])
                .collect(),
            covert,
        }
    }

    #[test]
    fn breaches_mark_the_transmitting_auvs_after_the_slice() {
        let trace = vec![slot(vec![true, false]), slot(vec![false, true])];
        let b = breaches(&trace);
        assert_eq!(b, vec![(2, [2.0, 0.0, -50.0]), (3, [1.0, 0.0, -50.0])]);
        assert_eq!(paths(&trace)[1].len(), 6);
    }

    #[test]
    fn trajectories_writes_both_files() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("trajectories");
        let world = World {
            box_min_m: [-100.0, -100.0, -200.0],
            box_max_m: [100.0, 100.0, 0.0],
            eve_m: [70.0, 70.0, -10.0],
            slice_s: 1.0,
        };
        trajectories(&stem, &[slot(vec![true, false])], &world).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("eavesdropper") && svg.contains("not covert"));
    }
}
