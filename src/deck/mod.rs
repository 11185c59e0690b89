//! The input deck reader (spec §11, upstream `src/core/Peridigm_Factory.cpp`).
//!
//! Peridigm decks come as YAML (root key `Peridigm:`) or as Trilinos Teuchos XML
//! parameter lists. Both are read into one [`ParamList`] tree, whose entries keep deck
//! order and their `file:line:col` location ([`Span`]), so that later stages can report
//! mistakes where they were made. The typing rules are Teuchos' (an unquoted YAML `1` is
//! an int, `1.0` a double; see [`yaml`] and [`xml`]).
//!
//! The format is chosen by the file extension ([`load`]): `.yaml` (and `.yml`, which
//! upstream does not accept) → YAML, `.xml` → XML, `.peridigm` → the free format that
//! upstream dropped in 2019 ([`free_format`]). YAML and free-format decks may define deck
//! variables (`#{NAME = expr}`) and substitute them (`{expr}`), as upstream's Aprepro pass
//! allowed until 2019 ([`variables`], spec §11); XML decks are read as written.
//! [`convert`] writes any deck back out as YAML (`peridigm convert`).
//!
//! Deliberate relaxations of upstream: key lookup is ASCII case-insensitive (so two keys
//! of one list that differ only by case are rejected as duplicates), and `.yml` and
//! upper-case extensions are accepted.

// `DeckError` carries the span, the names and the did-you-mean list by value (its shape
// is part of the public API), so it is larger than clippy's 128-byte default for `Err`.
// Deck errors are rare and end the run; boxing them would buy nothing.
#![allow(clippy::result_large_err)]

pub mod convert;
pub mod error;
pub mod free_format;
mod scalar;
pub mod tree;
pub mod variables;
pub mod xml;
pub mod yaml;

pub use error::DeckError;
pub use tree::{
    Param, ParamList, Span, Value, note_deck_warning, suggest, take_ignored_entry_warnings,
};

use std::path::Path;

/// The deck formats [`load`] tells apart by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.yaml` / `.yml`.
    Yaml,
    /// `.xml`.
    Xml,
    /// `.peridigm` (free format).
    FreeFormat,
}

impl Format {
    /// The format for `path`, by the text after its last `.` (case-insensitive), or
    /// `None` if that is not a deck extension.
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "yaml" | "yml" => Some(Format::Yaml),
            "xml" => Some(Format::Xml),
            "peridigm" => Some(Format::FreeFormat),
            _ => None,
        }
    }
}

/// Reads the deck at `path`, choosing the format by extension: `.yaml`/`.yml` → YAML,
/// `.xml` → XML, `.peridigm` → free format, anything else →
/// [`DeckError::UnknownFormat`]. A missing or unreadable (or non-UTF-8) file is
/// [`DeckError::Io`]. The format is checked before the file is opened.
pub fn load(path: &Path) -> Result<ParamList, DeckError> {
    let format = Format::of(path).ok_or_else(|| DeckError::UnknownFormat {
        path: path.to_owned(),
    })?;
    let text = std::fs::read_to_string(path).map_err(|source| DeckError::Io {
        path: path.to_owned(),
        source,
    })?;
    match format {
        Format::Yaml => parse_yaml(&text, path),
        Format::Xml => parse_xml(&text, path),
        Format::FreeFormat => parse_free_format(&text, path),
    }
}

/// [`load`], with the warnings of the deck reader: input Peridigm accepts that is suspicious,
/// one `file:line:col: …` line each (only the free format has any, see [`free_format`]).
pub fn load_with_warnings(path: &Path) -> Result<(ParamList, Vec<String>), DeckError> {
    if Format::of(path) != Some(Format::FreeFormat) {
        return load(path).map(|deck| (deck, Vec::new()));
    }
    let text = std::fs::read_to_string(path).map_err(|source| DeckError::Io {
        path: path.to_owned(),
        source,
    })?;
    free_format::parse_free_format_with_warnings(&text, path)
}

/// Parses YAML deck text; `file` names the deck in spans. See [`yaml`].
pub fn parse_yaml(text: &str, file: &Path) -> Result<ParamList, DeckError> {
    yaml::parse_yaml(text, file)
}

/// Parses Teuchos XML deck text; `file` names the deck in spans. See [`xml`].
pub fn parse_xml(text: &str, file: &Path) -> Result<ParamList, DeckError> {
    xml::parse_xml(text, file)
}

/// Parses free-format (`.peridigm`) deck text; `file` names the deck in spans. See
/// [`free_format`].
pub fn parse_free_format(text: &str, file: &Path) -> Result<ParamList, DeckError> {
    free_format::parse_free_format(text, file)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    const YAML: &str = r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    TensorProduct3DMeshGenerator:
      X Origin: -2.0
      Number Points X: 2
  Materials:
    My Material:
      Material Model: "Elastic"
      Apply Shear Correction Factor: false
      Bulk Modulus: 130.0e9
  Boundary Conditions:
    Min X Node Set: "1"
    Initial Velocity:
      Type: "Initial Velocity"
      Value: "-1.0"
  Solver:
    Verbose: no
    Final Time: 0.00005
    Verlet:
      Fixed dt: 1.E-5
"#;

    const XML: &str = r#"<ParameterList>
  <ParameterList name="Discretization">
    <Parameter name="Type" type="string" value="PdQuickGrid"/>
    <ParameterList name="TensorProduct3DMeshGenerator">
      <Parameter name="X Origin" type="double" value="-2.0"/>
      <Parameter name="Number Points X" type="int" value="2"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Materials">
    <ParameterList name="My Material">
      <Parameter name="Material Model" type="string" value="Elastic"/>
      <Parameter name="Apply Shear Correction Factor" type="bool" value="false"/>
      <Parameter name="Bulk Modulus" type="double" value="130.0e9"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Boundary Conditions">
    <Parameter name="Min X Node Set" type="string" value="1"/>
    <ParameterList name="Initial Velocity">
      <Parameter name="Type" type="string" value="Initial Velocity"/>
      <Parameter name="Value" type="string" value="-1.0"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Solver">
    <Parameter name="Verbose" type="bool" value="false"/>
    <Parameter name="Final Time" type="double" value="5e-5"/>
    <ParameterList name="Verlet">
      <Parameter name="Fixed dt" type="double" value="0.00001"/>
    </ParameterList>
  </ParameterList>
</ParameterList>
"#;

    /// [`YAML`] in the free format, with deck variables.
    const FREE: &str = r#"#{X0 = -2}  # deck variables, as Aprepro allowed
#{DT = 1.E-5}
Discretization
  Type "PdQuickGrid"
  TensorProduct3DMeshGenerator
    X Origin {X0}.0
    Number Points X 2
Materials
  My Material
    Material Model "Elastic"
    Apply Shear Correction Factor "false"
    Bulk Modulus 130.0e9
Boundary Conditions
  Min X Node Set "1"
  Initial Velocity
    Type "Initial Velocity"
    Value "-1.0"
Solver
  Verbose false
  Final Time 0.00005
  Verlet
    Fixed dt {DT}
"#;

    #[test]
    fn yaml_and_xml_give_the_same_tree() {
        let y = parse_yaml(YAML, Path::new("d.yaml")).unwrap();
        let x = parse_xml(XML, Path::new("d.xml")).unwrap();
        assert!(y.same_content(&x), "{y:#?}\n{x:#?}");
        assert_ne!(y, x, "spans differ");
        let mut changed = x.clone();
        changed
            .push(Param {
                name: "Extra".into(),
                value: Value::Int(1),
                span: x.span.clone(),
            })
            .unwrap();
        assert!(!y.same_content(&changed));
        let v = |l: &ParamList| {
            l.req_sublist("Solver")
                .unwrap()
                .req_sublist("Verlet")
                .unwrap()
                .get("Fixed dt")
                .unwrap()
                .clone()
        };
        let (vy, vx) = (v(&y), v(&x));
        assert_eq!(vy.value, vx.value);
        assert_eq!(vy.span.to_string(), "d.yaml:21:7");
        assert_eq!(vx.span.to_string(), "d.xml:27:7");
    }

    fn scratch_dir() -> PathBuf {
        let dir = std::env::temp_dir().join(format!("deck-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn load_by_extension() {
        let dir = scratch_dir();
        let y = dir.join("a.YML");
        std::fs::write(&y, YAML).unwrap();
        let x = dir.join("a.xml");
        std::fs::write(&x, XML).unwrap();
        let ly = load(&y).unwrap();
        let lx = load(&x).unwrap();
        assert!(ly.same_content(&lx));
        assert_eq!(ly.span.file.as_ref(), y.as_path());

        let missing = dir.join("missing.yaml");
        let e = load(&missing).unwrap_err();
        assert!(matches!(e, DeckError::Io { .. }));
        assert!(
            e.to_string()
                .starts_with(&format!("cannot read deck '{}': ", missing.display())),
            "{e}"
        );

        let e = load(Path::new("deck.json")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "cannot read deck 'deck.json': unknown deck format; name the file *.yaml (or \
             *.yml) for a YAML deck, *.xml for a Teuchos XML parameter list or *.peridigm for \
             a free-format deck"
        );
        assert!(matches!(
            load(Path::new("deck")),
            Err(DeckError::UnknownFormat { .. })
        ));

        let f = dir.join("a.peridigm");
        std::fs::write(&f, FREE).unwrap();
        let lf = load(&f).unwrap();
        assert!(lf.same_content(&lx), "{lf:#?}");
        assert!(matches!(
            load(&dir.join("missing.peridigm")),
            Err(DeckError::Io { .. })
        ));

        let bad = dir.join("bad.yaml");
        std::fs::write(&bad, "Peridigm:\n  A: 1\n B: 2\n").unwrap();
        let e = load(&bad).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("{}:3:3: syntax error", bad.display())),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Where the upstream regression decks live (`PERIDIGM_CASES`, default
    /// `../shared/peridigm-cases`) and the upstream examples (`PERIDIGM_EXAMPLES`, default
    /// `peridigm-examples` next to the cases folder).
    fn corpus_dirs() -> Vec<PathBuf> {
        let cases = std::env::var_os("PERIDIGM_CASES")
            .map(PathBuf::from)
            .unwrap_or_else(|| {
                PathBuf::from(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/../shared/peridigm-cases"
                ))
            });
        let examples = std::env::var_os("PERIDIGM_EXAMPLES")
            .map(PathBuf::from)
            .unwrap_or_else(|| {
                cases
                    .parent()
                    .unwrap_or(Path::new("."))
                    .join("peridigm-examples")
            });
        vec![cases, examples]
    }

    fn decks_under(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                decks_under(&p, out);
            } else if Format::of(&p).is_some() {
                out.push(p);
            }
        }
    }

    #[test]
    fn every_upstream_deck_parses() {
        let ci = std::env::var("CI").is_ok_and(|v| v == "true");
        let dirs = corpus_dirs();
        let mut decks = Vec::new();
        for dir in &dirs {
            if !dir.is_dir() {
                assert!(!ci, "deck folder {} is missing (CI=true)", dir.display());
                eprintln!("skipping: deck folder {} not found", dir.display());
                return;
            }
            decks_under(dir, &mut decks);
        }
        assert!(decks.len() >= 50, "only {} decks found", decks.len());
        let mut failures = Vec::new();
        for d in &decks {
            if let Err(e) = load(d) {
                failures.push(e.to_string());
            }
        }
        assert!(failures.is_empty(), "{}", failures.join("\n"));

        let find = |name: &str| {
            let p = decks
                .iter()
                .find(|p| p.file_name().is_some_and(|f| f == name))
                .unwrap_or_else(|| panic!("{name} not found"));
            load(p).unwrap()
        };

        let c = find("Compression_2x1x1.yaml");
        let verlet = c
            .req_sublist("Solver")
            .unwrap()
            .req_sublist("Verlet")
            .unwrap();
        assert_eq!(verlet.path, "Peridigm/Solver/Verlet");
        assert_eq!(
            verlet.get("Fixed dt").unwrap().value,
            Value::Double(0.00001)
        );
        let grid = c
            .req_sublist("Discretization")
            .unwrap()
            .req_sublist("TensorProduct3DMeshGenerator")
            .unwrap();
        assert_eq!(grid.get("Number Points X").unwrap().value, Value::Int(2));
        assert_eq!(grid.req_f64("X Origin").unwrap(), -2.0);
        let mat = c
            .req_sublist("Materials")
            .unwrap()
            .req_sublist("My Elastic Material")
            .unwrap();
        assert_eq!(mat.req_f64("Bulk Modulus").unwrap(), 130.0e9);
        assert!(!mat.req_bool("Apply Shear Correction Factor").unwrap());
        assert_eq!(
            c.req_sublist("Output")
                .unwrap()
                .get("Output Frequency")
                .unwrap()
                .value,
            Value::Int(1)
        );
        let bcs: Vec<_> = c
            .req_sublist("Boundary Conditions")
            .unwrap()
            .entries()
            .iter()
            .map(|p| p.name.as_str())
            .collect();
        assert_eq!(
            bcs,
            [
                "Min X Node Set",
                "Max X Node Set",
                "Initial Velocity Min X Face",
                "Initial Velocity Max X Face"
            ]
        );
        let fixed_dt = verlet.span_of("Fixed dt");
        assert!(
            fixed_dt
                .to_string()
                .ends_with("Compression_2x1x1.yaml:45:11"),
            "{fixed_dt}"
        );

        let b = find("BondBreakingInitialVelocity.xml");
        let out = b.req_sublist("Output").unwrap();
        assert_eq!(out.get("Output Frequency").unwrap().value, Value::Int(1000));
        assert!(!b.req_bool("Verbose").unwrap());
        assert_eq!(
            b.req_sublist("Solver")
                .unwrap()
                .req_sublist("Verlet")
                .unwrap()
                .req_f64("Fixed dt")
                .unwrap(),
            1.0e-8
        );
        let vars: Vec<_> = out
            .req_sublist("Output Variables")
            .unwrap()
            .entries()
            .iter()
            .map(|p| p.name.as_str())
            .collect();
        assert_eq!(vars[0], "Displacement");
        assert_eq!(vars.len(), 7);

        // The Aprepro-era `\{ \}` escapes read as braces, as in Teuchos.
        let t = find("twist_and_pull.yaml");
        let mut values = Vec::new();
        collect_strings(&t, &mut values);
        assert!(values.iter().any(|v| v.contains("if(t <= 0.2){ value =")));
        assert!(values.iter().all(|v| !v.contains('\\')));
    }

    /// `peridigm convert` on every upstream deck: the YAML reads back into the same tree.
    #[test]
    fn every_upstream_deck_converts_to_equivalent_yaml() {
        let mut decks = Vec::new();
        for dir in corpus_dirs() {
            if !dir.is_dir() {
                // `every_upstream_deck_parses` fails under CI=true when the folder is missing.
                eprintln!("skipping: deck folder {} not found", dir.display());
                return;
            }
            decks_under(&dir, &mut decks);
        }
        assert!(decks.len() >= 50, "only {} decks found", decks.len());
        for d in &decks {
            let deck = load(d).unwrap();
            let yaml = convert::to_yaml(&deck, d).unwrap_or_else(|e| panic!("{e}"));
            let back = parse_yaml(&yaml, Path::new("converted.yaml"))
                .unwrap_or_else(|e| panic!("{}: {e}\n{yaml}", d.display()));
            assert!(deck.same_content(&back), "{}:\n{yaml}", d.display());
        }
    }

    fn collect_strings(l: &ParamList, out: &mut Vec<String>) {
        for p in l.entries() {
            match &p.value {
                Value::Str(s) => out.push(s.clone()),
                Value::List(sub) => collect_strings(sub, out),
                _ => {}
            }
        }
    }
}
