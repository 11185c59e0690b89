//! `Type: Exodus Mesh` bond filters: a surface ("shell") mesh of triangles and quads read from
//! an Exodus file; a bond that crosses one of its faces is cut.
//!
//! What Peridigm does (upstream `src/io/discretization/Peridigm_GenesisToPolygons.cpp`,
//! `src/io/pdneigh/BondFilter.{h,cxx}` `TriangleFilter` / `QuadFilter`,
//! `Peridigm_Discretization.cpp` `createBondFilters`):
//!
//! * The file (`File Name`, relative to the current directory) is read block by block. Element
//!   types `TRI`, `TRI3`, `TRIANGLE`, `QUAD`, `QUAD4` (any case) are accepted, anything else is an
//!   "invalid element type" error. Each element becomes one filter: a triangle when it has 3
//!   nodes, a quad when it has 4 (Peridigm pushes a null filter for any other count and crashes,
//!   so that is an error here).
//! * Triangle v₁v₂v₃: unit normal n = (v₂ − v₁) × (v₃ − v₁) / |…|, plane through v₁. For a bond
//!   p₀ → p₁, t = ((v₁ − p₀)·n) / ((p₁ − p₀)·n), no intersection when |(p₁ − p₀)·n| < 10⁻¹⁴
//!   (a bond parallel to the face, even lying in it, is never cut); the bond is cut iff
//!   0 ≤ t ≤ 1 (an end point on the face counts) and x = p₀ + t(p₁ − p₀) is inside the
//!   triangle by its barycentric coordinates along a = v₃ − v₁, b = v₂ − v₁:
//!   α > −10⁻¹⁴, β > −10⁻¹⁴, α + β < 1 + 2·10⁻¹⁴, so a bond through an edge or a vertex is
//!   cut too (within the tolerance).
//! * Quad v₁v₂v₃v₄: the same plane (through v₁, normal from v₁, v₂, v₃; a warped quad is
//!   flattened onto it), and x is inside when it is inside triangle (v₁, v₂, v₃) or triangle
//!   (v₁, v₃, v₄) by the same test (the quad is split along its diagonal v₁v₃).
//! * A degenerate face (zero area) has a NaN normal, every comparison fails, and it cuts nothing.
//!
//! `Initial Damage` (`src/damage/Peridigm_InitialDamageModel.cpp`) reads the file the same way
//! but builds a `TriangleFilter` from the first three nodes of every element, so a quad there
//! cuts only its half v₁v₂v₃; [`ShellMesh::read`] reproduces that with `quads_as_triangles`.
//! DLR's fork (PeriHub/Peridigm) reads triangles only (`GenesisToTriangles`), for both; its
//! ShellBondFilter case is the triangle mesh of upstream's TriBondFilter.
//!
//! Beyond Peridigm: `SHELL`, `SHELL3` and `SHELL4` blocks (the same faces, as Cubit writes
//! them) are accepted with a note, where Peridigm stops with "invalid element type".
//!
//! Peridigm tests every bond against every face. The faces are binned here in a uniform grid so
//! that a bond is tested only against the faces whose (slightly padded) bounding box meets its
//! own: that skips only faces the exact test would reject, so the cut set is the same.
use std::path::{Path, PathBuf};

use crate::exodus::read::{ExodusFile, read_exodus};

/// Barycentric and parallel tolerance of `TriangleFilter` / `QuadFilter` (`tolerance_`).
const TOLERANCE: f64 = 1.0e-14;

/// Element types Peridigm's `GenesisToPolygons` accepts (upper-cased).
const PERIDIGM_TYPES: [&str; 5] = ["TRI", "TRI3", "TRIANGLE", "QUAD", "QUAD4"];
/// Shell element types accepted beyond Peridigm.
const SHELL_TYPES: [&str; 3] = ["SHELL", "SHELL3", "SHELL4"];

/// One face of the mesh.
#[derive(Debug, Clone, PartialEq)]
pub enum Face {
    /// Vertices v₁, v₂, v₃ and the unit normal.
    Triangle([[f64; 3]; 3], [f64; 3]),
    /// Vertices v₁ … v₄ and the unit normal of v₁, v₂, v₃.
    Quad([[f64; 3]; 4], [f64; 3]),
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The unit normal of v₁, v₂, v₃ as the filters' constructors compute it (NaN when degenerate).
fn unit_normal(v1: [f64; 3], v2: [f64; 3], v3: [f64; 3]) -> [f64; 3] {
    let (a, b) = (sub(v2, v1), sub(v3, v1));
    let n = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    let m = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    [n[0] / m, n[1] / m, n[2] / m]
}

/// Barycentric test of `pointInTriangle`: `a` = v₃ − v₁, `b` = the other edge from v₁,
/// `c` = x − v₁.
fn in_triangle(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    let dot00 = dot(a, a);
    let dot01 = dot(a, b);
    let dot02 = dot(a, c);
    let dot11 = dot(b, b);
    let dot12 = dot(b, c);
    let alpha = (dot11 * dot02 - dot01 * dot12) / (dot00 * dot11 - dot01 * dot01);
    let beta = (dot00 * dot12 - dot01 * dot02) / (dot00 * dot11 - dot01 * dot01);
    alpha > -TOLERANCE && beta > -TOLERANCE && alpha + beta < 1.0 + 2.0 * TOLERANCE
}

impl Face {
    /// A triangle v₁v₂v₃.
    pub fn triangle(v1: [f64; 3], v2: [f64; 3], v3: [f64; 3]) -> Self {
        Face::Triangle([v1, v2, v3], unit_normal(v1, v2, v3))
    }

    /// A quad v₁v₂v₃v₄ (nodes in order around it).
    pub fn quad(v1: [f64; 3], v2: [f64; 3], v3: [f64; 3], v4: [f64; 3]) -> Self {
        Face::Quad([v1, v2, v3, v4], unit_normal(v1, v2, v3))
    }

    fn vertices(&self) -> &[[f64; 3]] {
        match self {
            Face::Triangle(v, _) => v,
            Face::Quad(v, _) => v,
        }
    }

    /// Whether the bond p₀ → p₁ crosses the face (`bondIntersectsTriangle` /
    /// `bondIntersectsQuad`).
    pub fn cuts(&self, p0: [f64; 3], p1: [f64; 3]) -> bool {
        let (v, n) = match self {
            Face::Triangle(v, n) => (&v[..], *n),
            Face::Quad(v, n) => (&v[..], *n),
        };
        let v1 = v[0];
        let numerator = dot(sub(v1, p0), n);
        let denominator = dot(sub(p1, p0), n);
        let t = if denominator.abs() < TOLERANCE {
            f64::MAX
        } else {
            numerator / denominator
        };
        // Peridigm's `t < 0 || t > 1` lets a NaN t (degenerate face) through to the barycentric
        // test, which then fails; stopping here gives the same answer.
        if !(0.0..=1.0).contains(&t) {
            return false;
        }
        let x = [
            p0[0] + t * (p1[0] - p0[0]),
            p0[1] + t * (p1[1] - p0[1]),
            p0[2] + t * (p1[2] - p0[2]),
        ];
        let a = sub(v[2], v1);
        let c = sub(x, v1);
        if in_triangle(a, sub(v[1], v1), c) {
            return true;
        }
        v.len() == 4 && in_triangle(a, sub(v[3], v1), c)
    }
}

/// An axis-aligned box.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Aabb {
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Aabb {
    /// The box of `points`, padded by far more than the tolerance and the rounding of the exact
    /// test can reach: 10⁻⁸ of the largest coordinate magnitude plus the box diagonal.
    fn padded(points: &[[f64; 3]]) -> Self {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut magnitude = 0.0f64;
        for p in points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
                magnitude = magnitude.max(p[k].abs());
            }
        }
        let d = sub(hi, lo);
        let pad = 1e-8 * (magnitude + dot(d, d).sqrt()) + f64::MIN_POSITIVE;
        for k in 0..3 {
            lo[k] -= pad;
            hi[k] += pad;
        }
        Aabb { lo, hi }
    }

    fn meets(&self, o: &Aabb) -> bool {
        (0..3).all(|k| self.lo[k] <= o.hi[k] && o.lo[k] <= self.hi[k])
    }
}

/// Faces binned in a uniform grid of cells (compressed rows: `offsets[c]..offsets[c + 1]` of
/// `faces` lie in cell c, in face order).
#[derive(Debug, Clone, PartialEq)]
struct Grid {
    bounds: Aabb,
    dims: [usize; 3],
    cell: [f64; 3],
    offsets: Vec<usize>,
    faces: Vec<u32>,
}

impl Grid {
    fn build(boxes: &[Aabb]) -> Self {
        let mut bounds = Aabb {
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
        };
        for b in boxes {
            for k in 0..3 {
                bounds.lo[k] = bounds.lo[k].min(b.lo[k]);
                bounds.hi[k] = bounds.hi[k].max(b.hi[k]);
            }
        }
        let extent = sub(bounds.hi, bounds.lo);
        // About one cell per face, of equal size along the axes the mesh spans.
        let largest = extent.iter().cloned().fold(0.0f64, f64::max);
        let spanned: Vec<f64> = extent
            .iter()
            .copied()
            .filter(|&e| e > 1e-6 * largest)
            .collect();
        let n = boxes.len().max(1) as f64;
        let size = if spanned.is_empty() || !largest.is_finite() {
            f64::INFINITY
        } else {
            (spanned.iter().product::<f64>() / n).powf(1.0 / spanned.len() as f64)
        };
        let dims_for = |size: f64| {
            let mut dims = [1usize; 3];
            for k in 0..3 {
                let d = (extent[k] / size).ceil();
                dims[k] = if d.is_finite() {
                    (d as usize).clamp(1, 256)
                } else {
                    1
                };
            }
            dims
        };
        // Rounding up per axis can multiply the cell count; keep it within a few per face.
        let (mut size, mut dims) = (size, dims_for(size));
        while dims.iter().product::<usize>() > 8 * boxes.len() + 64 {
            size *= 1.25;
            dims = dims_for(size);
        }
        let mut cell = [1.0f64; 3];
        for k in 0..3 {
            cell[k] = if extent[k] > 0.0 {
                extent[k] / dims[k] as f64
            } else {
                1.0
            };
        }
        let mut grid = Grid {
            bounds,
            dims,
            cell,
            offsets: Vec::new(),
            faces: Vec::new(),
        };
        let n_cells = dims[0] * dims[1] * dims[2];
        let mut count = vec![0usize; n_cells + 1];
        for b in boxes {
            grid.for_cells(b, |c| count[c + 1] += 1);
        }
        for c in 0..n_cells {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut faces = vec![0u32; count[n_cells]];
        for (f, b) in boxes.iter().enumerate() {
            grid.for_cells(b, |c| {
                faces[fill[c]] = f as u32;
                fill[c] += 1;
            });
        }
        grid.offsets = count;
        grid.faces = faces;
        grid
    }

    /// Calls `f` with every cell the box meets (none when it misses the grid).
    fn for_cells(&self, b: &Aabb, mut f: impl FnMut(usize)) {
        if !self.bounds.meets(b) {
            return;
        }
        let range: [(usize, usize); 3] = std::array::from_fn(|k| {
            let index = |x: f64| {
                let i = ((x - self.bounds.lo[k]) / self.cell[k]).floor();
                if i.is_finite() {
                    (i.max(0.0) as usize).min(self.dims[k] - 1)
                } else {
                    0
                }
            };
            (index(b.lo[k]), index(b.hi[k]))
        });
        for i in range[0].0..=range[0].1 {
            for j in range[1].0..=range[1].1 {
                for l in range[2].0..=range[2].1 {
                    f(i + self.dims[0] * (j + self.dims[1] * l));
                }
            }
        }
    }
}

/// The faces of one `Exodus Mesh` filter.
#[derive(Debug, Clone, PartialEq)]
pub struct ShellMesh {
    /// The file the faces were read from.
    pub path: PathBuf,
    faces: Vec<Face>,
    boxes: Vec<Aabb>,
    grid: Grid,
}

impl ShellMesh {
    /// A mesh of these faces.
    pub fn new(path: PathBuf, faces: Vec<Face>) -> Self {
        let boxes: Vec<Aabb> = faces.iter().map(|f| Aabb::padded(f.vertices())).collect();
        let grid = Grid::build(&boxes);
        ShellMesh {
            path,
            faces,
            boxes,
            grid,
        }
    }

    /// The faces, in file order.
    pub fn faces(&self) -> &[Face] {
        &self.faces
    }

    /// Whether any face cuts the bond p₀ → p₁.
    pub fn cuts(&self, p0: [f64; 3], p1: [f64; 3]) -> bool {
        if self.faces.is_empty() {
            return false;
        }
        let b = Aabb::padded(&[p0, p1]);
        let mut cut = false;
        self.grid.for_cells(&b, |c| {
            if cut {
                return;
            }
            for &f in &self.grid.faces[self.grid.offsets[c]..self.grid.offsets[c + 1]] {
                let f = f as usize;
                if self.boxes[f].meets(&b) && self.faces[f].cuts(p0, p1) {
                    cut = true;
                    return;
                }
            }
        });
        cut
    }

    /// Reads the faces of the Exodus file at `path`. With `quads_as_triangles` (the `Initial
    /// Damage` model), a 4-node element gives the triangle of its first three nodes, as
    /// Peridigm's `InitialDamageModel` builds it. Notes go to `notes`.
    ///
    /// # Errors
    /// A file that cannot be read, an element type Peridigm refuses, elements with other than
    /// 3 or 4 nodes.
    pub fn read(
        path: &Path,
        quads_as_triangles: bool,
        notes: &mut Vec<String>,
    ) -> Result<Self, String> {
        let file = read_exodus(path).map_err(|e| format!("cannot read the shell mesh: {e}"))?;
        Self::from_file(&file, quads_as_triangles, notes)
    }

    /// The faces of an Exodus file read into memory (see [`ShellMesh::read`]).
    ///
    /// # Errors
    /// As [`ShellMesh::read`].
    pub fn from_file(
        file: &ExodusFile,
        quads_as_triangles: bool,
        notes: &mut Vec<String>,
    ) -> Result<Self, String> {
        let mut faces = Vec::new();
        let mut halved = 0usize;
        for block in &file.blocks {
            if block.num_elems == 0 {
                continue;
            }
            let ty = block.elem_type.trim().to_ascii_uppercase();
            let what = format!(
                "{}: element block {} ({} elements of type {})",
                file.path.display(),
                block.id,
                block.num_elems,
                block.elem_type.trim()
            );
            if SHELL_TYPES.contains(&ty.as_str()) {
                notes.push(format!(
                    "{what}: Peridigm's Exodus Mesh bond filter takes TRI, TRI3, TRIANGLE, QUAD and QUAD4 elements only and stops at {ty}; its faces are used here as triangles and quads"
                ));
            } else if !PERIDIGM_TYPES.contains(&ty.as_str()) {
                return Err(format!(
                    "{what}: an Exodus Mesh bond filter takes surface elements TRI, TRI3, TRIANGLE, QUAD or QUAD4 (Peridigm rejects other types as an invalid element type; SHELL, SHELL3 and SHELL4 are accepted here too)"
                ));
            }
            let npe = block.nodes_per_elem;
            if npe != 3 && npe != 4 {
                return Err(format!(
                    "{what}: its elements have {npe} nodes; a bond filter face needs 3 (triangle) or 4 (quad) (Peridigm has no filter for {npe}-node faces and would crash)"
                ));
            }
            if block.connectivity.len() < block.num_elems * npe {
                return Err(format!(
                    "{what}: the connectivity holds {} node indices, {} are needed",
                    block.connectivity.len(),
                    block.num_elems * npe
                ));
            }
            if let Some(&i) = block.connectivity.iter().find(|&&i| i >= file.coords.len()) {
                return Err(format!(
                    "{what}: the connectivity names node {}, the file has {}",
                    i + 1,
                    file.coords.len()
                ));
            }
            for e in block.connectivity.chunks_exact(npe).take(block.num_elems) {
                let x = |k: usize| file.coords[e[k]];
                faces.push(if npe == 3 {
                    Face::triangle(x(0), x(1), x(2))
                } else if quads_as_triangles {
                    halved += 1;
                    Face::triangle(x(0), x(1), x(2))
                } else {
                    Face::quad(x(0), x(1), x(2), x(3))
                });
            }
        }
        if halved > 0 {
            notes.push(format!(
                "warning: {}: Peridigm's Initial Damage model makes a triangle of the first three nodes of each of the {halved} quads of this shell mesh, so only that half of each quad damages bonds; reproduced as Peridigm does (use triangles to cover whole quads)",
                file.path.display()
            ));
        }
        let degenerate = faces
            .iter()
            .filter(|f| {
                let n = match f {
                    Face::Triangle(_, n) | Face::Quad(_, n) => n,
                };
                !n.iter().all(|c| c.is_finite())
            })
            .count();
        if degenerate > 0 {
            notes.push(format!(
                "warning: {}: {degenerate} faces of this shell mesh have no area (their first three nodes are in a line) and cut no bond, as in Peridigm",
                file.path.display()
            ));
        }
        Ok(ShellMesh::new(file.path.clone(), faces))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exodus::read::ExodusBlock;

    /// The unit right triangle (0,0,0), (1,0,0), (0,1,0) in the plane z = 0.
    fn unit_triangle() -> Face {
        Face::triangle([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    }

    fn vertical(x: f64, y: f64) -> ([f64; 3], [f64; 3]) {
        ([x, y, -1.0], [x, y, 1.0])
    }

    #[test]
    fn segment_triangle_crossings_inside_outside_and_on_the_boundary() {
        let f = unit_triangle();
        let cut = |x: f64, y: f64| {
            let (p0, p1) = vertical(x, y);
            f.cuts(p0, p1)
        };
        assert!(cut(0.25, 0.25), "through the interior");
        assert!(!cut(0.75, 0.75), "beyond the hypotenuse");
        assert!(!cut(-0.1, 0.5), "beside the leg x = 0");
        // Edges and vertices count: α, β > −10⁻¹⁴ and α + β < 1 + 2·10⁻¹⁴.
        assert!(cut(0.5, 0.0), "through the edge y = 0");
        assert!(cut(0.5, 0.5), "through the hypotenuse");
        assert!(cut(0.0, 0.0) && cut(1.0, 0.0) && cut(0.0, 1.0), "vertices");
        // Just outside an edge, beyond the tolerance, is not cut; within it, it is.
        assert!(!cut(0.5, -1e-12));
        assert!(cut(0.5, -1e-15));
        assert!(!cut(0.5 + 1e-12, 0.5));
    }

    #[test]
    fn segment_triangle_end_points_direction_and_parallel_bonds() {
        let f = unit_triangle();
        // An end point on the face counts (0 ≤ t ≤ 1); short of it does not.
        assert!(f.cuts([0.2, 0.2, 0.0], [0.2, 0.2, 1.0]));
        assert!(f.cuts([0.2, 0.2, -1.0], [0.2, 0.2, 0.0]));
        assert!(!f.cuts([0.2, 0.2, 1e-9], [0.2, 0.2, 1.0]));
        // The normal's sign does not matter: both directions and a reversed winding agree.
        assert!(f.cuts([0.2, 0.2, 1.0], [0.2, 0.2, -1.0]));
        let reversed = Face::triangle([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]);
        assert!(reversed.cuts([0.2, 0.2, 1.0], [0.2, 0.2, -1.0]));
        // An oblique bond crossing inside.
        assert!(f.cuts([-0.5, 0.2, -1.0], [1.0, 0.2, 1.0]));
        // A bond lying in the face's plane, or parallel to it within 10⁻¹⁴, is never cut.
        assert!(!f.cuts([0.1, 0.1, 0.0], [0.3, 0.3, 0.0]));
        assert!(!f.cuts([0.1, 0.1, 0.0], [0.3, 0.3, 5e-15]));
        assert!(f.cuts([0.1, 0.1, 0.0], [0.3, 0.3, 2e-14]));
        // A degenerate (zero-area) face cuts nothing.
        let flat = Face::triangle([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]);
        assert!(!flat.cuts([0.5, 0.0, -1.0], [0.5, 0.0, 1.0]));
    }

    #[test]
    fn segment_quad_is_split_along_the_diagonal_v1_v3() {
        // The unit square in z = 0, nodes counter-clockwise from the origin.
        let q = Face::quad(
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        );
        let cut = |x: f64, y: f64| {
            let (p0, p1) = vertical(x, y);
            q.cuts(p0, p1)
        };
        assert!(cut(0.75, 0.25), "in triangle v1 v2 v3");
        assert!(cut(0.25, 0.75), "in triangle v1 v3 v4");
        assert!(cut(0.5, 0.5), "on the diagonal");
        assert!(cut(1.0, 0.5) && cut(0.5, 1.0), "on the edges");
        assert!(cut(1.0, 1.0) && cut(0.0, 1.0), "at the vertices");
        assert!(!cut(1.1, 0.5) && !cut(0.5, -0.1), "outside");
        // A non-convex (dart) quad: v₄ pulled in towards v₁. Triangle (v₁, v₃, v₄) is then
        // the notch outside the quad, inside triangle (v₁, v₂, v₃): the union Peridigm tests
        // covers the notch too.
        let dart = Face::quad(
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.6, 0.4, 0.0],
        );
        assert!(dart.cuts([0.9, 0.1, -1.0], [0.9, 0.1, 1.0]));
        assert!(
            dart.cuts([0.5, 0.45, -1.0], [0.5, 0.45, 1.0]),
            "in the notch"
        );
        assert!(!dart.cuts([0.1, 0.9, -1.0], [0.1, 0.9, 1.0]));
        // A warped quad: the crossing point is found in the plane of v₁, v₂, v₃ (z = 0), and
        // the test of triangle (v₁, v₃, v₄) projects it onto that triangle's own plane.
        let warped = Face::quad(
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 1.0],
        );
        assert!(warped.cuts([0.1, 0.6, -0.5], [0.1, 0.6, 0.5]));
        assert!(
            !warped.cuts([0.1, 0.6, 0.5], [0.1, 0.6, 1.5]),
            "does not reach z = 0"
        );
    }

    /// An Exodus file in memory with one block of the given type and connectivity.
    fn file(ty: &str, npe: usize, coords: Vec<[f64; 3]>, conn: Vec<usize>) -> ExodusFile {
        let mut f = ExodusFile::default();
        f.path = PathBuf::from("shells.g");
        f.coords = coords;
        f.blocks = vec![ExodusBlock {
            id: 1,
            elem_type: ty.into(),
            num_elems: conn.len() / npe,
            nodes_per_elem: npe,
            connectivity: conn,
            ..ExodusBlock::default()
        }];
        f
    }

    fn square() -> Vec<[f64; 3]> {
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ]
    }

    #[test]
    fn element_types_and_node_counts() {
        let mut notes = Vec::new();
        for ty in ["TRI3", "tri", "TRIANGLE", "QUAD4", "quad"] {
            let npe = if ty.to_ascii_uppercase().starts_with("Q") {
                4
            } else {
                3
            };
            let conn: Vec<usize> = (0..npe).collect();
            let m = ShellMesh::from_file(&file(ty, npe, square(), conn), false, &mut notes)
                .unwrap_or_else(|e| panic!("{ty}: {e}"));
            assert_eq!(m.faces().len(), 1);
        }
        assert!(notes.is_empty(), "{notes:?}");
        let m = ShellMesh::from_file(
            &file("SHELL4", 4, square(), vec![0, 1, 2, 3]),
            false,
            &mut notes,
        )
        .unwrap();
        assert!(matches!(m.faces()[0], Face::Quad(..)));
        assert_eq!(notes.len(), 1, "a SHELL block is noted as beyond Peridigm");
        let e = ShellMesh::from_file(
            &file("HEX8", 4, square(), vec![0, 1, 2, 3]),
            false,
            &mut notes,
        )
        .unwrap_err();
        assert!(
            e.contains("HEX8") && e.contains("invalid element type"),
            "{e}"
        );
        let mut six = square();
        six.extend([[0.5, 0.0, 0.0], [0.5, 0.5, 0.0]]);
        let e = ShellMesh::from_file(&file("TRI", 6, six, (0..6).collect()), false, &mut notes)
            .unwrap_err();
        assert!(e.contains("6 nodes"), "{e}");
    }

    #[test]
    fn initial_damage_uses_the_first_three_nodes_of_a_quad() {
        let mut notes = Vec::new();
        let f = file("QUAD4", 4, square(), vec![0, 1, 2, 3]);
        let whole = ShellMesh::from_file(&f, false, &mut notes).unwrap();
        let half = ShellMesh::from_file(&f, true, &mut notes).unwrap();
        assert_eq!(notes.len(), 1, "{notes:?}");
        let (p0, p1) = ([0.25, 0.75, -1.0], [0.25, 0.75, 1.0]);
        assert!(whole.cuts(p0, p1));
        assert!(!half.cuts(p0, p1), "triangle v1 v3 v4 is dropped");
        assert!(half.cuts([0.75, 0.25, -1.0], [0.75, 0.25, 1.0]));
    }

    /// The grid finds exactly what testing every face finds, on a mesh of many small faces
    /// and bonds of every length and direction, including ones through shared edges.
    #[test]
    fn binned_search_cuts_exactly_what_every_face_cuts() {
        // A 12 × 9 patch of quads split into triangles in the plane x + 0.3 y + 0.1 z = 1,
        // tilted so no bond is axis-parallel to it.
        let (nx, ny) = (12usize, 9usize);
        let node = |i: usize, j: usize| {
            let (y, z) = (i as f64 * 0.25, j as f64 * 0.3);
            [1.0 - 0.3 * y - 0.1 * z, y, z]
        };
        let mut faces = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                faces.push(Face::triangle(
                    node(i, j),
                    node(i + 1, j),
                    node(i + 1, j + 1),
                ));
                faces.push(Face::triangle(
                    node(i, j),
                    node(i + 1, j + 1),
                    node(i, j + 1),
                ));
            }
        }
        let mesh = ShellMesh::new(PathBuf::from("patch"), faces.clone());
        let mut state = 12345u64;
        let mut rand = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut cuts = 0;
        for k in 0..20000 {
            let p0 = [rand() * 2.0 - 0.5, rand() * 3.5 - 0.25, rand() * 3.2 - 0.2];
            let len = if k % 2 == 0 { 0.3 } else { 3.0 };
            let p1 = [
                p0[0] + (rand() - 0.5) * len,
                p0[1] + (rand() - 0.5) * len,
                p0[2] + (rand() - 0.5) * len,
            ];
            // Every tenth bond ends on a mesh node, so shared edges and vertices are hit.
            let p1 = if k % 10 == 0 {
                node(k % (nx + 1), (k / 7) % (ny + 1))
            } else {
                p1
            };
            let brute = faces.iter().any(|f| f.cuts(p0, p1));
            assert_eq!(mesh.cuts(p0, p1), brute, "bond {p0:?} -> {p1:?}");
            cuts += brute as usize;
        }
        assert!(cuts > 2000 && cuts < 18000, "{cuts} of 20000 bonds cut");
    }
}
