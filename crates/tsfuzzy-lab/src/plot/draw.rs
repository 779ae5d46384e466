//! Rendering a [`Figure`] with plotters: one drawing routine, generic over
//! the backend, for SVG (text) and PNG (an RGB buffer encoded with `png`).

use super::{Figure, HeatMap};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::{Path, PathBuf};
use std::sync::Once;

/// The embedded font: DejaVu Sans (Bitstream Vera license, see
/// `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Why a figure could not be drawn or saved.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct PlotError(pub String);

fn font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // the embedded font is valid (a test draws text with it)
        let _ = register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Values beyond this are drawn at it: the span of any range, padded, stays
/// finite (a span of `1e308 - -1e308` is infinite, and tick placement on
/// it never ended).
const LIMIT: f64 = 1e300;

/// The finite values' range, each clamped to `[-LIMIT, LIMIT]`.
fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .map(|v| v.clamp(-LIMIT, LIMIT))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
    if hi - lo <= 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - d, hi + d)
    } else {
        let d = 0.05 * (hi - lo);
        (lo - d, hi + d)
    }
}

fn err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

/// The legend, in its own column so that it never covers a line.
fn draw_legend<DB: DrawingBackend>(
    legend_area: &DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), PlotError> {
    let mut y = 60i32;
    let entries = fig
        .series
        .iter()
        .enumerate()
        .map(|(k, s)| (PALETTE[k % PALETTE.len()], s.name.as_str(), s.dashed));
    for (color, name, dashed) in entries {
        let pts = if dashed {
            vec![(10, y), (18, y), (22, y), (30, y)]
        } else {
            vec![(10, y), (30, y)]
        };
        if dashed {
            legend_area
                .draw(&PathElement::new(pts[..2].to_vec(), color.stroke_width(3)))
                .map_err(err)?;
            legend_area
                .draw(&PathElement::new(pts[2..].to_vec(), color.stroke_width(3)))
                .map_err(err)?;
        } else {
            legend_area
                .draw(&PathElement::new(pts, color.stroke_width(3)))
                .map_err(err)?;
        }
        // a long name shrinks rather than run past the image
        let (lw, _) = legend_area.dim_in_pixel();
        let room = f64::from(lw.saturating_sub(40).max(40));
        let size = (room / (0.56 * name.chars().count().max(1) as f64)).clamp(8.0, 14.0);
        legend_area
            .draw(&Text::new(name.to_string(), (36, y - 8), (FAMILY, size)))
            .map_err(err)?;
        y += 22;
    }
    if let Some((_, _, name)) = &fig.band {
        legend_area
            .draw(&Rectangle::new(
                [(10, y - 6), (30, y + 6)],
                RGBColor(120, 120, 120).mix(0.3).filled(),
            ))
            .map_err(err)?;
        legend_area
            .draw(&Text::new(name.clone(), (36, y - 8), (FAMILY, 14)))
            .map_err(err)?;
    }
    Ok(())
}

/// How an axis writes its tick labels: as plotters does, or, for a range
/// whose numbers are large or small, with three significant digits and an
/// exponent (`1.6e11`, `-4e10`, `2.5e-5`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Tick {
    Plain,
    Exponent,
}

impl Tick {
    fn for_range((lo, hi): (f64, f64)) -> Tick {
        let m = lo.abs().max(hi.abs());
        if m >= 1e5 || (m > 0.0 && m < 1e-3) {
            Tick::Exponent
        } else {
            Tick::Plain
        }
    }

    fn label(self, v: f64) -> String {
        match self {
            Tick::Plain => plotters::data::float::FloatPrettyPrinter {
                allow_scientific: false,
                min_decimal: 1,
                max_decimal: 5,
            }
            .print(v),
            Tick::Exponent if v == 0.0 => "0".into(),
            Tick::Exponent => {
                let s = format!("{v:.2e}");
                match s.split_once('e') {
                    Some((m, e)) => {
                        let m = if m.contains('.') {
                            m.trim_end_matches('0').trim_end_matches('.')
                        } else {
                            m
                        };
                        format!("{m}e{e}")
                    }
                    None => s,
                }
            }
        }
    }
}

fn draw_on<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), PlotError> {
    font();
    root.fill(&WHITE).map_err(err)?;
    let (w, _) = root.dim_in_pixel();
    let legend_w = 230u32.min(w / 3);
    let (chart_area, legend_area) = root.split_horizontally(w - legend_w);
    let x_range =
        finite_range(fig.series.iter().flat_map(|s| s.x.iter().copied())).unwrap_or((0.0, 1.0));
    let y_range = if fig.stacked {
        (0.0, 1.0)
    } else {
        let ys = fig.series.iter().flat_map(|s| s.y.iter().copied());
        let band = fig.band.iter().flat_map(|(lo, hi, _)| [*lo, *hi]);
        finite_range(ys.chain(band)).unwrap_or((0.0, 1.0))
    };
    let x_range = if x_range.1 > x_range.0 {
        x_range
    } else {
        padded(x_range)
    };
    let y_range = if fig.stacked {
        (0.0, 1.02)
    } else {
        padded(y_range)
    };
    // a long title shrinks rather than run past the image
    let chart_w = f64::from(w - legend_w);
    let chars = fig.title.chars().count().max(1) as f64;
    let caption = (chart_w / (0.56 * chars)).clamp(10.0, 20.0);
    let mut chart = ChartBuilder::on(&chart_area)
        .caption(&fig.title, (FAMILY, caption))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(84)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(err)?;
    // ticks of a range beyond 1e5 (or within 1e-3) in exponent form:
    // written out in full (`160000000000.0`) they run past the image
    let (x_tick, y_tick) = (Tick::for_range(x_range), Tick::for_range(y_range));
    chart
        .configure_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .x_label_formatter(&|v| x_tick.label(*v))
        .y_label_formatter(&|v| y_tick.label(*v))
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    if let Some((lo, hi, _)) = &fig.band {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x_range.0, *lo), (x_range.1, *hi)],
                RGBColor(120, 120, 120).mix(0.18).filled(),
            )))
            .map_err(err)?;
    }
    if fig.stacked {
        let len = fig.series.iter().map(|s| s.y.len()).max().unwrap_or(0);
        let mut base = vec![0.0f64; len];
        for (k, s) in fig.series.iter().enumerate() {
            let top: Vec<f64> = base
                .iter()
                .zip(&s.y)
                .map(|(b, y)| b + if y.is_finite() { *y } else { 0.0 })
                .collect();
            let mut poly: Vec<(f64, f64)> = s.x.iter().copied().zip(top.iter().copied()).collect();
            poly.extend(s.x.iter().copied().zip(base.iter().copied()).rev());
            let color = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(std::iter::once(Polygon::new(
                    poly,
                    color.mix(0.75).filled(),
                )))
                .map_err(err)?;
            base = top;
        }
    } else if fig.scatter {
        for (k, s) in fig.series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let pts =
                s.x.iter()
                    .zip(&s.y)
                    .filter(|(x, y)| x.is_finite() && y.is_finite());
            chart
                .draw_series(pts.map(|(x, y)| Circle::new((*x, *y), 3, color.filled())))
                .map_err(err)?;
        }
    } else {
        for (k, s) in fig.series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let style = color.stroke_width(2);
            // a break in the line wherever a value is not finite
            let mut segment: Vec<(f64, f64)> = Vec::new();
            let mut segments = Vec::new();
            for (x, y) in s.x.iter().zip(&s.y) {
                if x.is_finite() && y.is_finite() {
                    segment.push((*x, *y));
                } else if !segment.is_empty() {
                    segments.push(std::mem::take(&mut segment));
                }
            }
            segments.push(segment);
            for seg in segments.into_iter().filter(|s| !s.is_empty()) {
                if s.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(seg, 8, 5, style))
                        .map_err(err)?;
                } else {
                    chart
                        .draw_series(LineSeries::new(seg, style))
                        .map_err(err)?;
                }
            }
        }
    }
    draw_legend(&legend_area, fig)?;
    root.present().map_err(err)?;
    Ok(())
}

/// The figure as an SVG document.
pub fn render_svg(fig: &Figure, size: (u32, u32)) -> Result<String, PlotError> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        draw_on(root, fig)?;
    }
    Ok(s)
}

/// The figure as a PNG file's bytes.
pub fn render_png(fig: &Figure, size: (u32, u32)) -> Result<Vec<u8>, PlotError> {
    let (w, h) = size;
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw_on(root, fig)?;
    }
    encode_png(&rgb, size)
}

/// Writes `dir/<file>.svg` and `dir/<file>.png`; returns both paths.
pub fn save(fig: &Figure, dir: &Path, size: (u32, u32)) -> Result<[PathBuf; 2], PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError(format!("{}: {e}", dir.display())))?;
    let svg = dir.join(format!("{}.svg", fig.file));
    let png = dir.join(format!("{}.png", fig.file));
    // through temporary names, like every output
    write_atomic(&svg, render_svg(fig, size)?.as_bytes())?;
    write_atomic(&png, &render_png(fig, size)?)?;
    Ok([svg, png])
}

/// A perceptual-ish blue-to-yellow ramp for `t` in `[0, 1]`.
fn ramp(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let stops = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = t * (stops.len() - 1) as f64;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn draw_heat_on<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    hm: &HeatMap,
) -> Result<(), PlotError> {
    use plotters::coord::ranged1d::{IntoSegmentedCoord, SegmentValue};
    font();
    root.fill(&WHITE).map_err(err)?;
    let (w, _) = root.dim_in_pixel();
    let (chart_area, legend_area) = root.split_horizontally(w - 160);
    let (nx, ny) = (hm.xs.len().max(1) as i32, hm.ys.len().max(1) as i32);
    // the colour coordinate: the value, or its log10 on a log scale
    let coord = |v: f64| if hm.log { v.log10() } else { v };
    let (lo, hi) = finite_range(
        hm.values
            .iter()
            .copied()
            .filter(|v| !hm.log || *v > 0.0)
            .map(coord),
    )
    .unwrap_or((0.0, 1.0));
    let span = if hi > lo { hi - lo } else { 1.0 };
    // one equal cell per grid value, whatever their spacing (log-spaced
    // gains included), labelled with the values themselves
    let mut chart = ChartBuilder::on(&chart_area)
        .caption(&hm.title, (FAMILY, 20))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(84)
        .build_cartesian_2d((0..nx - 1).into_segmented(), (0..ny - 1).into_segmented())
        .map_err(err)?;
    // at most about ten labels an axis, so that they never overlap
    let label = |values: &[String], v: &SegmentValue<i32>| match v {
        SegmentValue::CenterOf(k)
            if (*k as usize).is_multiple_of(values.len().div_ceil(10).max(1)) =>
        {
            values.get(*k as usize).cloned().unwrap_or_default()
        }
        _ => String::new(),
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&hm.x_label)
        .y_desc(&hm.y_label)
        .x_labels(nx as usize)
        .y_labels(ny as usize)
        .x_label_formatter(&|v| label(&hm.xs, v))
        .y_label_formatter(&|v| label(&hm.ys, v))
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .draw()
        .map_err(err)?;
    let colour_of = |k: usize, v: f64| {
        let (dr, dg, db) = super::DIVERGED_COLOUR;
        if hm.diverged.get(k).copied().unwrap_or(false) {
            RGBColor(dr, dg, db)
        } else if v.is_finite() && (!hm.log || v > 0.0) {
            ramp((coord(v) - lo) / span)
        } else {
            RGBColor(200, 200, 200)
        }
    };
    let cells = hm.values.iter().enumerate().map(|(k, v)| {
        let (ix, iy) = ((k as i32) % nx, (k as i32) / nx);
        let color = colour_of(k, *v);
        Rectangle::new(
            [
                (SegmentValue::Exact(ix), SegmentValue::Exact(iy)),
                (SegmentValue::Exact(ix + 1), SegmentValue::Exact(iy + 1)),
            ],
            color.filled(),
        )
    });
    chart.draw_series(cells).map_err(err)?;
    // how many of a cell's runs diverged, where some did (a grid too fine
    // for a word a cell gets none; the legend still says what they mean)
    let marked = hm.marks.iter().any(|m| !m.is_empty());
    if marked && nx * ny <= 144 {
        use plotters::style::text_anchor::{HPos, Pos, VPos};
        let words = hm
            .marks
            .iter()
            .enumerate()
            .filter(|(_, m)| !m.is_empty())
            .map(|(k, m)| {
                let (ix, iy) = ((k as i32) % nx, (k as i32) / nx);
                // white on a dark cell, black on a light one
                let v = hm.values.get(k).copied().unwrap_or(f64::NAN);
                let RGBColor(r, g, b) = colour_of(k, v);
                let light =
                    0.299 * f64::from(r) + 0.587 * f64::from(g) + 0.114 * f64::from(b) > 140.0;
                let style = TextStyle::from((FAMILY, 15).into_font())
                    .pos(Pos::new(HPos::Center, VPos::Center))
                    .color(if light { &BLACK } else { &WHITE });
                Text::new(
                    m.clone(),
                    (SegmentValue::CenterOf(ix), SegmentValue::CenterOf(iy)),
                    style,
                )
            });
        chart.draw_series(words).map_err(err)?;
    }
    // colour scale
    let (top, bottom) = (60i32, 360i32);
    for p in top..bottom {
        let t = 1.0 - (p - top) as f64 / (bottom - top) as f64;
        legend_area
            .draw(&Rectangle::new([(20, p), (44, p + 1)], ramp(t).filled()))
            .map_err(err)?;
    }
    legend_area
        .draw(&Text::new(hm.z_label.clone(), (10, top - 30), (FAMILY, 14)))
        .map_err(err)?;
    for (t, v) in [(0.0, lo), (0.5, lo + 0.5 * span), (1.0, hi)] {
        let y = bottom - (t * (bottom - top) as f64) as i32;
        let shown = if hm.log { 10f64.powf(v) } else { v };
        legend_area
            .draw(&Text::new(
                tsfuzzy::output::readable(shown),
                (50, y - 7),
                (FAMILY, 13),
            ))
            .map_err(err)?;
    }
    if hm.log {
        legend_area
            .draw(&Text::new("(log scale)", (10, bottom + 16), (FAMILY, 13)))
            .map_err(err)?;
    }
    if hm.diverged.iter().any(|d| *d) {
        let (dr, dg, db) = super::DIVERGED_COLOUR;
        legend_area
            .draw(&Rectangle::new(
                [(20, bottom + 36), (44, bottom + 52)],
                RGBColor(dr, dg, db).filled(),
            ))
            .map_err(err)?;
        legend_area
            .draw(&Text::new("all diverged", (50, bottom + 37), (FAMILY, 13)))
            .map_err(err)?;
    }
    if marked {
        for (i, line) in [
            "k/n div.: k of n",
            "runs diverged; the",
            "colour is the rest's",
        ]
        .iter()
        .enumerate()
        {
            legend_area
                .draw(&Text::new(
                    *line,
                    (10, bottom + 62 + 16 * i as i32),
                    (FAMILY, 13),
                ))
                .map_err(err)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// The heat map as SVG.
pub fn render_heat_svg(hm: &HeatMap, size: (u32, u32)) -> Result<String, PlotError> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        draw_heat_on(root, hm)?;
    }
    Ok(s)
}

/// The heat map as PNG bytes.
pub fn render_heat_png(hm: &HeatMap, size: (u32, u32)) -> Result<Vec<u8>, PlotError> {
    let (w, h) = size;
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw_heat_on(root, hm)?;
    }
    encode_png(&rgb, size)
}

fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, PlotError> {
    let mut png_bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png_bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(err)?;
        writer.write_image_data(rgb).map_err(err)?;
    }
    Ok(png_bytes)
}

fn write_atomic(p: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    let dir = p.parent().unwrap_or(Path::new("."));
    let name = p.file_name().unwrap_or_default().to_string_lossy();
    let tmp = crate::outdir::temporary(dir, &name);
    std::fs::write(&tmp, bytes)
        .and_then(|_| std::fs::rename(&tmp, p))
        .map_err(|e| PlotError(format!("{}: {e}", p.display())))
}

/// Writes `dir/<file>.svg` and `dir/<file>.png` of a heat map.
pub fn save_heat(hm: &HeatMap, dir: &Path, size: (u32, u32)) -> Result<[PathBuf; 2], PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError(format!("{}: {e}", dir.display())))?;
    let svg = dir.join(format!("{}.svg", hm.file));
    let png = dir.join(format!("{}.png", hm.file));
    write_atomic(&svg, render_heat_svg(hm, size)?.as_bytes())?;
    write_atomic(&png, &render_heat_png(hm, size)?)?;
    Ok([svg, png])
}

#[cfg(test)]
mod tests {
    use super::Tick;

    #[test]
    fn large_and_small_ranges_tick_in_exponent_form() {
        // a diverged run's z4 (up to 1.6e11), a tracking error (2.5e-5)
        let big = Tick::for_range((-4e10, 1.6e11));
        assert_eq!(big, Tick::Exponent);
        assert_eq!(big.label(1.6e11), "1.6e11");
        assert_eq!(big.label(-4e10), "-4e10");
        assert_eq!(big.label(1.234e11), "1.23e11");
        assert_eq!(big.label(0.0), "0");
        let small = Tick::for_range((0.0, 5e-4));
        assert_eq!(small, Tick::Exponent);
        assert_eq!(small.label(2.5e-5), "2.5e-5");
        // an everyday range keeps plotters' labels
        let plain = Tick::for_range((-1.0, 3.0));
        assert_eq!(plain, Tick::Plain);
        assert_eq!(plain.label(0.25), "0.25");
        assert_eq!(Tick::for_range((0.0, 0.0)), Tick::Plain);
    }
}
