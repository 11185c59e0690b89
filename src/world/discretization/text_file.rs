//! Text File points: one `x y z block_id volume` line per point (Peridigm
//! `src/io/discretization/Peridigm_TextFileDiscretization.cpp`; spec §1.2).
//!
//! DLR's fork (PeriHub/Peridigm, the same file) also reads 6, 8 or 9 numbers a line: 6 adds
//! the point time, 8 adds three local angles α_x α_y α_z (degrees), 9 the point time and then
//! the three angles (`x y z block volume time αx αy αz`). They become the per-point fields
//! `Point_Time` and `Local_Angles` (zero where a line has none, as the fork fills them); any
//! other count is an error, as in the fork.
//!
//! After trimming, empty lines and lines starting with `#`, `/` or `*` are comments. The global
//! id is the index of the data line (0-based), node-set numbers are that + 1, and the block is
//! `block_<block_id>`. Neighbours come from [`crate::world::neighbors`].
//!
//! As Peridigm's `istream_iterator<double>` does, a line is read up to its first token that is
//! not a number (text after the numbers, such as a trailing comment, is ignored with a
//! `warning:`), and the block id is `static_cast<int>` of its number: any integer, 0 and
//! negative ones included (`block_0`), and a fractional id truncated towards zero (with a
//! `warning:`, since it is more likely a column mix-up than meant).
use std::path::Path;

use super::{Discretized, Points};
use crate::deck::{DeckError, ParamList};

pub(super) fn discretize(list: &ParamList, base: &Path) -> Result<Discretized, DeckError> {
    let name = list.req_str("Input Mesh File")?;
    let path = base.join(name);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        DeckError::invalid(
            list.span_of("Input Mesh File"),
            "Input Mesh File",
            format!("cannot read the text mesh '{}': {e}", path.display()),
        )
    })?;
    let TextMesh {
        mut points,
        ids,
        warnings,
    } = parse(&text, &path)
        .map_err(|m| DeckError::invalid(list.span_of("Input Mesh File"), "Input Mesh File", m))?;
    let (block, blocks) = Discretized::blocks_from_ids(&ids);
    points.block = block;
    Ok(Discretized {
        warnings,
        points,
        neighbors: None,
        blocks,
        node_sets: Vec::new(),
        element_hexes: None,
        interface_mesh: None,
    })
}

/// A parsed text mesh.
#[derive(Debug, Clone, Default)]
pub struct TextMesh {
    /// The points (`Points::block` is left empty for the caller to fill).
    pub points: Points,
    /// The block id of each point.
    pub ids: Vec<i64>,
    /// `warning:` lines for what Peridigm reads silently but is likely a mistake.
    pub warnings: Vec<String>,
}

/// Largest block id magnitude: Peridigm casts the number to a 32-bit int.
const MAX_BLOCK_ID: f64 = i32::MAX as f64;

/// Parses a text mesh into its points and the block id of each.
///
/// # Errors
/// A message naming `path:line` for a line that does not start with 5, 6, 8 or 9 numbers, a
/// block id beyond a 32-bit int, a non-positive or non-finite volume, a non-finite coordinate,
/// or a file without points.
pub fn parse(text: &str, path: &Path) -> Result<TextMesh, String> {
    let mut points = Points::default();
    let mut ids = Vec::new();
    let mut warnings = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with(['#', '/', '*']) {
            continue;
        }
        let at = || format!("{}:{}", path.display(), k + 1);
        let tokens: Vec<&str> = line.split_whitespace().collect();
        // Peridigm's reader stops at the first token that is not a number.
        let numbers: Vec<f64> = tokens.iter().map_while(|f| f.parse::<f64>().ok()).collect();
        let rest = &tokens[numbers.len()..];
        if ![5, 6, 8, 9].contains(&numbers.len()) {
            let stop = rest
                .first()
                .map(|f| format!(" ('{f}' is not a number)"))
                .unwrap_or_default();
            return Err(format!(
                "{}: expected five numbers `x y z block_id volume` (or 6, 8, 9 with the point \
                 time and/or three angles, as DLR's Peridigm reads them), found {} field(s){stop}: \
                 '{line}'",
                at(),
                numbers.len()
            ));
        }
        if !rest.is_empty() {
            warnings.push(format!(
                "{}: '{}' after the {} numbers is ignored (Peridigm reads a line up to \
                 its first non-number)",
                at(),
                rest.join(" "),
                numbers.len()
            ));
        }
        let fields = &numbers;
        let mut v = [0.0; 9];
        v[..fields.len()].copy_from_slice(fields);
        if !v[..3].iter().all(|c| c.is_finite()) {
            return Err(format!("{}: coordinates must be finite", at()));
        }
        if !(v[3].is_finite() && v[3].abs() <= MAX_BLOCK_ID) {
            return Err(format!(
                "{}: block id '{}' is not a 32-bit integer (Peridigm casts it to an int)",
                at(),
                tokens[3]
            ));
        }
        if v[3].fract() != 0.0 {
            warnings.push(format!(
                "{}: block id '{}' is read as {} (Peridigm truncates it to an int); \
                 is a column out of place?",
                at(),
                tokens[3],
                v[3].trunc()
            ));
        }
        if !(v[4].is_finite() && v[4] > 0.0) {
            return Err(format!("{}: volume '{}' must be positive", at(), tokens[4]));
        }
        points.global_id.push(points.reference.len() as u64);
        points.reference.push([v[0], v[1], v[2]]);
        ids.push(v[3] as i64);
        points.volume.push(v[4]);
        if !v[5..fields.len()].iter().all(|c| c.is_finite()) {
            return Err(format!("{}: point time and angles must be finite", at()));
        }
        // Fork order: time before the angles when both are given.
        let (time, angles) = match fields.len() {
            6 => (v[5], [0.0; 3]),
            8 => (0.0, [v[5], v[6], v[7]]),
            9 => (v[5], [v[6], v[7], v[8]]),
            _ => (0.0, [0.0; 3]),
        };
        points.point_time.push(time);
        points.angles.push(angles);
    }
    if points.reference.is_empty() {
        return Err(format!("{}: the text mesh holds no points", path.display()));
    }
    Ok(TextMesh {
        points,
        ids,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_points_and_skips_comments() {
        let TextMesh {
            points: p,
            ids,
            warnings,
        } = parse(
            "# x y z b v\n\n0 0 0 1 0.5\n  1.0 2 3 2 1e-3\n* note\n",
            Path::new("m.txt"),
        )
        .unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        assert_eq!(p.reference, vec![[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]]);
        assert_eq!(ids, vec![1, 2]);
        assert_eq!(p.volume, vec![0.5, 1e-3]);
        assert_eq!(p.global_id, vec![0, 1]);
    }

    #[test]
    fn reads_the_forks_time_and_angle_columns() {
        let TextMesh { points: p, ids, .. } = parse(
            "0 0 0 1 1\n1 0 0 1 1 0.5\n2 0 0 1 1 10 20 30\n3 0 0 2 1 0.25 40 50 60\n",
            Path::new("m.txt"),
        )
        .unwrap();
        assert_eq!(ids, vec![1, 1, 1, 2]);
        assert_eq!(p.point_time, vec![0.0, 0.5, 0.0, 0.25]);
        assert_eq!(
            p.angles,
            vec![[0.0; 3], [0.0; 3], [10.0, 20.0, 30.0], [40.0, 50.0, 60.0]]
        );
    }

    #[test]
    fn rejects_bad_lines_with_location() {
        let e = parse("0 0 0 1\n", Path::new("m.txt")).unwrap_err();
        assert!(e.starts_with("m.txt:1: expected five numbers"), "{e}");
        let e = parse("0 0 0 1 1 2 3\n", Path::new("m.txt")).unwrap_err();
        assert!(e.contains("found 7 field(s)"), "{e}");
        let e = parse("0 0 0 1 1 inf\n", Path::new("m.txt")).unwrap_err();
        assert!(e.contains("must be finite"), "{e}");
        let e = parse("0 0 0 1 x\n", Path::new("m.txt")).unwrap_err();
        assert!(e.contains("found 4 field(s) ('x' is not a number)"), "{e}");
        let e = parse("#\n0 0 0 1 -1\n", Path::new("m.txt")).unwrap_err();
        assert!(
            e.starts_with("m.txt:2: volume '-1' must be positive"),
            "{e}"
        );
        let e = parse("0 0 0 3e9 1\n", Path::new("m.txt")).unwrap_err();
        assert!(e.contains("block id '3e9' is not a 32-bit integer"), "{e}");
    }

    /// Peridigm's `static_cast<int>` block ids and `istream_iterator<double>` lines
    /// (`Peridigm_TextFileDiscretization.cpp`).
    #[test]
    fn reads_block_ids_and_lines_as_peridigm_does() {
        let mesh = parse(
            "0 0 0 0 1\n1 0 0 -2 1\n2 0 0 1.7 1\n3 0 0 -1.5 1\n4 0 0 1 1 # last point\n",
            Path::new("m.txt"),
        )
        .unwrap();
        assert_eq!(mesh.ids, vec![0, -2, 1, -1, 1]);
        assert_eq!(mesh.points.volume, vec![1.0; 5]);
        assert_eq!(mesh.warnings.len(), 3, "{:?}", mesh.warnings);
        assert!(
            mesh.warnings[0].starts_with("m.txt:3: block id '1.7' is read as 1"),
            "{:?}",
            mesh.warnings
        );
        assert!(mesh.warnings[1].contains("'-1.5' is read as -1"));
        assert!(
            mesh.warnings[2].starts_with("m.txt:5: '# last point' after the 5 numbers is ignored"),
            "{:?}",
            mesh.warnings
        );
        let (index, blocks) = Discretized::blocks_from_ids(&mesh.ids);
        assert_eq!(index, vec![2, 0, 3, 1, 3]);
        let names: Vec<&str> = blocks.iter().map(|b| b.name.as_str()).collect();
        assert_eq!(names, ["block_-2", "block_-1", "block_0", "block_1"]);
    }
}
