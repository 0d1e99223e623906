//! Static x–y charts drawn as 2D line strips, for quantities plotted against a parameter (η)
//! rather than against time: a time-series view can only show the active timeline.

use rerun::RecordingStream;

use super::colour;
use crate::style::Rgb;

/// Width and height of the chart area in scene units.
const W: f64 = 100.0;
const H: f64 = 60.0;
/// Height of a legend row in scene units.
const LEGEND_ROW: f32 = 9.0;

/// One curve (or a set of markers) of a chart.
pub struct ChartSeries {
    pub name: String,
    pub colour: Rgb,
    pub points: Vec<(f64, f64)>,
    /// Draw markers only (e.g. the paper's values).
    pub markers: bool,
}

/// A "nice" tick step (1, 2 or 5 × 10ᵏ) giving about `n` ticks over `span`.
fn tick_step(span: f64, n: f64) -> f64 {
    let raw = span.abs().max(1e-12) / n;
    let mag = 10f64.powf(raw.log10().floor());
    let n = raw / mag;
    mag * if n < 1.5 {
        1.0
    } else if n < 3.5 {
        2.0
    } else if n < 7.5 {
        5.0
    } else {
        10.0
    }
}

/// A tick value with as many decimals as its step needs (no `0.6000000000000001`, no `-0`).
fn tick_label(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let text = format!("{:.*}", decimals, (v / step).round() * step);
    if text.trim_start_matches(['-', '0', '.']).is_empty() {
        "0".into()
    } else {
        text
    }
}

/// Logs a chart under `root` (y up: `root`'s parent carries the view's y-flip) and returns
/// the visual bounds [x0, x1, y0, y1] in the flipped view coordinates.
pub fn log_chart(
    rec: &RecordingStream,
    root: &str,
    x_label: &str,
    y_label: &str,
    series: &[ChartSeries],
) -> anyhow::Result<[f64; 4]> {
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let (mut x0, mut x1) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let (mut y0, mut y1) = all
        .iter()
        .fold((0.0f64, 0.0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
    if !x0.is_finite() || !x1.is_finite() {
        // No finite point at all (e.g. every sample singular): an empty chart on [0, 1].
        (x0, x1) = (0.0, 1.0);
    } else if x1 <= x0 {
        x0 -= 0.5;
        x1 += 0.5;
    }
    if y1 <= y0 {
        y0 -= 1.0;
        y1 += 1.0;
    }
    let pad = 0.08 * (y1 - y0);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let map = |x: f64, y: f64| {
        [
            ((x - x0) / (x1 - x0) * W) as f32,
            ((y - y0) / (y1 - y0) * H) as f32,
        ]
    };
    // Axes, the zero line and ticks.
    let mut lines = vec![
        vec![map(x0, y0), map(x1, y0)],
        vec![map(x0, y0), map(x0, y1)],
    ];
    if y0 < 0.0 && y1 > 0.0 {
        lines.push(vec![map(x0, 0.0), map(x1, 0.0)]);
    }
    let mut grid = Vec::new();
    let mut tick_pos = Vec::new();
    let mut tick_labels = Vec::new();
    let xs = tick_step(x1 - x0, 5.0);
    let mut x = (x0 / xs).ceil() * xs;
    while x <= x1 + 1e-9 * xs {
        let [px, py] = map(x, y0);
        lines.push(vec![[px, py], [px, py - 1.5]]);
        tick_pos.push([px, py - 4.0]);
        tick_labels.push(tick_label(x, xs));
        x += xs;
    }
    // Few y ticks: each label hangs below its grid line, clear of the next one.
    let ys = tick_step(y1 - y0, 3.0);
    let mut y = (y0 / ys).ceil() * ys;
    while y <= y1 + 1e-9 * ys {
        let [px, py] = map(x0, y);
        // A grid line with the label just below its left end (Rerun draws a point's label
        // below the point, whatever the zoom).
        grid.push(vec![[px - 1.5, py], [W as f32, py]]);
        tick_pos.push([px - 7.0, py]);
        tick_labels.push(tick_label(y, ys));
        y += ys;
    }
    tick_pos.push([(W / 2.0) as f32, -10.0]);
    tick_labels.push(x_label.to_owned());
    tick_pos.push([-14.0, (H + 5.0) as f32]);
    tick_labels.push(y_label.to_owned());
    let grey = rerun::Color::from_rgb(200, 200, 200);
    let mut colours = vec![grey; tick_labels.len()];
    let mut radii = vec![0.01f32; tick_labels.len()];
    // The legend: one row per series below the x label. The curves keep their names for the
    // hover text but do not draw them (they would overlap where the curves do).
    for (i, s) in series.iter().enumerate() {
        tick_pos.push([(W / 2.0) as f32, -18.0 - LEGEND_ROW * i as f32]);
        tick_labels.push(s.name.clone());
        colours.push(colour(s.colour));
        radii.push(1.0);
    }
    let mut line_colours = vec![rerun::Color::from_rgb(150, 150, 150); lines.len()];
    line_colours.extend(vec![rerun::Color::from_rgb(70, 70, 70); grid.len()]);
    lines.extend(grid);
    rec.log_static(
        format!("{root}/axes"),
        &rerun::LineStrips2D::new(lines)
            .with_colors(line_colours)
            .with_radii([0.15]),
    )?;
    rec.log_static(
        format!("{root}/ticks"),
        &rerun::Points2D::new(tick_pos)
            .with_radii(radii)
            .with_labels(tick_labels)
            .with_colors(colours),
    )?;
    for (i, s) in series.iter().enumerate() {
        let pts: Vec<[f32; 2]> = s
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|&(x, y)| map(x, y))
            .collect();
        let path = format!("{root}/series/{i}");
        if s.markers {
            rec.log_static(
                path,
                &rerun::Points2D::new(pts)
                    .with_colors([colour(s.colour)])
                    .with_radii([1.2])
                    .with_labels(vec![s.name.clone(); s.points.len()])
                    .with_show_labels(false),
            )?;
        } else {
            rec.log_static(
                path,
                &rerun::LineStrips2D::new([pts])
                    .with_colors([colour(s.colour)])
                    .with_radii([0.35])
                    .with_labels([s.name.as_str()])
                    .with_show_labels(false),
            )?;
        }
    }
    Ok([
        -22.0,
        W + 6.0,
        -(H + 10.0),
        20.0 + f64::from(LEGEND_ROW) * series.len() as f64,
    ])
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    #[test]
    fn tick_labels_have_the_steps_decimals() {
        assert_eq!(tick_label(0.6000000000000001, 0.2), "0.6");
        assert_eq!(tick_label(-0.0, 2.0), "0");
        assert_eq!(tick_label(-1e-17, 0.2), "0");
        assert_eq!(tick_label(-0.5, 0.5), "-0.5");
        assert_eq!(tick_label(0.05, 0.05), "0.05");
        assert_eq!(tick_label(150.0, 50.0), "150");
        assert_eq!(tick_label(2.0000000000000004, 1.0), "2");
    }
}
