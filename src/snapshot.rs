//! `peridigm snapshot FILE.e VARIABLE`: a picture of one frame of an Exodus file, every point
//! drawn where it is (reference position, plus the displacement with `--deformed`) and coloured
//! by a point variable with the viridis colour map, so a damage field or a crack can be looked
//! at without ParaView. Drawn with `plotters` like [`crate::plot`].
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

use crate::plot::PlotError;

/// Which plane the picture shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Plane {
    /// x to the right, y up.
    #[default]
    Xy,
    /// x to the right, z up.
    Xz,
    /// y to the right, z up.
    Yz,
}

impl Plane {
    fn axes(self) -> (usize, usize) {
        match self {
            Plane::Xy => (0, 1),
            Plane::Xz => (0, 2),
            Plane::Yz => (1, 2),
        }
    }
}

/// What to draw.
#[derive(Debug, Clone)]
pub struct SnapshotRequest {
    /// The Exodus file.
    pub file: PathBuf,
    /// An element variable (`Damage`, `Dilatation`, …) or a nodal one (`DisplacementX`, …).
    pub variable: String,
    /// The frame (0-based); `None` for the last.
    pub step: Option<usize>,
    /// The plane.
    pub plane: Plane,
    /// Draw points at X + u (needs Displacement in the file).
    pub deformed: bool,
    /// Colour range; `None` for the frame's min and max.
    pub range: Option<(f64, f64)>,
    /// Picture size in pixels.
    pub size: (u32, u32),
}

/// The points of a frame: position in the plane and value.
#[derive(Debug, Clone, PartialEq)]
pub struct FramePoints {
    /// (horizontal, vertical, value) per point.
    pub points: Vec<(f64, f64, f64)>,
    /// The time of the frame.
    pub time: f64,
    /// The frame drawn (0-based).
    pub step: usize,
}

fn csv_err(path: &Path, message: String) -> PlotError {
    PlotError::Csv {
        path: path.to_path_buf(),
        message,
    }
}

/// Reads the values to draw.
///
/// # Errors
/// The file cannot be read, has no such variable or frame, or lacks the displacement for
/// `deformed`.
pub fn frame_points(req: &SnapshotRequest) -> Result<FramePoints, PlotError> {
    let f = crate::exodus::read_exodus(&req.file).map_err(|e| csv_err(&req.file, e.to_string()))?;
    let steps = f.num_steps();
    if steps == 0 {
        return Err(csv_err(&req.file, "the file holds no frame".into()));
    }
    let step = req.step.unwrap_or(steps - 1);
    if step >= steps {
        return Err(csv_err(
            &req.file,
            format!(
                "frame {step} does not exist; the file has frames 0 to {}",
                steps - 1
            ),
        ));
    }
    // Value and node of every element (Peridigm writes one SPHERE element per point), or of
    // every node for a nodal variable.
    let mut values: Vec<(usize, f64)> = Vec::new();
    if let Some(k) = f.element_var_names.iter().position(|n| n == &req.variable) {
        let mut e = 0;
        for (b, block) in f.blocks.iter().enumerate() {
            let held = f.element_block_values(step, k, b);
            for el in 0..block.num_elems {
                let node = block.connectivity[el * block.nodes_per_elem];
                if let Some(v) = held {
                    values.push((node, v[el]));
                }
                e += 1;
            }
        }
        debug_assert_eq!(e, f.num_elements());
    } else if let Some(k) = f.nodal_var_names.iter().position(|n| n == &req.variable) {
        values.extend(f.nodal_values(step, k).iter().copied().enumerate());
    } else {
        let mut names: Vec<&str> = f.element_var_names.iter().map(String::as_str).collect();
        names.extend(f.nodal_var_names.iter().map(String::as_str));
        return Err(csv_err(
            &req.file,
            format!(
                "no point variable '{}'; the file has {}",
                req.variable,
                names.join(", ")
            ),
        ));
    }
    let (h, v) = req.plane.axes();
    let displacement: Option<[&[f64]; 3]> = if req.deformed {
        let comp = |c: &str| {
            f.nodal_var_names
                .iter()
                .position(|n| n == &format!("Displacement{c}"))
                .map(|k| f.nodal_values(step, k))
        };
        match (comp("X"), comp("Y"), comp("Z")) {
            (Some(x), Some(y), Some(z)) => Some([x, y, z]),
            _ => {
                return Err(csv_err(
                    &req.file,
                    "--deformed needs the Displacement output in the file".into(),
                ));
            }
        }
    } else {
        None
    };
    let at = |node: usize, axis: usize| {
        f.coords[node][axis] + displacement.map_or(0.0, |d| d[axis][node])
    };
    Ok(FramePoints {
        points: values
            .into_iter()
            .map(|(node, value)| (at(node, h), at(node, v), value))
            .collect(),
        time: f.times[step],
        step,
    })
}

/// Draws the frame into `out` (`.png` or `.svg`); returns the colour range used.
///
/// # Errors
/// As [`frame_points`], or the picture cannot be written.
pub fn snapshot(req: &SnapshotRequest, out: &Path) -> Result<(f64, f64), PlotError> {
    let frame = frame_points(req)?;
    crate::plot::register_font();
    let draw_err = |message: String| PlotError::Draw {
        path: out.to_path_buf(),
        message,
    };
    let range = req.range.unwrap_or_else(|| {
        let (lo, hi) = frame
            .points
            .iter()
            .filter(|p| p.2.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.2), hi.max(p.2))
            });
        if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) }
    });
    let caption = format!(
        "{} at t = {:.6e} (frame {})",
        req.variable, frame.time, frame.step
    );
    match out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
    {
        Some(e) if e == "png" => {
            let root = BitMapBackend::new(out, req.size).into_drawing_area();
            draw(&root, &frame, range, &caption).map_err(draw_err)?;
            root.present().map_err(|e| draw_err(e.to_string()))?;
        }
        Some(e) if e == "svg" => {
            let root = SVGBackend::new(out, req.size).into_drawing_area();
            draw(&root, &frame, range, &caption).map_err(draw_err)?;
            root.present().map_err(|e| draw_err(e.to_string()))?;
        }
        _ => {
            return Err(draw_err(
                "name the picture *.png or *.svg (the extension picks the format)".into(),
            ));
        }
    }
    Ok(range)
}

/// The ranges that show `x` and `y` at one scale in a plotting area of `pixels` (width,
/// height): the range that would be drawn larger per unit is widened about its centre.
pub fn equal_aspect(x: (f64, f64), y: (f64, f64), pixels: (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (f64::from(pixels.0.max(1)), f64::from(pixels.1.max(1)));
    let (dx, dy) = (x.1 - x.0, y.1 - y.0);
    // Units per pixel each way; the larger one is the common scale.
    let scale = (dx / w).max(dy / h);
    let widen = |r: (f64, f64), n: f64| {
        let (mid, half) = (0.5 * (r.0 + r.1), 0.5 * scale * n);
        (mid - half, mid + half)
    };
    (widen(x, w), widen(y, h))
}

/// The colour of `value` on the viridis map over `range` (clamped).
pub fn colour_of(value: f64, range: (f64, f64)) -> RGBColor {
    let span = range.1 - range.0;
    let h = if span > 0.0 {
        ((value - range.0) / span).clamp(0.0, 1.0)
    } else {
        0.5
    };
    ViridisRGB::get_color(h as f32)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    frame: &FramePoints,
    range: (f64, f64),
    caption: &str,
) -> Result<(), String> {
    let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(s)?;
    let (main, bar) = root.split_horizontally(root.dim_in_pixel().0.saturating_sub(110));
    let bounds = |f: fn(&(f64, f64, f64)) -> f64| {
        let (lo, hi) = frame
            .points
            .iter()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        let pad = ((hi - lo) * 0.03).max(1e-12);
        (lo - pad, hi + pad)
    };
    let (x0, x1) = bounds(|p| p.0);
    let (y0, y1) = bounds(|p| p.1);
    // The caption takes its own strip, so that the chart below it has the plain layout of
    // margins and label areas and its plotting area is known before the ranges are chosen.
    let main = main
        .titled(caption, (crate::plot::FONT_NAME, 20))
        .map_err(s)?;
    let builder = |(x0, x1): (f64, f64), (y0, y1): (f64, f64)| {
        ChartBuilder::on(&main)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
    };
    // A picture of a body keeps its shape: one length is the same number of pixels across and
    // up, whatever the picture's size, so the shorter side's range is widened about its centre.
    let (w, h) = builder((x0, x1), (y0, y1))
        .map_err(s)?
        .plotting_area()
        .dim_in_pixel();
    let (xr, yr) = equal_aspect((x0, x1), (y0, y1), (w, h));
    let mut chart = builder(xr, yr).map_err(s)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .label_style((crate::plot::FONT_NAME, 13))
        .draw()
        .map_err(s)?;
    // Marker size from the point density, so a lattice reads as a continuous field.
    let (w, _) = chart.plotting_area().dim_in_pixel();
    let per_row = (frame.points.len() as f64).sqrt().max(1.0);
    let radius = ((w as f64 / per_row) * 0.45).clamp(1.0, 12.0) as i32;
    chart
        .draw_series(
            frame
                .points
                .iter()
                .map(|&(x, y, v)| Circle::new((x, y), radius, colour_of(v, range).filled())),
        )
        .map_err(s)?;
    // Colour bar with its range.
    let bar = bar.margin(40, 40, 10, 50);
    let (bw, bh) = bar.dim_in_pixel();
    let steps = bh.max(2) as i32;
    for k in 0..steps {
        let v = range.1 - (range.1 - range.0) * k as f64 / (steps - 1) as f64;
        bar.draw(&Rectangle::new(
            [(0, k), (bw as i32 / 3, k + 1)],
            colour_of(v, range).filled(),
        ))
        .map_err(s)?;
    }
    let style = (crate::plot::FONT_NAME, 13).into_font().color(&BLACK);
    bar.draw_text(&format!("{:.3e}", range.1), &style, (0, -16))
        .map_err(s)?;
    bar.draw_text(&format!("{:.3e}", range.0), &style, (0, bh as i32 + 4))
        .map_err(s)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_span_the_viridis_map_and_clamp() {
        let lo = colour_of(0.0, (0.0, 1.0));
        let hi = colour_of(1.0, (0.0, 1.0));
        assert_ne!(lo, hi);
        assert_eq!(colour_of(-5.0, (0.0, 1.0)), lo);
        assert_eq!(colour_of(7.0, (0.0, 1.0)), hi);
        // Viridis runs from dark purple to yellow.
        assert!(lo.2 > lo.1 && hi.0 > hi.2);
    }

    /// The drawn extent (columns, rows) of the coloured pixels left of the colour bar.
    fn drawn_extent(frame: &FramePoints, size: (u32, u32)) -> (u32, u32) {
        crate::plot::register_font();
        let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            draw(&root, frame, (0.0, 1.0), "ring").unwrap();
            root.present().unwrap();
        }
        let (mut c0, mut c1, mut r0, mut r1) = (u32::MAX, 0, u32::MAX, 0);
        for r in 0..size.1 {
            for c in 0..size.0 - 110 {
                let p = &buf[((r * size.0 + c) * 3) as usize..][..3];
                let (hi, lo) = (*p.iter().max().unwrap(), *p.iter().min().unwrap());
                // Viridis colours are far from grey; text, axes and background are grey.
                if hi - lo > 40 {
                    (c0, c1, r0, r1) = (c0.min(c), c1.max(c), r0.min(r), r1.max(r));
                }
            }
        }
        assert!(c1 >= c0 && r1 >= r0, "nothing drawn");
        (c1 - c0 + 1, r1 - r0 + 1)
    }

    #[test]
    fn a_ring_is_drawn_round_in_any_picture_shape() {
        // A ring of outer radius 1 and inner radius 0.8, every point at the middle colour.
        let mut points = Vec::new();
        for k in 0..720 {
            let a = k as f64 * std::f64::consts::TAU / 720.0;
            for r in [0.8, 0.9, 1.0] {
                points.push((r * a.cos(), r * a.sin(), 0.5));
            }
        }
        let frame = FramePoints {
            points,
            time: 0.0,
            step: 0,
        };
        for size in [(1200, 500), (500, 1200), (800, 600), (640, 640)] {
            let (w, h) = drawn_extent(&frame, size);
            assert!(w.abs_diff(h) <= 1, "{size:?}: the ring is {w} x {h} pixels");
            // And it fills the tighter direction (3 % padding each side).
            assert!(w > 200, "{size:?}: {w}");
        }
    }

    #[test]
    fn equal_aspect_widens_the_short_side_about_its_centre() {
        let (x, y) = equal_aspect((0.0, 4.0), (0.0, 1.0), (400, 400));
        assert_eq!(x, (0.0, 4.0));
        assert_eq!(y, (-1.5, 2.5));
        let (x, y) = equal_aspect((0.0, 1.0), (0.0, 1.0), (200, 100));
        assert_eq!((x, y), ((-0.5, 1.5), (0.0, 1.0)));
    }
}
