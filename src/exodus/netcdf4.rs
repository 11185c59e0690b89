//! netCDF-4 (HDF5) Exodus files through the `netcdf` crate and the system libnetcdf (cargo
//! feature `netcdf`). Spec §10.2 notes that newer Exodus builds may write netCDF-4 by default;
//! this backend lets such files be read like the CDF-2 golds. It feeds the same
//! [`build`](super::read::build) as the classic reader.

use std::path::{Path, PathBuf};

use netcdf::{AttributeValue, Extent};

use super::ExodusError;
use super::read::{Source, clean_name};

pub(crate) struct Nc4 {
    path: PathBuf,
    file: netcdf::File,
}

fn nc_err(path: &Path, what: &str, e: netcdf::Error) -> ExodusError {
    ExodusError::format(path, format!("reading {what}: {e}"))
}

impl Nc4 {
    pub(crate) fn open(path: &Path) -> Result<Self, ExodusError> {
        let file = netcdf::open(path).map_err(|e| nc_err(path, "the netCDF-4 file", e))?;
        Ok(Nc4 {
            path: path.to_path_buf(),
            file,
        })
    }

    fn var(&self, name: &str) -> Result<netcdf::Variable<'_>, ExodusError> {
        self.file
            .variable(name)
            .ok_or_else(|| ExodusError::format(&self.path, format!("no variable {name}")))
    }

    fn unlimited_len(&self) -> usize {
        self.file
            .dimensions()
            .find(|d| d.is_unlimited())
            .map_or(0, |d| d.len())
    }
}

fn text_of(v: AttributeValue) -> Option<String> {
    match v {
        AttributeValue::Str(s) => Some(clean_name(s.as_bytes())),
        AttributeValue::Strs(s) => s.first().map(|s| clean_name(s.as_bytes())),
        AttributeValue::Uchars(b) => Some(clean_name(&b)),
        AttributeValue::Schars(b) => {
            Some(clean_name(&b.iter().map(|&c| c as u8).collect::<Vec<_>>()))
        }
        _ => None,
    }
}

impl Source for Nc4 {
    fn path(&self) -> &Path {
        &self.path
    }

    fn dim_len(&self, name: &str) -> Option<usize> {
        self.file.dimension_len(name)
    }

    fn has_var(&self, name: &str) -> bool {
        self.file.variable(name).is_some()
    }

    fn var_shape(&self, name: &str) -> Option<Vec<usize>> {
        let v = self.file.variable(name)?;
        Some(v.dimensions().iter().map(|d| d.len()).collect())
    }

    fn is_record_var(&self, name: &str) -> bool {
        self.file
            .variable(name)
            .and_then(|v| v.dimensions().first().map(|d| d.is_unlimited()))
            .unwrap_or(false)
    }

    fn num_records(&self) -> usize {
        self.unlimited_len()
    }

    fn read_f64(&mut self, name: &str) -> Result<Vec<f64>, ExodusError> {
        self.var(name)?
            .get_values::<f64, _>(..)
            .map_err(|e| nc_err(&self.path, name, e))
    }

    fn read_i64(&mut self, name: &str) -> Result<Vec<i64>, ExodusError> {
        self.var(name)?
            .get_values::<i64, _>(..)
            .map_err(|e| nc_err(&self.path, name, e))
    }

    fn read_chars(&mut self, name: &str) -> Result<Vec<u8>, ExodusError> {
        self.var(name)?
            .get_raw_values(..)
            .map_err(|e| nc_err(&self.path, name, e))
    }

    fn read_record_f64(&mut self, name: &str, record: usize) -> Result<Vec<f64>, ExodusError> {
        let var = self.var(name)?;
        let mut ext: Vec<Extent> = vec![Extent::Index(record)];
        ext.extend(std::iter::repeat_n(
            Extent::from(..),
            var.dimensions().len().saturating_sub(1),
        ));
        var.get_values::<f64, _>(ext)
            .map_err(|e| nc_err(&self.path, &format!("{name}, record {record}"), e))
    }

    fn var_attr_text(&self, var: &str, attr: &str) -> Option<String> {
        let v = self.file.variable(var)?;
        text_of(v.attribute_value(attr)?.ok()?)
    }

    fn global_attr_text(&self, attr: &str) -> Option<String> {
        text_of(self.file.attribute(attr)?.value().ok()?)
    }
}
