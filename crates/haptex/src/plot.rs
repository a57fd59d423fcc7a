//! SVG plots (Bode diagrams and x–y curves) with plotters.

use anyhow::{Context, Result};
use plotters::prelude::*;
use std::path::Path;

/// One curve of a Bode plot: frequencies in Hz, magnitude in dB, phase in degrees.
pub struct BodeCurve {
    /// Legend label.
    pub label: String,
    /// Hz.
    pub f_hz: Vec<f64>,
    /// dB.
    pub mag_db: Vec<f64>,
    /// Degrees (continuous).
    pub phase_deg: Vec<f64>,
}

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Tick label for a log frequency axis: only at 1, 2 and 5 times a power of ten.
fn fmt_hz(x: f64) -> String {
    let p = 10f64.powf(x.log10().floor());
    let m = (x / p).round();
    if (x / p - m).abs() > 1e-6 || !(m == 1.0 || m == 2.0 || m == 5.0) {
        return String::new();
    }
    if x >= 1.0 {
        format!("{x:.0}")
    } else {
        format!("{x}")
    }
}

fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = (hi - lo).max(1e-9);
    (lo - pad * span, hi + pad * span)
}

/// Write a two-panel Bode plot (magnitude over phase). `hlines_db` draws reference lines
/// on the magnitude panel (for example 0 dB).
pub fn bode_svg(path: &Path, title: &str, curves: &[BodeCurve], hlines_db: &[f64]) -> Result<()> {
    let draw = || -> std::result::Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(path, (900, 720)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(title, ("sans-serif", 20))?;
        let (top, bottom) = root.split_vertically(340);
        let (f0, f1) = curves
            .iter()
            .flat_map(|c| c.f_hz.iter().copied())
            .fold((f64::INFINITY, 0.0_f64), |(a, b), f| (a.min(f), b.max(f)));
        let (m0, m1) = range(
            curves
                .iter()
                .flat_map(|c| c.mag_db.iter().copied())
                .map(|m| m.max(-200.0)),
            0.05,
        );
        let (p0, p1) = range(
            curves.iter().flat_map(|c| c.phase_deg.iter().copied()),
            0.05,
        );
        let mut mag = ChartBuilder::on(&top)
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d((f0..f1).log_scale(), m0..m1)?;
        mag.configure_mesh()
            .x_labels(8)
            .x_label_formatter(&|x| fmt_hz(*x))
            .y_desc("magnitude (dB)")
            .draw()?;
        for &h in hlines_db {
            mag.draw_series(LineSeries::new(vec![(f0, h), (f1, h)], BLACK.mix(0.4)))?;
        }
        for (i, c) in curves.iter().enumerate() {
            let col = COLORS[i % COLORS.len()];
            mag.draw_series(LineSeries::new(
                c.f_hz
                    .iter()
                    .zip(&c.mag_db)
                    .map(|(&f, &m)| (f, m.max(-200.0))),
                col.stroke_width(2),
            ))?
            .label(c.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
        }
        mag.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        let mut ph = ChartBuilder::on(&bottom)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d((f0..f1).log_scale(), p0..p1)?;
        ph.configure_mesh()
            .x_labels(8)
            .x_label_formatter(&|x| fmt_hz(*x))
            .x_desc("frequency (Hz)")
            .y_desc("phase (deg)")
            .draw()?;
        for (i, c) in curves.iter().enumerate() {
            let col = COLORS[i % COLORS.len()];
            ph.draw_series(LineSeries::new(
                c.f_hz.iter().zip(&c.phase_deg).map(|(&f, &p)| (f, p)),
                col.stroke_width(2),
            ))?;
        }
        root.present()?;
        Ok(())
    };
    draw()
        .map_err(|e| anyhow::anyhow!("{e}"))
        .with_context(|| format!("writing {}", path.display()))
}

/// One x–y series.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
}

/// Write an x–y plot with a log x axis when `log_x`.
pub fn xy_svg(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    log_x: bool,
) -> Result<()> {
    let draw = || -> std::result::Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(path, (900, 500)).into_drawing_area();
        root.fill(&WHITE)?;
        let (x0, x1) = range(
            series.iter().flat_map(|s| s.points.iter().map(|p| p.0)),
            0.0,
        );
        let (y0, y1) = range(
            series.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
            0.08,
        );
        let mut b = ChartBuilder::on(&root);
        b.caption(title, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60);
        macro_rules! body {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(x_desc)
                    .y_desc(y_desc)
                    .draw()?;
                for (i, s) in series.iter().enumerate() {
                    let col = COLORS[i % COLORS.len()];
                    chart
                        .draw_series(LineSeries::new(
                            s.points.iter().copied(),
                            col.stroke_width(2),
                        ))?
                        .label(s.label.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                        });
                    chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, col.filled())))?;
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()?;
            }};
        }
        if log_x {
            body!(b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?);
        } else {
            body!(b.build_cartesian_2d(x0..x1, y0..y1)?);
        }
        root.present()?;
        Ok(())
    };
    draw()
        .map_err(|e| anyhow::anyhow!("{e}"))
        .with_context(|| format!("writing {}", path.display()))
}
