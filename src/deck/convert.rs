//! `peridigm convert DECK --to yaml`: any deck written out as an equivalent YAML deck, so
//! that XML and free-format decks can be migrated (upstream's `scripts/peridigm_to_yaml.py`
//! did this for free-format decks, spec §11).
//!
//! The YAML is written from the parameter tree, so it reads back into the same tree
//! ([`ParamList::same_content`]): entries in deck order, two blanks of indentation per
//! level, strings in double quotes (with `\\` and `\"`, the escapes Teuchos and YAML read
//! alike), strings with line breaks as `|` block scalars, doubles always with a `.` or an
//! exponent (`130000000000.0`, `1e-5`) so that they stay doubles, ints as ints, bools as
//! `true`/`false`, and an empty list as a bare `Key:`. Deck variables are substituted; the
//! definitions are not kept. One case needs them: an int that a substitution wrote, which
//! reads as a double where a double is expected ([`ParamList::substituted`]). Such a value is
//! written as `{8000}` under a definition line that turns deck variables on, and then every
//! literal brace in a string is written `\{` `\}`.
//!
//! Upstream's YAML reader is Teuchos, so the output uses nothing Teuchos lacks: no flow
//! collections, anchors, tags or escapes other than the two above.

use std::fmt::Write as _;
use std::path::Path;

use super::error::DeckError;
use super::scalar;
use super::tree::{ParamList, Span, Value};
use super::variables;

/// The definition line written when some value needs deck variables (see the module docs).
const DEFINITION: &str = "#{PERIDIGM_CONVERT = 1}";

/// `deck` as YAML text; `source` is named in the header comment.
///
/// # Errors
/// A name or string that YAML cannot hold as Teuchos reads it: control characters other
/// than tab and line break, a carriage return, a line break in a name, or a multi-line string
/// with braces in a deck that needs deck variables.
pub fn to_yaml(deck: &ParamList, source: &Path) -> Result<String, DeckError> {
    let braces = uses_substitution(deck);
    let name: String = source
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
        .chars()
        .map(|c| if c.is_control() { '?' } else { c })
        .collect();
    let mut out = format!("# Converted from {name} by `peridigm convert`.\n");
    if braces {
        out.push_str(
            "# Whole numbers that deck variables wrote are kept in braces, {8000}, so that\n\
             # each reads as an int or a double, whichever its parameter needs; the line\n\
             # below turns deck variables on for that.\n",
        );
        out.push_str(DEFINITION);
        out.push('\n');
    }
    let writer = Writer { braces };
    out.push_str(&writer.key(&deck.name, &deck.span)?);
    out.push_str(":\n");
    writer.list(deck, 1, &mut out)?;
    if !braces && variables::defines_variables(&out) {
        // Only a line of a multi-line string can look like `#{NAME = ...}`; read back, it
        // would turn substitution on and change the deck.
        return Err(DeckError::invalid(
            &deck.span,
            &deck.name,
            "a multi-line string has a line that reads as a deck-variable definition \
             (#{NAME = ...}), which a YAML deck would act on; change that line before \
             converting",
        ));
    }
    Ok(out)
}

/// Whether any int of the tree was written by a deck variable.
fn uses_substitution(list: &ParamList) -> bool {
    list.entries().iter().any(|p| match &p.value {
        Value::List(sub) => uses_substitution(sub),
        Value::Int(_) => list.substituted(&p.name),
        _ => false,
    })
}

struct Writer {
    /// Whether the output turns deck variables on (so literal braces need escapes).
    braces: bool,
}

impl Writer {
    fn list(&self, list: &ParamList, level: usize, out: &mut String) -> Result<(), DeckError> {
        let indent = "  ".repeat(level);
        for p in list.entries() {
            let key = self.key(&p.name, &p.span)?;
            match &p.value {
                Value::List(sub) => {
                    let _ = writeln!(out, "{indent}{key}:");
                    self.list(sub, level + 1, out)?;
                }
                Value::Bool(b) => {
                    let _ = writeln!(out, "{indent}{key}: {b}");
                }
                Value::Int(i) if self.braces && list.substituted(&p.name) => {
                    let _ = writeln!(out, "{indent}{key}: {{{i}}}");
                }
                Value::Int(i) => {
                    let _ = writeln!(out, "{indent}{key}: {i}");
                }
                Value::Double(x) => {
                    // Debug formatting is the shortest that reads back exactly, and always
                    // has a '.' or an exponent.
                    let _ = writeln!(out, "{indent}{key}: {x:?}");
                }
                Value::Str(s) if s.contains('\n') => {
                    self.check_text(s, &p.span, &p.name, true)?;
                    if self.braces && s.contains(['{', '}']) {
                        return Err(DeckError::invalid(
                            &p.span,
                            &p.name,
                            "a multi-line string with braces cannot be written in a YAML deck \
                             that uses deck variables; put the string on one line",
                        ));
                    }
                    // An explicit indentation (2) keeps leading blanks of the first line;
                    // `+` keeps trailing line breaks, `-` says there are none.
                    let chomp = if s.ends_with('\n') { '+' } else { '-' };
                    let _ = writeln!(out, "{indent}{key}: |2{chomp}");
                    let body = s.strip_suffix('\n').unwrap_or(s);
                    for line in body.split('\n') {
                        if line.is_empty() {
                            out.push('\n');
                        } else {
                            let _ = writeln!(out, "{indent}  {line}");
                        }
                    }
                }
                Value::Str(s) => {
                    self.check_text(s, &p.span, &p.name, false)?;
                    let _ = writeln!(out, "{indent}{key}: {}", self.quoted(s));
                }
            }
        }
        Ok(())
    }

    /// A key: plain when that reads back the same, else double-quoted.
    fn key(&self, name: &str, span: &Span) -> Result<String, DeckError> {
        self.check_text(name, span, name, false)?;
        if name.trim().is_empty() {
            // The readers reject such names too (`check_name`).
            return Err(DeckError::invalid(
                span,
                name,
                "a parameter name cannot be blank",
            ));
        }
        let plain = name
            .chars()
            .next()
            .is_some_and(|c| c.is_alphanumeric() || c == '_')
            && !name.ends_with(char::is_whitespace)
            && !name.contains(|c: char| {
                c.is_control()
                    || matches!(
                        c,
                        ':' | '#'
                            | '"'
                            | '\''
                            | '\\'
                            | '{'
                            | '}'
                            | '['
                            | ']'
                            | ','
                            | '&'
                            | '*'
                            | '!'
                            | '|'
                            | '>'
                            | '%'
                            | '@'
                            | '`'
                    )
            })
            && matches!(scalar::type_plain(name), Value::Str(_));
        Ok(if plain {
            name.to_owned()
        } else {
            self.quoted(name)
        })
    }

    /// `s` in double quotes, with the escapes the readers undo.
    fn quoted(&self, s: &str) -> String {
        let mut q = String::with_capacity(s.len() + 2);
        q.push('"');
        for c in s.chars() {
            match c {
                '\\' | '"' => q.push('\\'),
                '{' | '}' if self.braces => q.push('\\'),
                _ => {}
            }
            q.push(c);
        }
        q.push('"');
        q
    }

    /// Rejects characters YAML (as Teuchos reads it) cannot carry in a name or a string.
    fn check_text(
        &self,
        s: &str,
        span: &Span,
        key: &str,
        multi_line: bool,
    ) -> Result<(), DeckError> {
        let bad = s.chars().find(|&c| {
            (c.is_control() && c != '\t' && !(multi_line && c == '\n'))
                || matches!(c, '\u{feff}' | '\u{2028}' | '\u{2029}')
        });
        match bad {
            None => Ok(()),
            Some(c) => Err(DeckError::invalid(
                span,
                key,
                format!(
                    "holds the character {c:?}, which a YAML deck cannot carry; remove it \
                     before converting"
                ),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deck::{parse_free_format, parse_xml, parse_yaml};

    fn round_trip(deck: &ParamList) -> (String, ParamList) {
        let yaml = to_yaml(deck, Path::new("src.xml")).unwrap();
        let back =
            parse_yaml(&yaml, Path::new("out.yaml")).unwrap_or_else(|e| panic!("{e}\n{yaml}"));
        assert!(deck.same_content(&back), "{yaml}\n{deck:#?}\n{back:#?}");
        (yaml, back)
    }

    #[test]
    fn xml_becomes_yaml() {
        let xml = r#"<ParameterList>
  <Parameter name="Verbose" type="bool" value="false"/>
  <ParameterList name="Discretization">
    <Parameter name="Type" type="string" value="PdQuickGrid"/>
    <Parameter name="X Origin" type="double" value="-2"/>
    <Parameter name="Number Points X" type="int" value="2"/>
    <Parameter name="Bulk Modulus" type="double" value="130.0e9"/>
    <Parameter name="Fixed dt" type="double" value="1.0e-5"/>
  </ParameterList>
  <ParameterList name="Boundary Conditions">
    <Parameter name="Min X: Node Set" type="string" value="1 &quot;2&quot;"/>
    <ParameterList name="BC">
      <Parameter name="Value" type="string" value="if(t &lt;= 10.0e-6)\{value
=45.8216*t;\} else \{value=0;\}"/>
      <Parameter name="Other" type="string" value="  a\b  "/>
    </ParameterList>
    <ParameterList name="Empty"/>
  </ParameterList>
</ParameterList>
"#;
        let deck = parse_xml(xml, Path::new("src.xml")).unwrap();
        let (yaml, _) = round_trip(&deck);
        assert_eq!(
            yaml,
            r#"# Converted from src.xml by `peridigm convert`.
Peridigm:
  Verbose: false
  Discretization:
    Type: "PdQuickGrid"
    X Origin: -2.0
    Number Points X: 2
    Bulk Modulus: 130000000000.0
    Fixed dt: 1e-5
  Boundary Conditions:
    "Min X: Node Set": "1 \"2\""
    BC:
      Value: "if(t <= 10.0e-6)\\{value =45.8216*t;\\} else \\{value=0;\\}"
      Other: "  a\\b  "
    Empty:
"#
        );
    }

    #[test]
    fn free_format_with_deck_variables_becomes_yaml() {
        let free = "#{RHO = 8000}\n#{H = 1.5}\nMaterials\n  Steel\n    Density {RHO}\n    \
                    Horizon {H}\n    Value \"if(t<1){value=1;}\"\n    N 3\n";
        let deck = parse_free_format(free, Path::new("d.peridigm")).unwrap();
        let (yaml, back) = round_trip(&deck);
        assert_eq!(
            yaml,
            "# Converted from src.xml by `peridigm convert`.\n\
             # Whole numbers that deck variables wrote are kept in braces, {8000}, so that\n\
             # each reads as an int or a double, whichever its parameter needs; the line\n\
             # below turns deck variables on for that.\n\
             #{PERIDIGM_CONVERT = 1}\n\
             Peridigm:\n  Materials:\n    Steel:\n      Density: {8000}\n      Horizon: 1.5\n      \
             Value: \"if(t<1)\\{value=1;\\}\"\n      N: 3\n"
        );
        let steel = back
            .req_sublist("Materials")
            .unwrap()
            .req_sublist("Steel")
            .unwrap();
        assert_eq!(steel.req_f64("Density").unwrap(), 8000.0);
        assert_eq!(steel.req_str("Value").unwrap(), "if(t<1){value=1;}");
    }

    #[test]
    fn awkward_names_and_strings() {
        let yaml = "Deck:\n  \"true\": 1\n  \"12\": \"x\"\n  \"-a\": \"{b}\"\n  \"a #b\": \"\\t\"\n  \
                    Multi: \"x\n\n    y\n\n\n    \"\n  Lead: |2\n      two blanks first\n    then not\n";
        let deck = parse_yaml(yaml, Path::new("d.yaml")).unwrap();
        assert_eq!(deck.req_str("Multi").unwrap(), "x\ny\n\n");
        assert_eq!(
            deck.req_str("Lead").unwrap(),
            "  two blanks first\nthen not\n"
        );
        let (out, _) = round_trip(&deck);
        assert!(
            out.starts_with(
                "# Converted from src.xml by `peridigm convert`.\nDeck:\n  \"true\": 1\n"
            ),
            "{out}"
        );
    }

    #[test]
    fn a_string_line_that_reads_as_a_definition_is_an_error() {
        let deck = parse_xml(
            "<ParameterList><Parameter name=\"A\" type=\"string\" value=\"x&#10;#{N = 1}\"/>\
             </ParameterList>",
            Path::new("d.xml"),
        )
        .unwrap();
        assert_eq!(deck.req_str("A").unwrap(), "x\n#{N = 1}");
        let e = to_yaml(&deck, Path::new("d.yaml")).unwrap_err().to_string();
        assert!(e.contains("reads as a deck-variable definition"), "{e}");
    }

    #[test]
    fn characters_yaml_cannot_carry_are_errors() {
        let deck = parse_xml(
            "<ParameterList><Parameter name=\"A\" type=\"string\" value=\"a&#13;b\"/></ParameterList>",
            Path::new("d.xml"),
        )
        .unwrap();
        let e = to_yaml(&deck, Path::new("d.xml")).unwrap_err().to_string();
        assert!(
            e.starts_with("d.xml:1:16: invalid value for parameter 'A': holds the character '\\r'"),
            "{e}"
        );
    }
}
