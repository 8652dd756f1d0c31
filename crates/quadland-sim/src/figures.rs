//! Figs. 3–6 of the paper from fresh runs, as SVG and PNG (plotters, no system fonts:
//! text is rendered with `ab_glyph` and DejaVu Sans embedded from `assets/`).

use crate::scenario::{Controller, Scenario};
use crate::simulate::{SimResult, simulate};
use crate::{Result, SimError};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn pe<E: std::fmt::Display>(e: E) -> SimError {
    SimError::Plot(e.to_string())
}

/// One line of a figure: label, colour, (t, y) points.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Points.
    pub points: Vec<(f64, f64)>,
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    ylabel: &str,
    series: &[Series],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(pe)?;
    let pts = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in pts {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err(SimError::Plot(format!("{title}: nothing to plot")));
    }
    let pad = 0.05 * (y1 - y0).max(1e-3);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1.max(x0 + 1e-3), (y0 - pad)..(y1 + pad))
        .map_err(pe)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(ylabel)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(pe)?;
    for s in series {
        let c = s.color;
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied().filter(|p| p.1.is_finite()),
                c.stroke_width(2),
            ))
            .map_err(pe)?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(pe)?;
    root.present().map_err(pe)?;
    Ok(())
}

/// Writes `<out>/<stem>.svg` and `<out>/<stem>.png`.
pub fn plot(
    out: &Path,
    stem: &str,
    title: &str,
    ylabel: &str,
    series: &[Series],
) -> Result<Vec<PathBuf>> {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    std::fs::create_dir_all(out)?;
    let svg = out.join(format!("{stem}.svg"));
    let png = out.join(format!("{stem}.png"));
    draw(
        SVGBackend::new(&svg, (900, 540)).into_drawing_area(),
        title,
        ylabel,
        series,
    )?;
    draw(
        BitMapBackend::new(&png, (900, 540)).into_drawing_area(),
        title,
        ylabel,
        series,
    )?;
    Ok(vec![svg, png])
}

fn col(r: &SimResult, name: &str, t_from: f64, t_to: f64, shift: f64) -> Vec<(f64, f64)> {
    let cols = r.trace.columns();
    let Some((_, y)) = cols.iter().find(|(n, _)| *n == name) else {
        return Vec::new();
    };
    r.trace
        .t
        .iter()
        .zip(y.iter())
        .filter(|(t, _)| **t >= t_from && **t <= t_to)
        .map(|(t, y)| (t - shift, *y))
        .collect()
}

const RED: RGBColor = RGBColor(214, 39, 40);
const BROWN: RGBColor = RGBColor(140, 86, 75);
const BLUEC: RGBColor = RGBColor(31, 119, 180);
const GREENC: RGBColor = RGBColor(44, 160, 44);

/// Renders Figs. 3–6 into `out`; returns the files written.
pub fn render_all(out: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    // Fig. 3: z_r of the proposed method vs the divergence baseline, from the trigger.
    let base = Scenario::builtin("fig3-divergence")?;
    let div = simulate(&base, base.seed, None)?;
    let mut prop_sc = base.clone();
    prop_sc.controller = Controller::Proposed;
    let prop = simulate(&prop_sc, base.seed, None)?;
    let (tp, td) = (prop.summary.trigger_time, div.summary.trigger_time);
    files.extend(plot(
        out,
        "fig3",
        "Fig. 3: reference height from the trigger",
        "z_r (m)",
        &[
            Series {
                label: format!("proposed (lands in {:.2} s)", prop.summary.landing_time),
                color: RED,
                points: col(&prop, "z_ref", tp, tp + 15.0, tp),
            },
            Series {
                label: format!(
                    "constant divergence [1] ({:.2} s)",
                    div.summary.landing_time
                ),
                color: BROWN,
                points: col(&div, "z_ref", td, td + 15.0, td),
            },
        ],
    )?);
    // Fig. 4: ground effect, with and without adaptation.
    let ge = Scenario::builtin("fig4-ground-effect")?;
    let with = simulate(&ge, ge.seed, None)?;
    let mut na = ge.clone();
    na.lander.arc.adapt = false;
    let without = simulate(&na, ge.seed, None)?;
    let t0 = with.summary.trigger_time;
    let t1 = without.summary.trigger_time;
    files.extend(plot(
        out,
        "fig4",
        "Fig. 4: landing on the ground with ground effect",
        "z (m)",
        &[
            Series {
                label: "reference z_r".into(),
                color: BLUEC,
                points: col(&with, "z_ref", t0, t0 + 5.0, t0),
            },
            Series {
                label: format!(
                    "with adaptation (final err {:.3} m)",
                    with.summary.final_tracking_error
                ),
                color: RED,
                points: col(&with, "z", t0, t0 + 5.0, t0),
            },
            Series {
                label: format!(
                    "without adaptation (final err {:.3} m)",
                    without.summary.final_tracking_error
                ),
                color: GREENC,
                points: col(&without, "z", t1, t1 + 5.0, t1),
            },
        ],
    )?);
    // Fig. 5: estimation phase.
    let est = Scenario::builtin("fig5-estimation")?;
    let e = simulate(&est, est.seed, None)?;
    files.extend(plot(
        out,
        "fig5",
        "Fig. 5: platform motion estimate",
        "z_d (m)",
        &[
            Series {
                label: "true z_d".into(),
                color: BROWN,
                points: col(&e, "zd", 0.0, est.duration, 0.0),
            },
            Series {
                label: "estimate".into(),
                color: RED,
                points: col(&e, "zd_hat", 0.0, est.duration, 0.0),
            },
        ],
    )?);
    // Fig. 6: landing on the oscillating platform.
    let f6 = Scenario::builtin("fig6-oscillating")?;
    let r = simulate(&f6, f6.seed, None)?;
    let tt = r.summary.trigger_time;
    let (a, b) = (tt - 2.0, tt + r.summary.landing_time.max(1.0) + 1.0);
    files.extend(plot(
        out,
        "fig6",
        &format!(
            "Fig. 6: landing on the oscillating platform ({:.2} s)",
            r.summary.landing_time
        ),
        "height (m)",
        &[
            Series {
                label: "z".into(),
                color: BROWN,
                points: col(&r, "z", a, b, 0.0),
            },
            Series {
                label: "estimate".into(),
                color: RED,
                points: col(&r, "z_hat", a, b, 0.0),
            },
            Series {
                label: "reference z_r".into(),
                color: BLUEC,
                points: col(&r, "z_ref", a, b, 0.0),
            },
            Series {
                label: "platform z_d".into(),
                color: GREENC,
                points: col(&r, "zd", a, b, 0.0),
            },
        ],
    )?);
    Ok(files)
}

/// Bins of the campaign figure along T_p and H_s.
const CAMPAIGN_BINS: usize = 6;

/// One panel of the campaign figure: a (T_p, H_s) grid with one value per cell.
#[allow(clippy::too_many_arguments)]
fn campaign_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    tp: (f64, f64),
    hs: (f64, f64),
    cells: &[Vec<Option<(f64, usize)>>],
    colour: &dyn Fn(f64) -> RGBColor,
    label: &dyn Fn(f64) -> String,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(tp.0..tp.1, hs.0..hs.1)
        .map_err(pe)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("T_p (s)")
        .y_desc("H_s (m)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(pe)?;
    let n = CAMPAIGN_BINS as f64;
    let (dx, dy) = ((tp.1 - tp.0) / n, (hs.1 - hs.0) / n);
    for (i, row) in cells.iter().enumerate() {
        for (j, c) in row.iter().enumerate() {
            let (x0, y0) = (tp.0 + i as f64 * dx, hs.0 + j as f64 * dy);
            let (fill, text) = match c {
                Some((v, k)) => (colour(*v), format!("{} ({k})", label(*v))),
                None => (RGBColor(235, 235, 235), String::new()),
            };
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, y0), (x0 + dx, y0 + dy)],
                    fill.filled(),
                )))
                .map_err(pe)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    text,
                    (x0 + 0.08 * dx, y0 + 0.55 * dy),
                    ("sans-serif", 12),
                )))
                .map_err(pe)?;
        }
    }
    Ok(())
}

/// The campaign figure: success rate (soft or firm) and p95 relative touchdown speed per
/// (T_p, H_s) cell, cell counts in brackets. Writes `<prefix>.svg` and `<prefix>.png`.
pub fn render_campaign(
    rows: &[crate::SweepRow],
    prefix: &Path,
    name: &str,
) -> Result<Vec<PathBuf>> {
    let pts: Vec<&crate::SweepRow> = rows
        .iter()
        .filter(|r| r.inputs.hs.is_finite() && r.inputs.tp.is_finite())
        .collect();
    if pts.is_empty() {
        return Err(SimError::Plot(
            "campaign figure: no run has a sea state (H_s, T_p)".into(),
        ));
    }
    let range = |f: &dyn Fn(&crate::SweepRow) -> f64| {
        let lo = pts.iter().map(|r| f(r)).fold(f64::INFINITY, f64::min);
        let hi = pts.iter().map(|r| f(r)).fold(f64::NEG_INFINITY, f64::max);
        (lo, hi.max(lo + 1e-6))
    };
    let tp = range(&|r| r.inputs.tp);
    let hs = range(&|r| r.inputs.hs);
    let n = CAMPAIGN_BINS;
    let bin =
        |v: f64, (lo, hi): (f64, f64)| (((v - lo) / (hi - lo) * n as f64) as usize).min(n - 1);
    let mut groups = vec![vec![Vec::<&crate::SweepRow>::new(); n]; n];
    for r in &pts {
        groups[bin(r.inputs.tp, tp)][bin(r.inputs.hs, hs)].push(r);
    }
    let success: Vec<Vec<Option<(f64, usize)>>> = groups
        .iter()
        .map(|col| {
            col.iter()
                .map(|g| {
                    (!g.is_empty()).then(|| {
                        let ok = g.iter().filter(|r| r.success()).count();
                        (ok as f64 / g.len() as f64, g.len())
                    })
                })
                .collect()
        })
        .collect();
    let p95: Vec<Vec<Option<(f64, usize)>>> = groups
        .iter()
        .map(|col| {
            col.iter()
                .map(|g| {
                    let v: Vec<f64> = g
                        .iter()
                        .filter(|r| r.summary.contacts > 0)
                        .map(|r| r.summary.touchdown_velocity.abs())
                        .collect();
                    (!v.is_empty()).then(|| (crate::sweep::percentile(&v, 95.0), v.len()))
                })
                .collect()
        })
        .collect();
    // Green (1) → red (0) for success; green (0 m/s) → red (≥ 0.3 m/s, hard) for speed.
    let ramp = |x: f64| {
        let x = x.clamp(0.0, 1.0);
        RGBColor(
            (255.0 * (1.0 - x)) as u8 / 2 + 100,
            (200.0 * x) as u8 + 40,
            90,
        )
    };
    let s_col = move |v: f64| ramp(v);
    let v_col = move |v: f64| ramp(1.0 - v / crate::sweep::FIRM);
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    if let Some(d) = prefix.parent() {
        if !d.as_os_str().is_empty() {
            std::fs::create_dir_all(d)?;
        }
    }
    let svg = prefix.with_extension("svg");
    let png = prefix.with_extension("png");
    let title = format!("{name}: {} runs", pts.len());
    #[allow(clippy::too_many_arguments)]
    fn both<DB: DrawingBackend>(
        root: DrawingArea<DB, plotters::coord::Shift>,
        title: &str,
        tp: (f64, f64),
        hs: (f64, f64),
        success: &[Vec<Option<(f64, usize)>>],
        p95: &[Vec<Option<(f64, usize)>>],
        s_col: &dyn Fn(f64) -> RGBColor,
        v_col: &dyn Fn(f64) -> RGBColor,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(pe)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(pe)?;
        let (l, r) = root.split_horizontally(root.dim_in_pixel().0 / 2);
        campaign_panel(
            &l,
            "landed soft or firm (runs)",
            tp,
            hs,
            success,
            s_col,
            &|v| format!("{:.0} %", 100.0 * v),
        )?;
        campaign_panel(
            &r,
            "p95 |v_rel| at touchdown, m/s (contacts)",
            tp,
            hs,
            p95,
            v_col,
            &|v| format!("{v:.2}"),
        )?;
        root.present().map_err(pe)?;
        Ok(())
    }
    both(
        SVGBackend::new(&svg, (1200, 560)).into_drawing_area(),
        &title,
        tp,
        hs,
        &success,
        &p95,
        &s_col,
        &v_col,
    )?;
    both(
        BitMapBackend::new(&png, (1200, 560)).into_drawing_area(),
        &title,
        tp,
        hs,
        &success,
        &p95,
        &s_col,
        &v_col,
    )?;
    Ok(vec![svg, png])
}
