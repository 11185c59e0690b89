//! `peridigm plot`: a PNG of CSV columns whose size is the one asked for and whose line pixels
//! lie where the data says (within 2 pixels), and nowhere else; an SVG variant.
use std::path::Path;
use std::process::Command;

use peridigm::plot::{COLOURS, PlotLayout, plot, read_columns};

/// y = 2x + 1 and z = 10 − x on x = 0, 0.1, …, 10.
fn write_csv(path: &Path) {
    let mut s = String::from("time,Gage_DisplacementX,Reaction_ForceX,Other\n");
    for k in 0..=100 {
        let x = k as f64 / 10.0;
        s.push_str(&format!(
            "{},{x},{},{}\n",
            k as f64,
            2.0 * x + 1.0,
            10.0 - x
        ));
    }
    std::fs::write(path, s).unwrap();
}

/// The RGB image in a PNG file.
fn decode(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let pixels = buf[..info.buffer_size()]
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, pixels)
}

/// Whether a pixel within `r` of (x, y) has the colour `c` (to 40 per channel).
fn near(img: &(u32, u32, Vec<[u8; 3]>), (x, y): (i32, i32), r: i32, c: [u8; 3]) -> bool {
    for dy in -r..=r {
        for dx in -r..=r {
            let (px, py) = (x + dx, y + dy);
            if px < 0 || py < 0 || px >= img.0 as i32 || py >= img.1 as i32 {
                continue;
            }
            let p = img.2[(py as u32 * img.0 + px as u32) as usize];
            if (0..3).all(|k| (p[k] as i32 - c[k] as i32).abs() <= 40) {
                return true;
            }
        }
    }
    false
}

#[test]
fn png_line_pixels_lie_where_the_data_says() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    write_csv(&csv);
    let series =
        read_columns(&csv, "Gage_DisplacementX", &["Reaction_ForceX".to_string()]).unwrap();
    assert_eq!(series.points.len(), 101);
    let png = dir.path().join("lib.png");
    let layout: PlotLayout = plot(&series, &png, 640, 480).unwrap();
    let img = decode(&png);
    assert_eq!((img.0, img.1), (640, 480));
    // The axes span the data with 5 % room: x in [−0.5, 10.5], y in [0, 22].
    assert!((layout.x_range.0 + 0.5).abs() < 1e-12 && (layout.x_range.1 - 10.5).abs() < 1e-12);
    assert!((layout.y_range.0 - 0.0).abs() < 1e-12 && (layout.y_range.1 - 22.0).abs() < 1e-12);
    let blue = [COLOURS[0].0, COLOURS[0].1, COLOURS[0].2];
    let y_span = layout.y_range.1 - layout.y_range.0;
    for k in 0..=20 {
        let x = k as f64 / 2.0;
        let y = 2.0 * x + 1.0;
        assert!(
            near(&img, layout.pixel(x, y), 2, blue),
            "no line pixel at ({x}, {y})"
        );
        // A quarter of the y range above or below: no line there.
        let off = if y < 11.0 {
            y + 0.25 * y_span
        } else {
            y - 0.25 * y_span
        };
        assert!(
            !near(&img, layout.pixel(x, off), 2, blue),
            "stray line pixel at ({x}, {off})"
        );
    }
    // The picture holds text (axis labels drawn with the bundled font): dark pixels left of
    // the plotting area, where the y labels are.
    let dark = (0..layout.x_pixels.0)
        .flat_map(|x| (0..img.1 as i32).map(move |y| (x, y)))
        .filter(|&(x, y)| {
            img.2[(y as u32 * img.0 + x as u32) as usize]
                .iter()
                .all(|&c| c < 100)
        })
        .count();
    assert!(dark > 100, "{dark} dark pixels in the label area");

    // The command writes the same picture, at the size asked for.
    let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .args([
            "plot",
            "run.csv",
            "Gage_DisplacementX",
            "Reaction_ForceX",
            "-o",
            "cli.png",
        ])
        .args(["--width", "640", "--height", "480"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("101 points"));
    let cli = decode(&dir.path().join("cli.png"));
    assert_eq!((cli.0, cli.1), (640, 480));
    assert!(cli.2 == img.2, "the command draws what the library draws");
}

#[test]
fn svg_and_default_names_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    write_csv(&dir.path().join("run.csv"));
    let plot_cmd = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_peridigm"))
            .arg("plot")
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    let out = plot_cmd(&[
        "run.csv",
        "time",
        "Reaction_ForceX",
        "Other",
        "-o",
        "two.svg",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(dir.path().join("two.svg")).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..80.min(svg.len())]);
    assert!(svg.matches("<polyline").count() >= 2, "two series");
    assert!(svg.contains("Reaction_ForceX") && svg.contains("Other"));
    // Without -o: <csv stem>-<Y>-vs-<X>.png next to the CSV.
    let out = plot_cmd(&["run.csv", "time", "Other"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.path().join("run-Other-vs-time.png").is_file());
    // A misspelt column is an error naming the file and the closest column.
    let out = plot_cmd(&["run.csv", "time", "Reaction_Forcex2"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("run.csv") && err.contains("did you mean 'Reaction_ForceX'"),
        "{err}"
    );
    let out = plot_cmd(&["run.csv", "time", "Other", "-o", "x.jpg"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("*.png or *.svg"));
}
