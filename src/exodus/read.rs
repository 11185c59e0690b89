//! Reader of Exodus II files (spec §10.2 for what Peridigm's files hold; §1.3 for meshes read as
//! input).
//!
//! netCDF classic files (CDF-1 and the CDF-2 "64-bit offset" format of every gold) are read with
//! the pure-Rust `netcdf3` crate; netCDF-4 (HDF5) files through the `netcdf` crate when the cargo
//! feature `netcdf` is on. Everything is read into memory at open: coordinates, maps, blocks,
//! node sets and every frame of every result variable (about the file's size in memory).
//!
//! A file whose header counts more frames than its data holds (a copy cut short) reads with the
//! complete frames only. Names are trimmed of the NUL padding and blanks Exodus stores; text
//! attributes of the trailing NUL the Exodus library writes (`"HEX8\0"`).

use std::io::Read;
use std::path::{Path, PathBuf};

use netcdf3::{DataVector, FileReader};

use super::ExodusError;

/// One element block.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExodusBlock {
    /// Block id (`eb_prop1`).
    pub id: i64,
    /// Block name (`eb_names`), empty where the file has none.
    pub name: String,
    /// Element type of the connectivity (`"SPHERE"`, `"HEX8"`, ...), upper-cased as stored.
    pub elem_type: String,
    pub num_elems: usize,
    pub nodes_per_elem: usize,
    /// 0-based node indices, `nodes_per_elem` per element.
    pub connectivity: Vec<usize>,
    /// `num_attr` attributes per element, element by element.
    pub attributes: Vec<f64>,
    pub num_attr: usize,
    /// Attribute names (`attrib_name{b}`), where the file has them.
    pub attribute_names: Vec<String>,
}

/// One node set.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExodusNodeSet {
    /// Node set id (`ns_prop1`).
    pub id: i64,
    /// Name (`ns_names`), empty where the file has none.
    pub name: String,
    /// 0-based node indices.
    pub nodes: Vec<usize>,
}

/// An Exodus II file read into memory.
#[derive(Debug, Clone, Default)]
pub struct ExodusFile {
    pub path: PathBuf,
    /// `"CDF-1"`, `"CDF-2"` or `"netCDF-4"`.
    pub format: &'static str,
    pub title: String,
    pub num_dim: usize,
    /// `coor_names` (`x`, `y`, `z` in Peridigm's files).
    pub coord_names: Vec<String>,
    /// Node coordinates; missing dimensions read as 0.
    pub coords: Vec<[f64; 3]>,
    /// Node ids; 1..n where the file has no `node_num_map`.
    pub node_num_map: Vec<i64>,
    /// Element ids, blocks concatenated; 1..n where the file has no `elem_num_map`.
    pub elem_num_map: Vec<i64>,
    pub blocks: Vec<ExodusBlock>,
    pub node_sets: Vec<ExodusNodeSet>,
    /// QA records: (code, version, date, time).
    pub qa_records: Vec<[String; 4]>,
    pub info_records: Vec<String>,
    /// Time of each complete frame.
    pub times: Vec<f64>,
    pub global_var_names: Vec<String>,
    pub nodal_var_names: Vec<String>,
    pub element_var_names: Vec<String>,
    /// `[step]` -> one value per global variable.
    pub(super) globals: Vec<Vec<f64>>,
    /// `[k]` -> steps x nodes values.
    pub(super) nodal: Vec<Vec<f64>>,
    /// `[k][block]` -> steps x elements-of-block values, `None` where the block lacks the variable.
    pub(super) element: Vec<Vec<Option<Vec<f64>>>>,
}

impl ExodusFile {
    pub fn num_nodes(&self) -> usize {
        self.coords.len()
    }

    /// Elements over all blocks.
    pub fn num_elements(&self) -> usize {
        self.blocks.iter().map(|b| b.num_elems).sum()
    }

    /// Complete frames.
    pub fn num_steps(&self) -> usize {
        self.times.len()
    }

    /// Global variable values at `step` (0-based), one per global variable.
    ///
    /// # Panics
    /// If `step` is out of range.
    pub fn global_vars(&self, step: usize) -> Vec<f64> {
        self.globals[step].clone()
    }

    /// Nodal variable `k` (0-based, `nodal_var_names` order) at `step`, over all nodes.
    ///
    /// # Panics
    /// If `step` or `k` is out of range.
    pub fn nodal_var(&self, step: usize, k: usize) -> Vec<f64> {
        self.nodal_values(step, k).to_vec()
    }

    /// As [`ExodusFile::nodal_var`], borrowed.
    pub fn nodal_values(&self, step: usize, k: usize) -> &[f64] {
        let n = self.num_nodes();
        &self.nodal[k][step * n..(step + 1) * n]
    }

    /// Element variable `k` at `step` over all elements in file order (blocks concatenated);
    /// `None` where the element's block does not hold the variable.
    ///
    /// # Panics
    /// If `step` or `k` is out of range.
    pub fn element_var(&self, step: usize, k: usize) -> Vec<Option<f64>> {
        let mut out = Vec::with_capacity(self.num_elements());
        for b in 0..self.blocks.len() {
            match self.element_block_values(step, k, b) {
                Some(v) => out.extend(v.iter().map(|&x| Some(x))),
                None => out.extend(std::iter::repeat_n(None, self.blocks[b].num_elems)),
            }
        }
        out
    }

    /// Element variable `k` at `step` on block index `b` (file order), `None` where the block
    /// does not hold it.
    pub fn element_block_values(&self, step: usize, k: usize, b: usize) -> Option<&[f64]> {
        let n = self.blocks[b].num_elems;
        self.element[k][b]
            .as_ref()
            .map(|v| &v[step * n..(step + 1) * n])
    }

    /// Whether block index `b` holds element variable `k` (the truth table).
    pub fn element_var_held(&self, k: usize, b: usize) -> bool {
        self.element[k][b].is_some()
    }
}

/// Reads an Exodus II file: netCDF classic (CDF-1, CDF-2) always, netCDF-4/HDF5 with the cargo
/// feature `netcdf`.
pub fn read_exodus(path: &Path) -> Result<ExodusFile, ExodusError> {
    let mut magic = [0u8; 8];
    let n = std::fs::File::open(path)
        .and_then(|mut f| {
            let mut got = 0;
            while got < magic.len() {
                match f.read(&mut magic[got..])? {
                    0 => break,
                    k => got += k,
                }
            }
            Ok(got)
        })
        .map_err(|e| ExodusError::io(path, e))?;
    let magic = &magic[..n];
    if magic.starts_with(b"CDF\x01") || magic.starts_with(b"CDF\x02") {
        check_header_of(path)?;
        let mut src = Nc3::open(path)?;
        let mut file = build(&mut src)?;
        file.format = if magic[3] == 1 { "CDF-1" } else { "CDF-2" };
        Ok(file)
    } else if magic.starts_with(b"\x89HDF\r\n\x1a\n") || magic.starts_with(b"CDF\x05") {
        let format = if magic[0] == b'C' {
            "netCDF CDF-5 (64-bit data)"
        } else {
            "netCDF-4 (HDF5)"
        };
        read_other(path, format)
    } else {
        Err(ExodusError::format(
            path,
            "no netCDF signature (CDF-1, CDF-2, CDF-5 or HDF5) at the start of the file",
        ))
    }
}

/// Walks the header of the classic file at `path` ([`super::header_check`]), reading as much of
/// the file's start as the header needs.
fn check_header_of(path: &Path) -> Result<(), ExodusError> {
    let mut f = std::fs::File::open(path).map_err(|e| ExodusError::io(path, e))?;
    let len = f.metadata().map_err(|e| ExodusError::io(path, e))?.len();
    let mut prefix = Vec::new();
    let mut want: u64 = 1 << 16;
    loop {
        let more = want.min(len) - prefix.len() as u64;
        (&mut f)
            .take(more)
            .read_to_end(&mut prefix)
            .map_err(|e| ExodusError::io(path, e))?;
        match super::header_check::check(&prefix, len) {
            Ok(()) => return Ok(()),
            Err(super::header_check::HeaderProblem::NeedMore) if (prefix.len() as u64) < len => {
                want = want.saturating_mul(4);
            }
            Err(p) => return Err(header_error(path, p)),
        }
    }
}

fn header_error(path: &Path, p: super::header_check::HeaderProblem) -> ExodusError {
    match p {
        super::header_check::HeaderProblem::NeedMore => ExodusError::format(
            path,
            "the netCDF header ends early: the file is cut short (truncated), copy it again",
        ),
        super::header_check::HeaderProblem::Damaged(m) => {
            ExodusError::format(path, format!("the netCDF header is damaged: {m}"))
        }
    }
}

/// Reads an Exodus II file held in memory (netCDF classic only); `name` stands for its path
/// in messages. The fuzz targets and their regression test read through this, so no file is
/// written per input.
///
/// # Errors
/// As [`read_exodus`].
pub fn read_exodus_bytes(name: &Path, bytes: Vec<u8>) -> Result<ExodusFile, ExodusError> {
    let classic = bytes.starts_with(b"CDF\x01") || bytes.starts_with(b"CDF\x02");
    if !classic {
        return Err(ExodusError::format(
            name,
            "no netCDF classic signature (CDF-1 or CDF-2) at the start of the data",
        ));
    }
    super::header_check::check(&bytes, bytes.len() as u64).map_err(|p| header_error(name, p))?;
    let version = if bytes[3] == 1 { "CDF-1" } else { "CDF-2" };
    let reader = FileReader::open_seek_read(
        &name.to_string_lossy(),
        Box::new(std::io::Cursor::new(bytes)),
    )
    .map_err(|e| nc3_err(name, "the netCDF header", e))?;
    let mut src = Nc3::with_reader(name, reader);
    let mut file = build(&mut src)?;
    file.format = version;
    Ok(file)
}

#[cfg(feature = "netcdf")]
fn read_other(path: &Path, _format: &'static str) -> Result<ExodusFile, ExodusError> {
    let mut src = super::netcdf4::Nc4::open(path)?;
    let mut file = build(&mut src)?;
    file.format = "netCDF-4";
    Ok(file)
}

#[cfg(not(feature = "netcdf"))]
fn read_other(path: &Path, format: &'static str) -> Result<ExodusFile, ExodusError> {
    Err(ExodusError::UnsupportedFormat {
        path: path.to_path_buf(),
        format,
    })
}

/// What the Exodus layer needs of a netCDF file, whatever its container.
pub(crate) trait Source {
    fn path(&self) -> &Path;
    fn dim_len(&self, name: &str) -> Option<usize>;
    fn has_var(&self, name: &str) -> bool;
    /// Lengths of the variable's dimensions (the record dimension counts its complete records).
    fn var_shape(&self, name: &str) -> Option<Vec<usize>>;
    fn is_record_var(&self, name: &str) -> bool;
    /// Complete records.
    fn num_records(&self) -> usize;
    fn read_f64(&mut self, name: &str) -> Result<Vec<f64>, ExodusError>;
    fn read_i64(&mut self, name: &str) -> Result<Vec<i64>, ExodusError>;
    fn read_chars(&mut self, name: &str) -> Result<Vec<u8>, ExodusError>;
    /// One record of a record variable.
    fn read_record_f64(&mut self, name: &str, record: usize) -> Result<Vec<f64>, ExodusError>;
    fn var_attr_text(&self, var: &str, attr: &str) -> Option<String>;
    fn global_attr_text(&self, attr: &str) -> Option<String>;
}

/// netCDF classic files through the `netcdf3` crate.
struct Nc3 {
    path: PathBuf,
    reader: FileReader,
    records: usize,
}

fn nc3_err(path: &Path, what: &str, e: netcdf3::ReadError) -> ExodusError {
    match e {
        netcdf3::ReadError::IOErrorKind(kind) => {
            ExodusError::io(path, std::io::Error::new(kind, format!("reading {what}")))
        }
        // netcdf3 shows its errors with Debug only; say in words what a truncated file is.
        e if e.header_is_incomplete() => ExodusError::format(
            path,
            format!("{what} ends early: the file is cut short (truncated), copy it again ({e})"),
        ),
        other => ExodusError::format(path, format!("reading {what}: {other}")),
    }
}

fn dv_f64(dv: DataVector) -> Vec<f64> {
    match dv {
        DataVector::I8(v) => v.into_iter().map(f64::from).collect(),
        DataVector::U8(v) => v.into_iter().map(f64::from).collect(),
        DataVector::I16(v) => v.into_iter().map(f64::from).collect(),
        DataVector::I32(v) => v.into_iter().map(f64::from).collect(),
        DataVector::F32(v) => v.into_iter().map(f64::from).collect(),
        DataVector::F64(v) => v,
    }
}

impl Nc3 {
    fn open(path: &Path) -> Result<Self, ExodusError> {
        let reader = FileReader::open(path).map_err(|e| nc3_err(path, "the netCDF header", e))?;
        Ok(Self::with_reader(path, reader))
    }

    fn with_reader(path: &Path, reader: FileReader) -> Self {
        let mut me = Nc3 {
            path: path.to_path_buf(),
            reader,
            records: 0,
        };
        me.records = me.complete_records();
        me
    }

    /// Records whose last record variable can be read in full: the header's count, less the
    /// records a file cut short lacks. (Record data is interleaved, the last record variable's
    /// chunk closes each record.)
    fn complete_records(&mut self) -> usize {
        let header = self.reader.data_set().num_records().unwrap_or(0);
        let Some(last) = self
            .reader
            .data_set()
            .get_vars()
            .into_iter()
            .rev()
            .find(|v| v.is_record_var())
            .map(|v| v.name().to_string())
        else {
            return header;
        };
        if header == 0 || self.reader.read_record(&last, header - 1).is_ok() {
            return header;
        }
        // Readable records form a prefix: find its length by bisection.
        let (mut lo, mut hi) = (0usize, header - 1); // lo readable count, record hi unreadable
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.reader.read_record(&last, mid).is_ok() {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

impl Nc3 {
    /// Refuses a record variable where Exodus stores a fixed one (ids, names, connectivity):
    /// reading it whole would take as many records as the header claims, not as the file has.
    fn fixed(&self, name: &str) -> Result<(), ExodusError> {
        if self.is_record_var(name) {
            return Err(ExodusError::format(
                &self.path,
                format!("{name} is a record (time) variable, but Exodus stores it once"),
            ));
        }
        Ok(())
    }
}

impl Source for Nc3 {
    fn path(&self) -> &Path {
        &self.path
    }

    fn dim_len(&self, name: &str) -> Option<usize> {
        let ds = self.reader.data_set();
        let dim = ds.get_dim(name)?;
        if ds
            .get_unlimited_dim()
            .is_some_and(|u| u.name() == dim.name())
        {
            Some(self.records)
        } else {
            Some(dim.size())
        }
    }

    fn has_var(&self, name: &str) -> bool {
        self.reader.data_set().has_var(name)
    }

    fn var_shape(&self, name: &str) -> Option<Vec<usize>> {
        let var = self.reader.data_set().get_var(name)?;
        Some(
            var.dim_names()
                .iter()
                .map(|d| self.dim_len(d).unwrap_or(0))
                .collect(),
        )
    }

    fn is_record_var(&self, name: &str) -> bool {
        self.reader
            .data_set()
            .get_var(name)
            .is_some_and(|v| v.is_record_var())
    }

    fn num_records(&self) -> usize {
        self.records
    }

    fn read_f64(&mut self, name: &str) -> Result<Vec<f64>, ExodusError> {
        if self.is_record_var(name) {
            let mut out = Vec::new();
            for r in 0..self.records {
                out.extend(self.read_record_f64(name, r)?);
            }
            return Ok(out);
        }
        let dv = self
            .reader
            .read_var(name)
            .map_err(|e| nc3_err(&self.path, name, e))?;
        Ok(dv_f64(dv))
    }

    fn read_i64(&mut self, name: &str) -> Result<Vec<i64>, ExodusError> {
        self.fixed(name)?;
        let dv = self
            .reader
            .read_var(name)
            .map_err(|e| nc3_err(&self.path, name, e))?;
        Ok(match dv {
            DataVector::I8(v) => v.into_iter().map(i64::from).collect(),
            DataVector::U8(v) => v.into_iter().map(i64::from).collect(),
            DataVector::I16(v) => v.into_iter().map(i64::from).collect(),
            DataVector::I32(v) => v.into_iter().map(i64::from).collect(),
            DataVector::F32(v) => v.into_iter().map(|x| x as i64).collect(),
            DataVector::F64(v) => v.into_iter().map(|x| x as i64).collect(),
        })
    }

    fn read_chars(&mut self, name: &str) -> Result<Vec<u8>, ExodusError> {
        self.fixed(name)?;
        let dv = self
            .reader
            .read_var(name)
            .map_err(|e| nc3_err(&self.path, name, e))?;
        match dv {
            DataVector::U8(v) => Ok(v),
            DataVector::I8(v) => Ok(v.into_iter().map(|c| c as u8).collect()),
            _ => Err(ExodusError::format(
                &self.path,
                format!("{name} is not a character array"),
            )),
        }
    }

    fn read_record_f64(&mut self, name: &str, record: usize) -> Result<Vec<f64>, ExodusError> {
        let dv = self
            .reader
            .read_record(name, record)
            .map_err(|e| nc3_err(&self.path, &format!("{name}, record {record}"), e))?;
        Ok(dv_f64(dv))
    }

    fn var_attr_text(&self, var: &str, attr: &str) -> Option<String> {
        let a = self.reader.data_set().get_var_attr(var, attr)?;
        attr_text(a)
    }

    fn global_attr_text(&self, attr: &str) -> Option<String> {
        let a = self.reader.data_set().get_global_attr(attr)?;
        attr_text(a)
    }
}

fn attr_text(a: &netcdf3::Attribute) -> Option<String> {
    let bytes: Vec<u8> = match (a.get_u8(), a.get_i8()) {
        (Some(b), _) => b.to_vec(),
        (None, Some(b)) => b.iter().map(|&c| c as u8).collect(),
        _ => return None,
    };
    Some(clean_name(&bytes))
}

/// A stored name: up to the first NUL, blanks trimmed.
pub(crate) fn clean_name(bytes: &[u8]) -> String {
    let end = bytes.iter().position(|&c| c == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).trim().to_string()
}

/// The rows of a character array whose last dimension is the string length.
fn names(src: &mut dyn Source, var: &str) -> Result<Vec<String>, ExodusError> {
    if !src.has_var(var) {
        return Ok(Vec::new());
    }
    let shape = src.var_shape(var).unwrap_or_default();
    let width = shape.last().copied().unwrap_or(0);
    let chars = src.read_chars(var)?;
    if width == 0 {
        return Ok(Vec::new());
    }
    Ok(chars.chunks(width).map(clean_name).collect())
}

fn one_based(
    path: &Path,
    what: &str,
    v: Vec<i64>,
    limit: usize,
) -> Result<Vec<usize>, ExodusError> {
    v.into_iter()
        .map(|i| {
            if i >= 1 && (i as u64) <= limit as u64 {
                Ok(i as usize - 1)
            } else {
                Err(ExodusError::format(
                    path,
                    format!("{what} names node {i}, outside 1..={limit}"),
                ))
            }
        })
        .collect()
}

/// Reads everything through `src`.
pub(crate) fn build(src: &mut dyn Source) -> Result<ExodusFile, ExodusError> {
    let path = src.path().to_path_buf();
    let dim = |src: &dyn Source, name: &str| src.dim_len(name).unwrap_or(0);
    let mut f = ExodusFile {
        path: path.clone(),
        title: src.global_attr_text("title").unwrap_or_default(),
        num_dim: dim(src, "num_dim"),
        ..ExodusFile::default()
    };
    let n_nodes = dim(src, "num_nodes");
    let n_elem = dim(src, "num_elem");

    // Coordinates: coordx/y/z, or the old combined `coord` (num_dim, num_nodes).
    f.coords = vec![[0.0; 3]; n_nodes];
    if src.has_var("coord") && !src.has_var("coordx") {
        let all = src.read_f64("coord")?;
        for (c, chunk) in all.chunks(n_nodes.max(1)).take(3).enumerate() {
            for (p, &x) in f.coords.iter_mut().zip(chunk) {
                p[c] = x;
            }
        }
    } else {
        for (c, name) in ["coordx", "coordy", "coordz"].into_iter().enumerate() {
            if src.has_var(name) {
                let v = src.read_f64(name)?;
                for (p, x) in f.coords.iter_mut().zip(v) {
                    p[c] = x;
                }
            }
        }
    }
    f.coord_names = names(src, "coor_names")?;
    f.node_num_map = if src.has_var("node_num_map") {
        src.read_i64("node_num_map")?
    } else {
        (1..=n_nodes as i64).collect()
    };
    if f.node_num_map.len() != n_nodes {
        return Err(ExodusError::format(
            &path,
            format!(
                "node_num_map holds {} ids for {n_nodes} nodes",
                f.node_num_map.len()
            ),
        ));
    }

    // QA and info records.
    if src.has_var("qa_records") {
        let rows = names(src, "qa_records")?;
        f.qa_records = rows
            .chunks(4)
            .filter(|c| c.len() == 4)
            .map(|c| [c[0].clone(), c[1].clone(), c[2].clone(), c[3].clone()])
            .collect();
    }
    f.info_records = names(src, "info_records")?;

    // Element blocks.
    let n_blk = dim(src, "num_el_blk");
    let ids = if src.has_var("eb_prop1") {
        src.read_i64("eb_prop1")?
    } else {
        (1..=n_blk as i64).collect()
    };
    let blk_names = names(src, "eb_names")?;
    for b in 0..n_blk {
        let mut blk = ExodusBlock {
            id: ids.get(b).copied().unwrap_or(b as i64 + 1),
            name: blk_names.get(b).cloned().unwrap_or_default(),
            num_elems: dim(src, &format!("num_el_in_blk{}", b + 1)),
            nodes_per_elem: dim(src, &format!("num_nod_per_el{}", b + 1)),
            ..ExodusBlock::default()
        };
        let connect = format!("connect{}", b + 1);
        if src.has_var(&connect) {
            blk.elem_type = src.var_attr_text(&connect, "elem_type").unwrap_or_default();
            let raw = src.read_i64(&connect)?;
            blk.connectivity = one_based(&path, &connect, raw, n_nodes)?;
        }
        let attrib = format!("attrib{}", b + 1);
        if src.has_var(&attrib) {
            blk.num_attr = dim(src, &format!("num_att_in_blk{}", b + 1));
            blk.attributes = src.read_f64(&attrib)?;
            blk.attribute_names = names(src, &format!("attrib_name{}", b + 1))?;
        }
        f.blocks.push(blk);
    }
    let total: usize = f.blocks.iter().map(|b| b.num_elems).sum();
    f.elem_num_map = if src.has_var("elem_num_map") {
        src.read_i64("elem_num_map")?
    } else {
        (1..=total.max(n_elem) as i64).collect()
    };

    // Node sets.
    let n_ns = dim(src, "num_node_sets");
    let ns_ids = if src.has_var("ns_prop1") {
        src.read_i64("ns_prop1")?
    } else {
        (1..=n_ns as i64).collect()
    };
    let ns_names = names(src, "ns_names")?;
    for k in 0..n_ns {
        let var = format!("node_ns{}", k + 1);
        let nodes = if src.has_var(&var) {
            let raw = src.read_i64(&var)?;
            one_based(&path, &var, raw, n_nodes)?
        } else {
            Vec::new()
        };
        f.node_sets.push(ExodusNodeSet {
            id: ns_ids.get(k).copied().unwrap_or(k as i64 + 1),
            name: ns_names.get(k).cloned().unwrap_or_default(),
            nodes,
        });
    }

    // Frames.
    let steps = if src.has_var("time_whole") {
        src.num_records()
    } else {
        0
    };
    f.times = if steps > 0 {
        src.read_f64("time_whole")?
    } else {
        Vec::new()
    };
    f.times.truncate(steps);

    f.global_var_names = names(src, "name_glo_var")?;
    let n_glo = f.global_var_names.len();
    f.globals = vec![vec![0.0; n_glo]; steps];
    if n_glo > 0 && src.has_var("vals_glo_var") {
        for (s, row) in f.globals.iter_mut().enumerate() {
            let v = src.read_record_f64("vals_glo_var", s)?;
            for (dst, x) in row.iter_mut().zip(v) {
                *dst = x;
            }
        }
    }

    f.nodal_var_names = names(src, "name_nod_var")?;
    let n_nod = f.nodal_var_names.len();
    let old_layout = src.has_var("vals_nod_var") && !src.has_var("vals_nod_var1");
    for k in 0..n_nod {
        let mut all = Vec::with_capacity(steps * n_nodes);
        for s in 0..steps {
            let mut v = if old_layout {
                // (time_step, num_nod_var, num_nodes)
                let rec = src.read_record_f64("vals_nod_var", s)?;
                rec.get(k * n_nodes..(k + 1) * n_nodes)
                    .map(<[f64]>::to_vec)
                    .unwrap_or_default()
            } else {
                let var = format!("vals_nod_var{}", k + 1);
                if src.has_var(&var) {
                    src.read_record_f64(&var, s)?
                } else {
                    Vec::new()
                }
            };
            v.resize(n_nodes, 0.0);
            all.extend(v);
        }
        f.nodal.push(all);
    }

    f.element_var_names = names(src, "name_elem_var")?;
    for k in 0..f.element_var_names.len() {
        let mut per_block = Vec::with_capacity(n_blk);
        for (b, blk) in f.blocks.iter().enumerate() {
            let var = format!("vals_elem_var{}eb{}", k + 1, b + 1);
            if src.has_var(&var) && src.is_record_var(&var) {
                let mut all = Vec::with_capacity(steps * blk.num_elems);
                for s in 0..steps {
                    let mut v = src.read_record_f64(&var, s)?;
                    v.resize(blk.num_elems, 0.0);
                    all.extend(v);
                }
                per_block.push(Some(all));
            } else {
                per_block.push(None);
            }
        }
        f.element.push(per_block);
    }
    Ok(f)
}
