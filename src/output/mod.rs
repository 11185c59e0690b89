//! Output streams: every top-level list whose name contains `Output` (spec §10.1), each with
//! its own file, variables, frequency and step range. A stream whose variables are all global
//! goes to `<Output Filename>.h` with a one-point dummy mesh, as Peridigm writes it (spec §10.2);
//! any other to `<Output Filename>.e`. Every stream also writes `<Output Filename>.csv`, one row
//! per frame with the time and every global value (see [`csv`]); `Output Format: ASCII` adds a
//! CDL text rendition of the Exodus file ([`crate::exodus::cdl`]).
use std::path::{Path, PathBuf};

use crate::deck::{DeckError, ParamList, Span, Value};

pub mod bonds_vtp;
pub mod compute;
pub mod csv;
pub mod exodus;
pub mod fields;
pub mod globals;
pub mod hypoelastic_fields;
pub mod interfaces;
pub mod rerun;

pub use compute::ComputeClasses;
pub use fields::Field;
pub use globals::GlobalQuantity;

const OUTPUT_KEYS: &[&str] = &[
    "Output File Type",
    "Output Format",
    "Output Filename",
    "Output Frequency",
    "Initial Output Step",
    "Final Output Step",
    "Parallel Write",
    "Bond Family",
    "Output Variables",
    // DLR fork; `false` (its default) is accepted, `true` is exit 3 (`world::dlr_fork`).
    "Write After Damage",
];

/// Why an output stream could not be written. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The Exodus file.
    #[error(transparent)]
    Exodus(#[from] crate::exodus::ExodusError),
    /// The CSV or CDL file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
}

/// One requested output variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variable {
    /// A point variable (nodal vector or element scalar).
    Point(Field),
    /// One component of a vector or tensor point field, asked for by its output name
    /// (`DisplacementX`, `Deformation_GradientXY`): index into X, Y, Z or
    /// [`fields::TENSOR_COMPONENTS`]. Written alone, under that name, where the whole field
    /// writes it (nodal for vectors, element for tensors).
    Component(Field, usize),
    /// A global quantity.
    Global(GlobalQuantity),
    /// The compute class of this index in [`ComputeClasses`].
    Compute(usize),
    /// `Bond_Damage`: the bonds, written beside the Exodus file (see [`bonds_vtp`]).
    BondDamage,
}

impl Variable {
    /// The point field its values are computed from: the field itself, or the one a global
    /// sums (a distributed run gathers these from the ranks).
    pub fn point_field(&self) -> Option<Field> {
        match self {
            Variable::Point(f) | Variable::Component(f, _) => Some(*f),
            Variable::Global(g) => g.field(),
            Variable::Compute(_) | Variable::BondDamage => None,
        }
    }
}

/// `Output Format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The Exodus file only.
    Binary,
    /// The Exodus file and its CDL text rendition `<file>.cdl`.
    Ascii,
}

/// One output stream as the deck describes it.
#[derive(Debug, Clone)]
pub struct OutputSettings {
    /// Deck name of the list (`Output`, `Output1`, …).
    pub list_name: String,
    /// Where the list is (for messages).
    pub span: Span,
    /// File to write: `<Output Filename>.e`, or `.h` when every variable is global.
    pub path: PathBuf,
    /// The CSV time series next to it.
    pub csv_path: PathBuf,
    /// `Output Format`.
    pub format: Format,
    /// `Output Frequency` (≤ 0: never write, Peridigm's default −1).
    pub frequency: i64,
    /// `Initial Output Step` (default 1).
    pub initial_step: i64,
    /// `Final Output Step` (default INT_MAX − 1).
    pub final_step: i64,
    /// Requested variables in deck order.
    pub variables: Vec<Variable>,
}

impl OutputSettings {
    /// Whether the `counter`-th call of write (1 for the initial state) writes a frame
    /// (spec §10.4).
    pub fn writes(&self, counter: i64) -> bool {
        self.frequency > 0
            && (counter - 1) % self.frequency == 0
            && counter >= self.initial_step
            && counter <= self.final_step + 1
    }

    /// The point variables (whole or one component), in deck order.
    pub fn fields(&self) -> impl Iterator<Item = Field> + '_ {
        self.variables.iter().filter_map(|v| match v {
            Variable::Point(f) | Variable::Component(f, _) => Some(*f),
            _ => None,
        })
    }

    /// Whether every variable is global, so the stream goes to a `.h` file (spec §10.2; an
    /// empty list counts, as in Peridigm's `OutputManager_ExodusII`).
    pub fn globals_only(&self) -> bool {
        self.fields().next().is_none()
    }

    /// The CDL text file of an ASCII stream.
    pub fn cdl_path(&self) -> Option<PathBuf> {
        (self.format == Format::Ascii).then(|| {
            let mut name = self.path.as_os_str().to_owned();
            name.push(".cdl");
            PathBuf::from(name)
        })
    }
}

/// Reads every output list of the deck. Two lists may not write the same file; when two share
/// an `Output Filename` (an `.e` and a `.h`, as in Users Guide §3.11.1.2), their CSV files are
/// named after the whole file (`name.e.csv`, `name.h.csv`).
///
/// # Errors
/// Unknown keys or variables, formats and options of later issues (`Unsupported`), two lists
/// writing one file.
pub fn output_settings(
    deck: &ParamList,
    out_dir: &Path,
    computes: &ComputeClasses,
    loaded: Option<&'static str>,
    warnings: &mut Vec<String>,
) -> Result<Vec<OutputSettings>, DeckError> {
    let mut out: Vec<(OutputSettings, String)> = Vec::new();
    for list in deck.sublists().filter(|l| l.name.contains("Output")) {
        let (s, base) = settings(list, out_dir, computes, loaded, warnings)?;
        if let Some((other, _)) = out.iter().find(|(o, _)| o.path == s.path) {
            return Err(DeckError::invalid(
                list.span_of("Output Filename"),
                "Output Filename",
                format!(
                    "`{}` already writes {}; give each output list its own Output Filename",
                    other.list_name,
                    s.path.display()
                ),
            ));
        }
        out.push((s, base));
    }
    let shared: Vec<bool> = out
        .iter()
        .map(|(_, b)| out.iter().filter(|(_, o)| o == b).count() > 1)
        .collect();
    Ok(out
        .into_iter()
        .zip(shared)
        .map(|((mut s, base), shared)| {
            s.csv_path = if shared {
                let mut name = s.path.as_os_str().to_owned();
                name.push(".csv");
                PathBuf::from(name)
            } else {
                out_dir.join(format!("{base}.csv"))
            };
            s
        })
        .collect())
}

fn settings(
    list: &ParamList,
    out_dir: &Path,
    computes: &ComputeClasses,
    loaded: Option<&'static str>,
    warnings: &mut Vec<String>,
) -> Result<(OutputSettings, String), DeckError> {
    crate::world::dlr_fork::unsupported_key("Output", list)?;
    list.check_keys_strict(OUTPUT_KEYS)?;
    if let Some(t) = list.str("Output File Type")?
        && !t.eq_ignore_ascii_case("ExodusII")
    {
        return Err(DeckError::invalid(
            list.span_of("Output File Type"),
            "Output File Type",
            format!("only \"ExodusII\" exists, found \"{t}\""),
        ));
    }
    let format = match list.str("Output Format")? {
        None => Format::Binary,
        Some(f) if f.eq_ignore_ascii_case("BINARY") => Format::Binary,
        Some(f) if f.eq_ignore_ascii_case("ASCII") => Format::Ascii,
        Some(f) => {
            return Err(DeckError::invalid(
                list.span_of("Output Format"),
                "Output Format",
                format!("must be \"BINARY\" or \"ASCII\", found \"{f}\""),
            ));
        }
    };
    if list.bool("Bond Family")? == Some(true) {
        return Err(DeckError::unsupported(
            list.span_of("Bond Family"),
            "Bond Family",
            "not yet implemented",
        ));
    }
    list.bool("Parallel Write")?;
    let base: String = list
        .str("Output Filename")?
        .unwrap_or("dump")
        .chars()
        .map(|c| if c == '.' || c == ' ' { '_' } else { c })
        .collect();
    if base.trim().is_empty() {
        return Err(DeckError::invalid(
            list.span_of("Output Filename"),
            "Output Filename",
            format!("must name the output files (`<name>.e` and `<name>.csv`), found \"{base}\""),
        ));
    }
    let variables = match list.sublist("Output Variables")? {
        Some(v) => variables(v, computes, loaded, warnings)?,
        None => Vec::new(),
    };
    let mut s = OutputSettings {
        list_name: list.name.clone(),
        span: list.span.clone(),
        path: PathBuf::new(),
        csv_path: PathBuf::new(),
        format,
        frequency: list.i64("Output Frequency")?.unwrap_or(-1),
        initial_step: list.i64("Initial Output Step")?.unwrap_or(1),
        final_step: list
            .i64("Final Output Step")?
            .unwrap_or(i32::MAX as i64 - 1),
        variables,
    };
    let ext = if s.globals_only() { "h" } else { "e" };
    s.path = out_dir.join(format!("{base}.{ext}"));
    Ok((s, base))
}

/// The vector or tensor field and component index an output name like `DisplacementX` or
/// `Cauchy_StressYZ` names (case-insensitive, as every variable name here).
fn component_of(name: &str) -> Option<(Field, &'static str, usize)> {
    fields::FIELDS.iter().find_map(|&(n, f)| {
        let suffixes: &[&str] = match f.layout() {
            fields::Layout::NodalVector => &fields::VECTOR_COMPONENTS,
            fields::Layout::ElementTensor => &fields::TENSOR_COMPONENTS,
            _ => return None,
        };
        let (head, tail) = name.split_at_checked(n.len())?;
        if !head.eq_ignore_ascii_case(n) {
            return None;
        }
        let c = suffixes.iter().position(|s| s.eq_ignore_ascii_case(tail))?;
        Some((f, n, c))
    })
}

fn variables(
    list: &ParamList,
    computes: &ComputeClasses,
    loaded: Option<&'static str>,
    warnings: &mut Vec<String>,
) -> Result<Vec<Variable>, DeckError> {
    let mut out = Vec::new();
    // Where the first single component was asked for, and the names of all of them.
    let mut components: Option<(Span, Vec<String>)> = None;
    for entry in list.entries() {
        // Peridigm ignores the boolean (spec §10.1, Appendix A.21); users expect `false` to
        // leave the variable out, so it does here.
        match entry.value {
            Value::Bool(false) => continue,
            Value::Bool(true) => {}
            _ => {
                return Err(DeckError::invalid(
                    &entry.span,
                    &entry.name,
                    "an output variable takes true or false",
                ));
            }
        }
        let name = entry.name.trim();
        if name.eq_ignore_ascii_case("Bond_Damage") {
            if !out.contains(&Variable::BondDamage) {
                out.push(Variable::BondDamage);
            }
            continue;
        }
        let found = fields::FIELDS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, f)| Variable::Point(*f))
            .or_else(|| {
                globals::GLOBALS
                    .iter()
                    .find(|(n, _)| n.eq_ignore_ascii_case(name))
                    .map(|(_, g)| Variable::Global(*g))
            })
            .or_else(|| computes.find(name).map(Variable::Compute))
            // The `Data Loader` field, by its exact name as Peridigm's field manager.
            .or_else(|| {
                loaded
                    .filter(|n| *n == name)
                    .map(|n| Variable::Point(Field::Loaded(n)))
            });
        if let Some(v) = found {
            if let Variable::Point(f) = v {
                // The whole field writes every component: single ones asked for earlier go.
                out.retain(|w| !matches!(w, Variable::Component(g, _) if *g == f));
            }
            if !out.contains(&v) {
                out.push(v);
            }
            continue;
        }
        // One component of a vector or tensor. The Peridigm versions whose correspondence
        // models kept each tensor component as a scalar field of its own (`Deformation_GradientXX`,
        // … in `Peridigm_CorrespondenceMaterial.cpp` before the FULL_TENSOR fields) wrote it as
        // that element variable, which the ElasticPlasticCorrespondenceFullyPrescribedTension
        // gold holds; current Peridigm's `FieldManager::getFieldId(label)` knows only the whole
        // field. The component is written under the same name and relation as the whole field
        // would write it (`OutputManager_ExodusII`: label + X/Y/Z nodal, label + XX…ZZ element).
        if let Some((f, field_name, c)) = component_of(name) {
            components
                .get_or_insert_with(|| (entry.span.clone(), Vec::new()))
                .1
                .push(format!(
                    "{field_name}{}",
                    match f.layout() {
                        fields::Layout::NodalVector => fields::VECTOR_COMPONENTS[c],
                        _ => fields::TENSOR_COMPONENTS[c],
                    }
                ));
            let v = Variable::Component(f, c);
            if !out.contains(&v) && !out.contains(&Variable::Point(f)) {
                out.push(v);
            }
            continue;
        }
        if let Some(n) = fields::BOND_FIELDS
            .iter()
            .find(|n| n.eq_ignore_ascii_case(name))
        {
            return Err(DeckError::invalid(
                &entry.span,
                &entry.name,
                format!(
                    "{n} is a bond field (one value per bond), and Peridigm's Exodus output cannot write bond fields; it is kept as state (and in restart files) but cannot be an output variable"
                ),
            ));
        }
        if let Some(n) = fields::UNWRITTEN_FIELDS
            .iter()
            .find(|n| n.eq_ignore_ascii_case(name))
        {
            return Err(DeckError::unsupported(
                &entry.span,
                &format!("Output Variables: {n}"),
                "not implemented in this build",
            ));
        }
        if let Some(e) = crate::world::dlr_fork::unsupported("Output Variables", name, &entry.span)
        {
            return Err(e);
        }
        let known: Vec<&str> = fields::FIELDS
            .iter()
            .map(|(n, _)| *n)
            .chain(globals::GLOBALS.iter().map(|(n, _)| *n))
            .chain(computes.labels())
            .chain(["Bond_Damage"])
            .collect();
        return Err(DeckError::UnknownName {
            span: entry.span.clone(),
            key: entry.name.clone(),
            what: "output variable (or compute-class Output Label)".into(),
            name: entry.name.clone(),
            suggestion: crate::deck::suggest(name, known.iter().copied()).map(str::to_string),
            valid: known.iter().map(|n| n.to_string()).collect(),
        });
    }
    if let Some((span, names)) = components {
        warnings.push(format!(
            "{span}: `{}` asks for {} single component{} of vector or tensor fields ({}): each is written alone under that name, nodal for a vector and element for a tensor, as the Peridigm versions with per-component fields wrote them; current Peridigm knows only the whole fields (`Deformation_Gradient`, `Displacement`, …), which write every component",
            list.path,
            names.len(),
            if names.len() == 1 { "" } else { "s" },
            names.join(", ")
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn freq(f: i64) -> OutputSettings {
        OutputSettings {
            list_name: "Output".into(),
            span: Span::new(std::sync::Arc::from(Path::new("deck.yaml")), 1, 1),
            path: PathBuf::from("x.e"),
            csv_path: PathBuf::from("x.csv"),
            format: Format::Binary,
            frequency: f,
            initial_step: 1,
            final_step: i32::MAX as i64 - 1,
            variables: vec![],
        }
    }

    #[test]
    fn frequency_writes_the_initial_state_then_every_f_steps() {
        let s = freq(1000);
        assert!(s.writes(1));
        assert!(!s.writes(2));
        assert!(s.writes(1001));
        assert!(!freq(-1).writes(1));
    }
}
