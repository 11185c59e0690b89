//! A CDL text rendition of a netCDF classic file, laid out as `ncdump` prints it (Unidata's
//! netCDF Users Guide, "CDL syntax"): dimensions, variables with their attributes, global
//! attributes, then every variable's data. `Output Format: ASCII` writes it next to the Exodus
//! file so the results can be read in any text editor.
//!
//! Doubles are printed with the shortest digits that read back to the same value (`ncdump`
//! prints 15 significant digits); floats carry `ncdump`'s `f` suffix; character arrays print one
//! NUL-trimmed string per row of their last dimension.
use std::fmt::Write;
use std::path::Path;

use netcdf3::{DataType, DataVector, FileReader};

use super::ExodusError;
use crate::output::csv::format_number;

/// The CDL text of the file at `path`.
///
/// # Errors
/// The file cannot be read as netCDF classic.
pub fn dump(path: &Path) -> Result<String, ExodusError> {
    let fmt_err = |e: netcdf3::ReadError| ExodusError::format(path, format!("{e:?}"));
    let mut reader = FileReader::open(path).map_err(fmt_err)?;
    struct Var {
        name: String,
        data_type: DataType,
        dims: String,
        row: usize,
        attrs: Vec<(String, String)>,
    }
    let (dims, vars, globals) = {
        let ds = reader.data_set();
        let dims: Vec<(String, usize, bool)> = ds
            .get_dims()
            .iter()
            .map(|d| (d.name(), d.size(), d.is_unlimited()))
            .collect();
        let vars: Vec<Var> = ds
            .get_vars()
            .iter()
            .map(|v| Var {
                name: v.name().to_string(),
                data_type: v.data_type(),
                dims: v.dim_names().join(", "),
                row: v.get_dims().last().map_or(1, |d| d.size().max(1)),
                attrs: v
                    .get_attrs()
                    .iter()
                    .map(|a| (a.name().to_string(), attr_value(a)))
                    .collect(),
            })
            .collect();
        let globals: Vec<(String, String)> = ds
            .get_global_attrs()
            .iter()
            .map(|a| (a.name().to_string(), attr_value(a)))
            .collect();
        (dims, vars, globals)
    };
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut out = String::new();
    let w = &mut out;
    // `write!` into a String cannot fail.
    let _ = writeln!(w, "netcdf {name} {{");
    let _ = writeln!(w, "dimensions:");
    for (name, size, unlimited) in &dims {
        if *unlimited {
            let _ = writeln!(w, "\t{name} = UNLIMITED ; // ({size} currently)");
        } else {
            let _ = writeln!(w, "\t{name} = {size} ;");
        }
    }
    let _ = writeln!(w, "variables:");
    for v in &vars {
        let _ = writeln!(w, "\t{} {}({}) ;", type_name(&v.data_type), v.name, v.dims);
        for (a, value) in &v.attrs {
            let _ = writeln!(w, "\t\t{}:{a} = {value} ;", v.name);
        }
    }
    if !globals.is_empty() {
        let _ = writeln!(w, "\n// global attributes:");
        for (a, value) in &globals {
            let _ = writeln!(w, "\t\t:{a} = {value} ;");
        }
    }
    let _ = writeln!(w, "data:");
    for v in &vars {
        let data = reader.read_var(&v.name).map_err(fmt_err)?;
        let row = v.row;
        let items: Vec<String> = match &data {
            DataVector::U8(b) => b
                .chunks(row)
                .map(|r| {
                    let end = r.iter().position(|&c| c == 0).unwrap_or(r.len());
                    quote(&String::from_utf8_lossy(&r[..end]))
                })
                .collect(),
            DataVector::I8(x) => x.iter().map(|x| x.to_string()).collect(),
            DataVector::I16(x) => x.iter().map(|x| x.to_string()).collect(),
            DataVector::I32(x) => x.iter().map(|x| x.to_string()).collect(),
            DataVector::F32(x) => x.iter().map(|x| format!("{x}f")).collect(),
            DataVector::F64(x) => x.iter().map(|&x| format_number(x)).collect(),
        };
        let _ = write!(w, "\n {} =", v.name);
        if v.data_type == DataType::U8 {
            let _ = write!(w, "\n  {}", items.join(",\n  "));
        } else {
            let mut line = 0usize;
            for (k, item) in items.iter().enumerate() {
                let sep = if k + 1 < items.len() { "," } else { "" };
                if line + item.len() + 2 > 80 {
                    let _ = write!(w, "\n   ");
                    line = 3;
                }
                let _ = write!(w, " {item}{sep}");
                line += item.len() + 2;
            }
            if items.is_empty() {
                let _ = write!(w, " _");
            }
        }
        let _ = writeln!(w, " ;");
    }
    let _ = writeln!(w, "}}");
    Ok(out)
}

fn type_name(t: &DataType) -> &'static str {
    match t {
        DataType::I8 => "byte",
        DataType::U8 => "char",
        DataType::I16 => "short",
        DataType::I32 => "int",
        DataType::F32 => "float",
        DataType::F64 => "double",
    }
}

fn quote(s: &str) -> String {
    let mut q = String::with_capacity(s.len() + 2);
    q.push('"');
    for c in s.chars() {
        match c {
            '"' => q.push_str("\\\""),
            '\\' => q.push_str("\\\\"),
            '\n' => q.push_str("\\n"),
            c => q.push(c),
        }
    }
    q.push('"');
    q
}

fn attr_value(a: &netcdf3::Attribute) -> String {
    if let Some(b) = a.get_u8() {
        let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
        return quote(&String::from_utf8_lossy(&b[..end]));
    }
    let list: Vec<String> = if let Some(x) = a.get_i32() {
        x.iter().map(|x| x.to_string()).collect()
    } else if let Some(x) = a.get_f32() {
        x.iter().map(|x| format!("{x}f")).collect()
    } else if let Some(x) = a.get_f64() {
        x.iter().map(|&x| format_number(x)).collect()
    } else if let Some(x) = a.get_i16() {
        x.iter().map(|x| format!("{x}s")).collect()
    } else if let Some(x) = a.get_i8() {
        x.iter().map(|x| format!("{x}b")).collect()
    } else {
        Vec::new()
    };
    list.join(", ")
}
