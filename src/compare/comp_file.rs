//! Parser of SEACAS exodiff command files (`.comp`), as Peridigm's regression tests use them
//! (`peridigm-cases/CATALOGUE.md` §1, from exodiff's own help text and parser).
//!
//! ```text
//! DEFAULT TOLERANCE absolute 1.0E-9
//! COORDINATES absolute 1.0E-12
//! TIME STEPS absolute 1.0E-14
//! NODAL VARIABLES absolute 1.0E-12
//! <TAB>DisplacementX   absolute 1.0E-9
//! <TAB>Force_DensityX  relative 1.0e-5 floor 1e-12
//! ELEMENT VARIABLES relative 1.e-6 floor 0.0
//! <TAB>Equivalent_Plastic_Strain 1.0E-10     # bare number: the section's type
//! ```
//!
//! As in exodiff: keywords are case-insensitive and may be abbreviated as exodiff allows
//! (`COOR`, `DEF TOL`, ...); `#` starts a comment; variable names are indented lines under a
//! `... VARIABLES` header and are matched without regard to case; `!Name` excludes a name; a
//! header with no names under it (or with `all`) means every variable of that kind; each name
//! may set `absolute v`, `relative v`, `combined v`, `eigen_* v`, `ulps_* v` or `ignore`, a bare
//! number (the section's type) and `floor f`. A section starts from `DEFAULT TOLERANCE` as given
//! so far (compiled default relative 1e-6, floor 0); `COORDINATES` starts from absolute 1e-6
//! unless a default tolerance was given before it; `TIME STEPS` starts from the default tolerance,
//! and without a `TIME STEPS` line times are compared at exodiff's relative 1e-6, floor 1e-15.
//!
//! Deliberate leniencies against exodiff, none of which changes the verdict on a file exodiff
//! accepts: names may be indented with blanks as well as tabs; blank lines inside a list of names
//! do not end it; the last line of a file without a final newline is read (exodiff drops it:
//! `Body_Force.comp`'s `VelocityZ`). Other exodiff directives (`MAX NAMES`, `IGNORE CASE`,
//! `NODESET VARIABLES`, ...) are accepted and recorded in [`CompFile::ignored`].

use std::fmt;
use std::path::{Path, PathBuf};

use super::CompareError;

/// How a difference is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ToleranceKind {
    /// |a − b|
    Absolute,
    /// |a − b| / max(|a|, |b|)
    Relative,
    /// |a − b| / max(1, |a|, |b|)
    Combined,
    /// Absolute, on |a| and |b|.
    EigenAbsolute,
    /// Relative, on |a| and |b|.
    EigenRelative,
    /// Combined, on |a| and |b|.
    EigenCombined,
    /// Representable `f32` values between a and b.
    UlpsFloat,
    /// Representable `f64` values between a and b.
    UlpsDouble,
    /// Never different.
    Ignore,
}

impl ToleranceKind {
    fn name(self) -> &'static str {
        match self {
            ToleranceKind::Absolute => "absolute",
            ToleranceKind::Relative => "relative",
            ToleranceKind::Combined => "combined",
            ToleranceKind::EigenAbsolute => "eigen_absolute",
            ToleranceKind::EigenRelative => "eigen_relative",
            ToleranceKind::EigenCombined => "eigen_combined",
            ToleranceKind::UlpsFloat => "ulps_float",
            ToleranceKind::UlpsDouble => "ulps_double",
            ToleranceKind::Ignore => "ignore",
        }
    }

    /// The keyword as exodiff accepts it (shortest abbreviations as in its parser).
    fn parse(word: &str) -> Option<Self> {
        let w = word.to_ascii_lowercase();
        let abbr = |full: &str, min: usize| w.len() >= min && full.starts_with(w.as_str());
        Some(if abbr("relative", 3) {
            ToleranceKind::Relative
        } else if abbr("absolute", 3) {
            ToleranceKind::Absolute
        } else if abbr("combined", 3) {
            ToleranceKind::Combined
        } else if abbr("eigen_relative", 7) {
            ToleranceKind::EigenRelative
        } else if abbr("eigen_absolute", 7) {
            ToleranceKind::EigenAbsolute
        } else if abbr("eigen_combined", 7) {
            ToleranceKind::EigenCombined
        } else if abbr("ulps_float", 6) {
            ToleranceKind::UlpsFloat
        } else if abbr("ulps_double", 6) {
            ToleranceKind::UlpsDouble
        } else if abbr("ignore", 3) {
            ToleranceKind::Ignore
        } else {
            return None;
        })
    }
}

/// A tolerance: kind, value and floor (values both at or below the floor are equal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    pub kind: ToleranceKind,
    pub value: f64,
    pub floor: f64,
}

impl Tolerance {
    pub const fn new(kind: ToleranceKind, value: f64, floor: f64) -> Self {
        Tolerance { kind, value, floor }
    }

    /// exodiff's compiled default for variables: relative 1e-6.
    pub const DEFAULT: Tolerance = Tolerance::new(ToleranceKind::Relative, 1e-6, 0.0);
    /// exodiff's compiled default for coordinates: absolute 1e-6.
    pub const COORDINATES: Tolerance = Tolerance::new(ToleranceKind::Absolute, 1e-6, 0.0);
    /// exodiff's compiled default for times: relative 1e-6, floor 1e-15.
    pub const TIME: Tolerance = Tolerance::new(ToleranceKind::Relative, 1e-6, 1e-15);

    /// The difference of `a` and `b` in this tolerance's measure: 0 when both are at or below the
    /// floor, NaN when either is NaN.
    pub fn measure(&self, a: f64, b: f64) -> f64 {
        if a.is_nan() || b.is_nan() {
            return f64::NAN;
        }
        if a.abs() <= self.floor && b.abs() <= self.floor {
            return 0.0;
        }
        let (x, y) = match self.kind {
            ToleranceKind::EigenAbsolute
            | ToleranceKind::EigenRelative
            | ToleranceKind::EigenCombined => (a.abs(), b.abs()),
            _ => (a, b),
        };
        let diff = (x - y).abs();
        match self.kind {
            ToleranceKind::Absolute | ToleranceKind::EigenAbsolute => diff,
            ToleranceKind::Relative | ToleranceKind::EigenRelative => {
                let scale = x.abs().max(y.abs());
                if scale > 0.0 { diff / scale } else { 0.0 }
            }
            ToleranceKind::Combined | ToleranceKind::EigenCombined => {
                diff / 1f64.max(x.abs()).max(y.abs())
            }
            ToleranceKind::UlpsFloat => ulps(f64::from(x as f32), f64::from(y as f32), true),
            ToleranceKind::UlpsDouble => ulps(x, y, false),
            ToleranceKind::Ignore => 0.0,
        }
    }

    /// Whether a measure exceeds this tolerance (NaN always does).
    pub fn fails(&self, measure: f64) -> bool {
        self.kind != ToleranceKind::Ignore && (measure.is_nan() || measure > self.value)
    }
}

/// Representable values between `a` and `b`.
fn ulps(a: f64, b: f64, single: bool) -> f64 {
    fn ordered(bits: i64) -> i64 {
        if bits < 0 { i64::MIN - bits } else { bits }
    }
    if single {
        let (a, b) = (a as f32, b as f32);
        let oa = ordered(i64::from(a.to_bits() as i32));
        let ob = ordered(i64::from(b.to_bits() as i32));
        (oa - ob).unsigned_abs() as f64
    } else {
        let oa = ordered(a.to_bits() as i64) as i128;
        let ob = ordered(b.to_bits() as i64) as i128;
        (oa - ob).unsigned_abs() as f64
    }
}

impl fmt::Display for Tolerance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.kind == ToleranceKind::Ignore {
            return f.write_str("ignore");
        }
        write!(f, "{} {:e}", self.kind.name(), self.value)?;
        if self.floor > 0.0 {
            write!(f, " floor {:e}", self.floor)?;
        }
        Ok(())
    }
}

/// A name listed under a `... VARIABLES` header.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableSpec {
    /// As written in the file.
    pub name: String,
    pub tolerance: Tolerance,
    /// 1-based line in the `.comp` file.
    pub line: usize,
}

/// One `GLOBAL`, `NODAL` or `ELEMENT VARIABLES` section.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableSection {
    /// The header's tolerance, which names without their own take.
    pub tolerance: Tolerance,
    /// The names listed; empty (or `all`) means every variable of this kind.
    pub variables: Vec<VariableSpec>,
    /// Names listed as `!Name`.
    pub excluded: Vec<String>,
    /// `all` given, or no name listed: every variable of this kind (less the excluded ones).
    pub all: bool,
    /// 1-based line of the header.
    pub line: usize,
}

impl VariableSection {
    /// The tolerance for `name` (case-insensitive): its own, else the section's.
    pub fn tolerance_for(&self, name: &str) -> Tolerance {
        self.variables
            .iter()
            .find(|v| v.name.eq_ignore_ascii_case(name))
            .map_or(self.tolerance, |v| v.tolerance)
    }

    pub fn is_excluded(&self, name: &str) -> bool {
        self.excluded.iter().any(|x| x.eq_ignore_ascii_case(name))
    }
}

/// A parsed `.comp` file.
#[derive(Debug, Clone, PartialEq)]
pub struct CompFile {
    pub path: PathBuf,
    /// `DEFAULT TOLERANCE` as last given (compiled default relative 1e-6).
    pub default: Tolerance,
    /// Coordinate tolerance: `COORDINATES`, else absolute 1e-6 (exodiff always compares
    /// coordinates).
    pub coordinates: Tolerance,
    /// Whether a `COORDINATES` line was given.
    pub coordinates_given: bool,
    /// Time tolerance: `TIME STEPS`, else relative 1e-6 floor 1e-15 (exodiff always compares
    /// times).
    pub time: Tolerance,
    pub time_given: bool,
    pub global: Option<VariableSection>,
    pub nodal: Option<VariableSection>,
    pub element: Option<VariableSection>,
    /// exodiff directives read but not acted on, with their line numbers.
    pub ignored: Vec<(usize, String)>,
}

impl CompFile {
    /// Reads and parses a `.comp` file.
    pub fn read(path: &Path) -> Result<Self, CompareError> {
        let text = std::fs::read_to_string(path).map_err(|source| CompareError::CompIo {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses `.comp` text; `path` names the file in error messages.
    pub fn parse(text: &str, path: &Path) -> Result<Self, CompareError> {
        let mut comp = CompFile {
            path: path.to_path_buf(),
            default: Tolerance::DEFAULT,
            coordinates: Tolerance::COORDINATES,
            coordinates_given: false,
            time: Tolerance::TIME,
            time_given: false,
            global: None,
            nodal: None,
            element: None,
            ignored: Vec::new(),
        };
        let mut default_given = false;
        // Which section an indented name belongs to.
        #[derive(Clone, Copy, PartialEq)]
        enum Current {
            None,
            Global,
            Nodal,
            Element,
            Skipped,
        }
        let mut current = Current::None;
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let err = |message: String| CompareError::CompFile {
                path: path.to_path_buf(),
                line: line_no,
                message,
            };
            let code = raw
                .split('#')
                .next()
                .unwrap_or("")
                .trim_end_matches(['\r', '\n']);
            let words: Vec<&str> = code.split_whitespace().collect();
            if words.is_empty() {
                continue;
            }
            // A tab-indented line is a name; so is a blank-indented one that is no command,
            // inside a section.
            let indented = raw.starts_with('\t')
                || (raw.starts_with(' ') && current != Current::None && !is_command(&words));
            if indented {
                let section = match current {
                    Current::Global => comp.global.as_mut(),
                    Current::Nodal => comp.nodal.as_mut(),
                    Current::Element => comp.element.as_mut(),
                    Current::Skipped => continue,
                    Current::None => {
                        return Err(err(format!(
                            "indented name {:?} outside a GLOBAL, NODAL or ELEMENT VARIABLES section",
                            words[0]
                        )));
                    }
                };
                let section = section.expect("current section exists");
                let name = words[0];
                if let Some(excluded) = name.strip_prefix('!') {
                    if !excluded.is_empty() {
                        section.excluded.push(excluded.to_string());
                    }
                    continue;
                }
                let tolerance = parse_tolerance(&words[1..], section.tolerance, true)
                    .map_err(|m| err(format!("variable {name}: {m}")))?;
                section.variables.push(VariableSpec {
                    name: name.to_string(),
                    tolerance,
                    line: line_no,
                });
                continue;
            }
            current = Current::None;
            let w0 = words[0].to_ascii_lowercase();
            let w1 = words
                .get(1)
                .map(|w| w.to_ascii_lowercase())
                .unwrap_or_default();
            let abbr = |w: &str, full: &str, min: usize| w.len() >= min && full.starts_with(w);
            if abbr(&w0, "default", 3) && abbr(&w1, "tolerance", 3) {
                comp.default = parse_tolerance(&words[2..], comp.default, true)
                    .map_err(|m| err(format!("DEFAULT TOLERANCE: {m}")))?;
                if words.len() == 2 {
                    return Err(err("DEFAULT TOLERANCE needs a value".into()));
                }
                default_given = true;
            } else if abbr(&w0, "coordinates", 4) {
                let start = if default_given {
                    comp.default
                } else {
                    Tolerance::COORDINATES
                };
                comp.coordinates = parse_tolerance(&words[1..], start, true)
                    .map_err(|m| err(format!("COORDINATES: {m}")))?;
                comp.coordinates_given = true;
            } else if w0 == "time" && abbr(&w1, "steps", 4) {
                comp.time = parse_tolerance(&words[2..], comp.default, true)
                    .map_err(|m| err(format!("TIME STEPS: {m}")))?;
                comp.time_given = true;
            } else if abbr(&w1, "variables", 3)
                && (abbr(&w0, "global", 4) || abbr(&w0, "nodal", 4) || abbr(&w0, "element", 4))
            {
                let mut rest = &words[2..];
                let mut all = false;
                if let Some(first) = rest.first()
                    && (first.eq_ignore_ascii_case("all") || first.eq_ignore_ascii_case("(all)"))
                {
                    all = true;
                    rest = &rest[1..];
                }
                let tolerance = parse_tolerance(rest, comp.default, true)
                    .map_err(|m| err(format!("{} {}: {m}", words[0], words[1])))?;
                let section = VariableSection {
                    tolerance,
                    variables: Vec::new(),
                    excluded: Vec::new(),
                    all,
                    line: line_no,
                };
                let (slot, cur) = if w0.starts_with("glob") {
                    (&mut comp.global, Current::Global)
                } else if w0.starts_with("noda") {
                    (&mut comp.nodal, Current::Nodal)
                } else {
                    (&mut comp.element, Current::Element)
                };
                if slot.is_some() {
                    return Err(err(format!("second {} {} section", words[0], words[1])));
                }
                *slot = Some(section);
                current = cur;
            } else if (w0 == "nodeset" || abbr(&w0, "sideset", 4)) && abbr(&w1, "variables", 3)
                || abbr(&w0, "element", 4) && abbr(&w1, "attributes", 3)
            {
                comp.ignored.push((line_no, code.trim().to_string()));
                current = Current::Skipped;
            } else if is_other_directive(&w0, &w1) {
                comp.ignored.push((line_no, code.trim().to_string()));
            } else {
                return Err(err(format!("unknown command {:?}", code.trim())));
            }
        }
        for section in [&mut comp.global, &mut comp.nodal, &mut comp.element]
            .into_iter()
            .flatten()
        {
            if section.variables.is_empty() {
                section.all = true;
            }
        }
        Ok(comp)
    }
}

/// Whether the words start a command line (any keyword this parser knows).
fn is_command(words: &[&str]) -> bool {
    let w0 = words[0].to_ascii_lowercase();
    let w1 = words
        .get(1)
        .map(|w| w.to_ascii_lowercase())
        .unwrap_or_default();
    let abbr = |w: &str, full: &str, min: usize| w.len() >= min && full.starts_with(w);
    (abbr(&w0, "default", 3) && abbr(&w1, "tolerance", 3))
        || abbr(&w0, "coordinates", 4)
        || (w0 == "time" && abbr(&w1, "steps", 4))
        || ((abbr(&w1, "variables", 3) || abbr(&w1, "attributes", 3))
            && ["global", "nodal", "element", "nodeset", "sideset"]
                .iter()
                .any(|f| abbr(&w0, f, 4)))
        || is_other_directive(&w0, &w1)
}

/// exodiff directives this comparer reads but does not act on.
fn is_other_directive(w0: &str, w1: &str) -> bool {
    let abbr = |w: &str, full: &str, min: usize| w.len() >= min && full.starts_with(w);
    (abbr(w0, "max", 3) && abbr(w1, "names", 3))
        || (abbr(w0, "final", 3) && abbr(w1, "time", 3))
        || (abbr(w0, "return", 3) && abbr(w1, "status", 3))
        || (abbr(w0, "ignore", 3)
            && ["status", "case", "maps", "nans", "dups", "attributes"]
                .iter()
                .any(|f| abbr(w1, f, 3)))
        || (abbr(w0, "exclude", 3) && abbr(w1, "times", 3))
        || (abbr(w0, "apply", 3) && abbr(w1, "matching", 3))
        || (abbr(w0, "calculate", 3) && abbr(w1, "norms", 3))
        || ((w0 == "nodeset" || w0 == "sideset") && abbr(w1, "match", 3))
        || w0 == "pedantic"
        || w0 == "interpolate"
        || (abbr(w0, "short", 3) && abbr(w1, "blocks", 3))
        || (w0 == "no" && abbr(w1, "short", 3))
        || (abbr(w0, "case", 3) && abbr(w1, "sensitive", 3))
        || (w0 == "step" && w1 == "offset")
}

/// `[type] [value] [floor f]` after a keyword or a name, starting from `inherited`.
fn parse_tolerance(
    words: &[&str],
    inherited: Tolerance,
    bare_ok: bool,
) -> Result<Tolerance, String> {
    let mut tol = inherited;
    let mut i = 0;
    let number = |w: &str| -> Result<f64, String> {
        let v: f64 = w
            .parse()
            .map_err(|_| format!("expected a number, found {w:?}"))?;
        if v < 0.0 || !v.is_finite() {
            return Err(format!("tolerance {w} is negative or not finite"));
        }
        Ok(v)
    };
    if let Some(w) = words.first() {
        if let Some(kind) = ToleranceKind::parse(w) {
            tol.kind = kind;
            i = 1;
            if kind == ToleranceKind::Ignore {
                tol.value = 0.0;
            } else {
                let v = words
                    .get(1)
                    .filter(|w| !w.eq_ignore_ascii_case("floor"))
                    .ok_or_else(|| format!("{w} needs a value"))?;
                tol.value = number(v)?;
                i = 2;
            }
        } else if !w.to_ascii_lowercase().starts_with("flo") {
            if !bare_ok {
                return Err(format!("unexpected {w:?}"));
            }
            tol.value = number(w)?;
            i = 1;
        }
    }
    if let Some(w) = words.get(i) {
        let lw = w.to_ascii_lowercase();
        if lw.len() >= 3 && "floor".starts_with(lw.as_str()) {
            let v = words.get(i + 1).ok_or("floor needs a value")?;
            tol.floor = number(v)?;
            i += 2;
        } else {
            return Err(format!("unexpected {w:?}"));
        }
    }
    if let Some(w) = words.get(i) {
        return Err(format!("unexpected {w:?}"));
    }
    Ok(tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> CompFile {
        CompFile::parse(text, Path::new("t.comp")).unwrap()
    }

    fn abs(v: f64) -> Tolerance {
        Tolerance::new(ToleranceKind::Absolute, v, 0.0)
    }

    #[test]
    fn template_file() {
        let c = parse(
            "DEFAULT TOLERANCE absolute 1.0E-9\nCOORDINATES absolute 1.0E-12\nTIME STEPS absolute 1.0E-14\n\
             NODAL VARIABLES absolute 1.0E-12\n\tDisplacementX   absolute 1.0E-9\n\tVelocityX 5.0E-8\n\
             ELEMENT VARIABLES absolute 1.E-12\n\tDamage\n",
        );
        assert_eq!(c.default, abs(1e-9));
        assert_eq!(c.coordinates, abs(1e-12));
        assert_eq!(c.time, abs(1e-14));
        assert!(c.global.is_none());
        let n = c.nodal.unwrap();
        assert!(!n.all);
        assert_eq!(n.tolerance, abs(1e-12));
        assert_eq!(n.variables[0].tolerance, abs(1e-9));
        assert_eq!(n.variables[1].tolerance, abs(5e-8));
        assert_eq!(n.tolerance_for("velocityx"), abs(5e-8));
        assert_eq!(n.tolerance_for("Other"), abs(1e-12));
        let e = c.element.unwrap();
        assert_eq!(e.variables[0].name, "Damage");
        assert_eq!(e.variables[0].tolerance, abs(1e-12));
    }

    #[test]
    fn relative_floor_comments_and_order() {
        // Pals_Simple_Shear.comp: COORDINATES before DEFAULT TOLERANCE, comments everywhere.
        let c = parse(
            "COORDINATES absolute 1.e-9    # min separation\ndefault tolerance absolute 1.0e-9\n\
             TIME STEPS absolute 1.e-14\n\n\n# No GLOBAL VARIABLES\n\n\
             NODAL VARIABLES relative 1.e-6 floor 0.0\n# NODAL VARIABLES absolute 1.e-9\n\
             \tDisplacementX  # min: 0 @ t1,n1\tmax: 9.2e-07 @ t4,n154\n\
             \t#ForceX         # min: 0\n\tForceX         relative 1.0e-5\n\
             \tForceY         relative 1.e-3 floor 0.5\n",
        );
        assert_eq!(c.coordinates, abs(1e-9));
        assert_eq!(c.default, abs(1e-9));
        let n = c.nodal.unwrap();
        let rel = |v, f| Tolerance::new(ToleranceKind::Relative, v, f);
        assert_eq!(n.tolerance, rel(1e-6, 0.0));
        let names: Vec<&str> = n.variables.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["DisplacementX", "ForceX", "ForceY"]);
        assert_eq!(n.variables[0].tolerance, rel(1e-6, 0.0));
        assert_eq!(n.variables[1].tolerance, rel(1e-5, 0.0));
        assert_eq!(n.variables[2].tolerance, rel(1e-3, 0.5));
        assert_eq!(n.variables[2].line, 13);
    }

    #[test]
    fn defaults_and_all() {
        let c = parse("GLOBAL VARIABLES absolute 1.E-12\n\nNODAL VARIABLES\n\t!VelocityX\n");
        assert!(!c.coordinates_given && !c.time_given);
        assert_eq!(c.coordinates, Tolerance::COORDINATES);
        assert_eq!(c.time, Tolerance::TIME);
        let g = c.global.unwrap();
        assert!(g.all);
        assert_eq!(g.tolerance, abs(1e-12));
        let n = c.nodal.unwrap();
        assert!(n.all);
        assert_eq!(n.tolerance, Tolerance::DEFAULT);
        assert!(n.is_excluded("velocityx"));
        // A section picks up the default given before it; TIME STEPS too.
        let c = parse("DEFAULT TOLERANCE relative 1e-3\nTIME STEPS\nELEMENT VARIABLES\n\tDamage\n");
        assert_eq!(c.time, Tolerance::new(ToleranceKind::Relative, 1e-3, 0.0));
        assert_eq!(
            c.element.unwrap().variables[0].tolerance,
            Tolerance::new(ToleranceKind::Relative, 1e-3, 0.0)
        );
        // No final newline: the last name still counts.
        let c = parse("NODAL VARIABLES absolute 1e-12\n\tVelocityZ       absolute 5.0E-8");
        assert_eq!(c.nodal.unwrap().variables[0].tolerance, abs(5e-8));
    }

    #[test]
    fn errors_name_file_and_line() {
        for (text, line) in [
            ("DEFAULT TOLERANCE absolute\n", 1),
            ("NODAL VARIABLES\n\tDisplacementX absolute x\n", 2),
            ("NODAL VARIABLES\n\tDisplacementX relative 1e-3 flor\n", 2),
            ("COORDINATES absolute 1e-9\nBOGUS LINE here\n", 2),
            ("\tDisplacementX 1e-3\n", 1),
            ("NODAL VARIABLES\n\tDisplacementX absolute -1\n", 2),
            ("TIME STEPS absolute 1e-9 extra\n", 1),
        ] {
            let e = CompFile::parse(text, Path::new("case/x.comp")).unwrap_err();
            let msg = e.to_string();
            assert!(msg.starts_with(&format!("case/x.comp:{line}: ")), "{msg}");
        }
    }

    #[test]
    fn measures() {
        let rel = Tolerance::new(ToleranceKind::Relative, 1e-6, 0.0);
        assert_eq!(rel.measure(2.0, 1.0), 0.5);
        assert_eq!(rel.measure(0.0, 0.0), 0.0);
        assert_eq!(rel.measure(-1.0, 1.0), 2.0);
        let floored = Tolerance::new(ToleranceKind::Relative, 1e-6, 1e-10);
        assert_eq!(floored.measure(1e-11, -5e-11), 0.0);
        assert_eq!(abs(1e-9).measure(1.0, 1.5), 0.5);
        assert!(abs(1e-9).fails(f64::NAN));
        assert!(abs(1e-9).measure(f64::NAN, 1.0).is_nan());
        assert!(!abs(0.5).fails(0.5));
        let comb = Tolerance::new(ToleranceKind::Combined, 1e-6, 0.0);
        assert!((comb.measure(0.1, 0.3) - 0.2).abs() < 1e-15);
        assert_eq!(comb.measure(10.0, 30.0), 20.0 / 30.0);
        let ulp = Tolerance::new(ToleranceKind::UlpsDouble, 2.0, 0.0);
        assert_eq!(ulp.measure(1.0, f64::from_bits(1f64.to_bits() + 3)), 3.0);
        assert_eq!(ulp.measure(-0.0, 0.0), 0.0);
        let ign = Tolerance::new(ToleranceKind::Ignore, 0.0, 0.0);
        assert!(!ign.fails(1e300));
        assert_eq!(abs(1e-9).to_string(), "absolute 1e-9");
        assert_eq!(floored.to_string(), "relative 1e-6 floor 1e-10");
    }

    /// Every `.comp` file of the cases folder parses. Files differ in their tolerances (the
    /// hand-written template, or `exodiff -summary` output with exodiff's compiled defaults), so
    /// only what the file itself says is asserted: a file without a `DEFAULT TOLERANCE` line
    /// gets exodiff's compiled default, and the named files below their own values.
    #[test]
    fn every_case_comp_file_parses() {
        let Some(dir) = crate::compare::tests::cases_dir() else {
            return;
        };
        let files = crate::compare::tests::case_files(&dir, &[".comp"]);
        assert!(files.len() >= 29, "found {}", files.len());
        for path in &files {
            let c = CompFile::read(path).unwrap_or_else(|e| panic!("{e}"));
            assert!(
                c.nodal.is_some() || c.element.is_some() || c.global.is_some(),
                "{}",
                path.display()
            );
            let text = std::fs::read_to_string(path).unwrap().to_ascii_uppercase();
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            if !text
                .lines()
                .any(|l| l.trim_start().starts_with("DEFAULT TOLERANCE"))
            {
                assert_eq!(c.default, Tolerance::DEFAULT, "{name}");
            }
            let template = ["NOX_QS.comp", "Body_Force.comp", "Compression_2x1x1.comp"];
            if template.contains(&name.as_str()) {
                assert!(c.coordinates_given && c.time_given, "{name}");
                assert_eq!(c.default, abs(1e-9), "{name}");
                assert_eq!(c.coordinates, abs(1e-12), "{name}");
                assert_eq!(c.time, abs(1e-14), "{name}");
            }
            match name.as_str() {
                "Pals_Simple_Shear.comp" => {
                    assert_eq!(c.coordinates, abs(1e-9));
                    let n = c.nodal.as_ref().unwrap();
                    assert_eq!(n.variables.len(), 9);
                    assert_eq!(n.tolerance_for("ForceX").value, 1e-5);
                    assert_eq!(c.element.as_ref().unwrap().variables.len(), 18);
                }
                // `exodiff -summary` output: no DEFAULT TOLERANCE line, relative sections,
                // absolute per-variable tolerances.
                "Notched_Plate_Data_Loader.comp" => {
                    assert_eq!(c.default, Tolerance::DEFAULT);
                    assert_eq!(c.coordinates, abs(1e-6));
                    assert_eq!(c.time, Tolerance::new(ToleranceKind::Relative, 1e-6, 0.0));
                    let n = c.nodal.as_ref().unwrap();
                    assert_eq!(n.variables.len(), 10);
                    assert_eq!(n.tolerance_for("ForceX"), abs(5.3160294e3));
                    assert_eq!(n.tolerance_for("External_Force_DensityX"), abs(0.0));
                    assert!(c.element.is_none() && c.global.is_none());
                }
                "NOX_QS.comp" => {
                    let g = c.global.as_ref().unwrap();
                    assert_eq!(g.variables[0].name, "Nonlinear_Solver_Iterations");
                }
                "Body_Force.comp" => {
                    let n = c.nodal.as_ref().unwrap();
                    assert_eq!(n.tolerance_for("VelocityZ"), abs(5e-8));
                }
                "IsotropicHardeningPlasticFullyPrescribedTension_NoFlaw.comp" => {
                    let e = c.element.as_ref().unwrap();
                    assert_eq!(e.tolerance_for("Equivalent_Plastic_Strain"), abs(1e-10));
                }
                "InterfaceAwareDamageModel.comp" => {
                    let e = c.element.as_ref().unwrap();
                    assert_eq!(e.variables.len(), 1);
                    assert_eq!(e.tolerance_for("damage"), abs(1e-12));
                    assert!(c.nodal.is_none());
                }
                _ => {}
            }
        }
    }
}
