//! Free-format `.peridigm` decks (Users Guide §2.2.2.2 and the "Free format" examples of
//! chapter 3; spec §11; the reader upstream removed in commit `4d605244`,
//! `src/core/Peridigm_Factory.cpp`, and upstream's `scripts/peridigm_to_yaml.py`).
//!
//! ```text
//! #{HORIZON = 1.75}
//! Discretization
//!   Type "PdQuickGrid"
//!   TensorProduct3DMeshGenerator
//!     Number Points X 4
//!     X Length 4.0
//! Blocks
//!   My Block
//!     Block Names "block_1"
//!     Horizon {HORIZON}
//! Boundary Conditions
//!   Min X Node Set "1 5 9 13"
//! ```
//!
//! Rules, as upstream read these decks:
//!
//! * One `Name value` per line. A line followed by a more indented line is a list header: its
//!   whole text is the list's name and the indented lines are its entries, to any depth
//!   (upstream stopped at six levels). Dedenting closes lists; a line must line up with one
//!   of the open levels. Lines at the outermost level are the entries of the root list,
//!   `Peridigm`. Indentation is blanks or tabs, each one column, as upstream counted them.
//!   Upstream's mixing check ("The Combination of Spaces and Tabs Can Affect Parser
//!   Accuracy", `preParse` in `src/core/Peridigm_Factory.cpp` before `4d605244`) is per line
//!   and looks at the indentation after its first character: a line whose indentation holds
//!   both there is an error, as upstream; a deck that indents some lines with tabs and others
//!   with blanks, or a line that mixes them only through its first character, is read with a
//!   warning, and a nesting error in a deck with tabs says which indentation upstream saw.
//! * A line whose first non-blank character is not a letter or a digit is a comment
//!   (upstream's rule; `#` is the usual one), and so is everything after a `#` that follows a
//!   blank outside quotes, as in YAML. Blank lines are ignored.
//! * A value in double quotes is a string (`Node Set "1"` is the string `1`), except
//!   `"true"`/`"false"` in any case, which are bools, as upstream (and `peridigm_to_yaml.py`)
//!   read them. The name is the text before the opening quote; one quoted value per line,
//!   with nothing after it; `\{` `\}` read as braces (Aprepro's escapes, which upstream
//!   removed before reading). Entries cannot span lines (Users Guide §2.2.4.2).
//! * Without quotes the value is the last blank-separated word: an int if it is a whole
//!   number (`Number Points X 4`), a double if it is a C double (`Density 8.05`, `1.E-12`,
//!   `.5`), a bool if it is `true` or `false` in any case. Any other last word is part of the
//!   name: `Output Variables` with nothing under it is an empty list, as `Output Variables:`
//!   is in YAML.
//! * Deck variables (`#{NAME = expr}` lines, `{expr}` anywhere) are substituted first, as
//!   upstream's Aprepro pass did ([`super::variables`]); a value that is one whole-number
//!   substitution reads as an int or a double, whichever the parameter needs.
//! * A name given twice in one list: the later entry replaces the earlier one, in its place,
//!   as upstream's `TextParser` did (it calls `Teuchos::ParameterList::set` for every
//!   parameter and for every list it has built, and `set` replaces), with a warning naming
//!   both lines and, for a list, the entries of the earlier one that the later one does not
//!   have. Names that differ only by case are an error, as in the other formats.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use super::error::{DeckError, caret_excerpt};
use super::scalar;
use super::tree::{Param, ParamList, Span, Value};
use super::variables::{self, Dialect};

/// Nesting deeper than this is rejected (see [`super::yaml::MAX_DEPTH`]).
pub const MAX_DEPTH: usize = 100;

/// Parses a free-format deck; `file` is only used for spans. See the module docs.
pub fn parse_free_format(text: &str, file: &Path) -> Result<ParamList, DeckError> {
    parse_free_format_with_warnings(text, file).map(|(deck, _)| deck)
}

/// [`parse_free_format`], with the warnings about input upstream accepted but that is
/// suspicious (a repeated name, mixed indentation), one `file:line:col: …` line each.
pub fn parse_free_format_with_warnings(
    text: &str,
    file: &Path,
) -> Result<(ParamList, Vec<String>), DeckError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let substituted = variables::substitute(text, file, Dialect::FreeFormat)?;
    let file: Arc<Path> = Arc::from(file);
    let mut warnings = Vec::new();
    let (lines, tabs) = data_lines(&substituted.text, &file, &mut warnings)?;
    let deck = build(
        &lines,
        &file,
        &substituted.whole_numbers,
        tabs,
        &mut warnings,
    )?;
    Ok((deck, warnings))
}

/// One line that holds an entry.
struct Line<'t> {
    /// 1-based line number.
    number: usize,
    /// Indentation width in characters.
    indent: usize,
    /// The line without its indentation and trailing comment.
    body: &'t str,
    /// The whole line, for messages.
    full: &'t str,
}

/// The entry lines of the deck, with upstream's per-line check of the indentation, and
/// whether any entry line is indented with tabs.
fn data_lines<'t>(
    text: &'t str,
    file: &Arc<Path>,
    warnings: &mut Vec<String>,
) -> Result<(Vec<Line<'t>>, bool), DeckError> {
    let mut lines = Vec::new();
    // The first entry lines indented with tabs only and with blanks only, and whether any
    // entry line has a tab in its indentation.
    let (mut tab_line, mut blank_line, mut any_tab) = (None, None, false);
    for (i, full) in text.split('\n').enumerate() {
        let number = i + 1;
        let full = full.strip_suffix('\r').unwrap_or(full);
        let body = full.trim_start_matches([' ', '\t']);
        let lead = &full[..full.len() - body.len()];
        // Upstream's `preParse` checks every non-empty line, comments included, and only the
        // indentation after its first character (its loop classifies line[1], line[2], …).
        let (tab, blank) = (lead.contains('\t'), lead.contains(' '));
        if tab && blank {
            let after_first = &lead[1..];
            if after_first.contains('\t') && after_first.contains(' ') {
                return Err(DeckError::syntax(
                    &Span::new(file.clone(), number, 1),
                    "this line's indentation mixes tabs and blanks; Peridigm's free-format \
                     reader stops on it too (\"The Combination of Spaces and Tabs Can Affect \
                     Parser Accuracy\"): indent it with one of them"
                        .to_string(),
                ));
            }
            warnings.push(format!(
                "{}:{number}:1: this line's indentation mixes a tab and blanks; Peridigm's \
                 free-format reader accepts it (its check skips the first character) and, as \
                 here, counts each as one column: indentation {}",
                file.display(),
                lead.chars().count()
            ));
        }
        if !body.chars().next().is_some_and(char::is_alphanumeric) {
            continue;
        }
        any_tab |= tab;
        if tab && !blank {
            tab_line.get_or_insert(number);
        }
        if blank && !tab {
            blank_line.get_or_insert(number);
        }
        lines.push(Line {
            number,
            indent: lead.chars().count(),
            body: strip_comment(body).trim_end(),
            full,
        });
    }
    if let (Some(t), Some(b)) = (tab_line, blank_line) {
        warnings.push(format!(
            "{}:{t}:1: line {t} is indented with tabs and line {b} with blanks; Peridigm's \
             free-format reader accepts this (its check is per line) and, as here, counts a tab \
             as one column, so a tab nests like one blank",
            file.display()
        ));
    }
    Ok((lines, any_tab))
}

/// `body` without a trailing `# comment` (a `#` after a blank, outside double quotes).
fn strip_comment(body: &str) -> &str {
    let mut quoted = false;
    let mut prev_blank = false;
    for (i, c) in body.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '#' if !quoted && prev_blank => return &body[..i],
            _ => {}
        }
        prev_blank = c.is_whitespace();
    }
    body
}

/// An open list while the lines are read.
struct Open {
    list: ParamList,
    /// The indentation of its entries.
    indent: usize,
}

/// Builds the tree from the entry lines.
fn build(
    lines: &[Line],
    file: &Arc<Path>,
    whole_numbers: &HashMap<(usize, usize), String>,
    tabs: bool,
    warnings: &mut Vec<String>,
) -> Result<ParamList, DeckError> {
    let Some(first) = lines.first() else {
        return Err(DeckError::syntax(
            &Span::new(file.clone(), 1, 1),
            "the deck is empty; a free-format deck has one `Name value` per line, with lists \
             as a name followed by more indented lines",
        ));
    };
    let mut stack = vec![Open {
        list: ParamList::new("Peridigm", "Peridigm", Span::new(file.clone(), 1, 1)),
        indent: first.indent,
    }];
    for (k, line) in lines.iter().enumerate() {
        let span = Span::new(file.clone(), line.number, line.indent + 1);
        let mut dedented = false;
        while stack.len() > 1 && line.indent < stack[stack.len() - 1].indent {
            close(&mut stack, warnings)?;
            dedented = true;
        }
        let open = &stack[stack.len() - 1];
        if line.indent != open.indent {
            let message = if line.indent > open.indent && !dedented {
                format!(
                    "this line is indented more than the entries of '{}' above it (by {} \
                     instead of {}); indent the entries of one list alike",
                    open.list.path, line.indent, open.indent
                )
            } else {
                format!(
                    "this line's indentation ({}) matches none of the lists it could belong \
                     to; line it up with the entries of '{}' ({}) or of a list around it",
                    line.indent, open.list.path, open.indent
                )
            };
            // With tabs in the deck the nesting may look right in an editor and not be: say
            // what upstream (which counted a tab as one column, like this reader) saw.
            let tabs_note = if tabs {
                format!(
                    "; a tab counts as one column, as in Peridigm's free-format reader, which \
                     sees indentation {} on this line and {} for the entries of '{}'",
                    line.indent, open.indent, open.list.path
                )
            } else {
                String::new()
            };
            return Err(DeckError::syntax(
                &span,
                format!(
                    "{message}{tabs_note}{}",
                    caret_excerpt(line.full, 1, line.indent + 1)
                ),
            ));
        }
        let child = lines.get(k + 1).filter(|next| next.indent > line.indent);
        let entry = entry(line, &span, whole_numbers)?;
        match (child, entry) {
            (Some(next), Entry::Scalar { quoted: true, .. }) => {
                let tabs_note = if tabs {
                    format!(
                        "; a tab counts as one column, as in Peridigm's free-format reader, \
                         which sees indentation {} on this line and {} on line {}",
                        next.indent, line.indent, line.number
                    )
                } else {
                    String::new()
                };
                return Err(DeckError::syntax(
                    &Span::new(file.clone(), next.number, next.indent + 1),
                    format!(
                        "this line is indented under line {}, which has a value; only a \
                         name without a value can start a list{tabs_note}",
                        line.number
                    ),
                ));
            }
            (Some(next), _) => {
                // A header: its whole text names the list (a trailing number included).
                if stack.len() >= MAX_DEPTH {
                    return Err(DeckError::syntax(
                        &span,
                        format!("parameter lists are nested more than {MAX_DEPTH} deep"),
                    ));
                }
                let name = line.body;
                let path = format!("{}/{name}", stack[stack.len() - 1].list.path);
                stack.push(Open {
                    list: ParamList::new(name, path, span),
                    indent: next.indent,
                });
            }
            (
                None,
                Entry::Scalar {
                    name,
                    value,
                    substituted,
                    ..
                },
            ) => {
                let parent = &mut stack.last_mut().expect("invariant: the root stays").list;
                set(parent, Param { name, value, span }, substituted, warnings)?;
            }
            (None, Entry::Name(name)) => {
                let parent = &mut stack.last_mut().expect("invariant: the root stays").list;
                let path = format!("{}/{name}", parent.path);
                let list = ParamList::new(name.clone(), path, span.clone());
                let p = Param {
                    name,
                    value: Value::List(list),
                    span,
                };
                set(parent, p, false, warnings)?;
            }
        }
    }
    while stack.len() > 1 {
        close(&mut stack, warnings)?;
    }
    Ok(stack.pop().expect("invariant: the root stays").list)
}

/// Closes the innermost open list into its parent.
fn close(stack: &mut Vec<Open>, warnings: &mut Vec<String>) -> Result<(), DeckError> {
    let done = stack
        .pop()
        .expect("invariant: called with an inner list open")
        .list;
    let parent = &mut stack.last_mut().expect("invariant: the root stays").list;
    let p = Param {
        name: done.name.clone(),
        span: done.span.clone(),
        value: Value::List(done),
    };
    set(parent, p, false, warnings)
}

/// Stores `p` in `parent` as upstream's `TextParser` did, with `Teuchos::ParameterList::set`:
/// a name given again replaces the earlier entry (a list replaces the whole earlier list; the
/// two are not merged), with a warning. An identical repeated scalar changes nothing and says
/// nothing (see `ParamList::push_or_repeat`).
fn set(
    parent: &mut ParamList,
    p: Param,
    substituted: bool,
    warnings: &mut Vec<String>,
) -> Result<(), DeckError> {
    if let Some(first) = parent.get(&p.name)
        && first.name == p.name
        && first.value == p.value
        && !matches!(p.value, Value::List(_))
    {
        return Ok(());
    }
    let (span, name, path) = (p.span.clone(), p.name.clone(), parent.path.clone());
    let later = p.value.clone();
    let Some(earlier) = parent.set_replacing(p, substituted)? else {
        return Ok(());
    };
    let what = match (&earlier.value, &later) {
        (Value::List(old), Value::List(new)) => {
            let dropped: Vec<String> = old
                .entries()
                .iter()
                .filter(|e| new.get(&e.name).is_none())
                .map(|e| format!("'{}'", e.name))
                .collect();
            if dropped.is_empty() {
                "the later list replaces the earlier one, which held no entry the later one \
                 lacks"
                    .to_string()
            } else {
                format!(
                    "the later list replaces the earlier one, dropping its {}",
                    dropped.join(", ")
                )
            }
        }
        (Value::List(_), v) => {
            format!("the later value {v} replaces the earlier list")
        }
        (old, Value::List(_)) => {
            format!("the later list replaces the earlier value {old}")
        }
        (old, new) => format!("the later value {new} replaces the earlier {old}"),
    };
    warnings.push(format!(
        "{span}: '{name}' is given twice in '{path}' (lines {} and {}): {what}, as Peridigm's \
         free-format reader does (Teuchos::ParameterList::set replaces)",
        earlier.span.line, span.line
    ));
    Ok(())
}

/// What one line says.
enum Entry {
    /// `Name value`.
    Scalar {
        name: String,
        value: Value,
        /// Whether the value was in double quotes.
        quoted: bool,
        /// Whether the value is one whole-number substitution.
        substituted: bool,
    },
    /// A name alone (a list header, or an empty list).
    Name(String),
}

/// Splits one line into name and value (see the module docs).
fn entry(
    line: &Line,
    span: &Span,
    whole_numbers: &HashMap<(usize, usize), String>,
) -> Result<Entry, DeckError> {
    let body = line.body;
    let bad = |col: usize, message: &str| {
        DeckError::syntax(
            &Span::new(span.file.clone(), line.number, col),
            format!("{message}{}", caret_excerpt(line.full, 1, col)),
        )
    };
    let col_of = |byte: usize| line.indent + body[..byte].chars().count() + 1;
    if let Some(open) = body.find('"') {
        let close = body.rfind('"').unwrap_or(open);
        if close == open {
            return Err(bad(
                col_of(open),
                "this quote is not closed; a string value is written in double quotes on one \
                 line",
            ));
        }
        let inner = &body[open + 1..close];
        if let Some(extra) = inner.find('"') {
            return Err(bad(
                col_of(open + 1 + extra),
                "a line holds one value in double quotes, and the value cannot contain a \
                 double quote",
            ));
        }
        if !body[close + 1..].trim().is_empty() {
            return Err(bad(
                col_of(close + 1),
                "unexpected text after the quoted value; write `Name \"value\"`, one per line",
            ));
        }
        let name = body[..open].trim_end();
        if name.is_empty() {
            return Err(bad(
                col_of(open),
                "a value needs a name before it: `Name \"value\"`",
            ));
        }
        if !body[..open].ends_with([' ', '\t']) {
            return Err(bad(
                col_of(open),
                "put a blank between the name and the quoted value",
            ));
        }
        let value = match inner.trim().to_ascii_lowercase().as_str() {
            "true" => Value::Bool(true),
            "false" => Value::Bool(false),
            _ => Value::Str(inner.replace("\\{", "{").replace("\\}", "}")),
        };
        return Ok(Entry::Scalar {
            name: name.to_owned(),
            value,
            quoted: true,
            substituted: false,
        });
    }
    let Some(split) = body.rfind([' ', '\t']) else {
        return Ok(Entry::Name(body.to_owned()));
    };
    let word = &body[split + 1..];
    let name = body[..split].trim_end();
    let value = if let Some(i) = scalar::int(word) {
        Value::Int(i)
    } else if let Some(x) = scalar::double(word) {
        Value::Double(x)
    } else if word.eq_ignore_ascii_case("true") {
        Value::Bool(true)
    } else if word.eq_ignore_ascii_case("false") {
        Value::Bool(false)
    } else {
        return Ok(Entry::Name(body.to_owned()));
    };
    let substituted = matches!(value, Value::Int(_))
        && whole_numbers
            .get(&(line.number, col_of(split + 1)))
            .is_some_and(|digits| digits == word);
    Ok(Entry::Scalar {
        name: name.to_owned(),
        value,
        quoted: false,
        substituted,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deck::parse_yaml;

    fn parse(text: &str) -> Result<ParamList, DeckError> {
        parse_free_format(text, Path::new("d.peridigm"))
    }

    fn err(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    /// The Users Guide's free-format examples (§3.6.1 node sets and conditions, §3.3.6 a
    /// material with a deck variable, §3.4.2 damage, §3.7.1 contact), put together.
    const GUIDE: &str = r#"# Users Guide, chapter 3
#{MAT_DENSITY=8.05}
#{MODEL_ESIZE_FIBRE=0.5}
Materials
  testadhesivematerial
    Material Model "Pals"
    Density {MAT_DENSITY}
    Bulk Modulus 3202.81124497992
    Shear Modulus 1195.6521739130435
    Dilatation Influence Function "One"
Damage Models
  My Damage Model
    Damage Model "Critical Stretch"
    Critical Stretch 0.001
Boundary Conditions
  Min X Node Set "1"
  nset_NSET-BC_BOT_SIDE Node Set "nset_NSET-BC_BOT_SIDE.txt"
  Initial Velocity Min X Face
    Type "Initial Velocity"
    Node Set "Min X Node Set"
    Coordinate "x"
    Value "1.0"
Contact
  Verbose "true"
  Search Radius {0.8*MODEL_ESIZE_FIBRE}
  Search Frequency 1
  Models
    My Contact Model
      Contact Model "Short Range Force"
      Spring Constant 2000.001e3
Output
  Output Variables
"#;

    const GUIDE_YAML: &str = r#"Peridigm:
  Materials:
    testadhesivematerial:
      Material Model: "Pals"
      Density: 8.05
      Bulk Modulus: 3202.81124497992
      Shear Modulus: 1195.6521739130435
      Dilatation Influence Function: "One"
  Damage Models:
    My Damage Model:
      Damage Model: "Critical Stretch"
      Critical Stretch: 0.001
  Boundary Conditions:
    Min X Node Set: "1"
    nset_NSET-BC_BOT_SIDE Node Set: "nset_NSET-BC_BOT_SIDE.txt"
    Initial Velocity Min X Face:
      Type: "Initial Velocity"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "1.0"
  Contact:
    Verbose: true
    Search Radius: 0.4
    Search Frequency: 1
    Models:
      My Contact Model:
        Contact Model: "Short Range Force"
        Spring Constant: 2000.001e3
  Output:
    Output Variables:
"#;

    #[test]
    fn guide_examples_read_like_their_yaml() {
        let f = parse(GUIDE).unwrap();
        let y = parse_yaml(GUIDE_YAML, Path::new("d.yaml")).unwrap();
        assert!(f.same_content(&y), "{f:#?}\n{y:#?}");
        let m = f
            .req_sublist("Materials")
            .unwrap()
            .req_sublist("testadhesivematerial")
            .unwrap();
        assert_eq!(m.path, "Peridigm/Materials/testadhesivematerial");
        assert_eq!(m.span.to_string(), "d.peridigm:5:3");
        assert_eq!(m.span_of("Density").to_string(), "d.peridigm:7:5");
        assert_eq!(m.req_f64("Density").unwrap(), 8.05);
        let c = f.req_sublist("Contact").unwrap();
        assert!(c.req_bool("Verbose").unwrap());
        assert_eq!(c.req_i64("Search Frequency").unwrap(), 1);
    }

    #[test]
    fn typing_of_values() {
        let f = parse(
            "#{N = 4}\nA 2\nB -2.5e3\nC .5\nD TRUE\nE \"False\"\nF \"12\"\nG {N}\nH x{N}\n\
             I \"a \\{ b \\}\"\nJ value 1.E-12\nK 3 # a comment\nL \"a # b\" # c\nM\n",
        )
        .unwrap();
        assert_eq!(f.get("A").unwrap().value, Value::Int(2));
        assert_eq!(f.get("B").unwrap().value, Value::Double(-2500.0));
        assert_eq!(f.get("C").unwrap().value, Value::Double(0.5));
        assert_eq!(f.get("D").unwrap().value, Value::Bool(true));
        assert_eq!(f.get("E").unwrap().value, Value::Bool(false));
        assert_eq!(f.get("F").unwrap().value, Value::Str("12".into()));
        assert_eq!(f.req_f64("G").unwrap(), 4.0);
        assert_eq!(f.req_i64("G").unwrap(), 4);
        assert!(f.substituted("G"));
        // `x4` is not a value: the whole line is a name (an empty list).
        assert!(f.req_sublist("H x4").unwrap().is_empty());
        assert_eq!(f.req_str("I").unwrap(), "a { b }");
        assert_eq!(f.req_f64("J value").unwrap(), 1e-12);
        assert_eq!(f.req_i64("K").unwrap(), 3);
        assert_eq!(f.req_str("L").unwrap(), "a # b");
        assert!(f.req_sublist("M").unwrap().is_empty());
        assert!(!f.substituted("A"));
        assert!(f.req_f64("A").is_err());
    }

    #[test]
    fn nesting_by_indentation() {
        let f = parse(
            "Solver\n\tVerlet\n\t\tFixed dt 1.0e-6\n\tFinal Time 1.0\nBlocks\n\tBlock 2\n\t\tHorizon 1.5\n",
        )
        .unwrap();
        let s = f.req_sublist("Solver").unwrap();
        assert_eq!(
            s.req_sublist("Verlet")
                .unwrap()
                .req_f64("Fixed dt")
                .unwrap(),
            1e-6
        );
        assert_eq!(s.req_f64("Final Time").unwrap(), 1.0);
        // A header keeps its whole text, a trailing number included.
        let b = f
            .req_sublist("Blocks")
            .unwrap()
            .req_sublist("Block 2")
            .unwrap();
        assert_eq!(b.path, "Peridigm/Blocks/Block 2");
        // Top-level lines may be indented, alike.
        let f = parse("  A 1\n  B\n    C 2\n").unwrap();
        assert_eq!(f.req_i64("A").unwrap(), 1);
    }

    fn parse_warned(text: &str) -> (ParamList, Vec<String>) {
        parse_free_format_with_warnings(text, Path::new("d.peridigm")).unwrap()
    }

    #[test]
    fn a_repeated_name_is_replaced_by_the_later_entry_with_a_warning() {
        let (f, w) = parse_warned(
            "Materials\n  Steel\n    Density 1.0\n    Bulk Modulus 2.0\n  Steel\n    Density 3.0\n\
             A 1\nA 2\nA 2\nB\n  C 1\nB\n  C 1\n",
        );
        let m = f.req_sublist("Materials").unwrap();
        assert_eq!(m.len(), 1);
        let steel = m.req_sublist("Steel").unwrap();
        assert_eq!(
            steel.req_f64("Density").unwrap(),
            3.0,
            "the later list wins"
        );
        assert!(!steel.contains("Bulk Modulus"), "the lists are not merged");
        assert_eq!(steel.span.line, 5);
        assert_eq!(f.req_i64("A").unwrap(), 2);
        // The replaced entry keeps its place (Teuchos' ordered list).
        let names: Vec<&str> = f.entries().iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["Materials", "A", "B"]);
        assert_eq!(
            w,
            [
                "d.peridigm:5:3: 'Steel' is given twice in 'Peridigm/Materials' (lines 2 and 5): \
                 the later list replaces the earlier one, dropping its 'Bulk Modulus', as \
                 Peridigm's free-format reader does (Teuchos::ParameterList::set replaces)",
                "d.peridigm:8:1: 'A' is given twice in 'Peridigm' (lines 7 and 8): the later \
                 value 2 replaces the earlier 1, as Peridigm's free-format reader does \
                 (Teuchos::ParameterList::set replaces)",
                "d.peridigm:12:1: 'B' is given twice in 'Peridigm' (lines 10 and 12): the later \
                 list replaces the earlier one, which held no entry the later one lacks, as \
                 Peridigm's free-format reader does (Teuchos::ParameterList::set replaces)",
            ]
        );
    }

    #[test]
    fn tab_indented_lines_count_one_column_as_upstream() {
        // Tabs in one list, blanks in another: upstream's check is per line, so it is read.
        let (f, w) = parse_warned("A\n\tB 1\nC\n D 2\nE\n\t F 3\n \tG 4\n");
        assert_eq!(f.req_sublist("A").unwrap().req_i64("B").unwrap(), 1);
        assert_eq!(f.req_sublist("C").unwrap().req_i64("D").unwrap(), 2);
        let e = f.req_sublist("E").unwrap();
        assert_eq!((e.req_i64("F").unwrap(), e.req_i64("G").unwrap()), (3, 4));
        assert_eq!(
            w,
            [
                "d.peridigm:6:1: this line's indentation mixes a tab and blanks; Peridigm's \
                 free-format reader accepts it (its check skips the first character) and, as \
                 here, counts each as one column: indentation 2",
                "d.peridigm:7:1: this line's indentation mixes a tab and blanks; Peridigm's \
                 free-format reader accepts it (its check skips the first character) and, as \
                 here, counts each as one column: indentation 2",
                "d.peridigm:2:1: line 2 is indented with tabs and line 4 with blanks; Peridigm's \
                 free-format reader accepts this (its check is per line) and, as here, counts a \
                 tab as one column, so a tab nests like one blank",
            ]
        );
        // A deck indented with tabs only says nothing.
        assert!(parse_warned("A\n\tB\n\t\tC 1\n").1.is_empty());
    }

    #[test]
    fn errors_name_the_line() {
        assert_eq!(
            err("A\n    B 1\n  C 2\n"),
            "d.peridigm:3:3: syntax error: this line's indentation (2) matches none of the \
             lists it could belong to; line it up with the entries of 'Peridigm' (0) or of a \
             list around it\n      C 2\n      ^"
        );
        assert!(err("A\n  B 1\n\tC 2\n").starts_with(
            "d.peridigm:3:2: syntax error: this line's indentation (1) matches none of the \
             lists it could belong to; line it up with the entries of 'Peridigm' (0) or of a \
             list around it; a tab counts as one column, as in Peridigm's free-format reader, \
             which sees indentation 1 on this line and 0 for the entries of 'Peridigm'\n"
        ));
        assert!(err("A\n \t B 1\n").starts_with(
            "d.peridigm:2:1: syntax error: this line's indentation mixes tabs and blanks; \
             Peridigm's free-format reader stops on it too"
        ));
        assert!(err("A \"x\"\n  B 1\n").starts_with(
            "d.peridigm:2:3: syntax error: this line is indented under line 1, which has a value"
        ));
        assert!(
            err("A \"x\n").starts_with("d.peridigm:1:3: syntax error: this quote is not closed")
        );
        assert!(err("A \"x\"y\"\n").contains("cannot contain a double quote"));
        assert!(err("A \"x\" y\n").contains("unexpected text after the quoted value"));
        assert!(err("A\"x\"\n").contains("put a blank between"));
        assert!(
            err("A 1\na 2\n").starts_with("d.peridigm:2:1: syntax error: duplicate parameter 'a'")
        );
        assert!(err("# nothing\n\n").contains("the deck is empty"));
        assert!(err("#{X = 1}\nA {Y}\n").contains("unknown variable 'Y'"));
        let deep: String = (0..=MAX_DEPTH)
            .map(|i| format!("{}L{i}\n", " ".repeat(i)))
            .collect::<String>()
            + &" ".repeat(MAX_DEPTH + 1)
            + "x 1\n";
        assert!(err(&deep).contains("nested more than 100 deep"));
    }
}
