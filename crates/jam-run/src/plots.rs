//! SVG plots (plotters): g(x) with its fit, g_x and g_y, C_rot and C_div, the
//! time series of p and E, and log-log plots for sweeps.

use std::path::Path;

use jam_corr::{LineCorrelations, WindowCorrelations};
use plotters::prelude::*;

use crate::sampling::SampleRow;

/// One curve: name, points, whether drawn as points (else a line).
pub struct Series<'a> {
    /// Legend label.
    pub name: &'a str,
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Draw markers instead of a line.
    pub markers: bool,
}

const COLOURS: [RGBColor; 5] = [BLUE, RED, RGBColor(0, 140, 0), MAGENTA, BLACK];

/// A plot of several series; `log` for log-log axes (non-positive points dropped).
pub fn plot(
    path: &Path,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series<'_>],
    log: bool,
) -> Result<(), String> {
    let err = |e: String| format!("cannot draw {}: {e}", path.display());
    let pts: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log || (*x > 0.0 && *y > 0.0)))
        .collect();
    if pts.is_empty() {
        return Ok(());
    }
    let (mut x0, mut x1, mut y0, mut y1) = pts.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), (x, y)| (a.min(*x), b.max(*x), c.min(*y), d.max(*y)),
    );
    if log {
        x0 /= 1.3;
        x1 *= 1.3;
        y0 /= 1.3;
        y1 *= 1.3;
    } else {
        let (dx, dy) = ((x1 - x0).max(1e-12) * 0.03, (y1 - y0).max(1e-12) * 0.05);
        x0 -= dx;
        x1 += dx;
        y0 -= dy;
        y1 += dy;
    }
    let root = SVGBackend::new(path, (720, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(xlabel)
                .y_desc(ylabel)
                .draw()
                .map_err(|e| err(e.to_string()))?;
            for (k, s) in series.iter().enumerate() {
                let colour = COLOURS[k % COLOURS.len()];
                let data: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|(x, y)| {
                        x.is_finite() && y.is_finite() && (!log || (*x > 0.0 && *y > 0.0))
                    })
                    .collect();
                let anno = if s.markers {
                    chart
                        .draw_series(data.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                        .map_err(|e| err(e.to_string()))?
                } else {
                    chart
                        .draw_series(LineSeries::new(data, colour.stroke_width(2)))
                        .map_err(|e| err(e.to_string()))?
                };
                anno.label(s.name).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| err(e.to_string()))?;
        }};
    }
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70);
    if log {
        draw!(
            builder
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(|e| err(e.to_string()))?
        );
    } else {
        draw!(
            builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(e.to_string()))?
        );
    }
    root.present().map_err(|e| err(e.to_string()))
}

/// The correlation plots of one run: g(x) with the fitted curve, g_x and
/// g_y, C_rot and C_div.
pub fn corr_plots(
    dir: &Path,
    line: &LineCorrelations,
    windows: &WindowCorrelations,
    curve: Option<Vec<(f64, f64)>>,
    l: f64,
) -> Result<(), String> {
    let half: Vec<usize> = (0..line.x.len())
        .filter(|&k| line.x[k] <= 0.5 * l)
        .collect();
    let pick = |v: &[f64]| half.iter().map(|&k| (line.x[k], v[k])).collect::<Vec<_>>();
    let mut g_series = vec![Series {
        name: "g(x)",
        points: pick(&line.g),
        markers: true,
    }];
    if let Some(c) = curve {
        g_series.push(Series {
            name: "fit",
            points: c,
            markers: false,
        });
    }
    plot(
        &dir.join("g.svg"),
        "g(x) = (C_xx - C_yy)/(<|dv|^2>/2)",
        "x",
        "g",
        &g_series,
        false,
    )?;
    plot(
        &dir.join("gxgy.svg"),
        "line correlations along x",
        "x",
        "g",
        &[
            Series {
                name: "g_x",
                points: pick(&line.g_x),
                markers: false,
            },
            Series {
                name: "g_y",
                points: pick(&line.g_y),
                markers: false,
            },
        ],
        false,
    )?;
    let w = |v: &[f64]| {
        windows
            .r
            .iter()
            .copied()
            .zip(v.iter().copied())
            .collect::<Vec<_>>()
    };
    plot(
        &dir.join("windows.svg"),
        "window correlations",
        "r",
        "C",
        &[
            Series {
                name: "C_rot",
                points: w(&windows.c_rot),
                markers: false,
            },
            Series {
                name: "C_div",
                points: w(&windows.c_div),
                markers: false,
            },
        ],
        false,
    )
}

/// The time series plots of one run: p and E against strain.
pub fn timeseries_plots(dir: &Path, samples: &[SampleRow]) -> Result<(), String> {
    let ts =
        |f: fn(&SampleRow) -> f64| samples.iter().map(|s| (s.strain, f(s))).collect::<Vec<_>>();
    plot(
        &dir.join("pressure.svg"),
        "pressure",
        "strain",
        "p",
        &[Series {
            name: "p",
            points: ts(|s| s.pressure),
            markers: false,
        }],
        false,
    )?;
    plot(
        &dir.join("energy.svg"),
        "energy per particle",
        "strain",
        "E",
        &[Series {
            name: "E",
            points: ts(|s| s.energy),
            markers: false,
        }],
        false,
    )
}
