//! `Type: Exodus`: one point per mesh element, at its centroid with its volume (Peridigm
//! `src/io/discretization/Peridigm_ExodusDiscretization.cpp`, `Peridigm_GeometryUtils.cpp`;
//! spec §1.3, checked there against the golds of all 14 Exodus-mesh cases).
//!
//! * HEX8 (and the corner nodes of HEX20/HEX27): the hex is split into 24 tets, four per face,
//!   each (n_a, n_b, face centroid, centre), in the order of [`HEX_TETS`]; volume = Σ V_t,
//!   centroid = Σ V_t x̄_t / V. Exact for planar faces, a faceted approximation otherwise, and
//!   independent of the hex's orientation (Users Guide §2.3.3.6).
//! * TET4 (and the corner nodes of TET10): mean of the four nodes, V = ⅙ a·(b×c).
//! * SPHERE: the node's position, volume = the element's second attribute.
//!
//! A negative (tet or sub-tet) volume is an error, as in Peridigm: the element is inverted or
//! its nodes are in the wrong order. Point id = element number map − 1; points keep the mesh's
//! element order. A point belongs to a mesh node set when its element holds at least one of the
//! set's nodes; sets without a name are called `nodelist_<id>`.
use std::path::Path;

use super::{Discretized, MeshBlock, Points};
use crate::deck::{DeckError, ParamList};
use crate::exodus::{ExodusFile, read_exodus};
use crate::world::NodeSet;

/// The face node groups of a hex (Exodus node order), whose centroids split it (spec §1.3).
const HEX_FACES: [[usize; 4]; 6] = [
    [0, 1, 4, 5],
    [1, 2, 5, 6],
    [2, 3, 6, 7],
    [0, 3, 4, 7],
    [0, 1, 2, 3],
    [4, 5, 6, 7],
];

/// The 24 tets (node a, node b, face) of `hexCentroidAndVolume`; the fourth vertex is the centre.
pub const HEX_TETS: [(usize, usize, usize); 24] = [
    (1, 0, 0),
    (5, 1, 0),
    (4, 5, 0),
    (0, 4, 0),
    (2, 1, 1),
    (6, 2, 1),
    (5, 6, 1),
    (1, 5, 1),
    (3, 2, 2),
    (7, 3, 2),
    (6, 7, 2),
    (2, 6, 2),
    (0, 3, 3),
    (3, 7, 3),
    (7, 4, 3),
    (4, 0, 3),
    (0, 1, 4),
    (1, 2, 4),
    (2, 3, 4),
    (3, 0, 4),
    (5, 4, 5),
    (4, 7, 5),
    (7, 6, 5),
    (6, 5, 5),
];

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Signed tet volume ⅙ a·(b×c) with a, b, c the edges from `p0` (`tetVolume`).
pub fn tet_volume(p0: [f64; 3], p1: [f64; 3], p2: [f64; 3], p3: [f64; 3]) -> f64 {
    let (a, b, c) = (sub(p1, p0), sub(p2, p0), sub(p3, p0));
    let cross = [
        b[1] * c[2] - b[2] * c[1],
        b[2] * c[0] - b[0] * c[2],
        b[0] * c[1] - b[1] * c[0],
    ];
    (a[0] * cross[0] + a[1] * cross[1] + a[2] * cross[2]) / 6.0
}

/// Centroid and volume of a tet; `Err` with the signed volume when it is negative.
pub fn tet_centroid_and_volume(n: [[f64; 3]; 4]) -> Result<([f64; 3], f64), f64> {
    let v = tet_volume(n[0], n[1], n[2], n[3]);
    if v < 0.0 {
        return Err(v);
    }
    let mut c = [0.0; 3];
    for k in 0..3 {
        c[k] = (n[0][k] + n[1][k] + n[2][k] + n[3][k]) / 4.0;
    }
    Ok((c, v))
}

/// Centroid and volume of a hex by the 24-tet split; `Err` with the first negative sub-tet
/// volume (an inverted element or a wrong node order).
pub fn hex_centroid_and_volume(n: [[f64; 3]; 8]) -> Result<([f64; 3], f64), f64> {
    let face: Vec<[f64; 3]> = HEX_FACES
        .iter()
        .map(|f| {
            let mut c = [0.0; 3];
            for k in 0..3 {
                c[k] = 0.25 * (n[f[0]][k] + n[f[1]][k] + n[f[2]][k] + n[f[3]][k]);
            }
            c
        })
        .collect();
    let mut centre = [0.0; 3];
    for k in 0..3 {
        centre[k] = 0.5 * (face[4][k] + face[5][k]);
    }
    let mut volume = 0.0;
    let mut moment = [0.0; 3];
    for &(a, b, f) in &HEX_TETS {
        let v = tet_volume(n[a], n[b], face[f], centre);
        if v < 0.0 {
            return Err(v);
        }
        volume += v;
        for k in 0..3 {
            moment[k] += v * 0.25 * (n[a][k] + n[b][k] + face[f][k] + centre[k]);
        }
    }
    Ok((
        [moment[0] / volume, moment[1] / volume, moment[2] / volume],
        volume,
    ))
}

/// Signed volume of a hex by the same 24-tet split, without the inversion check (the sub-hexes of
/// the partial-volume recursion, [`crate::world::partial_volume`]).
pub fn hex_volume(n: [[f64; 3]; 8]) -> f64 {
    let face: [[f64; 3]; 6] = HEX_FACES.map(|f| {
        std::array::from_fn(|k| 0.25 * (n[f[0]][k] + n[f[1]][k] + n[f[2]][k] + n[f[3]][k]))
    });
    let centre: [f64; 3] = std::array::from_fn(|k| 0.5 * (face[4][k] + face[5][k]));
    HEX_TETS
        .iter()
        .map(|&(a, b, f)| tet_volume(n[a], n[b], face[f], centre))
        .fold(0.0, |v, t| v + t)
}

/// The corner nodes of every element, in point order, for the element-horizon intersections.
///
/// # Errors
/// A message naming the block when it is not a hex block: Peridigm computes intersections for
/// hexahedra only.
pub fn hex_nodes(file: &ExodusFile) -> Result<Vec<[[f64; 3]; 8]>, String> {
    let mut out = Vec::new();
    for block in &file.blocks {
        if block.num_elems == 0 {
            continue;
        }
        if shape_of(&block.elem_type) != Some(Shape::Hex) || block.nodes_per_elem < 8 {
            return Err(format!(
                "{}: block id {} has {} elements; element-horizon intersections are computed for hexahedra only (as in Peridigm)",
                file.path.display(),
                block.id,
                block.elem_type
            ));
        }
        let npe = block.nodes_per_elem;
        for e in 0..block.num_elems {
            let conn = &block.connectivity[e * npe..(e + 1) * npe];
            out.push(std::array::from_fn(|k| file.coords[conn[k]]));
        }
    }
    Ok(out)
}

/// How one element type becomes a point.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    Sphere,
    Tet,
    Hex,
}

fn shape_of(elem_type: &str) -> Option<Shape> {
    match elem_type.trim().to_ascii_uppercase().as_str() {
        "SPHERE" => Some(Shape::Sphere),
        "TET" | "TETRA" | "TET4" | "TETRA4" | "TET10" | "TETRA10" => Some(Shape::Tet),
        "HEX" | "HEX8" | "HEX20" | "HEX27" => Some(Shape::Hex),
        _ => None,
    }
}

pub(super) fn discretize(list: &ParamList, base: &Path) -> Result<Discretized, DeckError> {
    let name = list.req_str("Input Mesh File")?;
    let path = base.join(name);
    let span = list.span_of("Input Mesh File");
    let invalid = |m: String| DeckError::invalid(span, "Input Mesh File", m);
    let file =
        read_exodus(&path).map_err(|e| invalid(format!("cannot read the Exodus mesh: {e}")))?;
    let mut disc = from_file(&file).map_err(invalid)?;
    if let Some(settings) = super::intersection_settings(list)? {
        let nodes = hex_nodes(&file).map_err(|m| {
            DeckError::invalid(
                list.span_of("Compute Element-Horizon Intersections"),
                "Compute Element-Horizon Intersections",
                m,
            )
        })?;
        disc.element_hexes = Some(super::ElementHexes { settings, nodes });
    }
    // Peridigm `ExodusDiscretization` constructor: the mesh is kept when `Construct
    // Interfaces` is true, and the interfaces are built after the neighbourhoods.
    if list.bool("Construct Interfaces")?.unwrap_or(false) {
        disc.interface_mesh = Some(super::interfaces::InterfaceMesh::of(&file));
    }
    Ok(disc)
}

/// Points, blocks and node sets of an Exodus file.
///
/// # Errors
/// A message naming the block (and element) for an unsupported element type, a SPHERE block
/// without a volume attribute, an inverted element, or duplicate block names.
pub fn from_file(file: &ExodusFile) -> Result<Discretized, String> {
    let mut points = Points::default();
    let mut blocks = Vec::new();
    // The element's nodes, kept for the node-set rule.
    let mut element_nodes: Vec<&[usize]> = Vec::new();
    let mut element = 0usize;
    for (b, block) in file.blocks.iter().enumerate() {
        let name = if block.name.trim().is_empty() {
            format!("block_{}", block.id)
        } else {
            block.name.trim().to_string()
        };
        if blocks.iter().any(|m: &MeshBlock| m.name == name) {
            return Err(format!(
                "{}: two element blocks are named '{name}'",
                file.path.display()
            ));
        }
        let id = super::super::blocks::block_id_of(&name).unwrap_or(block.id);
        let at = |e: usize| {
            format!(
                "{}: block '{name}' (id {}), element {}",
                file.path.display(),
                block.id,
                file.elem_num_map.get(e).copied().unwrap_or(e as i64 + 1)
            )
        };
        if block.num_elems == 0 {
            blocks.push(MeshBlock { name, id });
            continue;
        }
        let shape = shape_of(&block.elem_type).ok_or_else(|| {
            format!(
                "{}: block '{name}' (id {}) has elements of type {}; Peridigm meshes take HEX8, HEX20, HEX27, TET4, TET10 or SPHERE elements",
                file.path.display(),
                block.id,
                block.elem_type
            )
        })?;
        let npe = block.nodes_per_elem;
        let needed = match shape {
            Shape::Sphere => 1,
            Shape::Tet => 4,
            Shape::Hex => 8,
        };
        if npe < needed {
            return Err(format!(
                "{}: block '{name}' has {} elements with {npe} nodes each; at least {needed} are needed",
                file.path.display(),
                block.elem_type
            ));
        }
        if shape == Shape::Sphere && block.num_attr < 2 {
            return Err(format!(
                "{}: SPHERE block '{name}' has {} attribute(s); the volume is its second attribute",
                file.path.display(),
                block.num_attr
            ));
        }
        for e in 0..block.num_elems {
            let conn = &block.connectivity[e * npe..(e + 1) * npe];
            let node = |k: usize| file.coords[conn[k]];
            let (centroid, volume) = match shape {
                Shape::Sphere => (node(0), block.attributes[e * block.num_attr + 1]),
                Shape::Tet => tet_centroid_and_volume([node(0), node(1), node(2), node(3)])
                    .map_err(|v| format!("{}: negative volume {v:e}: the tet is inverted or its nodes are out of order", at(element)))?,
                Shape::Hex => hex_centroid_and_volume(std::array::from_fn(node))
                    .map_err(|v| format!("{}: a sub-tet has negative volume {v:e}: the hex is inverted or its nodes are out of order", at(element)))?,
            };
            if !(volume.is_finite() && volume > 0.0) {
                return Err(format!(
                    "{}: the element volume is {volume:e}; it must be positive",
                    at(element)
                ));
            }
            let gid = file
                .elem_num_map
                .get(element)
                .copied()
                .unwrap_or(element as i64 + 1)
                - 1;
            if gid < 0 {
                return Err(format!("{}: element numbers start at 1", at(element)));
            }
            points.reference.push(centroid);
            points.volume.push(volume);
            points.block.push(b as u32);
            points.global_id.push(gid as u64);
            element_nodes.push(conn);
            element += 1;
        }
        blocks.push(MeshBlock { name, id });
    }
    let mut ids = points.global_id.clone();
    ids.sort_unstable();
    if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!(
            "{}: element number {} appears twice in the element map",
            file.path.display(),
            w[0] + 1
        ));
    }
    let node_sets = file
        .node_sets
        .iter()
        .map(|set| {
            let mut member = vec![false; file.coords.len()];
            for &n in &set.nodes {
                if let Some(m) = member.get_mut(n) {
                    *m = true;
                }
            }
            let name = if set.name.trim().is_empty() {
                format!("nodelist_{}", set.id)
            } else {
                set.name.trim().to_string()
            };
            NodeSet {
                name,
                points: (0..element_nodes.len())
                    .filter(|&e| element_nodes[e].iter().any(|&n| member[n]))
                    .map(|e| e as u32)
                    .collect(),
            }
        })
        .collect();
    Ok(Discretized {
        warnings: Vec::new(),
        points,
        neighbors: None,
        blocks,
        node_sets,
        element_hexes: None,
        interface_mesh: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const UNIT_CUBE: [[f64; 3]; 8] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 1.0],
    ];

    fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
        (0..3).all(|k| (a[k] - b[k]).abs() <= tol)
    }

    #[test]
    fn unit_cube_hex_has_unit_volume_and_centre_centroid() {
        let (c, v) = hex_centroid_and_volume(UNIT_CUBE).unwrap();
        assert!((v - 1.0).abs() < 1e-15, "{v}");
        assert!(close(c, [0.5, 0.5, 0.5], 1e-15));
    }

    #[test]
    fn sheared_and_scaled_hex_matches_the_parallelepiped() {
        // x' = 2x + 0.5y + 0.3z, y' = 3y, z' = 0.5z + 0.2x: a parallelepiped of volume det = 3.0
        // − 0.3·0.6 ... computed: det [[2,0.5,0.3],[0,3,0],[0.2,0,0.5]] = 2·1.5 − 0.5·0 + 0.3·(−0.6) = 2.82.
        let map = |p: [f64; 3]| {
            [
                2.0 * p[0] + 0.5 * p[1] + 0.3 * p[2],
                3.0 * p[1],
                0.2 * p[0] + 0.5 * p[2],
            ]
        };
        let nodes = UNIT_CUBE.map(map);
        let (c, v) = hex_centroid_and_volume(nodes).unwrap();
        assert!((v - 2.82).abs() < 1e-14, "{v}");
        assert!(close(c, map([0.5, 0.5, 0.5]), 1e-14));
    }

    #[test]
    fn non_planar_hex_gets_the_faceted_volume() {
        // Lift node 6 (the corner (1,1,1)) to z = 1.5: three faces are no longer planar. The
        // 24-tet split replaces each face by four triangles through its centroid, so its volume
        // is that of the closed triangulated surface, which the divergence theorem gives
        // independently: V = Σ_triangles ⅙ p_a·(p_b × c_f), faces in outward cyclic order.
        let mut n = UNIT_CUBE;
        n[6][2] = 1.5;
        let faces = [
            [0, 3, 2, 1],
            [4, 5, 6, 7],
            [0, 1, 5, 4],
            [1, 2, 6, 5],
            [2, 3, 7, 6],
            [3, 0, 4, 7],
        ];
        let mut expected = 0.0;
        for f in faces {
            let mut c = [0.0; 3];
            for k in 0..3 {
                c[k] = f.iter().map(|&v| n[v][k]).sum::<f64>() / 4.0;
            }
            for k in 0..4 {
                expected += tet_volume([0.0; 3], n[f[k]], n[f[(k + 1) % 4]], c);
            }
        }
        let (_, v) = hex_centroid_and_volume(n).unwrap();
        assert!((v - expected).abs() < 1e-14, "{v} vs {expected}");
        // The lifted corner adds volume; the faceted answer here is 9/8 (each of the three
        // warped faces contributes its triangles' share of the 0.5 lift).
        assert!((v - 1.125).abs() < 1e-14, "{v}");
    }

    #[test]
    fn tet_centroid_and_volume_are_exact() {
        let n = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 3.0, 0.0],
            [0.0, 0.0, 4.0],
        ];
        let (c, v) = tet_centroid_and_volume(n).unwrap();
        assert!((v - 4.0).abs() < 1e-15); // 2·3·4/6
        assert!(close(c, [0.5, 0.75, 1.0], 1e-15));
        // Swapping two nodes inverts it: an error, as in Peridigm.
        assert!(tet_centroid_and_volume([n[0], n[2], n[1], n[3]]).is_err());
    }

    #[test]
    fn inverted_hex_is_an_error() {
        let mut nodes = UNIT_CUBE;
        nodes.swap(1, 3);
        assert!(hex_centroid_and_volume(nodes).is_err());
    }

    use crate::exodus::{ExodusBlock, ExodusNodeSet};

    /// Two unit hexes side by side along x (nodes 0..12), as an in-memory Exodus file.
    fn two_hexes(elem_type: &str, extra_nodes: usize) -> ExodusFile {
        let mut coords = Vec::new();
        for z in [0.0, 1.0] {
            for y in [0.0, 1.0] {
                for x in [0.0, 1.0, 2.0] {
                    coords.push([x, y, z]);
                }
            }
        }
        // Node index = x + 3y + 6z; Exodus order of a hex: bottom face counter-clockwise, then top.
        let hex = |x0: usize| {
            let n = |x: usize, y: usize, z: usize| x0 + x + 3 * y + 6 * z;
            vec![
                n(0, 0, 0),
                n(1, 0, 0),
                n(1, 1, 0),
                n(0, 1, 0),
                n(0, 0, 1),
                n(1, 0, 1),
                n(1, 1, 1),
                n(0, 1, 1),
            ]
        };
        let mut connectivity = Vec::new();
        for x0 in [0, 1] {
            connectivity.extend(hex(x0));
            // Mid-side nodes of a HEX20 are ignored; point them anywhere (the origin).
            connectivity.extend(std::iter::repeat_n(0, extra_nodes));
        }
        let mut file = ExodusFile::default();
        file.coords = coords;
        file.elem_num_map = vec![7, 3];
        file.blocks = vec![ExodusBlock {
            id: 5,
            name: String::new(),
            elem_type: elem_type.into(),
            num_elems: 2,
            nodes_per_elem: 8 + extra_nodes,
            connectivity,
            ..Default::default()
        }];
        // Node 1 = (1, 0, 0) is shared by both hexes; node 2 = (2, 0, 0) only by the second.
        file.node_sets = vec![
            ExodusNodeSet {
                id: 4,
                name: String::new(),
                nodes: vec![1],
            },
            ExodusNodeSet {
                id: 9,
                name: "far_end".into(),
                nodes: vec![2, 8],
            },
        ];
        file
    }

    #[test]
    fn hex20_mesh_uses_its_corner_nodes_and_element_ids() {
        let d = from_file(&two_hexes("HEX20", 12)).unwrap();
        assert_eq!(d.points.reference.len(), 2);
        assert!(close(d.points.reference[0], [0.5, 0.5, 0.5], 1e-15));
        assert!(close(d.points.reference[1], [1.5, 0.5, 0.5], 1e-15));
        assert!(d.points.volume.iter().all(|v| (v - 1.0).abs() < 1e-15));
        // Point id = element number − 1 (spec §1.3); an unnamed block is block_<id>.
        assert_eq!(d.points.global_id, vec![6, 2]);
        assert_eq!(
            d.blocks,
            vec![MeshBlock {
                name: "block_5".into(),
                id: 5
            }]
        );
    }

    #[test]
    fn mesh_node_sets_take_every_element_touching_a_node() {
        let d = from_file(&two_hexes("HEX8", 0)).unwrap();
        assert_eq!(d.node_sets[0].name, "nodelist_4");
        assert_eq!(
            d.node_sets[0].points,
            vec![0, 1],
            "a shared node puts both elements in"
        );
        assert_eq!(d.node_sets[1].name, "far_end");
        assert_eq!(d.node_sets[1].points, vec![1]);
    }

    #[test]
    fn unsupported_element_type_names_the_block_and_type() {
        let e = from_file(&two_hexes("WEDGE6", 0)).unwrap_err();
        assert!(e.contains("block 'block_5'") && e.contains("WEDGE6"), "{e}");
    }

    #[test]
    fn sphere_elements_take_their_second_attribute_as_volume() {
        let mut file = ExodusFile::default();
        file.coords = vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        file.elem_num_map = vec![1, 2];
        file.blocks = vec![ExodusBlock {
            id: 1,
            name: "balls".into(),
            elem_type: "SPHERE".into(),
            num_elems: 2,
            nodes_per_elem: 1,
            connectivity: vec![0, 1],
            num_attr: 2,
            attributes: vec![0.1, 0.25, 0.1, 0.5],
            ..Default::default()
        }];
        let d = from_file(&file).unwrap();
        assert_eq!(d.points.reference, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        assert_eq!(d.points.volume, vec![0.25, 0.5]);
        // A name without a trailing number keeps the mesh's block id.
        assert_eq!(
            d.blocks,
            vec![MeshBlock {
                name: "balls".into(),
                id: 1
            }]
        );
    }
}
