//! `Bond Filters` and `Omit Bonds Between Blocks`: bonds removed from the families before the
//! run, so they are never created (Peridigm `src/io/pdneigh/BondFilter.cxx`,
//! `Peridigm_Discretization.cpp`, `filterBonds`; spec §1.6, §1.7).
//!
//! **`Rectangular_Plane`**: normal n, lower-left corner r₀, bottom unit vector u_b, bottom
//! length b, side length a, u_a = u_b × n. A bond p₀ → p₁ meets the plane at
//! t = ((r₀ − p₀)·n)/((p₁ − p₀)·n) (no intersection when |(p₁ − p₀)·n| < 10⁻¹⁴); for
//! 0 ≤ t ≤ 1, q = p₀ + t(p₁ − p₀), α = (q − r₀)·u_a, β = (q − r₀)·u_b, and the bond is cut iff
//! −ε < α, α/a < 1 + ε, −ε < β, β/b < 1 + ε with ε = 10⁻¹⁵.
//!
//! **`Disk`**: centre c, normal n, radius R; the same t (parallel tolerance 10⁻¹⁵), cut iff
//! |q − c|² < R² (strict).
//!
//! **`Exodus Mesh`**: `File Name` of an Exodus surface mesh (relative to the current directory,
//! as Peridigm opens it); a bond that crosses one of its triangles or quads is cut (module
//! [`shell`]).
//!
//! **Omit Bonds Between Blocks**: `All` keeps a bond only between points of one block; `None`
//! (default) keeps all; beyond Peridigm, a list of block pairs `"block_1 block_2, block_2
//! block_3"` omits only the bonds between those pairs.
use std::path::Path;
use std::sync::Arc;

use crate::deck::{DeckError, ParamList};

pub mod shell;

pub use shell::ShellMesh;

/// One geometric filter.
#[derive(Debug, Clone, PartialEq)]
pub enum BondFilter {
    /// A rectangle in a plane.
    RectangularPlane {
        /// Plane normal n.
        normal: [f64; 3],
        /// Lower-left corner r₀.
        corner: [f64; 3],
        /// Bottom edge direction u_b.
        bottom: [f64; 3],
        /// Bottom length b.
        bottom_length: f64,
        /// Side length a.
        side_length: f64,
    },
    /// A disk.
    Disk {
        /// Centre c.
        center: [f64; 3],
        /// Normal n.
        normal: [f64; 3],
        /// Radius R.
        radius: f64,
    },
    /// The faces of an Exodus surface mesh (`Type: Exodus Mesh`).
    Mesh(Arc<ShellMesh>),
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Where segment p₀ → p₁ meets the plane through `point` with normal `n`, if it does within
/// the segment (0 ≤ t ≤ 1).
fn crossing(
    p0: [f64; 3],
    p1: [f64; 3],
    point: [f64; 3],
    n: [f64; 3],
    parallel: f64,
) -> Option<[f64; 3]> {
    let d = sub(p1, p0);
    let denom = dot(d, n);
    if denom.abs() < parallel {
        return None;
    }
    let t = dot(sub(point, p0), n) / denom;
    if !(0.0..=1.0).contains(&t) {
        return None;
    }
    Some([p0[0] + t * d[0], p0[1] + t * d[1], p0[2] + t * d[2]])
}

impl BondFilter {
    /// Whether the bond p₀ → p₁ is cut.
    pub fn cuts(&self, p0: [f64; 3], p1: [f64; 3]) -> bool {
        match *self {
            BondFilter::RectangularPlane {
                normal,
                corner,
                bottom,
                bottom_length,
                side_length,
            } => {
                let Some(q) = crossing(p0, p1, corner, normal, 1e-14) else {
                    return false;
                };
                let eps = 1e-15;
                let ua = cross(bottom, normal);
                let r = sub(q, corner);
                let (alpha, beta) = (dot(r, ua), dot(r, bottom));
                -eps < alpha
                    && alpha / side_length < 1.0 + eps
                    && -eps < beta
                    && beta / bottom_length < 1.0 + eps
            }
            BondFilter::Disk {
                center,
                normal,
                radius,
            } => {
                let Some(q) = crossing(p0, p1, center, normal, 1e-15) else {
                    return false;
                };
                let r = sub(q, center);
                dot(r, r) < radius * radius
            }
            BondFilter::Mesh(ref mesh) => mesh.cuts(p0, p1),
        }
    }
}

fn vector(list: &ParamList, prefix: &str) -> Result<[f64; 3], DeckError> {
    let mut v = [0.0; 3];
    for (k, c) in ["X", "Y", "Z"].iter().enumerate() {
        v[k] = list.req_f64(&format!("{prefix}{c}"))?;
    }
    Ok(v)
}

/// Length of a filter vector that counts as not unit (relative to 1), and the |n·u_b| that
/// counts as not orthogonal.
const UNIT_TOLERANCE: f64 = 1e-9;

/// One warning per `Rectangular_Plane` or `Disk` filter of `list` whose `Normal_*` or
/// `Bottom_Unit_Vector_*` is not of unit length, or whose two vectors are not orthogonal.
/// Peridigm uses them as given (`src/io/pdneigh/PdBondFilter.cxx`: `FinitePlane` stores n and
/// u_b unnormalised, u_a = u_b × n), and so does [`BondFilter::cuts`]: the crossing point does
/// not depend on |n|, but the rectangle's α = (q − r₀)·u_a and β = (q − r₀)·u_b scale with the
/// lengths, so its sides are b/|u_b| and a/|u_a| long, and skewed when n·u_b ≠ 0. Filters that
/// [`read`] rejects are skipped here (it reports them).
pub fn suspicious_vectors(list: &ParamList) -> Vec<String> {
    let mut out = Vec::new();
    for f in list.sublists() {
        let ty = f.str("Type").ok().flatten().unwrap_or("");
        let rect = ty == "Rectangular_Plane";
        if !rect && ty != "Disk" {
            continue;
        }
        let Ok(normal) = vector(f, "Normal_") else {
            continue;
        };
        let mut problems = Vec::new();
        let n_len = dot(normal, normal).sqrt();
        if (n_len - 1.0).abs() > UNIT_TOLERANCE {
            problems.push(format!("Normal_X/Y/Z has length {n_len}"));
        }
        if rect {
            let Ok(bottom) = vector(f, "Bottom_Unit_Vector_") else {
                continue;
            };
            let b_len = dot(bottom, bottom).sqrt();
            if (b_len - 1.0).abs() > UNIT_TOLERANCE {
                problems.push(format!("Bottom_Unit_Vector_X/Y/Z has length {b_len}"));
            }
            let nb = dot(normal, bottom);
            if nb.abs() > UNIT_TOLERANCE {
                problems.push(format!(
                    "the normal and the bottom unit vector are not orthogonal (n·u_b = {nb})"
                ));
            }
        }
        if problems.is_empty() {
            continue;
        }
        let effect = if rect {
            "the rectangle's sides measure Bottom_Length/|u_b| along u_b and Side_Length/|u_b × n| along u_b × n"
        } else {
            "the disk is the same as with the unit normal"
        };
        out.push(format!(
            "{}: bond filter `{}`: {}; Peridigm uses the vectors as given (its PdBondFilter.cxx filters do not normalise them), and so does this run: {effect}",
            f.span_of("Normal_X"),
            f.name,
            problems.join(", ")
        ));
    }
    out
}

/// Which model reads a `Bond Filters` list: the two build `Exodus Mesh` quads differently.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reader {
    /// The discretization's filters (`Peridigm_Discretization.cpp`).
    Discretization,
    /// The `Initial Damage` model's (`Peridigm_InitialDamageModel.cpp`): a quad gives the
    /// triangle of its first three nodes.
    InitialDamage,
}

/// Reads the `Bond Filters` list. Relative `File Name`s resolve against `base` (the current
/// directory, as in Peridigm); notes (input Peridigm takes that deserves a word) go to `notes`.
///
/// # Errors
/// Unknown filter types or keys, missing values, a shell mesh that cannot be read or has
/// elements a filter cannot use. Vectors that are not unit or not orthogonal are used as given,
/// as Peridigm does ([`suspicious_vectors`] says so).
pub fn read(
    list: &ParamList,
    reader: Reader,
    base: &Path,
    notes: &mut Vec<String>,
) -> Result<Vec<BondFilter>, DeckError> {
    Ok(read_with_display(list, reader, base, notes)?
        .into_iter()
        .map(|(f, _)| f)
        .collect())
}

/// Reads the `Bond Filters` list of a discretization, with each filter's `Show As Damage`
/// (default false): whether the bonds it removes count as broken in the point `Damage`, so a
/// pre-crack shows in the output.
///
/// # Errors
/// As [`read`].
pub fn read_with_display(
    list: &ParamList,
    reader: Reader,
    base: &Path,
    notes: &mut Vec<String>,
) -> Result<Vec<(BondFilter, bool)>, DeckError> {
    let mut out = Vec::new();
    for f in list.sublists() {
        let shown = f.bool("Show As Damage")?.unwrap_or(false);
        let ty = f
            .choice(
                "Type",
                "bond filter type",
                &["Rectangular_Plane", "Disk", "Exodus Mesh"],
            )?
            .ok_or_else(|| DeckError::MissingKey {
                span: f.span.clone(),
                key: "Type".into(),
                list_path: f.path.clone(),
            })?;
        match ty {
            "Rectangular_Plane" => {
                let mut keys = vec![
                    "Type".to_string(),
                    "Show As Damage".into(),
                    "Bottom_Length".into(),
                    "Side_Length".into(),
                ];
                for p in ["Normal_", "Lower_Left_Corner_", "Bottom_Unit_Vector_"] {
                    for c in ["X", "Y", "Z"] {
                        keys.push(format!("{p}{c}"));
                    }
                }
                f.check_keys(&keys.iter().map(String::as_str).collect::<Vec<_>>())?;
                let normal = vector(f, "Normal_")?;
                let bottom = vector(f, "Bottom_Unit_Vector_")?;
                let filter = BondFilter::RectangularPlane {
                    normal,
                    corner: vector(f, "Lower_Left_Corner_")?,
                    bottom,
                    bottom_length: f.req_positive_f64("Bottom_Length")?,
                    side_length: f.req_positive_f64("Side_Length")?,
                };
                out.push((filter, shown));
            }
            "Disk" => {
                f.check_keys(&[
                    "Type",
                    "Center_X",
                    "Center_Y",
                    "Center_Z",
                    "Normal_X",
                    "Normal_Y",
                    "Normal_Z",
                    "Radius",
                    "Show As Damage",
                ])?;
                let filter = BondFilter::Disk {
                    center: vector(f, "Center_")?,
                    normal: vector(f, "Normal_")?,
                    radius: f.req_positive_f64("Radius")?,
                };
                out.push((filter, shown));
            }
            _ => {
                f.check_keys(&["Type", "File Name", "Show As Damage"])?;
                let name = f.req_str("File Name")?;
                let mut mesh_notes = Vec::new();
                let mesh = ShellMesh::read(
                    &base.join(name),
                    reader == Reader::InitialDamage,
                    &mut mesh_notes,
                )
                .map_err(|m| DeckError::invalid(f.span_of("File Name"), "File Name", m))?;
                let at = f.span_of("File Name");
                // A shell mesh's warning keeps its `warning: ` in front, so it prints as one.
                notes.extend(
                    mesh_notes
                        .into_iter()
                        .map(|n| match n.strip_prefix("warning: ") {
                            Some(w) => format!("warning: {at}: {w}"),
                            None => format!("{at}: {n}"),
                        }),
                );
                out.push((BondFilter::Mesh(Arc::new(mesh)), shown));
            }
        }
    }
    Ok(out)
}

/// Which block pairs keep no bonds (`Omit Bonds Between Blocks`).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum OmitBonds {
    /// Keep every bond (`None`, the default).
    #[default]
    None,
    /// Keep only bonds within one block (`All`).
    All,
    /// Omit bonds between these pairs of block indices (either order).
    Pairs(Vec<(u32, u32)>),
}

impl OmitBonds {
    /// Reads the option; `block_index` maps a block name to its index.
    ///
    /// # Errors
    /// A pair that is not two block names, or a name that is not a block.
    pub fn read(
        list: &ParamList,
        block_index: &dyn Fn(&str) -> Option<u32>,
    ) -> Result<Self, DeckError> {
        let key = "Omit Bonds Between Blocks";
        let Some(v) = list.str(key)? else {
            return Ok(OmitBonds::None);
        };
        if v.trim().eq_ignore_ascii_case("None") {
            return Ok(OmitBonds::None);
        }
        if v.trim().eq_ignore_ascii_case("All") {
            return Ok(OmitBonds::All);
        }
        let mut pairs = Vec::new();
        for pair in v.split([',', ';']).filter(|p| !p.trim().is_empty()) {
            let names: Vec<&str> = pair.split_whitespace().collect();
            if names.len() != 2 {
                return Err(DeckError::invalid(
                    list.span_of(key),
                    key,
                    format!(
                        "expected \"None\", \"All\" or block pairs such as \"block_1 block_2, block_2 block_3\"; '{}' is not a pair",
                        pair.trim()
                    ),
                ));
            }
            let idx = |n: &str| {
                block_index(n).ok_or_else(|| {
                    DeckError::invalid(
                        list.span_of(key),
                        key,
                        format!("'{n}' is not a block of the discretization"),
                    )
                })
            };
            pairs.push((idx(names[0])?, idx(names[1])?));
        }
        Ok(OmitBonds::Pairs(pairs))
    }

    /// Whether a bond between blocks `a` and `b` is kept.
    pub fn keeps(&self, a: u32, b: u32) -> bool {
        match self {
            OmitBonds::None => true,
            OmitBonds::All => a == b,
            OmitBonds::Pairs(p) => !p
                .iter()
                .any(|&(x, y)| (x == a && y == b) || (x == b && y == a)),
        }
    }
}

/// Removes from `lists` every bond a filter cuts or the block rule omits. Returns, per point,
/// the count and the neighbour volume of the bonds removed by filters shown as damage (empty
/// when no filter is).
pub fn apply(
    lists: &mut [Vec<u32>],
    x: &[[f64; 3]],
    volume: &[f64],
    block: &[u32],
    filters: &[(BondFilter, bool)],
    omit: &OmitBonds,
) -> Vec<[f64; 2]> {
    use rayon::prelude::*;
    let any_shown = filters.iter().any(|&(_, shown)| shown);
    let mut precrack = if any_shown {
        vec![[0.0; 2]; lists.len()]
    } else {
        Vec::new()
    };
    if filters.is_empty() && *omit == OmitBonds::None {
        return precrack;
    }
    let shown_of = |i: usize, j: usize| {
        filters
            .iter()
            .any(|(f, shown)| *shown && f.cuts(x[i], x[j]))
    };
    if any_shown {
        precrack
            .par_iter_mut()
            .zip(lists.par_iter())
            .enumerate()
            .for_each(|(i, (pre, list))| {
                for &j in list {
                    let j = j as usize;
                    if omit.keeps(block[i], block[j]) && shown_of(i, j) {
                        pre[0] += 1.0;
                        pre[1] += volume[j];
                    }
                }
            });
    }
    lists.par_iter_mut().enumerate().for_each(|(i, list)| {
        list.retain(|&j| {
            let j = j as usize;
            omit.keeps(block[i], block[j]) && !filters.iter().any(|(f, _)| f.cuts(x[i], x[j]))
        });
    });
    precrack
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plane x = 0 restricted to the rectangle 0 ≤ y ≤ 2, 0 ≤ z ≤ 1.
    fn rectangle() -> BondFilter {
        BondFilter::RectangularPlane {
            normal: [1.0, 0.0, 0.0],
            corner: [0.0, 0.0, 0.0],
            bottom: [0.0, 1.0, 0.0],
            bottom_length: 2.0,
            side_length: 1.0,
        }
    }

    #[test]
    fn rectangle_cuts_exactly_the_bonds_crossing_it() {
        let f = rectangle();
        // u_a = u_b × n = (0,1,0) × (1,0,0) = (0,0,−1): the side runs towards −z from the
        // corner, so the rectangle spans y ∈ [0, 2], z ∈ [−1, 0].
        assert!(f.cuts([-0.5, 1.0, -0.5], [0.5, 1.0, -0.5]));
        assert!(
            !f.cuts([-0.5, 1.0, 0.5], [0.5, 1.0, 0.5]),
            "beside the rectangle"
        );
        assert!(
            !f.cuts([-0.5, 2.5, -0.5], [0.5, 2.5, -0.5]),
            "beyond its bottom edge"
        );
        assert!(
            !f.cuts([0.5, 1.0, -0.5], [1.5, 1.0, -0.5]),
            "does not reach the plane"
        );
        assert!(
            !f.cuts([0.0, 0.0, -0.5], [0.0, 1.0, -0.5]),
            "parallel to the plane"
        );
        // Touching the plane at an end point counts (0 ≤ t ≤ 1 inclusive).
        assert!(f.cuts([0.0, 1.0, -0.5], [1.0, 1.0, -0.5]));
    }

    #[test]
    fn non_unit_vectors_scale_the_rectangle_as_peridigm_does() {
        // n = (2,0,0), u_b = (0,2,0): u_a = u_b × n = (0,0,−4), so β = 2y and α = −4z, and the
        // rectangle of lengths b = a = 1 spans y ∈ [0, 0.5], z ∈ [−0.25, 0] (with unit vectors:
        // y ∈ [0, 1], z ∈ [−1, 0]).
        let f = BondFilter::RectangularPlane {
            normal: [2.0, 0.0, 0.0],
            corner: [0.0, 0.0, 0.0],
            bottom: [0.0, 2.0, 0.0],
            bottom_length: 1.0,
            side_length: 1.0,
        };
        let bond = |y: f64, z: f64| f.cuts([-0.5, y, z], [0.5, y, z]);
        assert!(bond(0.4, -0.2));
        assert!(
            !bond(0.6, -0.2),
            "inside the unit rectangle, beyond |u_b|-scaled b"
        );
        assert!(!bond(0.4, -0.3), "beyond the |u_a|-scaled side");
        // The crossing point does not depend on |n|: a bond ending short of the plane is not cut.
        assert!(!f.cuts([-0.5, 0.4, -0.2], [-0.1, 0.4, -0.2]));
        let unit = BondFilter::Disk {
            center: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
            radius: 1.0,
        };
        let long = BondFilter::Disk {
            center: [0.0; 3],
            normal: [0.0, 0.0, 3.0],
            radius: 1.0,
        };
        for x in [0.5, 0.99, 1.0, 1.5] {
            let (p0, p1) = ([x, 0.0, -1.0], [x, 0.0, 1.0]);
            assert_eq!(unit.cuts(p0, p1), long.cuts(p0, p1), "x = {x}");
        }
    }

    #[test]
    fn non_unit_or_skew_filter_vectors_are_read_with_one_warning_each() {
        let deck = crate::deck::parse_yaml(
            "Peridigm:\n  Bond Filters:\n    Long:\n      Type: \"Rectangular_Plane\"\n      Normal_X: 2.0\n      Normal_Y: 0.0\n      Normal_Z: 0.0\n      Lower_Left_Corner_X: 0.0\n      Lower_Left_Corner_Y: 0.0\n      Lower_Left_Corner_Z: 0.0\n      Bottom_Unit_Vector_X: 1.0\n      Bottom_Unit_Vector_Y: 1.0\n      Bottom_Unit_Vector_Z: 0.0\n      Bottom_Length: 1.0\n      Side_Length: 1.0\n    Fine:\n      Type: \"Disk\"\n      Center_X: 0.0\n      Center_Y: 0.0\n      Center_Z: 0.0\n      Normal_X: 0.0\n      Normal_Y: 0.0\n      Normal_Z: 1.0\n      Radius: 1.0\n    Disk:\n      Type: \"Disk\"\n      Center_X: 0.0\n      Center_Y: 0.0\n      Center_Z: 0.0\n      Normal_X: 0.0\n      Normal_Y: 0.0\n      Normal_Z: 0.5\n      Radius: 1.0\n",
            std::path::Path::new("f.yaml"),
        )
        .expect("deck parses");
        let list = deck.req_sublist("Bond Filters").expect("list");
        let filters = read(
            list,
            Reader::Discretization,
            Path::new("."),
            &mut Vec::new(),
        )
        .expect("Peridigm accepts these vectors");
        assert_eq!(
            filters[0],
            BondFilter::RectangularPlane {
                normal: [2.0, 0.0, 0.0],
                corner: [0.0; 3],
                bottom: [1.0, 1.0, 0.0],
                bottom_length: 1.0,
                side_length: 1.0,
            },
            "used as given, not normalised"
        );
        let w = suspicious_vectors(list);
        assert_eq!(w.len(), 2, "{w:#?}");
        assert_eq!(
            w[0],
            "f.yaml:5:7: bond filter `Long`: Normal_X/Y/Z has length 2, Bottom_Unit_Vector_X/Y/Z has length 1.4142135623730951, the normal and the bottom unit vector are not orthogonal (n·u_b = 2); Peridigm uses the vectors as given (its PdBondFilter.cxx filters do not normalise them), and so does this run: the rectangle's sides measure Bottom_Length/|u_b| along u_b and Side_Length/|u_b × n| along u_b × n"
        );
        assert!(
            w[1].starts_with("f.yaml:30:7: bond filter `Disk`: Normal_X/Y/Z has length 0.5; ")
                && w[1].ends_with("the disk is the same as with the unit normal"),
            "{}",
            w[1]
        );
    }

    #[test]
    fn disk_cuts_inside_its_radius_only() {
        let f = BondFilter::Disk {
            center: [0.0, 0.0, 0.0],
            normal: [0.0, 0.0, 1.0],
            radius: 1.0,
        };
        assert!(f.cuts([0.5, 0.0, -1.0], [0.5, 0.0, 1.0]));
        assert!(
            !f.cuts([1.0, 0.0, -1.0], [1.0, 0.0, 1.0]),
            "on the rim: strict <"
        );
        assert!(!f.cuts([0.5, 0.0, 0.5], [0.5, 0.0, 1.0]));
    }

    #[test]
    fn filter_removes_both_copies_of_a_crossing_bond_on_a_lattice() {
        // A 4×4 lattice in the z = −0.5 plane; the rectangle x = 1.5, y ∈ [0, 2], z ∈ [−1, 0]
        // separates columns x ∈ {0, 1} from {2, 3} for rows y ∈ {0, 1, 2} only.
        let mut x = Vec::new();
        for j in 0..4 {
            for i in 0..4 {
                x.push([i as f64, j as f64, -0.5]);
            }
        }
        let f = BondFilter::RectangularPlane {
            normal: [1.0, 0.0, 0.0],
            corner: [1.5, 0.0, 0.0],
            bottom: [0.0, 1.0, 0.0],
            bottom_length: 2.0,
            side_length: 1.0,
        };
        let mut lists: Vec<Vec<u32>> = (0..16)
            .map(|i| (0..16).filter(|&j| j != i).map(|j| j as u32).collect())
            .collect();
        let before = lists.clone();
        let pre = apply(
            &mut lists,
            &x,
            &[1.0; 16],
            &[0; 16],
            &[(f.clone(), false)],
            &OmitBonds::None,
        );
        assert!(pre.is_empty(), "no filter is shown as damage");
        // Shown as damage: the removed bonds are counted per point.
        let mut shown = before.clone();
        let pre = apply(
            &mut shown,
            &x,
            &[2.0; 16],
            &[0; 16],
            &[(f, true)],
            &OmitBonds::None,
        );
        assert_eq!(shown, lists);
        for i in 0..16 {
            let removed = (before[i].len() - lists[i].len()) as f64;
            assert_eq!(pre[i], [removed, 2.0 * removed]);
        }
        for i in 0..16 {
            for j in 0..16 {
                if i == j {
                    continue;
                }
                let crosses = (x[i][0] < 1.5) != (x[j][0] < 1.5);
                // Where the segment crosses x = 1.5, at y = y_i + (y_j − y_i)(1.5 − x_i)/(x_j − x_i).
                let y_at = if crosses {
                    x[i][1] + (x[j][1] - x[i][1]) * (1.5 - x[i][0]) / (x[j][0] - x[i][0])
                } else {
                    f64::NAN
                };
                let cut = crosses && y_at <= 2.0 + 1e-12;
                assert_eq!(lists[i].contains(&(j as u32)), !cut, "bond {i}–{j}");
            }
        }
    }

    #[test]
    fn omit_bonds_between_blocks() {
        assert!(OmitBonds::All.keeps(1, 1) && !OmitBonds::All.keeps(1, 2));
        let p = OmitBonds::Pairs(vec![(0, 1)]);
        assert!(!p.keeps(1, 0) && p.keeps(1, 2) && p.keeps(0, 0));
    }
}
