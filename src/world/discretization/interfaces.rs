//! `Construct Interfaces` (Exodus discretization): the faces shared by bonded elements, written
//! to their own Exodus file with the aperture (change of centroid distance) of each face.
//!
//! Peridigm `src/io/discretization/Peridigm_ExodusDiscretization.cpp`
//! (`constructInterfaceData`, `ghostExodusMeshData`) and `src/core/Peridigm_InterfaceData.cpp`
//! (`Initialize`, `InitializeExodusOutput`, `WriteExodusOutput`):
//!
//! * every element is visited in mesh order, and each of its neighbours (its bond list, after
//!   the bond filters) in list order; a pair is an interface when the two elements share more
//!   than two nodes and the neighbour's global id is the larger. Blocks play no part: every
//!   internal face between bonded elements is an interface.
//! * a hex (8 nodes) tries its six faces in Peridigm's order `{4,5,6,7}, {7,6,2,3}, {0,4,7,3},
//!   {0,1,2,3}, {0,4,5,1}, {1,5,6,2}` (local node numbers), counting for each face node the
//!   neighbour's nodes equal to it; the first face with more than two matches is the interface,
//!   with the hex's face nodes in that order (so quads never fold). Any other element takes the
//!   matching nodes in its own node order.
//! * the neighbour's nodes are read as Peridigm reads them: as many entries of the flattened
//!   connectivity, from the neighbour's first, as the *visiting* element has nodes. A hex next
//!   to a tet therefore also sees the nodes of the element after the tet, and a tet next to a
//!   hex sees the hex's first four nodes only. Past the end of the connectivity Peridigm reads
//!   memory it does not own; here nothing matches there.
//! * an interface of 4 nodes is a QUAD4 of block 1, of 3 nodes a TRI3 of block 2; any other count
//!   (10-node tets, 20-node hexes, duplicated elements) stops Peridigm (`numQuads + numTris
//!   should sum up to numShells`), and is an error here.
//! * the file holds every node some element uses, sorted by global id, as floats (Peridigm
//!   writes with word size 4); elements are numbered 1..n in file order.
//! * each frame of the point output writes one frame here, at the same time: the apertures
//!   *before* this frame's update (the first frame 0), then updates them to
//!   |y_R − y_L| − |X_R − X_L| of the two elements' points.
use crate::exodus::{ElementShape, ExodusFile, OutputBlock, OutputMesh, OutputVariables};

/// Faces of a hex in Exodus local node numbers (`constructInterfaceData`).
const HEX_FACES: [[usize; 4]; 6] = [
    [4, 5, 6, 7],
    [7, 6, 2, 3],
    [0, 4, 7, 3],
    [0, 1, 2, 3],
    [0, 4, 5, 1],
    [1, 5, 6, 2],
];

/// The mesh's element connectivity, kept for the interfaces (Peridigm's
/// `exodusMeshElementConnectivity` and `exodusMeshNodePositions`).
#[derive(Debug, Clone, Default)]
pub struct InterfaceMesh {
    /// Node global ids (0-based, from `node_num_map`) of every element, flattened in element
    /// (point) order.
    pub conn: Vec<i64>,
    /// Start of each element's nodes in `conn`, plus the end.
    pub offsets: Vec<usize>,
    /// Node positions by global id (`None` for a global id no element uses).
    pub positions: std::collections::BTreeMap<i64, [f64; 3]>,
}

impl InterfaceMesh {
    /// The elements of `file` in point order (the order of `exodus::from_file`: blocks in file
    /// order, empty blocks contribute nothing).
    pub fn of(file: &ExodusFile) -> Self {
        let gid = |n: usize| file.node_num_map.get(n).copied().unwrap_or(n as i64 + 1) - 1;
        let mut mesh = InterfaceMesh {
            offsets: vec![0],
            ..Self::default()
        };
        for block in &file.blocks {
            let npe = block.nodes_per_elem;
            for e in 0..block.num_elems {
                for &n in &block.connectivity[e * npe..(e + 1) * npe] {
                    let g = gid(n);
                    mesh.conn.push(g);
                    mesh.positions.entry(g).or_insert(file.coords[n]);
                }
                mesh.offsets.push(mesh.conn.len());
            }
        }
        mesh
    }

    fn nodes_of(&self, e: usize) -> &[i64] {
        &self.conn[self.offsets[e]..self.offsets[e + 1]]
    }
}

/// The interfaces and what their output needs.
#[derive(Debug, Clone, Default)]
pub struct Interfaces {
    /// Point (element) index of the lower-id element of each interface, in creation order.
    pub left: Vec<u32>,
    /// Point index of the higher-id element.
    pub right: Vec<u32>,
    /// Node global ids of each interface (3 or 4).
    pub nodes: Vec<Vec<i64>>,
    /// The mesh behind them.
    pub mesh: InterfaceMesh,
}

/// Builds the interfaces of `mesh` from the bond lists `lists` (point indices, after the bond
/// filters) and the points' global ids.
///
/// # Errors
/// An interface of other than 3 or 4 nodes (Peridigm stops there too), with the two elements.
pub fn construct(
    mesh: InterfaceMesh,
    lists: &[Vec<u32>],
    global_id: &[u64],
) -> Result<Interfaces, String> {
    let mut out = Interfaces::default();
    for (i, list) in lists.iter().enumerate() {
        let own = mesh.nodes_of(i);
        let npe = own.len();
        let self_gid = global_id[i];
        for &j in list {
            let j = j as usize;
            let start = mesh.offsets[j];
            // As many entries as this element has nodes, from the neighbour's first one.
            let neigh: Vec<i64> = (0..npe)
                .map(|k| mesh.conn.get(start + k).copied().unwrap_or(-1))
                .collect();
            let higher = global_id[j] > self_gid;
            let found: Option<Vec<i64>> = if npe == 8 {
                let mut hit = None;
                for face in HEX_FACES {
                    let count: usize = face
                        .iter()
                        .map(|&f| neigh.iter().filter(|&&n| n == own[f]).count())
                        .sum();
                    if count > 2 && higher {
                        let nodes: Vec<i64> = face.iter().map(|&f| own[f]).collect();
                        hit = Some((count, nodes));
                        break;
                    }
                }
                match hit {
                    Some((count, nodes)) if count <= 4 => Some(nodes[..count].to_vec()),
                    Some((count, _)) => return Err(bad_count(count, self_gid, global_id[j])),
                    None => None,
                }
            } else {
                let mut nodes = Vec::new();
                for &a in own {
                    for &b in &neigh {
                        if a == b {
                            nodes.push(a);
                        }
                    }
                }
                (nodes.len() > 2 && higher).then_some(nodes)
            };
            if let Some(nodes) = found {
                if nodes.len() > 4 {
                    return Err(bad_count(nodes.len(), self_gid, global_id[j]));
                }
                out.left.push(i as u32);
                out.right.push(j as u32);
                out.nodes.push(nodes);
            }
        }
    }
    out.mesh = mesh;
    Ok(out)
}

fn bad_count(count: usize, a: u64, b: u64) -> String {
    format!(
        "elements {} and {} share a face of {count} nodes; interfaces are triangles or \
         quadrilaterals of 4-node tets and 8-node hexes (Peridigm stops here too: \"numQuads + \
         numTris should sum up to numShells\")",
        a + 1,
        b + 1
    )
}

impl Interfaces {
    /// The interfaces file's mesh and variable (`InitializeExodusOutput`): the nodes used by
    /// the elements, sorted by global id, at float precision; the quads as block 1, the
    /// triangles as block 2 (each in creation order); elements numbered 1..n.
    pub fn output_mesh(&self) -> (OutputMesh, OutputVariables) {
        let gids: Vec<i64> = self.mesh.positions.keys().copied().collect();
        let local = |g: i64| gids.binary_search(&g).unwrap_or(0);
        let coords = self
            .mesh
            .positions
            .values()
            .map(|p| p.map(|c| c as f32 as f64))
            .collect();
        let mut blocks = Vec::new();
        let mut next_id = 1i64;
        for (id, size, ty) in [(1, 4, "QUAD4"), (2, 3, "TRI3")] {
            let faces: Vec<&Vec<i64>> = self.nodes.iter().filter(|n| n.len() == size).collect();
            let ids: Vec<i64> = (next_id..next_id + faces.len() as i64).collect();
            next_id += faces.len() as i64;
            blocks.push(OutputBlock {
                id,
                name: String::new(),
                elems: faces
                    .iter()
                    .flat_map(|f| f.iter().map(|&g| local(g)))
                    .collect(),
                shape: Some(ElementShape {
                    elem_type: if faces.is_empty() { "NULL" } else { ty }.into(),
                    nodes_per_elem: size,
                    ids,
                }),
            });
        }
        let mesh = OutputMesh {
            title: "Interfaces.e".into(),
            coords,
            node_num_map: gids.iter().map(|g| g + 1).collect(),
            blocks,
            node_sets: Vec::new(),
        };
        let vars = OutputVariables {
            element: vec!["interface_aperture".into()],
            truth_table: vec![vec![true], vec![true]],
            ..OutputVariables::default()
        };
        (mesh, vars)
    }

    /// Apertures in file order (quads, then triangles) from per-interface values.
    pub fn in_file_order(&self, values: &[f64]) -> Vec<f64> {
        let mut out = Vec::with_capacity(values.len());
        for size in [4, 3] {
            out.extend(
                self.nodes
                    .iter()
                    .zip(values)
                    .filter(|(n, _)| n.len() == size)
                    .map(|(_, &v)| v),
            );
        }
        out
    }

    /// |y_R − y_L| − |X_R − X_L| of every interface (`WriteExodusOutput`).
    pub fn apertures(&self, reference: &[[f64; 3]], current: &[[f64; 3]]) -> Vec<f64> {
        let dist = |p: &[[f64; 3]], a: u32, b: u32| {
            let (a, b) = (p[a as usize], p[b as usize]);
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        };
        self.left
            .iter()
            .zip(&self.right)
            .map(|(&l, &r)| dist(current, l, r) - dist(reference, l, r))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two unit hexes side by side along x, then a tet on the far face of the second.
    fn mesh() -> InterfaceMesh {
        // Nodes 0..11: x in {0,1,2}, y,z in {0,1}; node 12 the tet's apex.
        let n = |x: i64, y: i64, z: i64| x + 3 * y + 6 * z;
        let hex = |x: i64| {
            [
                n(x, 0, 0),
                n(x + 1, 0, 0),
                n(x + 1, 1, 0),
                n(x, 1, 0),
                n(x, 0, 1),
                n(x + 1, 0, 1),
                n(x + 1, 1, 1),
                n(x, 1, 1),
            ]
        };
        let mut conn: Vec<i64> = Vec::new();
        conn.extend(hex(0));
        conn.extend(hex(1));
        conn.extend([n(2, 0, 0), n(2, 1, 0), n(2, 0, 1), 12]);
        let mut positions = std::collections::BTreeMap::new();
        for z in 0..2 {
            for y in 0..2 {
                for x in 0..3 {
                    positions.insert(n(x, y, z), [x as f64, y as f64, z as f64]);
                }
            }
        }
        positions.insert(12, [3.0, 0.0, 0.0]);
        InterfaceMesh {
            conn,
            offsets: vec![0, 8, 16, 20],
            positions,
        }
    }

    #[test]
    fn shared_hex_face_is_a_quad_in_peridigm_face_order() {
        let lists = vec![vec![1, 2], vec![0, 2], vec![0, 1]];
        let i = construct(mesh(), &lists, &[0, 1, 2]).unwrap();
        // Hex 0 meets hex 1 on its face {1,5,6,2} (x = 1), the sixth of Peridigm's list.
        assert_eq!(i.left, [0, 1]);
        assert_eq!(i.nodes[0], [1, 7, 10, 4]);
        // Hex 1 meets the tet on its face x = 2: three of the face's nodes match, so the
        // interface is a triangle of the hex face's first three nodes.
        assert_eq!((i.left[1], i.right[1]), (1, 2));
        assert_eq!(i.nodes[1], [2, 8, 11]);
        // The tet (id 2) meets nothing of higher id; hex 0 shares no face with the tet.
        assert_eq!(i.nodes.len(), 2);
    }

    #[test]
    fn lower_id_neighbour_and_list_order_decide() {
        // Reversed ids: the pair is made by the element whose neighbour has the higher id.
        let lists = vec![vec![1], vec![0]];
        let i = construct(mesh(), &lists, &[5, 3, 9]).unwrap();
        assert_eq!((i.left.clone(), i.right.clone()), (vec![1], vec![0]));
        // Hex 1 (visiting) finds the shared face x = 1 as its face {0,4,7,3}.
        assert_eq!(i.nodes[0], [1, 7, 10, 4]);
        let (m, _) = i.output_mesh();
        assert_eq!(m.blocks[0].shape.as_ref().unwrap().ids, [1]);
        assert_eq!(m.blocks[1].shape.as_ref().unwrap().elem_type, "NULL");
        assert_eq!(m.node_num_map.len(), 13);
    }

    #[test]
    fn a_tet_sees_only_the_first_four_nodes_of_a_hex() {
        // The tet visiting hex 1 (higher id) reads its nodes {1,2,5,4}: only 2 and 5 are the
        // tet's, although the whole hex holds three of them (2, 5, 8).
        let lists = vec![vec![], vec![], vec![1]];
        let i = construct(mesh(), &lists, &[0, 9, 2]).unwrap();
        assert!(i.nodes.is_empty());
    }

    #[test]
    fn apertures_are_the_change_of_centroid_distance() {
        let lists = vec![vec![1], vec![]];
        let i = construct(mesh(), &lists, &[0, 1, 2]).unwrap();
        let x = [[0.5, 0.5, 0.5], [1.5, 0.5, 0.5]];
        let y = [[0.5, 0.5, 0.5], [1.5, 4.5, 0.5]];
        // |(1, 4, 0)| − 1.
        assert_eq!(i.apertures(&x, &y), [17f64.sqrt() - 1.0]);
        assert_eq!(i.in_file_order(&[0.25]), [0.25]);
    }

    #[test]
    fn a_face_of_more_than_four_nodes_is_refused() {
        // Two identical 10-node "tets" share all 10 nodes.
        let m = InterfaceMesh {
            conn: (0..10).chain(0..10).collect(),
            offsets: vec![0, 10, 20],
            positions: (0..10).map(|g| (g, [g as f64, 0.0, 0.0])).collect(),
        };
        let e = construct(m, &[vec![1], vec![0]], &[0, 1]).unwrap_err();
        assert!(e.contains("10 nodes"), "{e}");
    }
}
