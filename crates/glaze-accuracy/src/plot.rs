//! Error against time, one plot per family (SVG and PNG, with plotters),
//! the Pareto front drawn as a line through the choices on it.

use std::path::Path;

use plotters::prelude::*;

use crate::write::pareto;
use crate::{Crop, Curve, Entry, Report};

/// Whether plots carry text (a system font was found).
pub fn plots_have_text() -> bool {
    glaze_fonts::system_font()
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    family: &str,
    entries: &[&Entry],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let timed: Vec<(&Entry, f64)> = entries
        .iter()
        .filter_map(|e| e.time_ms.map(|t| (*e, t)))
        .collect();
    if timed.is_empty() {
        return Ok(());
    }
    let front = pareto(entries);
    // Errors span decades: a log axis, zero drawn at a tenth of the least.
    let least = timed
        .iter()
        .map(|(e, _)| e.mean_error)
        .filter(|x| *x > 0.0)
        .fold(f64::MAX, f64::min);
    let floor = if least == f64::MAX {
        1e-9
    } else {
        least / 10.0
    };
    let y = |e: &Entry| e.mean_error.max(floor);
    let (t0, t1) = timed.iter().fold((f64::MAX, f64::MIN), |(a, b), (_, t)| {
        (a.min(*t), b.max(*t))
    });
    let (e0, e1) = timed.iter().fold((f64::MAX, f64::MIN), |(a, b), (e, _)| {
        (a.min(y(e)), b.max(y(e)))
    });
    let pad = ((t1 - t0) * 0.15).max(t1 * 0.05).max(1e-6);
    let x_range = (t0 - pad).max(0.0)..(t1 + pad);
    let y_range = (e0 / 3.0)..(e1 * 3.0);
    let text = glaze_fonts::system_font();
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .x_label_area_size(if text { 45 } else { 0 })
        .y_label_area_size(if text { 70 } else { 0 })
        .caption(
            if text {
                format!("{family}: error against time")
            } else {
                String::new()
            },
            ("sans-serif", 22),
        )
        .build_cartesian_2d(x_range, y_range.log_scale())
        .map_err(err)?;
    if text {
        chart
            .configure_mesh()
            .x_desc(format!("time, {} (ms)", entries[0].timed))
            .y_desc("mean error")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(err)?;
    }
    let mut on_front: Vec<(f64, f64)> = timed
        .iter()
        .zip(&front)
        .filter(|(_, f)| **f)
        .map(|((e, t), _)| (*t, y(e)))
        .collect();
    on_front.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(LineSeries::new(on_front, RED.stroke_width(2)))
        .map_err(err)?;
    for ((e, t), f) in timed.iter().zip(&front) {
        let colour = if *f { RED } else { BLUE };
        chart
            .draw_series(std::iter::once(Circle::new((*t, y(e)), 6, colour.filled())))
            .map_err(err)?;
        if text {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{}{}", e.choice, if *f { " *" } else { "" }),
                    (*t, y(e) * 1.25),
                    ("sans-serif", 15).into_font(),
                )))
                .map_err(err)?;
        }
    }
    root.present().map_err(err)
}

/// A curve plot: every line of `c`, y against x, with a legend.
fn draw_curve<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    c: &Curve,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let points = c.lines.iter().flat_map(|(_, p)| p.iter());
    let (x0, x1, y0, y1) = points.fold(
        (f64::MAX, f64::MIN, f64::MAX, f64::MIN),
        |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
    );
    if x0 > x1 {
        return Ok(());
    }
    let text = glaze_fonts::system_font();
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .x_label_area_size(if text { 45 } else { 0 })
        .y_label_area_size(if text { 60 } else { 0 })
        .caption(
            if text { c.title.clone() } else { String::new() },
            ("sans-serif", 22),
        )
        .build_cartesian_2d(x0..x1, (y0 - 0.05).min(0.0)..(y1 + 0.05))
        .map_err(err)?;
    if text {
        chart
            .configure_mesh()
            .x_desc(c.x.as_str())
            .y_desc(c.y.as_str())
            .draw()
            .map_err(err)?;
    }
    for (i, (label, pts)) in c.lines.iter().enumerate() {
        let colour = Palette99::pick(i / 2);
        // Each pair: single scattering dashed-thin, its compensation thick.
        let style = colour.stroke_width(if i % 2 == 0 { 1 } else { 3 });
        let series = chart
            .draw_series(LineSeries::new(pts.iter().copied(), style))
            .map_err(err)?;
        if text {
            series
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
    }
    if text {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerLeft)
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)
}

/// The crops side by side, each enlarged `scale` times, labelled.
fn draw_crops<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    crops: &[&Crop],
    columns: usize,
    scale: i32,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let text = glaze_fonts::system_font();
    for (i, c) in crops.iter().enumerate() {
        let (w, h) = (c.width as i32 * scale, c.height as i32 * scale);
        let (cx, cy) = ((i % columns) as i32, (i / columns) as i32);
        let (x0, y0) = (8 + cx * crop_cell(w), 8 + cy * (h + 30));
        for (j, code) in c.codes.iter().enumerate() {
            let (px, py) = ((j as u32 % c.width) as i32, (j as u32 / c.width) as i32);
            let (x, y) = (x0 + px * scale, y0 + py * scale);
            root.draw(&Rectangle::new(
                [(x, y), (x + scale, y + scale)],
                RGBColor(code[0], code[1], code[2]).filled(),
            ))
            .map_err(err)?;
        }
        if text {
            root.draw(&Text::new(
                c.choice.clone(),
                (x0, y0 + h + 4),
                ("sans-serif", 14).into_font(),
            ))
            .map_err(err)?;
        }
    }
    root.present().map_err(err)
}

/// The width a crop takes with its label.
fn crop_cell(width: i32) -> i32 {
    width.max(200) + 12
}

/// Each crop enlarged to about 160 pixels across, by a whole factor.
fn crop_scale(c: &Crop) -> i32 {
    (160 / c.width.max(1)).clamp(1, 8) as i32
}

fn write_png(path: &Path, buf: &[u8], (w, h): (u32, u32)) -> Result<(), String> {
    let mut png_bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png_bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        wr.write_image_data(buf).map_err(|e| e.to_string())?;
    }
    std::fs::write(path, png_bytes).map_err(|e| e.to_string())
}

/// Writes `plots/<family>.svg` and `.png` under `dir` for every family
/// with times, and `plots/<family>-crops.png` for every family with
/// crops.
pub fn write_plots(report: &Report, dir: &Path) -> Result<Vec<String>, String> {
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|e| e.to_string())?;
    let mut written = Vec::new();
    for family in report.families() {
        let entries: Vec<&Entry> = report
            .entries
            .iter()
            .filter(|e| e.family == family)
            .collect();
        if entries.iter().all(|e| e.time_ms.is_none()) {
            continue;
        }
        let svg = plots.join(format!("{family}.svg"));
        draw(
            SVGBackend::new(&svg, (720, 480)).into_drawing_area(),
            family,
            &entries,
        )?;
        let (w, h) = (720u32, 480u32);
        let mut buf = vec![0u8; (w * h * 3) as usize];
        draw(
            BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area(),
            family,
            &entries,
        )?;
        write_png(&plots.join(format!("{family}.png")), &buf, (w, h))?;
        written.push(family.to_string());
    }
    for c in &report.curves {
        let name = format!("{}-{}", c.family, c.name);
        draw_curve(
            SVGBackend::new(&plots.join(format!("{name}.svg")), (720, 480)).into_drawing_area(),
            c,
        )?;
        let (w, h) = (720u32, 480u32);
        let mut buf = vec![0u8; (w * h * 3) as usize];
        draw_curve(
            BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area(),
            c,
        )?;
        write_png(&plots.join(format!("{name}.png")), &buf, (w, h))?;
        written.push(name);
    }
    let mut families: Vec<&str> = report.crops.iter().map(|c| c.family.as_str()).collect();
    families.dedup();
    for family in families {
        let crops: Vec<&Crop> = report.crops.iter().filter(|c| c.family == family).collect();
        let (columns, scale) = (5usize, crop_scale(crops[0]));
        let (cw, ch) = (
            crops[0].width * scale as u32,
            crops[0].height * scale as u32,
        );
        let rows = crops.len().div_ceil(columns) as u32;
        let (w, h) = (
            8 + columns as u32 * crop_cell(cw as i32) as u32,
            8 + rows * (ch + 30),
        );
        let mut buf = vec![0u8; (w * h * 3) as usize];
        draw_crops(
            BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area(),
            &crops,
            columns,
            scale,
        )?;
        write_png(&plots.join(format!("{family}-crops.png")), &buf, (w, h))?;
        written.push(format!("{family}-crops"));
    }
    Ok(written)
}
