//! An exodiff-style comparer of two Exodus files under a Peridigm `.comp` command file, the check
//! Peridigm's regression tests make (`exodiff -stat -f case.comp case.e case_gold.e`,
//! `peridigm-cases/CATALOGUE.md` §1; what the files hold: spec §10.2).
//!
//! What is compared, as exodiff does by default:
//! * nodes and elements are paired through `node_num_map` and `elem_num_map` (exodiff's
//!   `-match_ids`), not by position, so a result may list its points in another order than the
//!   gold; maps whose ids differ are a failure;
//! * the number of time steps must match (unless only the last step is compared), and times are
//!   compared under the `TIME STEPS` tolerance;
//! * coordinates are always compared, under `COORDINATES` (default absolute 1e-6);
//! * global, nodal and element variables only where the `.comp` has a section for them: the
//!   names listed, or every variable of that kind where none is listed; a listed variable
//!   missing from either file, or (for a section without names) a variable only one file has,
//!   is a failure naming it. Element variables are compared where both files hold them; an
//!   element holding a value in one file only is a failure.
//!
//! The difference measures are those of [`Tolerance`]: absolute |a−b|, relative
//! |a−b|/max(|a|,|b|), and so on; values both at or below the floor are equal; NaN always differs.
//! Node-set and block differences are not checked (exodiff only warns about them).

pub mod comp_file;

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

pub use comp_file::{CompFile, Tolerance, ToleranceKind, VariableSection, VariableSpec};

use crate::exodus::{ExodusError, ExodusFile, read_exodus};

/// How to compare.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CompareOptions {
    /// Compare the last time step of each file only (exodiff `-steps last`, used by Peridigm's
    /// restart test); the step counts may then differ.
    pub last_step_only: bool,
}

/// The outcome of a comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareReport {
    /// No row failed and no problem was found.
    pub passed: bool,
    /// One row per quantity compared: coordinates, time, each variable.
    pub rows: Vec<CompareRow>,
    /// Failures that are not a difference of values: step counts, id maps, missing variables.
    pub problems: Vec<String>,
}

/// The worst difference of one quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareRow {
    /// `"coordinates"`, `"time"`, `"global"`, `"nodal"` or `"element"`.
    pub category: &'static str,
    pub name: String,
    /// Worst difference in the tolerance's measure (NaN where a value is NaN).
    pub worst: f64,
    /// e.g. `"absolute 1e-9"`.
    pub tolerance: String,
    /// Where the worst difference is, e.g. `"step 6, id 3"` (1-based step, gold's id); `"-"`
    /// where every value is equal.
    pub at: String,
    pub passed: bool,
}

/// Why a comparison could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// One of the Exodus files cannot be read.
    #[error(transparent)]
    Read(#[from] ExodusError),
    /// The `.comp` file cannot be read.
    #[error("{}: {source}", path.display())]
    CompIo {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A `.comp` line cannot be understood.
    #[error("{}:{line}: {message}", path.display())]
    CompFile {
        path: PathBuf,
        line: usize,
        message: String,
    },
}

/// Reads both files and the `.comp` file and compares them; see the module documentation.
pub fn compare_files(
    result: &Path,
    gold: &Path,
    comp: &Path,
    opts: &CompareOptions,
) -> Result<CompareReport, CompareError> {
    let comp = CompFile::read(comp)?;
    let result = read_exodus(result)?;
    let gold = read_exodus(gold)?;
    Ok(compare(&result, &gold, &comp, opts))
}

/// As [`compare_files`] for a result written as several files (one per output list of a run):
/// they are joined in the order given, as Peridigm's regression scripts join them with SEACAS
/// `conjoin` before exodiff ([`crate::exodus::conjoin`]). One file is compared as it is.
///
/// # Errors
/// A file cannot be read, or the results are not parts of one model.
pub fn compare_joined_files(
    results: &[PathBuf],
    gold: &Path,
    comp: &Path,
    opts: &CompareOptions,
) -> Result<CompareReport, CompareError> {
    let comp = CompFile::read(comp)?;
    let parts = results
        .iter()
        .map(|r| read_exodus(r))
        .collect::<Result<Vec<_>, _>>()?;
    let result = crate::exodus::conjoin::conjoin(parts)?;
    let gold = read_exodus(gold)?;
    Ok(compare(&result, &gold, &comp, opts))
}

/// Compares `result` against `gold` under `comp`.
pub fn compare(
    result: &ExodusFile,
    gold: &ExodusFile,
    comp: &CompFile,
    opts: &CompareOptions,
) -> CompareReport {
    let mut c = Comparison {
        result,
        gold,
        rows: Vec::new(),
        problems: Vec::new(),
    };
    let steps = c.pair_steps(opts.last_step_only);
    let nodes = c.pair_ids("node", &result.node_num_map, &gold.node_num_map);
    let elems = c.pair_ids("element", &result.elem_num_map, &gold.elem_num_map);
    c.times(&steps, comp.time);
    if let Some(nodes) = &nodes {
        c.coordinates(nodes, comp.coordinates);
    }
    if let Some(section) = &comp.global {
        c.globals(section, &steps);
    }
    if let Some(section) = &comp.nodal {
        if let Some(nodes) = &nodes {
            c.nodal(section, &steps, nodes);
        } else {
            c.problems
                .push("nodal variables not compared: the node ids do not pair up".into());
        }
    }
    if let Some(section) = &comp.element {
        if let Some(elems) = &elems {
            c.element(section, &steps, elems);
        } else {
            c.problems
                .push("element variables not compared: the element ids do not pair up".into());
        }
    }
    let passed = c.problems.is_empty() && c.rows.iter().all(|r| r.passed);
    CompareReport {
        passed,
        rows: c.rows,
        problems: c.problems,
    }
}

struct Comparison<'a> {
    result: &'a ExodusFile,
    gold: &'a ExodusFile,
    rows: Vec<CompareRow>,
    problems: Vec<String>,
}

/// Running worst difference.
struct Worst {
    value: f64,
    step: Option<usize>,
    id: Option<i64>,
}

impl Worst {
    fn new() -> Self {
        Worst {
            value: 0.0,
            step: None,
            id: None,
        }
    }

    fn see(&mut self, measure: f64, step: Option<usize>, id: Option<i64>) {
        let worse = if measure.is_nan() {
            !self.value.is_nan()
        } else {
            measure > self.value
        };
        if worse {
            *self = Worst {
                value: measure,
                step,
                id,
            };
        }
    }

    fn at(&self) -> String {
        match (self.step, self.id) {
            _ if self.value == 0.0 => "-".into(),
            (Some(s), Some(id)) => format!("step {}, id {id}", s + 1),
            (Some(s), None) => format!("step {}", s + 1),
            (None, Some(id)) => format!("id {id}"),
            (None, None) => "-".into(),
        }
    }
}

/// Index of `name` in `names`, case-insensitively.
fn find(names: &[String], name: &str) -> Option<usize> {
    names.iter().position(|n| n.eq_ignore_ascii_case(name))
}

impl Comparison<'_> {
    fn row(&mut self, category: &'static str, name: &str, tol: Tolerance, worst: &Worst) {
        self.rows.push(CompareRow {
            category,
            name: name.to_string(),
            worst: worst.value,
            tolerance: tol.to_string(),
            at: worst.at(),
            passed: !tol.fails(worst.value),
        });
    }

    /// (result step, gold step) pairs.
    fn pair_steps(&mut self, last_only: bool) -> Vec<(usize, usize)> {
        let (rn, gn) = (self.result.num_steps(), self.gold.num_steps());
        if last_only {
            return match (rn, gn) {
                (0, 0) => Vec::new(),
                (0, _) | (_, 0) => {
                    self.problems.push(format!(
                        "time steps: the result has {rn}, the gold {gn}: no last step to compare"
                    ));
                    Vec::new()
                }
                _ => vec![(rn - 1, gn - 1)],
            };
        }
        if rn != gn {
            self.problems.push(format!(
                "time steps: the result has {rn}, the gold {gn} (the first {} are compared)",
                rn.min(gn)
            ));
        }
        (0..rn.min(gn)).map(|s| (s, s)).collect()
    }

    /// For each gold entry, the index of the result entry with the same id.
    fn pair_ids(&mut self, what: &str, result: &[i64], gold: &[i64]) -> Option<Vec<usize>> {
        if result.len() != gold.len() {
            self.problems.push(format!(
                "{what}s: the result has {}, the gold {}",
                result.len(),
                gold.len()
            ));
            return None;
        }
        if result == gold {
            return Some((0..gold.len()).collect());
        }
        let mut at = HashMap::with_capacity(result.len());
        for (i, &id) in result.iter().enumerate() {
            if at.insert(id, i).is_some() {
                self.problems
                    .push(format!("{what} id {id} appears twice in the result"));
                return None;
            }
        }
        let mut pairs = Vec::with_capacity(gold.len());
        for &id in gold {
            match at.get(&id) {
                Some(&i) => pairs.push(i),
                None => {
                    self.problems
                        .push(format!("{what} id {id} of the gold is not in the result"));
                    return None;
                }
            }
        }
        Some(pairs)
    }

    fn times(&mut self, steps: &[(usize, usize)], tol: Tolerance) {
        if steps.is_empty() {
            return;
        }
        let mut w = Worst::new();
        for &(rs, gs) in steps {
            w.see(
                tol.measure(self.result.times[rs], self.gold.times[gs]),
                Some(gs),
                None,
            );
        }
        self.row("time", "time", tol, &w);
    }

    fn coordinates(&mut self, nodes: &[usize], tol: Tolerance) {
        let dims = match self.gold.num_dim {
            1..=3 => self.gold.num_dim,
            _ => 3,
        };
        for (c, name) in ["x", "y", "z"].into_iter().enumerate().take(dims) {
            let mut w = Worst::new();
            for (g, &r) in nodes.iter().enumerate() {
                w.see(
                    tol.measure(self.result.coords[r][c], self.gold.coords[g][c]),
                    None,
                    Some(self.gold.node_num_map[g]),
                );
            }
            self.row("coordinates", name, tol, &w);
        }
    }

    /// The variables a section selects: (name, tolerance, result index, gold index); names
    /// missing from a file become problems.
    fn select(
        &mut self,
        kind: &str,
        section: &VariableSection,
        result: &[String],
        gold: &[String],
    ) -> Vec<(String, Tolerance, usize, usize)> {
        let mut out = Vec::new();
        let mut seen: Vec<String> = Vec::new();
        let mut wanted: Vec<(String, Option<usize>)> = Vec::new();
        if section.all {
            for name in result.iter().chain(gold) {
                wanted.push((name.clone(), None));
            }
        }
        for v in &section.variables {
            wanted.push((v.name.clone(), Some(v.line)));
        }
        for (name, line) in wanted {
            let key = name.to_ascii_lowercase();
            if seen.contains(&key) || section.is_excluded(&name) {
                continue;
            }
            seen.push(key);
            let listed = line
                .map(|l| format!(" (line {l} of the .comp file)"))
                .unwrap_or_default();
            match (find(result, &name), find(gold, &name)) {
                (Some(r), Some(g)) => {
                    out.push((gold[g].clone(), section.tolerance_for(&name), r, g))
                }
                (None, Some(_)) => self.problems.push(format!(
                    "{kind} variable {name}{listed} is in the gold but not in the result"
                )),
                (Some(_), None) => self.problems.push(format!(
                    "{kind} variable {name}{listed} is in the result but not in the gold"
                )),
                (None, None) => self
                    .problems
                    .push(format!("{kind} variable {name}{listed} is in neither file")),
            }
        }
        out
    }

    fn globals(&mut self, section: &VariableSection, steps: &[(usize, usize)]) {
        let (result, gold) = (self.result, self.gold);
        let vars = self.select(
            "global",
            section,
            &result.global_var_names,
            &gold.global_var_names,
        );
        for (name, tol, ri, gi) in vars {
            let mut w = Worst::new();
            for &(rs, gs) in steps {
                let a = result.global_vars(rs)[ri];
                let b = gold.global_vars(gs)[gi];
                w.see(tol.measure(a, b), Some(gs), None);
            }
            self.row("global", &name, tol, &w);
        }
    }

    fn nodal(&mut self, section: &VariableSection, steps: &[(usize, usize)], nodes: &[usize]) {
        let (result, gold) = (self.result, self.gold);
        let vars = self.select(
            "nodal",
            section,
            &result.nodal_var_names,
            &gold.nodal_var_names,
        );
        for (name, tol, ri, gi) in vars {
            let mut w = Worst::new();
            for &(rs, gs) in steps {
                let a = result.nodal_values(rs, ri);
                let b = gold.nodal_values(gs, gi);
                for (g, &r) in nodes.iter().enumerate() {
                    w.see(
                        tol.measure(a[r], b[g]),
                        Some(gs),
                        Some(gold.node_num_map[g]),
                    );
                }
            }
            self.row("nodal", &name, tol, &w);
        }
    }

    fn element(&mut self, section: &VariableSection, steps: &[(usize, usize)], elems: &[usize]) {
        let (result, gold) = (self.result, self.gold);
        let vars = self.select(
            "element",
            section,
            &result.element_var_names,
            &gold.element_var_names,
        );
        for (name, tol, ri, gi) in vars {
            let mut w = Worst::new();
            let mut lonely: Option<(usize, i64)> = None;
            for &(rs, gs) in steps {
                let a = result.element_var(rs, ri);
                let b = gold.element_var(gs, gi);
                for (g, &r) in elems.iter().enumerate() {
                    match (a[r], b[g]) {
                        (Some(x), Some(y)) => {
                            w.see(tol.measure(x, y), Some(gs), Some(gold.elem_num_map[g]));
                        }
                        (None, None) => {}
                        _ => {
                            let id = gold.elem_num_map[g];
                            let (n, first) = lonely.unwrap_or((0, id));
                            lonely = Some((n + 1, first));
                        }
                    }
                }
            }
            if let Some((n, id)) = lonely {
                self.problems.push(format!(
                    "element variable {name}: {n} values are held by one file only (first at element id {id}): the blocks' truth tables differ"
                ));
            }
            self.row("element", &name, tol, &w);
        }
    }
}

impl CompareReport {
    /// The rows that failed.
    pub fn failed_rows(&self) -> impl Iterator<Item = &CompareRow> {
        self.rows.iter().filter(|r| !r.passed)
    }
}

impl fmt::Display for CompareReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let worst: Vec<String> = self
            .rows
            .iter()
            .map(|r| format!("{:.3e}", r.worst))
            .collect();
        let width =
            |head: &str, cells: &mut dyn Iterator<Item = usize>| cells.fold(head.len(), usize::max);
        let wc = width("quantity", &mut self.rows.iter().map(|r| r.category.len()));
        let wn = width("name", &mut self.rows.iter().map(|r| r.name.len()));
        let ww = width("worst", &mut worst.iter().map(String::len));
        let wt = width(
            "tolerance",
            &mut self.rows.iter().map(|r| r.tolerance.len()),
        );
        let wa = width("at", &mut self.rows.iter().map(|r| r.at.len()));
        writeln!(
            f,
            "{:<wc$}  {:<wn$}  {:>ww$}  {:<wt$}  {:<wa$}  result",
            "quantity", "name", "worst", "tolerance", "at"
        )?;
        for (r, w) in self.rows.iter().zip(&worst) {
            writeln!(
                f,
                "{:<wc$}  {:<wn$}  {:>ww$}  {:<wt$}  {:<wa$}  {}",
                r.category,
                r.name,
                w,
                r.tolerance,
                r.at,
                if r.passed { "ok" } else { "FAIL" }
            )?;
        }
        for p in &self.problems {
            writeln!(f, "problem: {p}")?;
        }
        let failed = self.failed_rows().count();
        if self.passed {
            write!(f, "PASS: {} quantities within tolerance", self.rows.len())
        } else {
            write!(
                f,
                "FAIL: {failed} of {} quantities differ, {} other problem{}",
                self.rows.len(),
                self.problems.len(),
                if self.problems.len() == 1 { "" } else { "s" }
            )
        }
    }
}

#[cfg(test)]
pub(crate) mod tests;
