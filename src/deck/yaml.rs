//! YAML decks (spec §11, Teuchos YAML parameter lists).
//!
//! A YAML deck is one mapping with a single top-level key (conventionally `Peridigm:`)
//! whose value is a block (or flow) map; nested maps become nested parameter lists, to
//! any depth. The root list takes the key's name; its path is `Peridigm`.
//!
//! Scalars are typed as Teuchos does (spec §11): a quoted scalar (single, double, or a
//! `|`/`>` block) is a string; an unquoted one is a bool if it is `true/yes/false/no` in
//! any case, else an int if it parses completely as an integer, else a double if it
//! parses as a C double (`1.E-12`, `.5`, `130.0e9`), else a string. Keys are always
//! strings. A key with no value at all (`Output Variables:` and nothing indented under
//! it) is an empty parameter list, as in Teuchos.
//!
//! Teuchos treats a backslash inside a double-quoted string as "take the next character
//! literally", so the Aprepro-era escapes `\{` `\}` found in Peridigm's own examples
//! (`examples/twist_and_pull/twist_and_pull.yaml`) read as `{` `}`, whereas standard YAML
//! rejects them. Before parsing, such escapes are rewritten the Teuchos way (`\X` → `X`,
//! except `\"` and `\\`, which YAML already reads as `"` and `\`). This can shift the
//! column of anything that follows the string on the same line, nothing else.
//!
//! YAML features that cannot be a Teuchos parameter list of scalars — sequences
//! (`- item`, `[a, b]`), anchors and aliases (`&a`, `*a`), tags (`!!str`), complex keys,
//! several documents — are [`DeckError::Unsupported`] at their location.

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use yaml_rust2::parser::{Event, Parser, Tag};
use yaml_rust2::scanner::{Marker, TScalarStyle};

use super::error::DeckError;
use super::scalar;
use super::tree::{Param, ParamList, Span, Value};
use super::variables::{self, Dialect};

/// Nesting deeper than this is rejected (no real deck comes close; it keeps hostile input
/// from exhausting the stack when the tree is dropped or compared).
pub const MAX_DEPTH: usize = 100;

/// Parses a YAML deck; `file` is only used for spans. Deck variables (`#{NAME = expr}`
/// before `Peridigm:`, `{expr}` anywhere) are substituted first ([`super::variables`]). See
/// the module docs for the rules.
pub fn parse_yaml(text: &str, file: &Path) -> Result<ParamList, DeckError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let substituted = variables::substitute(text, file, Dialect::Yaml)?;
    let (source, drops) = teuchos_escapes_and_drops(&substituted.text);
    let mut reader = Reader {
        parser: Parser::new_from_str(&source),
        file: Arc::from(file),
        whole_numbers: &substituted.whole_numbers,
        drops,
    };
    reader.document()
}

/// Rewrites backslash escapes inside double-quoted scalars the way the Teuchos YAML
/// parser reads them: `\X` becomes `X`, except `\"`, `\\` and a backslash before a line
/// break, which are left for the YAML parser (it reads them the same way Teuchos does, or
/// as a line continuation). Plain scalars, single-quoted scalars and comments are
/// untouched. Returns the input itself when there is no backslash at all.
#[cfg(test)]
fn teuchos_escapes(text: &str) -> Cow<'_, str> {
    teuchos_escapes_and_drops(text).0
}

/// [`teuchos_escapes`], and where it dropped a backslash: the 1-based line and the column of
/// the output character that followed it. (Lines are kept; columns shift left by one after
/// each drop, which [`Reader::source_col`] undoes.)
fn teuchos_escapes_and_drops(text: &str) -> (Cow<'_, str>, Vec<(usize, usize)>) {
    enum State {
        /// Between tokens.
        Between,
        /// Inside a plain (unquoted) scalar, where quotes are ordinary characters.
        Plain,
        Comment,
        Single,
        Double,
    }
    if !text.contains('\\') {
        return (Cow::Borrowed(text), Vec::new());
    }
    let mut drops = Vec::new();
    let block = block_scalar_lines(text);
    let (mut line, mut col) = (1, 1);
    let mut out = String::with_capacity(text.len());
    let mut state = State::Between;
    let mut prev: Option<char> = None;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if col == 1 && block.get(line - 1).copied().unwrap_or(false) {
            // A block scalar's line is literal text: copy it as it is.
            out.push(c);
            let mut end = c;
            while end != '\n' {
                let Some(d) = chars.next() else { break };
                out.push(d);
                end = d;
            }
            line += 1;
            state = State::Between;
            prev = Some(end);
            continue;
        }
        let next = chars.peek().copied();
        let next_is_blank = next.is_none_or(char::is_whitespace);
        match state {
            State::Comment => {
                if c == '\n' {
                    state = State::Between;
                }
            }
            State::Single => {
                if c == '\'' {
                    if next == Some('\'') {
                        // `''` is an escaped quote, not the end of the scalar.
                        chars.next();
                        out.push_str("''");
                        col += 2;
                        prev = Some(c);
                        continue;
                    }
                    state = State::Between;
                }
            }
            State::Double => match c {
                '\\' => match next {
                    Some('"' | '\\') => {
                        out.push(c);
                        out.push(chars.next().unwrap_or(c));
                        col += 2;
                        prev = None;
                        continue;
                    }
                    Some('\n' | '\r') | None => {}
                    // Teuchos: the backslash only protects the next character.
                    Some(_) => {
                        drops.push((line, col));
                        prev = Some(c);
                        continue;
                    }
                },
                '"' => state = State::Between,
                _ => {}
            },
            State::Plain => {
                if c == '\n' || matches!(c, ',' | '[' | ']' | '{' | '}') {
                    state = State::Between;
                } else if c == '#' && prev.is_some_and(char::is_whitespace) {
                    state = State::Comment;
                } else if c == ':' && next_is_blank {
                    state = State::Between;
                }
            }
            State::Between => match c {
                '#' => state = State::Comment,
                '"' => state = State::Double,
                '\'' => state = State::Single,
                '-' | '?' | ':' if next_is_blank => {}
                c if c.is_whitespace() || matches!(c, ',' | '[' | ']' | '{' | '}') => {}
                _ => state = State::Plain,
            },
        }
        out.push(c);
        if c == '\n' {
            (line, col) = (line + 1, 1);
        } else {
            col += 1;
        }
        prev = Some(c);
    }
    (Cow::Owned(out), drops)
}

/// For each line of `text` (split at `\n`), whether it belongs to the body of a `|` or `>`
/// block scalar: the lines after one that ends in `: |` or `: >` (with indentation and
/// chomping indicators, and a comment, allowed) that are blank or indented more than that
/// line. Text passes that follow YAML quoting ([`teuchos_escapes`], the deck-variable pass)
/// treat those lines as literal text, as YAML does.
pub(super) fn block_scalar_lines(text: &str) -> Vec<bool> {
    let indent = |l: &str| l.len() - l.trim_start_matches(' ').len();
    let mut parent: Option<usize> = None;
    text.split('\n')
        .map(|l| {
            let l = l.strip_suffix('\r').unwrap_or(l);
            if let Some(p) = parent {
                if l.trim().is_empty() || indent(l) > p {
                    return true;
                }
                parent = None;
            }
            // `: |` or `: >`, then only indicators, and blanks or a comment.
            let starts_block = l.match_indices([':']).any(|(i, _)| {
                let rest = &l[i + 1..];
                let Some(rest) = rest.strip_prefix([' ', '\t']) else {
                    return false;
                };
                let Some(rest) = rest
                    .trim_start_matches([' ', '\t'])
                    .strip_prefix(['|', '>'])
                else {
                    return false;
                };
                let rest =
                    rest.trim_start_matches(|c: char| c.is_ascii_digit() || c == '+' || c == '-');
                rest.trim().is_empty()
                    || (rest.starts_with([' ', '\t']) && rest.trim_start().starts_with('#'))
            });
            if starts_block {
                parent = Some(indent(l));
            }
            false
        })
        .collect()
}

/// Pulls events from the YAML parser and builds the parameter tree.
struct Reader<'a> {
    parser: Parser<std::str::Chars<'a>>,
    file: Arc<Path>,
    /// Where deck variables wrote whole numbers ([`variables::Substituted::whole_numbers`]).
    whole_numbers: &'a HashMap<(usize, usize), String>,
    /// Where [`teuchos_escapes_and_drops`] dropped backslashes.
    drops: Vec<(usize, usize)>,
}

impl Reader<'_> {
    /// The column in the text before Teuchos escapes were rewritten of `line`:`col` after.
    fn source_col(&self, line: usize, col: usize) -> usize {
        col + self
            .drops
            .iter()
            .filter(|&&(l, c)| l == line && c <= col)
            .count()
    }

    fn span(&self, m: Marker) -> Span {
        Span::new(self.file.clone(), m.line().max(1), m.col() + 1)
    }

    /// The next event and where it starts.
    fn next(&mut self) -> Result<(Event, Span), DeckError> {
        match self.parser.next_token() {
            Ok((ev, m)) => Ok((ev, self.span(m))),
            Err(e) => Err(DeckError::syntax(
                &self.span(*e.marker()),
                format!(
                    "{} (check the indentation, which must use spaces and no tabs, and \
                     the quoting near here)",
                    e.info()
                ),
            )),
        }
    }

    /// The whole stream: exactly one document holding `Key: {map}`.
    fn document(&mut self) -> Result<ParamList, DeckError> {
        let (ev, span) = self.next()?;
        if ev != Event::StreamStart {
            return Err(unexpected(&ev, &span));
        }
        let empty = |span: &Span| {
            DeckError::syntax(
                span,
                "the deck is empty; a YAML deck is one top-level key, `Peridigm:`, with the \
                 parameter lists indented under it",
            )
        };
        let (ev, span) = self.next()?;
        match ev {
            Event::DocumentStart => {}
            Event::StreamEnd => return Err(empty(&span)),
            _ => return Err(unexpected(&ev, &span)),
        }

        // The root node: a mapping with one key.
        let (ev, span) = self.next()?;
        match ev {
            Event::MappingStart(anchor, tag) => check_props(anchor, tag.as_ref(), &span)?,
            Event::DocumentEnd => return Err(empty(&span)),
            Event::SequenceStart(..) | Event::Scalar(..) => {
                return Err(DeckError::syntax(
                    &span,
                    "a YAML deck must be a map with one top-level key, `Peridigm:`, with the \
                     parameter lists indented under it",
                ));
            }
            _ => return Err(unexpected(&ev, &span)),
        }
        let (ev, key_span) = self.next()?;
        let root_name = match ev {
            Event::Scalar(name, _, anchor, tag) => {
                check_props(anchor, tag.as_ref(), &key_span)?;
                check_name(&name, &key_span)?;
                name
            }
            Event::MappingEnd => return Err(empty(&key_span)),
            _ => return Err(unexpected(&ev, &key_span)),
        };
        let root = ParamList::new(root_name, "Peridigm", key_span);
        let (ev, span) = self.next()?;
        let root = match ev {
            Event::MappingStart(anchor, tag) => {
                check_props(anchor, tag.as_ref(), &span)?;
                self.map_body(root)?
            }
            Event::Scalar(text, TScalarStyle::Plain, 0, None) if text.is_empty() => root,
            Event::Scalar(..) => {
                return Err(DeckError::syntax(
                    &span,
                    format!(
                        "the top-level key '{}' must hold the parameter lists as an \
                         indented map, not a single value",
                        root.name
                    ),
                ));
            }
            _ => return Err(self.bad_value(&ev, &span, &root.name)),
        };

        // Nothing else may follow the root key.
        let (ev, span) = self.next()?;
        match ev {
            Event::MappingEnd => {}
            Event::Scalar(key, ..) => {
                return Err(DeckError::syntax(
                    &span,
                    format!(
                        "a deck has exactly one top-level key, but '{key}' follows '{}'; \
                         indent it under '{}:' or remove it",
                        root.name, root.name
                    ),
                ));
            }
            _ => return Err(unexpected(&ev, &span)),
        }
        let (ev, span) = self.next()?;
        if ev != Event::DocumentEnd {
            return Err(unexpected(&ev, &span));
        }
        let (ev, span) = self.next()?;
        match ev {
            Event::StreamEnd => Ok(root),
            Event::DocumentStart => Err(DeckError::unsupported(
                &span,
                "multiple YAML documents",
                "a deck is a single YAML document; remove the '---' separator and what \
                 follows it",
            )),
            _ => Err(unexpected(&ev, &span)),
        }
    }

    /// Reads the entries of the mapping whose `MappingStart` was just consumed, into
    /// `list`, up to and including its `MappingEnd`. Nested maps are handled with an
    /// explicit stack, so hostile nesting cannot overflow the call stack.
    fn map_body(&mut self, list: ParamList) -> Result<ParamList, DeckError> {
        let mut stack = vec![list];
        loop {
            let (ev, span) = self.next()?;
            match ev {
                Event::MappingEnd => {
                    let Some(done) = stack.pop() else {
                        return Err(unexpected(&Event::MappingEnd, &span));
                    };
                    let Some(parent) = stack.last_mut() else {
                        return Ok(done);
                    };
                    parent.push(Param {
                        name: done.name.clone(),
                        span: done.span.clone(),
                        value: Value::List(done),
                    })?;
                }
                Event::Scalar(key, _, anchor, tag) => {
                    check_props(anchor, tag.as_ref(), &span)?;
                    check_name(&key, &span)?;
                    let (value_ev, value_span) = self.next()?;
                    let Some(parent) = stack.last_mut() else {
                        return Err(unexpected(&value_ev, &value_span));
                    };
                    let path = format!("{}/{key}", parent.path);
                    match value_ev {
                        Event::Scalar(text, style, anchor, tag) => {
                            check_props(anchor, tag.as_ref(), &value_span)?;
                            let plain = style == TScalarStyle::Plain;
                            let substituted = plain
                                && self
                                    .whole_numbers
                                    .get(&(
                                        value_span.line,
                                        self.source_col(value_span.line, value_span.col),
                                    ))
                                    .is_some_and(|digits| *digits == text);
                            let value = match style {
                                // `Key:` with nothing after it: an empty list (Teuchos).
                                TScalarStyle::Plain if text.is_empty() => {
                                    Value::List(ParamList::new(key.clone(), path, span.clone()))
                                }
                                TScalarStyle::Plain => scalar::type_plain(&text),
                                _ => Value::Str(text),
                            };
                            let substituted = substituted && matches!(value, Value::Int(_));
                            parent.push_scalar(
                                Param {
                                    name: key,
                                    value,
                                    span,
                                },
                                substituted,
                            )?;
                        }
                        Event::MappingStart(anchor, tag) => {
                            check_props(anchor, tag.as_ref(), &value_span)?;
                            if stack.len() >= MAX_DEPTH {
                                return Err(DeckError::syntax(
                                    &span,
                                    format!(
                                        "parameter lists are nested more than {MAX_DEPTH} \
                                         deep; check the indentation"
                                    ),
                                ));
                            }
                            stack.push(ParamList::new(key, path, span));
                        }
                        _ => return Err(self.bad_value(&value_ev, &value_span, &key)),
                    }
                }
                Event::MappingStart(..) | Event::SequenceStart(..) => {
                    return Err(DeckError::unsupported(
                        &span,
                        "YAML complex key",
                        "a map key must be a plain name such as `Horizon`",
                    ));
                }
                Event::Alias(_) => return Err(alias(&span)),
                _ => return Err(unexpected(&ev, &span)),
            }
        }
    }

    /// The error for a value event that is neither a scalar nor a map.
    fn bad_value(&self, ev: &Event, span: &Span, key: &str) -> DeckError {
        match ev {
            Event::SequenceStart(..) => DeckError::unsupported(
                span,
                "YAML sequence",
                format!(
                    "parameter '{key}' holds a sequence ('- item' or '[a, b]'), but Peridigm \
                     parameters are single values or nested maps; write a list of names as \
                     one quoted, blank-separated string, e.g. \"block_1 block_2\""
                ),
            ),
            Event::Alias(_) => alias(span),
            _ => unexpected(ev, span),
        }
    }
}

/// Anchors and tags are not part of a Teuchos parameter list.
fn check_props(anchor: usize, tag: Option<&Tag>, span: &Span) -> Result<(), DeckError> {
    if anchor != 0 {
        return Err(DeckError::unsupported(
            span,
            "YAML anchor",
            "anchors (&name) and aliases (*name) are not supported; write the values out \
             in full",
        ));
    }
    if let Some(tag) = tag {
        return Err(DeckError::unsupported(
            span,
            "YAML tag",
            format!(
                "YAML tags (here '{}{}') are not supported; quote a value to make it a \
                 string",
                tag.handle, tag.suffix
            ),
        ));
    }
    Ok(())
}

fn check_name(name: &str, span: &Span) -> Result<(), DeckError> {
    if name.trim().is_empty() {
        return Err(DeckError::syntax(
            span,
            "empty parameter name; write a name before the ':'",
        ));
    }
    Ok(())
}

fn alias(span: &Span) -> DeckError {
    DeckError::unsupported(
        span,
        "YAML alias",
        "anchors (&name) and aliases (*name) are not supported; write the values out in full",
    )
}

/// An event the YAML parser should never produce at this point.
fn unexpected(ev: &Event, span: &Span) -> DeckError {
    DeckError::syntax(span, format!("unexpected YAML structure ({ev:?}) here"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<ParamList, DeckError> {
        parse_yaml(text, Path::new("t.yaml"))
    }

    fn err(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    const DECK: &str = r#"# a comment
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    Number Points X: 2
    X Origin: -2.0
  Solver:
    Verbose: false
    Final Time: 0.00005
    Verlet:
      Fixed dt: 1.E-12
      Flag: YES
      Safety: .5
  Names: 'block_1 block_2'
  Quoted Number: "1.0"
  Plain Text: Elastic Plastic   # trailing comment
  Expr: "if(t <= 0.2)\{ value = 0.0; \} else\{ value = 1; \}"
  Esc: "a\"b\\c"
  Block: |
    line one
    line two
  Tilde: ~
  Output Variables:
"#;

    #[test]
    fn typing_and_structure() {
        let root = parse(DECK).unwrap();
        assert_eq!(root.name, "Peridigm");
        assert_eq!(root.path, "Peridigm");
        assert_eq!((root.span.line, root.span.col), (2, 1));
        let d = root.req_sublist("discretization").unwrap();
        assert_eq!(d.path, "Peridigm/Discretization");
        assert_eq!(
            d.get("Type").unwrap().value,
            Value::Str("PdQuickGrid".into())
        );
        assert_eq!(d.get("Number Points X").unwrap().value, Value::Int(2));
        assert_eq!(d.req_f64("X Origin").unwrap(), -2.0);
        let s = root.req_sublist("Solver").unwrap();
        assert_eq!(s.get("Verbose").unwrap().value, Value::Bool(false));
        assert_eq!(s.req_f64("Final Time").unwrap(), 0.00005);
        let v = s.req_sublist("Verlet").unwrap();
        assert_eq!(v.path, "Peridigm/Solver/Verlet");
        assert_eq!((v.span.line, v.span.col), (10, 5));
        assert_eq!(v.req_f64("Fixed dt").unwrap(), 1e-12);
        assert_eq!(
            (v.span_of("Fixed dt").line, v.span_of("Fixed dt").col),
            (11, 7)
        );
        assert!(v.req_bool("flag").unwrap());
        assert_eq!(v.req_f64("Safety").unwrap(), 0.5);
        assert_eq!(root.req_str("Names").unwrap(), "block_1 block_2");
        assert_eq!(
            root.get("Quoted Number").unwrap().value,
            Value::Str("1.0".into())
        );
        assert_eq!(root.req_str("Plain Text").unwrap(), "Elastic Plastic");
        assert_eq!(
            root.req_str("Expr").unwrap(),
            "if(t <= 0.2){ value = 0.0; } else{ value = 1; }"
        );
        assert_eq!(root.req_str("Esc").unwrap(), "a\"b\\c");
        assert_eq!(root.req_str("Block").unwrap(), "line one\nline two\n");
        assert_eq!(root.req_str("Tilde").unwrap(), "~");
        let ov = root.req_sublist("Output Variables").unwrap();
        assert!(ov.is_empty());
        assert_eq!(ov.path, "Peridigm/Output Variables");
        let order: Vec<_> = root.entries().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            order,
            [
                "Discretization",
                "Solver",
                "Names",
                "Quoted Number",
                "Plain Text",
                "Expr",
                "Esc",
                "Block",
                "Tilde",
                "Output Variables"
            ]
        );
    }

    #[test]
    fn flow_maps_and_other_root_names() {
        let root = parse("Deck: {A: 1, B: {C: x}}\n").unwrap();
        assert_eq!(root.name, "Deck");
        assert_eq!(root.path, "Peridigm");
        assert_eq!(root.req_i64("a").unwrap(), 1);
        assert_eq!(root.req_sublist("B").unwrap().path, "Peridigm/B");
        assert!(parse("---\nPeridigm:\n...\n").unwrap().is_empty());
    }

    #[test]
    fn escapes_only_inside_double_quotes() {
        assert_eq!(teuchos_escapes("a: b"), "a: b");
        assert_eq!(
            teuchos_escapes("k: \"x\\{y\\}\" # c\\{\n"),
            "k: \"x{y}\" # c\\{\n"
        );
        assert_eq!(teuchos_escapes("k: 'a\\{''b'"), "k: 'a\\{''b'");
        assert_eq!(teuchos_escapes("k: it's \"a\\{\""), "k: it's \"a\\{\"");
        assert_eq!(teuchos_escapes("k: \"\\\\{\""), "k: \"\\\\{\"");
        let root = parse("P:\n  k: 'a\\{b'\n  p: a\\b\n").unwrap();
        assert_eq!(root.req_str("k").unwrap(), "a\\{b");
        assert_eq!(root.req_str("p").unwrap(), "a\\b");
    }

    #[test]
    fn block_scalars_are_literal_text() {
        let text = "P:\n  A: |2- # c\n    \"x\\{\n\n    y\n  B: \"\\{\"\n  C: >\n   z\n  D: 1\n";
        assert_eq!(
            block_scalar_lines(text),
            [
                false, false, true, true, true, false, false, true, false, false
            ]
        );
        // A quoted key with " #" in it.
        assert_eq!(
            block_scalar_lines("P:\n  \"a #b\": |\n    \"\\x\n"),
            [false, false, true, true]
        );
        let root = parse(text).unwrap();
        assert_eq!(root.req_str("A").unwrap(), "\"x\\{\n\ny");
        assert_eq!(root.req_str("C").unwrap(), "z\n");
        assert_eq!(root.req_i64("D").unwrap(), 1);
        assert_eq!(root.req_str("B").unwrap(), "{");
    }

    #[test]
    fn syntax_errors_have_locations() {
        assert_eq!(
            err("Peridigm:\n  A: 1\n B: 2\n"),
            "t.yaml:3:3: syntax error: while parsing a block mapping, did not find expected \
             key (check the indentation, which must use spaces and no tabs, and the quoting \
             near here)"
        );
        assert_eq!(
            err("Peridigm:\n  A: \"open\n"),
            "t.yaml:2:6: syntax error: while scanning a quoted scalar, found unexpected end \
             of stream (check the indentation, which must use spaces and no tabs, and the \
             quoting near here)"
        );
        assert_eq!(
            err("Peridigm:\n\tA: 1\n"),
            "t.yaml:2:2: syntax error: tabs disallowed within this context (block \
             indentation) (check the indentation, which must use spaces and no tabs, and \
             the quoting near here)"
        );
        assert_eq!(
            err(""),
            "t.yaml:1:1: syntax error: the deck is empty; a YAML deck is one top-level key, \
             `Peridigm:`, with the parameter lists indented under it"
        );
        assert!(err("# only a comment\n").contains("the deck is empty"));
        assert_eq!(
            err("- a\n- b\n"),
            "t.yaml:1:1: syntax error: a YAML deck must be a map with one top-level key, \
             `Peridigm:`, with the parameter lists indented under it"
        );
        assert_eq!(
            err("Peridigm:\n  A: 1\nSolver:\n  B: 2\n"),
            "t.yaml:3:1: syntax error: a deck has exactly one top-level key, but 'Solver' \
             follows 'Peridigm'; indent it under 'Peridigm:' or remove it"
        );
        assert_eq!(
            err("Peridigm: 5\n"),
            "t.yaml:1:11: syntax error: the top-level key 'Peridigm' must hold the parameter \
             lists as an indented map, not a single value"
        );
        assert_eq!(
            err("Peridigm:\n  \"\": 1\n"),
            "t.yaml:2:3: syntax error: empty parameter name; write a name before the ':'"
        );
    }

    #[test]
    fn duplicates_point_at_the_second() {
        assert_eq!(parse("P:\n  A: 1\n  A: 1\n").unwrap().len(), 1);
        assert!(err("P:\n  A: 1\n  A: \"1\"\n").starts_with("t.yaml:3:3: syntax error: duplicate"));
        assert_eq!(
            err("Peridigm:\n  Solver:\n    A: 1\n  solver:\n    B: 2\n"),
            "t.yaml:4:3: syntax error: duplicate parameter 'solver' in 'Peridigm' (first \
             given as 'Solver' at line 2); keep only one of them (names are compared \
             ignoring case)"
        );
        assert!(
            err("Peridigm:\n  S:\n    Horizon: 1.0\n    Horizon: 2.0\n").starts_with(
                "t.yaml:4:5: syntax error: duplicate parameter 'Horizon' in 'Peridigm/S'"
            )
        );
    }

    #[test]
    fn unsupported_yaml_features() {
        assert_eq!(
            err("Peridigm:\n  Blocks:\n    - a\n    - b\n"),
            "unsupported: YAML sequence (t.yaml:3:5): parameter 'Blocks' holds a sequence \
             ('- item' or '[a, b]'), but Peridigm parameters are single values or nested \
             maps; write a list of names as one quoted, blank-separated string, e.g. \
             \"block_1 block_2\""
        );
        assert!(
            err("Peridigm:\n  B: [1, 2]\n").starts_with("unsupported: YAML sequence (t.yaml:2:6)")
        );
        assert_eq!(
            err("Peridigm:\n  A: &x 1\n  B: *x\n"),
            "unsupported: YAML anchor (t.yaml:2:9): anchors (&name) and aliases (*name) are \
             not supported; write the values out in full"
        );
        assert!(err("Peridigm:\n  A: 1\n  B: *x\n").starts_with("t.yaml:3:6: syntax error: "));
        assert_eq!(
            err("Peridigm:\n  A: !!str 1\n"),
            "unsupported: YAML tag (t.yaml:2:12): YAML tags (here 'tag:yaml.org,2002:str') \
             are not supported; quote a value to make it a string"
        );
        assert!(
            err("Peridigm:\n  ? [a, b]\n  : 1\n")
                .starts_with("unsupported: YAML complex key (t.yaml:2:5)")
        );
        assert_eq!(
            err("Peridigm:\n  A: 1\n---\nPeridigm:\n  B: 2\n"),
            "unsupported: multiple YAML documents (t.yaml:3:1): a deck is a single YAML \
             document; remove the '---' separator and what follows it"
        );
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let mut deck = String::from("P:\n");
        for i in 0..(MAX_DEPTH + 5) {
            deck.push_str(&" ".repeat(2 * (i + 1)));
            deck.push_str(&format!("L{i}:\n"));
        }
        deck.push_str(&" ".repeat(2 * (MAX_DEPTH + 6)));
        deck.push_str("x: 1\n");
        assert!(err(&deck).contains("nested more than 100 deep"));
        let flow = format!("P: {}{}", "{a: ".repeat(500), "}".repeat(500));
        assert!(parse(&flow).is_err());
    }

    #[test]
    fn deck_variables_are_typed_as_users_expect() {
        let root = parse(
            "#{RHO = 8000}\n#{N = 10}\n#{H = 3*0.5}\n#{FILE = \"plate.g\"}\nPeridigm:\n  \
             Density: {RHO}\n  Number Points X: {N}\n  Horizon: {H}\n  Literal: 8000\n  \
             Glued: 1{N}\n  Mesh: \"{FILE}\"\n  Bulk Modulus: {RHO}.0\n",
        )
        .unwrap();
        // A whole number that one substitution wrote reads as a double or an int.
        assert_eq!(root.req_f64("Density").unwrap(), 8000.0);
        assert_eq!(root.req_i64("Density").unwrap(), 8000);
        assert!(root.substituted("density"));
        assert_eq!(root.req_i64("Number Points X").unwrap(), 10);
        assert_eq!(root.req_f64("Horizon").unwrap(), 1.5);
        assert_eq!(root.req_str("Mesh").unwrap(), "plate.g");
        assert_eq!(root.req_f64("Bulk Modulus").unwrap(), 8000.0);
        // Literal ints, and ints only partly substituted, stay strict.
        assert!(!root.substituted("Literal"));
        assert!(
            root.req_f64("Literal")
                .unwrap_err()
                .to_string()
                .contains("write 8000.0")
        );
        assert!(!root.substituted("Glued"));
        assert!(root.req_f64("Glued").is_err());
        assert_eq!(root.get("Glued").unwrap().span.line, 10);
    }

    #[test]
    fn never_panics_on_mutations() {
        // Deterministic mutation fuzzing: delete, duplicate or replace bytes of a deck.
        let base = DECK.as_bytes();
        let specials = b" \t\n:#\"'\\-[]{}&*!|>?,.0e";
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut rand = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for _ in 0..3000 {
            let mut bytes = base.to_vec();
            for _ in 0..(1 + rand() % 4) {
                let i = (rand() as usize) % bytes.len();
                match rand() % 3 {
                    0 => {
                        bytes.remove(i);
                    }
                    1 => bytes.insert(i, specials[(rand() as usize) % specials.len()]),
                    _ => bytes[i] = specials[(rand() as usize) % specials.len()],
                }
            }
            let text = String::from_utf8_lossy(&bytes);
            let _ = parse(&text);
        }
    }
}
