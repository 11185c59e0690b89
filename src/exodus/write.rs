//! Appending writer of Exodus II files in the netCDF classic "64-bit offset" format (CDF-2), the
//! format of every Peridigm gold file (spec §10.2).
//!
//! The file is written directly against the netCDF classic format specification: a header
//! (dimensions, global attributes, variables with their offsets), the fixed-size variables, then
//! one record per frame holding every record variable in definition order. The number of records
//! (`numrecs`, bytes 4..8) is rewritten in place after each frame has been written and handed to
//! the operating system, so the header never counts a half-written frame, whenever the process
//! is killed; the file is synced to disk (`fsync`) at least every half second of writing and at
//! the end (`docs/exodus-io-notes.md`). The `netcdf3` crate's own writer cannot do this: it needs the
//! number of frames up front.
//!
//! Layout, mirroring the golds written by Exodus API 6.08 (e.g. `Body_Force_Explicit_gold.e`):
//! dimensions `len_string`, `len_line`, `four`, `len_name` (33), `time_step` (unlimited),
//! `num_dim`, `num_nodes`, `num_elem`, `num_el_blk`, `num_node_sets`, `num_qa_rec`,
//! `num_nod_ns{k}`, `num_el_in_blk{b}`/`num_nod_per_el{b}`, `num_glo_var`, `num_nod_var`,
//! `num_elem_var`; variables `time_whole`, `eb_status`, `eb_prop1`, `ns_status`, `ns_prop1`,
//! `coordx/y/z`, `eb_names`, `ns_names`, `coor_names`, `qa_records`, `node_ns{k}`, `connect{b}`
//! (`elem_type = "SPHERE"`, or a block's [`ElementShape`]), `node_num_map`, `elem_num_map`, `name_glo_var`, `vals_glo_var`,
//! `vals_nod_var{k}` (one variable per nodal variable), `name_nod_var`, `name_elem_var`,
//! `vals_elem_var{k}eb{b}` (only where the truth table holds), `elem_var_tab`.
//! A dimension of length zero cannot exist in the classic format (length 0 marks the unlimited
//! dimension), so, as the Exodus library does, an empty node set gets `ns_status` 0 and no node
//! list, an empty block gets `eb_status` 0 and no connectivity, and a category without variables
//! gets no dimension or variables at all.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::{ExodusError, MAX_NAME_LENGTH, MAX_TITLE_LENGTH};

/// The mesh part of an output file: points as SPHERE elements of one node each (spec §10.2).
#[derive(Debug, Clone, Default)]
pub struct OutputMesh {
    /// File title: `"Peridigm"`.
    pub title: String,
    /// Reference positions, one node per point, in output order.
    pub coords: Vec<[f64; 3]>,
    /// Global id + 1 of each node.
    pub node_num_map: Vec<i64>,
    /// Element blocks in output order.
    pub blocks: Vec<OutputBlock>,
    /// Node sets; the writer sorts them by name (byte order) and numbers them 1..n.
    pub node_sets: Vec<OutputNodeSet>,
}

/// One element block: the points of one Peridigm block, or (with a [`ElementShape`]) elements
/// of several nodes each, such as the faces of Peridigm's `Construct Interfaces` output.
#[derive(Debug, Clone, Default)]
pub struct OutputBlock {
    /// Block id (the `N` of `block_N`).
    pub id: i64,
    /// Block name (`eb_names`), at most 32 bytes.
    pub name: String,
    /// Connectivity, 0-based node indices. Points (`shape: None`): one node per element, and
    /// `elem_num_map` is `node_num_map[elem]` concatenated block by block.
    pub elems: Vec<usize>,
    /// `None`: SPHERE elements of one node each, Peridigm's points (spec §10.2).
    pub shape: Option<ElementShape>,
}

/// The elements of a block that are not points: `elems` holds `nodes_per_elem` node indices per
/// element. Element values of such a block are read from the element arrays at the element's
/// position in the file (elements of earlier blocks first), not at a node index.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ElementShape {
    /// Exodus element type (`QUAD4`, `TRI3`, `HEX8`, ...): the `elem_type` attribute.
    pub elem_type: String,
    /// Nodes per element (`num_nod_per_el`), at least 1.
    pub nodes_per_elem: usize,
    /// Element ids (`elem_num_map`), one per element.
    pub ids: Vec<i64>,
}

impl OutputBlock {
    /// Nodes per element: 1 for points.
    pub fn nodes_per_elem(&self) -> usize {
        self.shape.as_ref().map_or(1, |s| s.nodes_per_elem.max(1))
    }

    /// Number of elements.
    pub fn num_elems(&self) -> usize {
        self.elems.len() / self.nodes_per_elem()
    }

    fn elem_type(&self) -> &str {
        self.shape
            .as_ref()
            .map_or("SPHERE", |s| s.elem_type.as_str())
    }
}

/// One node set.
#[derive(Debug, Clone, Default)]
pub struct OutputNodeSet {
    /// Name (`ns_names`), at most 32 bytes.
    pub name: String,
    /// 0-based node indices. An empty set gets `ns_status` 0 and no node list.
    pub nodes: Vec<usize>,
}

/// The result variables of an output file, each name at most 32 bytes.
#[derive(Debug, Clone, Default)]
pub struct OutputVariables {
    pub global: Vec<String>,
    pub nodal: Vec<String>,
    pub element: Vec<String>,
    /// `[block][element variable]`: true where the block holds the variable. An empty table means
    /// every block holds every element variable.
    pub truth_table: Vec<Vec<bool>>,
}

// ---------------------------------------------------------------------------------------------
// netCDF classic (CDF-2) model

const NC_DIMENSION: u32 = 0x0A;
const NC_VARIABLE: u32 = 0x0B;
const NC_ATTRIBUTE: u32 = 0x0C;
const NC_CHAR: u32 = 2;
const NC_INT: u32 = 4;
const NC_FLOAT: u32 = 5;
const NC_DOUBLE: u32 = 6;

/// `len_string` and `len_name`: 32 characters plus the terminating NUL, as in the golds.
const LEN_NAME: usize = MAX_NAME_LENGTH + 1;
const LEN_LINE: usize = 81;
/// The Exodus API version the layout mirrors (the golds of 2015-2017, e.g. Body_Force).
const API_VERSION: f32 = 6.08;
/// Output buffer: the writer hands the OS blocks of this size.
const BUFFER_BYTES: usize = 4 << 20;
/// Longest time a written frame stays in the operating system's cache before the file is synced
/// to disk (see [`ExodusWriter::write_frame`]).
const SYNC_INTERVAL: std::time::Duration = std::time::Duration::from_millis(500);

enum AttrValue {
    Text(Vec<u8>),
    Int(Vec<i32>),
    Float(Vec<f32>),
}

struct Attr {
    name: &'static str,
    value: AttrValue,
}

/// Values of a fixed-size variable, produced when the data section is written.
enum Fixed<'a> {
    Ints(Vec<i32>),
    Chars(Vec<u8>),
    Coord(&'a [[f64; 3]], usize),
    /// 0-based node indices, written 1-based.
    OneBased(&'a [usize]),
    Ids(&'a [i64]),
    ElemIds(&'a [i64], &'a [OutputBlock]),
}

struct Var<'a> {
    name: String,
    dims: Vec<usize>,
    attrs: Vec<Attr>,
    nc_type: u32,
    /// `None` for a record variable.
    data: Option<Fixed<'a>>,
}

/// What one record variable holds, in record order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RecordItem {
    Time,
    Globals,
    Nodal(usize),
    /// (element variable, block index)
    Element(usize, usize),
}

struct Layout<'a> {
    dims: Vec<(String, usize)>,
    gatts: Vec<Attr>,
    vars: Vec<Var<'a>>,
    records: Vec<RecordItem>,
}

impl<'a> Layout<'a> {
    fn dim(&mut self, name: impl Into<String>, len: usize) -> Option<usize> {
        if len == 0 {
            return None;
        }
        self.dims.push((name.into(), len));
        Some(self.dims.len() - 1)
    }

    fn fixed(
        &mut self,
        name: impl Into<String>,
        dims: &[Option<usize>],
        nc_type: u32,
        attrs: Vec<Attr>,
        data: Fixed<'a>,
    ) {
        if let Some(dims) = dims.iter().copied().collect::<Option<Vec<usize>>>() {
            self.vars.push(Var {
                name: name.into(),
                dims,
                attrs,
                nc_type,
                data: Some(data),
            });
        }
    }

    fn record(&mut self, name: impl Into<String>, dims: &[Option<usize>], item: RecordItem) {
        if let Some(dims) = dims.iter().copied().collect::<Option<Vec<usize>>>() {
            self.vars.push(Var {
                name: name.into(),
                dims,
                attrs: Vec::new(),
                nc_type: NC_DOUBLE,
                data: None,
            });
            self.records.push(item);
        }
    }

    fn type_size(nc_type: u32) -> usize {
        match nc_type {
            NC_CHAR => 1,
            NC_INT | NC_FLOAT => 4,
            _ => 8,
        }
    }

    /// Bytes of one variable (one record of it for a record variable), before padding.
    fn var_bytes(&self, var: &Var) -> usize {
        let values: usize = var
            .dims
            .iter()
            .map(|&d| self.dims[d].1)
            .filter(|&len| len != 0)
            .product();
        values * Self::type_size(var.nc_type)
    }
}

fn pad4(n: usize) -> usize {
    n.div_ceil(4) * 4
}

fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_be_bytes());
}

fn put_name(out: &mut Vec<u8>, name: &str) {
    put_u32(out, name.len() as u32);
    out.extend_from_slice(name.as_bytes());
    out.resize(pad4(out.len()), 0);
}

fn put_attrs(out: &mut Vec<u8>, attrs: &[Attr]) {
    if attrs.is_empty() {
        put_u32(out, 0);
        put_u32(out, 0);
        return;
    }
    put_u32(out, NC_ATTRIBUTE);
    put_u32(out, attrs.len() as u32);
    for a in attrs {
        put_name(out, a.name);
        match &a.value {
            AttrValue::Text(t) => {
                put_u32(out, NC_CHAR);
                put_u32(out, t.len() as u32);
                out.extend_from_slice(t);
            }
            AttrValue::Int(v) => {
                put_u32(out, NC_INT);
                put_u32(out, v.len() as u32);
                v.iter()
                    .for_each(|x| out.extend_from_slice(&x.to_be_bytes()));
            }
            AttrValue::Float(v) => {
                put_u32(out, NC_FLOAT);
                put_u32(out, v.len() as u32);
                v.iter()
                    .for_each(|x| out.extend_from_slice(&x.to_be_bytes()));
            }
        }
        out.resize(pad4(out.len()), 0);
    }
}

/// Text attribute with the trailing NUL the Exodus library writes.
fn text(s: &str) -> AttrValue {
    let mut t = s.as_bytes().to_vec();
    t.push(0);
    AttrValue::Text(t)
}

/// NUL-padded rows of `width` bytes.
fn char_rows<S: AsRef<str>>(names: &[S], width: usize) -> Vec<u8> {
    let mut out = vec![0u8; names.len() * width];
    for (row, name) in out.chunks_exact_mut(width).zip(names) {
        let b = name.as_ref().as_bytes();
        let n = b.len().min(width - 1);
        row[..n].copy_from_slice(&b[..n]);
    }
    out
}

/// The encoded header and where everything lies.
struct Encoded {
    header: Vec<u8>,
    /// (begin, bytes) of each fixed variable, in `Layout::vars` order (record variables: None).
    begins: Vec<Option<(u64, usize)>>,
    record_start: u64,
    record_size: u64,
}

fn encode(layout: &Layout, path: &Path) -> Result<Encoded, ExodusError> {
    let mut vsizes = Vec::with_capacity(layout.vars.len());
    for var in &layout.vars {
        let bytes = layout.var_bytes(var);
        let padded = pad4(bytes);
        if padded > u32::MAX as usize {
            return Err(ExodusError::invalid(
                path,
                format!(
                    "variable {} needs {bytes} bytes, more than the 4 GiB a CDF-2 variable can hold",
                    var.name
                ),
            ));
        }
        vsizes.push(padded);
    }
    // Header with zero offsets first: its length does not depend on their values.
    let build = |begins: &[u64]| {
        let mut h = Vec::with_capacity(4096);
        h.extend_from_slice(b"CDF\x02");
        put_u32(&mut h, 0);
        put_u32(&mut h, NC_DIMENSION);
        put_u32(&mut h, layout.dims.len() as u32);
        for (name, len) in &layout.dims {
            put_name(&mut h, name);
            put_u32(&mut h, *len as u32);
        }
        put_attrs(&mut h, &layout.gatts);
        put_u32(&mut h, NC_VARIABLE);
        put_u32(&mut h, layout.vars.len() as u32);
        for (i, var) in layout.vars.iter().enumerate() {
            put_name(&mut h, &var.name);
            put_u32(&mut h, var.dims.len() as u32);
            var.dims.iter().for_each(|&d| put_u32(&mut h, d as u32));
            put_attrs(&mut h, &var.attrs);
            put_u32(&mut h, var.nc_type);
            put_u32(&mut h, vsizes[i] as u32);
            h.extend_from_slice(&begins[i].to_be_bytes());
        }
        h
    };
    let header_len = build(&vec![0; layout.vars.len()]).len() as u64;
    let mut begins = vec![0u64; layout.vars.len()];
    let mut fixed = Vec::with_capacity(layout.vars.len());
    let mut at = header_len;
    for (i, var) in layout.vars.iter().enumerate() {
        if var.data.is_some() {
            begins[i] = at;
            fixed.push(Some((at, layout.var_bytes(var))));
            at += vsizes[i] as u64;
        } else {
            fixed.push(None);
        }
    }
    let record_start = at;
    let mut in_record = 0u64;
    for (i, var) in layout.vars.iter().enumerate() {
        if var.data.is_none() {
            begins[i] = record_start + in_record;
            in_record += vsizes[i] as u64;
        }
    }
    Ok(Encoded {
        header: build(&begins),
        begins: fixed,
        record_start,
        record_size: in_record,
    })
}

/// Calendar date and time (UTC) as the QA record wants them: `mm/dd/yy`, `hh:mm:ss`, of the
/// `SOURCE_DATE_EPOCH` environment variable when it is set (seconds since 1970-01-01 UTC;
/// the reproducible-builds.org convention, so that two runs can write byte-identical files),
/// else of now. A value that is not a whole number of seconds is an error, as that
/// convention asks.
fn qa_date_time(path: &Path) -> Result<(String, String), ExodusError> {
    qa_date_time_of(path, std::env::var_os("SOURCE_DATE_EPOCH").as_deref())
}

/// [`qa_date_time`] for a given `SOURCE_DATE_EPOCH` value.
fn qa_date_time_of(
    path: &Path,
    epoch: Option<&std::ffi::OsStr>,
) -> Result<(String, String), ExodusError> {
    let secs = match epoch {
        Some(v) => v.to_str().and_then(|v| v.trim().parse::<u64>().ok()).ok_or_else(|| {
            ExodusError::invalid(
                path,
                format!(
                    "SOURCE_DATE_EPOCH is {v:?}, but it must be a whole number of seconds since \
                     1970-01-01 UTC (or unset, for the current time)"
                ),
            )
        })?,
        None => std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0),
    };
    Ok(civil_date_time(secs))
}

/// `mm/dd/yy`, `hh:mm:ss` (UTC) of `secs` seconds since 1970-01-01 UTC.
fn civil_date_time(secs: u64) -> (String, String) {
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    (
        format!("{month:02}/{day:02}/{:02}", year.rem_euclid(100)),
        format!("{:02}:{:02}:{:02}", rem / 3600, (rem / 60) % 60, rem % 60),
    )
}

fn check_name(path: &Path, what: &str, name: &str) -> Result<(), ExodusError> {
    if name.len() > MAX_NAME_LENGTH {
        return Err(ExodusError::invalid(
            path,
            format!(
                "{what} name {name:?} is {} bytes long; Exodus names hold at most {MAX_NAME_LENGTH}",
                name.len()
            ),
        ));
    }
    if name.as_bytes().contains(&0) {
        return Err(ExodusError::invalid(
            path,
            format!("{what} name {name:?} contains a NUL byte"),
        ));
    }
    Ok(())
}

fn to_i32(path: &Path, what: &str, v: i64) -> Result<i32, ExodusError> {
    i32::try_from(v).map_err(|_| {
        ExodusError::invalid(
            path,
            format!("{what} {v} does not fit the 32-bit integers of this file"),
        )
    })
}

/// Checks the mesh and variables and builds the file layout. `qa` = (date, time).
fn build_layout<'a>(
    path: &Path,
    mesh: &'a OutputMesh,
    vars: &OutputVariables,
    qa: (String, String),
) -> Result<(Layout<'a>, Vec<Vec<bool>>), ExodusError> {
    let n_nodes = mesh.coords.len();
    if mesh.title.len() > MAX_TITLE_LENGTH {
        return Err(ExodusError::invalid(
            path,
            format!("the title is longer than {MAX_TITLE_LENGTH} bytes"),
        ));
    }
    if mesh.node_num_map.len() != n_nodes {
        return Err(ExodusError::invalid(
            path,
            format!(
                "node_num_map has {} entries for {n_nodes} nodes",
                mesh.node_num_map.len()
            ),
        ));
    }
    if n_nodes > i32::MAX as usize {
        return Err(ExodusError::invalid(
            path,
            format!("{n_nodes} nodes do not fit the 32-bit node indices of this file"),
        ));
    }
    for &id in &mesh.node_num_map {
        to_i32(path, "node id", id)?;
    }
    let mut block_ids = std::collections::HashSet::new();
    for b in &mesh.blocks {
        check_name(path, "block", &b.name)?;
        to_i32(path, "block id", b.id)?;
        if !block_ids.insert(b.id) {
            return Err(ExodusError::invalid(
                path,
                format!("block id {} appears twice", b.id),
            ));
        }
        if let Some(shape) = &b.shape {
            check_name(path, "element type", &shape.elem_type)?;
            let per = shape.nodes_per_elem;
            if per == 0 || b.elems.len() % per != 0 || shape.ids.len() * per != b.elems.len() {
                return Err(ExodusError::invalid(
                    path,
                    format!(
                        "block {} has {} connectivity entries and {} element ids for {per} nodes \
                         per element",
                        b.id,
                        b.elems.len(),
                        shape.ids.len()
                    ),
                ));
            }
            to_i32(
                path,
                "element id",
                shape.ids.iter().copied().max().unwrap_or(0),
            )?;
        }
        if let Some(&bad) = b.elems.iter().find(|&&e| e >= n_nodes) {
            return Err(ExodusError::invalid(
                path,
                format!("block {} names node index {bad} of {n_nodes} nodes", b.id),
            ));
        }
    }
    let n_elem: usize = mesh.blocks.iter().map(OutputBlock::num_elems).sum();
    for ns in &mesh.node_sets {
        check_name(path, "node set", &ns.name)?;
        if let Some(&bad) = ns.nodes.iter().find(|&&e| e >= n_nodes) {
            return Err(ExodusError::invalid(
                path,
                format!(
                    "node set {} names node index {bad} of {n_nodes} nodes",
                    ns.name
                ),
            ));
        }
    }
    for (what, names) in [
        ("global variable", &vars.global),
        ("nodal variable", &vars.nodal),
        ("element variable", &vars.element),
    ] {
        for n in names.iter() {
            check_name(path, what, n)?;
        }
    }
    let truth: Vec<Vec<bool>> = if vars.truth_table.is_empty() {
        vec![vec![true; vars.element.len()]; mesh.blocks.len()]
    } else {
        if vars.truth_table.len() != mesh.blocks.len()
            || vars
                .truth_table
                .iter()
                .any(|row| row.len() != vars.element.len())
        {
            return Err(ExodusError::invalid(
                path,
                format!(
                    "the truth table must be {} blocks x {} element variables",
                    mesh.blocks.len(),
                    vars.element.len()
                ),
            ));
        }
        vars.truth_table.clone()
    };

    let mut sets: Vec<&OutputNodeSet> = mesh.node_sets.iter().collect();
    sets.sort_by(|a, b| a.name.as_bytes().cmp(b.name.as_bytes()));

    let mut l = Layout {
        dims: Vec::new(),
        gatts: Vec::new(),
        vars: Vec::new(),
        records: Vec::new(),
    };
    l.gatts = vec![
        Attr {
            name: "api_version",
            value: AttrValue::Float(vec![API_VERSION]),
        },
        Attr {
            name: "version",
            value: AttrValue::Float(vec![API_VERSION]),
        },
        Attr {
            name: "floating_point_word_size",
            value: AttrValue::Int(vec![8]),
        },
        Attr {
            name: "file_size",
            value: AttrValue::Int(vec![1]),
        },
        Attr {
            name: "maximum_name_length",
            value: AttrValue::Int(vec![MAX_NAME_LENGTH as i32]),
        },
        Attr {
            name: "int64_status",
            value: AttrValue::Int(vec![0]),
        },
        Attr {
            name: "title",
            value: text(&mesh.title),
        },
    ];
    let len_string = l.dim("len_string", LEN_NAME);
    l.dim("len_line", LEN_LINE);
    let four = l.dim("four", 4);
    let len_name = l.dim("len_name", LEN_NAME);
    l.dims.push(("time_step".into(), 0));
    let time_step = Some(l.dims.len() - 1);
    let num_dim = l.dim("num_dim", 3);
    let num_nodes = l.dim("num_nodes", n_nodes);
    let num_elem = l.dim("num_elem", n_elem);
    let num_el_blk = l.dim("num_el_blk", mesh.blocks.len());
    let num_node_sets = l.dim("num_node_sets", sets.len());
    let num_qa_rec = l.dim("num_qa_rec", 1);
    let ns_dims: Vec<Option<usize>> = sets
        .iter()
        .enumerate()
        .map(|(k, s)| l.dim(format!("num_nod_ns{}", k + 1), s.nodes.len()))
        .collect();
    let blk_dims: Vec<(Option<usize>, Option<usize>)> = mesh
        .blocks
        .iter()
        .enumerate()
        .map(|(b, blk)| {
            let n = l.dim(format!("num_el_in_blk{}", b + 1), blk.num_elems());
            let per =
                n.and_then(|_| l.dim(format!("num_nod_per_el{}", b + 1), blk.nodes_per_elem()));
            (n, per)
        })
        .collect();
    let num_glo_var = l.dim("num_glo_var", vars.global.len());
    let num_nod_var = l.dim("num_nod_var", vars.nodal.len());
    let num_elem_var = l.dim("num_elem_var", vars.element.len());

    let id_attr = || {
        vec![Attr {
            name: "name",
            value: text("ID"),
        }]
    };
    l.record("time_whole", &[time_step], RecordItem::Time);
    let eb_status = mesh
        .blocks
        .iter()
        .map(|b| i32::from(!b.elems.is_empty()))
        .collect();
    l.fixed(
        "eb_status",
        &[num_el_blk],
        NC_INT,
        vec![],
        Fixed::Ints(eb_status),
    );
    let eb_ids = mesh.blocks.iter().map(|b| b.id as i32).collect();
    l.fixed(
        "eb_prop1",
        &[num_el_blk],
        NC_INT,
        id_attr(),
        Fixed::Ints(eb_ids),
    );
    let ns_status = sets
        .iter()
        .map(|s| i32::from(!s.nodes.is_empty()))
        .collect();
    l.fixed(
        "ns_status",
        &[num_node_sets],
        NC_INT,
        vec![],
        Fixed::Ints(ns_status),
    );
    let ns_ids = (1..=sets.len() as i32).collect();
    l.fixed(
        "ns_prop1",
        &[num_node_sets],
        NC_INT,
        id_attr(),
        Fixed::Ints(ns_ids),
    );
    for (c, name) in ["coordx", "coordy", "coordz"].into_iter().enumerate() {
        l.fixed(
            name,
            &[num_nodes],
            NC_DOUBLE,
            vec![],
            Fixed::Coord(&mesh.coords, c),
        );
    }
    let eb_names: Vec<&str> = mesh.blocks.iter().map(|b| b.name.as_str()).collect();
    l.fixed(
        "eb_names",
        &[num_el_blk, len_name],
        NC_CHAR,
        vec![],
        Fixed::Chars(char_rows(&eb_names, LEN_NAME)),
    );
    let ns_names: Vec<&str> = sets.iter().map(|s| s.name.as_str()).collect();
    l.fixed(
        "ns_names",
        &[num_node_sets, len_name],
        NC_CHAR,
        vec![],
        Fixed::Chars(char_rows(&ns_names, LEN_NAME)),
    );
    l.fixed(
        "coor_names",
        &[num_dim, len_name],
        NC_CHAR,
        vec![],
        Fixed::Chars(char_rows(&["x", "y", "z"], LEN_NAME)),
    );
    let qa = [
        "peridigm",
        env!("CARGO_PKG_VERSION"),
        qa.0.as_str(),
        qa.1.as_str(),
    ];
    l.fixed(
        "qa_records",
        &[num_qa_rec, four, len_string],
        NC_CHAR,
        vec![],
        Fixed::Chars(char_rows(&qa, LEN_NAME)),
    );
    for (k, s) in sets.iter().enumerate() {
        l.fixed(
            format!("node_ns{}", k + 1),
            &[ns_dims[k]],
            NC_INT,
            vec![],
            Fixed::OneBased(&s.nodes),
        );
    }
    for (b, blk) in mesh.blocks.iter().enumerate() {
        let (n, per) = blk_dims[b];
        l.fixed(
            format!("connect{}", b + 1),
            &[n, per],
            NC_INT,
            vec![Attr {
                name: "elem_type",
                value: text(blk.elem_type()),
            }],
            Fixed::OneBased(&blk.elems),
        );
    }
    l.fixed(
        "node_num_map",
        &[num_nodes],
        NC_INT,
        vec![],
        Fixed::Ids(&mesh.node_num_map),
    );
    l.fixed(
        "elem_num_map",
        &[num_elem],
        NC_INT,
        vec![],
        Fixed::ElemIds(&mesh.node_num_map, &mesh.blocks),
    );
    l.fixed(
        "name_glo_var",
        &[num_glo_var, len_name],
        NC_CHAR,
        vec![],
        Fixed::Chars(char_rows(&vars.global, LEN_NAME)),
    );
    l.record(
        "vals_glo_var",
        &[time_step, num_glo_var],
        RecordItem::Globals,
    );
    for k in 0..vars.nodal.len() {
        l.record(
            format!("vals_nod_var{}", k + 1),
            &[time_step, num_nodes],
            RecordItem::Nodal(k),
        );
    }
    l.fixed(
        "name_nod_var",
        &[num_nod_var, len_name],
        NC_CHAR,
        vec![],
        Fixed::Chars(char_rows(&vars.nodal, LEN_NAME)),
    );
    l.fixed(
        "name_elem_var",
        &[num_elem_var, len_name],
        NC_CHAR,
        vec![],
        Fixed::Chars(char_rows(&vars.element, LEN_NAME)),
    );
    for (b, row) in truth.iter().enumerate() {
        for (k, &held) in row.iter().enumerate() {
            if held {
                l.record(
                    format!("vals_elem_var{}eb{}", k + 1, b + 1),
                    &[time_step, blk_dims[b].0],
                    RecordItem::Element(k, b),
                );
            }
        }
    }
    let tab = truth
        .iter()
        .flat_map(|row| row.iter().map(|&t| i32::from(t)))
        .collect();
    l.fixed(
        "elem_var_tab",
        &[num_el_blk, num_elem_var],
        NC_INT,
        vec![],
        Fixed::Ints(tab),
    );
    Ok((l, truth))
}

/// A sink for the data section: the file (through a buffer) or, when reopening, a comparer.
trait Sink {
    fn put(&mut self, bytes: &[u8]) -> std::io::Result<()>;
}

/// Buffered output: blocks of [`BUFFER_BYTES`] go to the file.
struct Buffered {
    file: File,
    buf: Vec<u8>,
}

impl Buffered {
    fn flush(&mut self) -> std::io::Result<()> {
        if !self.buf.is_empty() {
            self.file.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    /// Appends `values` big-endian, converting in place in the buffer.
    fn put_f64s(&mut self, values: impl ExactSizeIterator<Item = f64>) -> std::io::Result<()> {
        let mut values = values.peekable();
        while values.peek().is_some() {
            if self.buf.len() + 8 > BUFFER_BYTES {
                self.flush()?;
            }
            let room = (BUFFER_BYTES - self.buf.len()) / 8;
            let n = room.min(values.len());
            let start = self.buf.len();
            self.buf.resize(start + 8 * n, 0);
            for (dst, v) in self.buf[start..].chunks_exact_mut(8).zip(values.by_ref()) {
                dst.copy_from_slice(&v.to_be_bytes());
            }
        }
        Ok(())
    }
}

impl Sink for Buffered {
    fn put(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        if self.buf.len() + bytes.len() > BUFFER_BYTES {
            self.flush()?;
        }
        if bytes.len() >= BUFFER_BYTES {
            self.file.write_all(bytes)
        } else {
            self.buf.extend_from_slice(bytes);
            Ok(())
        }
    }
}

/// Compares what would be written with what an existing file holds, ignoring the byte range
/// `skip` (the QA record, which holds the date).
struct Comparer<'f> {
    file: &'f mut File,
    at: u64,
    skip: (u64, u64),
    differs: bool,
    scratch: Vec<u8>,
}

impl Sink for Comparer<'_> {
    fn put(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.scratch.resize(bytes.len(), 0);
        self.file.read_exact(&mut self.scratch)?;
        for (i, (a, b)) in bytes.iter().zip(&self.scratch).enumerate() {
            let pos = self.at + i as u64;
            if a != b && !(self.skip.0..self.skip.1).contains(&pos) {
                self.differs = true;
                break;
            }
        }
        self.at += bytes.len() as u64;
        Ok(())
    }
}

/// Writes the data of the fixed-size variables, in `layout.vars` order, padded to 4 bytes.
fn write_fixed(layout: &Layout, sink: &mut dyn Sink) -> std::io::Result<()> {
    const CHUNK: usize = 8192;
    let mut chunk: Vec<u8> = Vec::with_capacity(CHUNK * 8);
    for var in &layout.vars {
        let Some(data) = &var.data else { continue };
        let mut bytes = 0usize;
        let mut emit = |chunk: &mut Vec<u8>, force: bool, sink: &mut dyn Sink| {
            if force || chunk.len() >= CHUNK * 8 - 8 {
                bytes += chunk.len();
                let r = sink.put(chunk);
                chunk.clear();
                r
            } else {
                Ok(())
            }
        };
        match data {
            Fixed::Ints(v) => {
                for x in v {
                    chunk.extend_from_slice(&x.to_be_bytes());
                    emit(&mut chunk, false, sink)?;
                }
            }
            Fixed::Chars(v) => {
                chunk.extend_from_slice(v);
                emit(&mut chunk, true, sink)?;
            }
            Fixed::Coord(coords, c) => {
                for p in coords.iter() {
                    chunk.extend_from_slice(&p[*c].to_be_bytes());
                    emit(&mut chunk, false, sink)?;
                }
            }
            Fixed::OneBased(idx) => {
                for &i in idx.iter() {
                    // Checked against the node count (an i32) when the layout was built.
                    chunk.extend_from_slice(&(i as i32 + 1).to_be_bytes());
                    emit(&mut chunk, false, sink)?;
                }
            }
            Fixed::Ids(ids) => {
                for &id in ids.iter() {
                    chunk.extend_from_slice(&(id as i32).to_be_bytes());
                    emit(&mut chunk, false, sink)?;
                }
            }
            Fixed::ElemIds(ids, blocks) => {
                for b in blocks.iter() {
                    let block_ids: Box<dyn Iterator<Item = i64>> = match &b.shape {
                        None => Box::new(b.elems.iter().map(|&e| ids[e])),
                        Some(shape) => Box::new(shape.ids.iter().copied()),
                    };
                    for id in block_ids {
                        // Checked against i32 when the layout was built.
                        chunk.extend_from_slice(&(id as i32).to_be_bytes());
                        emit(&mut chunk, false, sink)?;
                    }
                }
            }
        }
        emit(&mut chunk, true, sink)?;
        let pad = pad4(bytes) - bytes;
        if pad > 0 {
            sink.put(&[0u8; 3][..pad])?;
        }
    }
    Ok(())
}

/// Where each element of each block reads its element values: a point at its node, another
/// element at its position in the file.
fn element_value_indices(mesh: &OutputMesh) -> Vec<Vec<usize>> {
    let mut first = 0;
    mesh.blocks
        .iter()
        .map(|b| {
            let n = b.num_elems();
            let at = match b.shape {
                None => b.elems.clone(),
                Some(_) => (first..first + n).collect(),
            };
            first += n;
            at
        })
        .collect()
}

/// Length of an element array: see [`ExodusWriter::write_frame`].
fn element_len(mesh: &OutputMesh) -> usize {
    if mesh.blocks.iter().all(|b| b.shape.is_none()) {
        return mesh.coords.len();
    }
    let elements: usize = mesh.blocks.iter().map(OutputBlock::num_elems).sum();
    if mesh.blocks.iter().any(|b| b.shape.is_none()) {
        elements.max(mesh.coords.len())
    } else {
        elements
    }
}

/// Appends frames to an Exodus II (CDF-2) file; see the module documentation.
pub struct ExodusWriter {
    path: PathBuf,
    out: Buffered,
    num_nodes: usize,
    num_global: usize,
    num_nodal: usize,
    num_element: usize,
    /// For each block, the index into an element array of each of its elements: the node of a
    /// point, the file position of another element.
    blocks: Vec<Vec<usize>>,
    /// Values an element array holds: the nodes when every block holds points, else at least
    /// the elements (and the nodes, when some blocks hold points).
    element_len: usize,
    records: Vec<RecordItem>,
    record_start: u64,
    record_size: u64,
    frames: usize,
    /// Set when a write failed half-way: the file then holds a partial record after the last
    /// counted frame, and nothing more may be appended.
    broken: bool,
    /// When the file was last synced to disk.
    last_sync: std::time::Instant,
}

impl std::fmt::Debug for ExodusWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExodusWriter")
            .field("path", &self.path)
            .field("frames", &self.frames)
            .field("record_size", &self.record_size)
            .finish_non_exhaustive()
    }
}

impl ExodusWriter {
    /// Creates (truncates) `path` and writes the header and the fixed data: SPHERE element blocks
    /// of one node per element without attributes, block names, connectivity, node and element
    /// number maps, node sets (sorted by name, ids 1..n) with names, coordinates named `x`, `y`,
    /// `z`, one QA record (`peridigm`, crate version, date, time in UTC), no info records,
    /// `len_name` 33, `maximum_name_length` 32, word size 8 and the title. Names longer than 32
    /// bytes, ids outside the 32-bit range, node indices out of range or a truth table of the
    /// wrong shape are errors, and nothing is written then.
    pub fn create(
        path: &Path,
        mesh: &OutputMesh,
        vars: &OutputVariables,
    ) -> Result<Self, ExodusError> {
        let (layout, _) = build_layout(path, mesh, vars, qa_date_time(path)?)?;
        let enc = encode(&layout, path)?;
        let file = File::create(path).map_err(|e| ExodusError::io(path, e))?;
        let mut out = Buffered {
            file,
            buf: Vec::with_capacity(BUFFER_BYTES),
        };
        let io = |e| ExodusError::io(path, e);
        out.put(&enc.header).map_err(io)?;
        write_fixed(&layout, &mut out).map_err(io)?;
        out.flush().map_err(io)?;
        Ok(Self::from_parts(path, mesh, vars, &layout, &enc, out, 0))
    }

    /// Reopens a file this writer made for the same mesh and variables (a restart continuing its
    /// output), keeping its first `keep_frames` complete frames (all of them when `None`), and
    /// appends after them. The header and fixed data must be exactly those [`create`] would write
    /// (the QA record's date and time aside); otherwise the file is left alone and an error says
    /// so. Frames beyond those kept, and any partial frame a killed run left, are cut off.
    ///
    /// [`create`]: ExodusWriter::create
    pub fn reopen(
        path: &Path,
        mesh: &OutputMesh,
        vars: &OutputVariables,
        keep_frames: Option<usize>,
    ) -> Result<Self, ExodusError> {
        let (layout, _) = build_layout(path, mesh, vars, qa_date_time(path)?)?;
        let enc = encode(&layout, path)?;
        let io = |e| ExodusError::io(path, e);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        let mismatch = || {
            ExodusError::invalid(
                path,
                "the existing file was not written for this mesh and these output variables, so it cannot be continued",
            )
        };
        if len < enc.record_start {
            return Err(mismatch());
        }
        let mut header = vec![0u8; enc.header.len()];
        file.read_exact(&mut header).map_err(io)?;
        if header[..4] != enc.header[..4] || header[8..] != enc.header[8..] {
            return Err(mismatch());
        }
        let numrecs = u32::from_be_bytes([header[4], header[5], header[6], header[7]]) as u64;
        let qa = layout
            .vars
            .iter()
            .position(|v| v.name == "qa_records")
            .and_then(|i| enc.begins[i])
            .map(|(b, n)| (b, b + n as u64))
            .unwrap_or((0, 0));
        let mut cmp = Comparer {
            file: &mut file,
            at: enc.header.len() as u64,
            skip: qa,
            differs: false,
            scratch: Vec::new(),
        };
        write_fixed(&layout, &mut cmp).map_err(io)?;
        if cmp.differs {
            return Err(mismatch());
        }
        let complete = (len - enc.record_start)
            .checked_div(enc.record_size)
            .unwrap_or(numrecs);
        let keep = keep_frames.map_or(u64::MAX, |k| k as u64);
        let frames = numrecs.min(complete).min(keep);
        let end = enc.record_start + frames * enc.record_size;
        file.set_len(end).map_err(io)?;
        file.seek(SeekFrom::Start(4)).map_err(io)?;
        file.write_all(&(frames as u32).to_be_bytes()).map_err(io)?;
        file.seek(SeekFrom::Start(end)).map_err(io)?;
        let out = Buffered {
            file,
            buf: Vec::with_capacity(BUFFER_BYTES),
        };
        Ok(Self::from_parts(
            path,
            mesh,
            vars,
            &layout,
            &enc,
            out,
            frames as usize,
        ))
    }

    fn from_parts(
        path: &Path,
        mesh: &OutputMesh,
        vars: &OutputVariables,
        layout: &Layout,
        enc: &Encoded,
        out: Buffered,
        frames: usize,
    ) -> Self {
        ExodusWriter {
            path: path.to_path_buf(),
            out,
            num_nodes: mesh.coords.len(),
            num_global: vars.global.len(),
            num_nodal: vars.nodal.len(),
            num_element: vars.element.len(),
            blocks: element_value_indices(mesh),
            element_len: element_len(mesh),
            records: layout.records.clone(),
            record_start: enc.record_start,
            record_size: enc.record_size,
            frames,
            broken: false,
            last_sync: std::time::Instant::now(),
        }
    }

    /// Appends one frame at `time`. `global` holds one value per global variable; `nodal[k]` and
    /// `element[k]` are full arrays over all nodes in node order (`coords.len()` values each).
    /// Element values are scattered per block through the block's `elems`; where blocks hold
    /// elements other than points ([`ElementShape`]), `element[k]` holds one value per element
    /// in file order instead (or the longer of the two, with points as well), and blocks whose
    /// truth-table entry is false are skipped. Once the record is written the header's record
    /// count is updated in place, so readers only ever see complete frames.
    pub fn write_frame(
        &mut self,
        time: f64,
        global: &[f64],
        nodal: &[&[f64]],
        element: &[&[f64]],
    ) -> Result<(), ExodusError> {
        let frame = self.frames + 1;
        let bad = |message: String| ExodusError::BadFrame {
            path: self.path.clone(),
            frame,
            message,
        };
        if self.broken {
            return Err(bad(
                "an earlier write to this file failed, so no more frames can be appended".into(),
            ));
        }
        if self.frames >= u32::MAX as usize {
            return Err(bad("a CDF-2 file holds at most 2^32 - 1 frames".into()));
        }
        if global.len() != self.num_global {
            return Err(bad(format!(
                "{} global values for {} global variables",
                global.len(),
                self.num_global
            )));
        }
        for (what, arrays, want) in [
            ("nodal", nodal, self.num_nodal),
            ("element", element, self.num_element),
        ] {
            if arrays.len() != want {
                return Err(bad(format!(
                    "{} {what} arrays for {want} {what} variables",
                    arrays.len()
                )));
            }
            let (len, of) = if what == "nodal" || self.element_len == self.num_nodes {
                (self.num_nodes, "nodes")
            } else {
                (self.element_len, "elements")
            };
            if let Some((k, a)) = arrays.iter().enumerate().find(|(_, a)| a.len() != len) {
                return Err(bad(format!(
                    "{what} variable {} has {} values for {len} {of}",
                    k + 1,
                    a.len(),
                )));
            }
        }
        self.broken = true;
        let io = |e| ExodusError::io(&self.path, e);
        for item in &self.records {
            match *item {
                RecordItem::Time => self.out.put_f64s(std::iter::once(time)),
                RecordItem::Globals => self.out.put_f64s(global.iter().copied()),
                RecordItem::Nodal(k) => self.out.put_f64s(nodal[k].iter().copied()),
                RecordItem::Element(k, b) => {
                    let values = element[k];
                    self.out.put_f64s(self.blocks[b].iter().map(|&e| values[e]))
                }
            }
            .map_err(io)?;
        }
        // With the operating system before it is counted: a process killed at any moment leaves
        // a header that counts complete frames only.
        self.out.flush().map_err(io)?;
        // On the disk itself at most SYNC_INTERVAL later, so a machine crash loses at most that
        // much. Not every frame: one fsync took 3 ms on the development machine's ext4 disk,
        // which made a 16-point run writing all of its 2,000 steps take 5.9 s instead of 0.02 s.
        if self.last_sync.elapsed() >= SYNC_INTERVAL {
            self.out.file.sync_data().map_err(io)?;
            self.last_sync = std::time::Instant::now();
        }
        self.frames += 1;
        let file = &mut self.out.file;
        file.seek(SeekFrom::Start(4)).map_err(io)?;
        file.write_all(&(self.frames as u32).to_be_bytes())
            .map_err(io)?;
        let end = self.record_start + self.frames as u64 * self.record_size;
        file.seek(SeekFrom::Start(end)).map_err(io)?;
        self.broken = false;
        Ok(())
    }

    /// Flushes, syncs and closes the file. Every frame written is already on disk and counted
    /// in the header, so dropping the writer without `finish` loses nothing either.
    pub fn finish(mut self) -> Result<(), ExodusError> {
        let path = self.path.clone();
        let io = |e| ExodusError::io(&path, e);
        self.out.flush().map_err(io)?;
        self.out.file.sync_data().map_err(io)
    }

    /// Frames in the file: those written plus those kept by [`ExodusWriter::reopen`].
    pub fn frames_written(&self) -> usize {
        self.frames
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Bytes one frame adds to the file.
    pub fn frame_bytes(&self) -> u64 {
        self.record_size
    }
}

#[cfg(test)]
mod qa_clock_tests {
    use super::*;

    #[test]
    fn source_date_epoch_sets_the_qa_date_and_time() {
        let p = Path::new("x.e");
        let at = |v: &str| qa_date_time_of(p, Some(std::ffi::OsStr::new(v)));
        assert_eq!(at("0").unwrap(), ("01/01/70".into(), "00:00:00".into()));
        // 1700000000 s is 2023-11-14 22:13:20 UTC.
        assert_eq!(
            at(" 1700000000 ").unwrap(),
            ("11/14/23".into(), "22:13:20".into())
        );
        let e = at("yesterday").unwrap_err().to_string();
        assert!(e.contains("SOURCE_DATE_EPOCH is \"yesterday\""), "{e}");
        assert!(at("-5").is_err());
        let (date, time) = qa_date_time_of(p, None).unwrap();
        assert_eq!((date.len(), time.len()), (8, 8));
    }
}
