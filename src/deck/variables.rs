//! Deck variables: `#{NAME = expr}` definitions and `{expr}` substitutions (Users Guide
//! §2.2.4.3 "Variables"; spec §11 "Preprocessing").
//!
//! Until 2019 Peridigm ran every YAML and free-format deck through SEAMS Aprepro before
//! reading it (spec §11, upstream commit `4d605244`). Decks of that time define variables on
//! comment lines at the top and use them in braces (Users Guide §2.2.4.3, §3.6.6.2):
//!
//! ```yaml
//! #{DENSITY = 8000}
//! #{HORIZON = 3*0.5}
//! Peridigm:
//!   Materials:
//!     Steel:
//!       Density: {DENSITY}
//! ```
//!
//! This module is the part of Aprepro those decks use, run on the text before the YAML or
//! free-format reader sees it:
//!
//! * Substitution is on only in a deck that defines a variable, that is, has a *definition
//!   line*. Any other deck is read exactly as written, so the braces of RTC code in today's
//!   decks (`if(t<=1){value=-y*1.0e-6*t;}`, used unescaped by the regression cases) need no
//!   escaping.
//! * A definition line holds `#{NAME = expr}` (or `{NAME = expr}`), possibly several on one
//!   line, then optionally a `#` comment. `expr` is an expression of the function language
//!   (`systems::function`, Users Guide §2.2.4.2, Table 2.5) over the variables defined on
//!   earlier lines, or a double-quoted string (`#{MESH = "plate.g"}`), which `{MESH}`
//!   substitutes alone. A variable may be redefined; each use sees the latest definition
//!   above it. The line itself reads as a blank line, so line numbers stay the file's.
//! * Elsewhere, `{expr}` is replaced by the value of `expr`, except in `#` comments and
//!   except braces that hold RTC code, which stay as written while their inside is still
//!   substituted: a group with a `;` or an assignment (`=`, `+=`, ...), such as
//!   `if(t <= {T1}) { value = {V}*t; }`. `\{` and `\}` are literal braces (Aprepro's
//!   escapes, as in `examples/twist_and_pull/twist_and_pull.yaml`); they are passed on
//!   unchanged and the readers and the function language read them as braces.
//! * A whole number (|v| < 2^53) is written without a decimal point, anything else in the
//!   shortest form that reads back as the same double (`0.3333333333333333`, `1e-7`). A
//!   negative value right after an operator (`+ - * / % ^`) is parenthesised, so `t-{A}`
//!   with `A = -1` gives `t-(-1)` and not `t--1` (Aprepro does not do this).
//! * Typing: Aprepro wrote `8000` for `Density: {DENSITY}` above, which Teuchos read as an
//!   int, so Peridigm stopped with its int/double error. Here a scalar that is exactly one
//!   whole-number substitution is remembered ([`Substituted::whole_numbers`],
//!   `ParamList::substituted`) and reads as an int where an int is expected
//!   (`Number Points X: {N}`) and as a double where a double is expected. Numbers written
//!   literally keep the strict rules (`Horizon: 1` stays an error).
//! * Errors are [`DeckError::Syntax`] at the offending character, with the deck line and a
//!   caret under it; an unknown name gets a did-you-mean from the function language.
//!
//! Not implemented, as no deck we know uses them: Aprepro's string functions, `{if}`/`{loop}`
//! blocks, `{include}`, `{ECHO}` control, definitions inside a value (write them on their own
//! lines), and substitution in XML decks (Peridigm never ran Aprepro on XML).

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use systems::function::Function;

use super::error::{DeckError, caret_excerpt};
use super::tree::Span;

/// Which reader the text is for; it decides what a comment is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dialect {
    /// YAML: `#` at the start of a token or after a blank, outside quoted scalars.
    Yaml,
    /// Free format: `#` at the start of the line or after a blank, outside double quotes.
    FreeFormat,
}

/// The text after substitution.
#[derive(Debug, Clone, PartialEq)]
pub struct Substituted<'t> {
    /// The text the reader parses: the input itself when the deck defines no variable.
    pub text: Cow<'t, str>,
    /// Every whole-number substitution, by the 1-based line and column (in characters) of
    /// its first character in [`Substituted::text`], with the digits written there. A
    /// reader marks a scalar that starts there and consists of exactly those digits as
    /// `substituted` (see the module docs on typing).
    pub whole_numbers: HashMap<(usize, usize), String>,
}

/// Longest text of one `{...}` group that is looked at; a longer group is an error (no deck
/// needs one, and it keeps hostile input from making the scan quadratic in practice).
const MAX_GROUP_CHARS: usize = 100_000;

/// Runs the substitution pass over `text` (see the module docs); `file` names the deck in
/// errors.
///
/// # Errors
/// An expression that does not compile or has no finite value, an unclosed `{`, a bad
/// variable name, a string variable used in arithmetic.
pub fn substitute<'t>(
    text: &'t str,
    file: &Path,
    dialect: Dialect,
) -> Result<Substituted<'t>, DeckError> {
    if !defines_variables(text) {
        return Ok(Substituted {
            text: Cow::Borrowed(text),
            whole_numbers: HashMap::new(),
        });
    }
    let mut pass = Pass {
        src: text,
        chars: text.chars().collect(),
        file: Arc::from(file),
        dialect,
        names: Vec::new(),
        values: Vec::new(),
        strings: Vec::new(),
        out: String::with_capacity(text.len()),
        out_line: 1,
        out_col: 1,
        last_significant: None,
        state: State::Between,
        block: match dialect {
            Dialect::Yaml => super::yaml::block_scalar_lines(text),
            Dialect::FreeFormat => Vec::new(),
        },
        in_block: false,
        whole_numbers: HashMap::new(),
    };
    pass.run()?;
    Ok(Substituted {
        text: Cow::Owned(pass.out),
        whole_numbers: pass.whole_numbers,
    })
}

/// Whether `text` has a definition line, which turns substitution on (see the module docs).
pub fn defines_variables(text: &str) -> bool {
    text.lines().any(|l| definition_start(l).is_some())
}

/// Where the first definition of `line` starts (the index of its `{`, in characters) if the
/// line is a definition line: blanks, an optional `#`, then `{NAME =` (not `==`).
fn definition_start(line: &str) -> Option<usize> {
    let chars: Vec<char> = line.chars().collect();
    let mut i = 0;
    while i < chars.len() && matches!(chars[i], ' ' | '\t') {
        i += 1;
    }
    if chars.get(i) == Some(&'#') {
        i += 1;
    }
    let open = i;
    (chars.get(i) == Some(&'{')).then_some(())?;
    split_definition(&chars[open + 1..])?;
    Some(open)
}

/// `NAME = rest` → `(NAME, index of rest)`, if `content` starts that way (blanks allowed,
/// `==` is not an assignment).
fn split_definition(content: &[char]) -> Option<(String, usize)> {
    let mut i = 0;
    let skip_blanks = |i: &mut usize| {
        while *i < content.len() && content[*i].is_whitespace() {
            *i += 1;
        }
    };
    skip_blanks(&mut i);
    let start = i;
    if !content
        .get(i)
        .is_some_and(|c| c.is_ascii_alphabetic() || *c == '_')
    {
        return None;
    }
    while i < content.len() && (content[i].is_ascii_alphanumeric() || content[i] == '_') {
        i += 1;
    }
    let name: String = content[start..i].iter().collect();
    skip_blanks(&mut i);
    if content.get(i) != Some(&'=') || content.get(i + 1) == Some(&'=') {
        return None;
    }
    Some((name, i + 1))
}

/// Where the scan is, for telling comments from text (see [`Dialect`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    /// Between tokens.
    Between,
    /// Inside a plain (unquoted) YAML scalar, or a free-format word.
    Plain,
    /// In a `#` comment, up to the end of the line.
    Comment,
    /// Inside a single-quoted YAML scalar.
    Single,
    /// Inside a double-quoted scalar.
    Double,
}

/// One run over the text.
struct Pass<'t> {
    src: &'t str,
    chars: Vec<char>,
    file: Arc<Path>,
    dialect: Dialect,
    /// Numeric variables, in definition order, and their values.
    names: Vec<String>,
    values: Vec<f64>,
    /// String variables and their text.
    strings: Vec<(String, String)>,
    out: String,
    /// Line and column of the next character written to `out`.
    out_line: usize,
    out_col: usize,
    /// The last non-blank character written on the current output line.
    last_significant: Option<char>,
    state: State,
    /// Which lines are the body of a YAML block scalar (literal text: no quotes, no
    /// comments), and whether the current line is one.
    block: Vec<bool>,
    in_block: bool,
    whole_numbers: HashMap<(usize, usize), String>,
}

impl Pass<'_> {
    fn run(&mut self) -> Result<(), DeckError> {
        let (mut i, mut line, mut col) = (0, 1, 1);
        let n = self.chars.len();
        while i < n {
            if col == 1 {
                self.in_block = self.block.get(line - 1).copied().unwrap_or(false);
            }
            if col == 1
                && self.state == State::Between
                && let Some(end) = self.definition_line(i, line)?
            {
                // The line reads as blank; its line break is copied below.
                col += end - i;
                i = end;
                continue;
            }
            let c = self.chars[i];
            let next = self.chars.get(i + 1).copied();
            if c == '\\' && matches!(next, Some('{' | '}')) {
                self.step_state(c, i);
                self.emit('\\');
                self.emit(next.unwrap_or('{'));
                i += 2;
                col += 2;
                continue;
            }
            if c == '{' && self.state != State::Comment {
                let close = self.matching_brace(i, line, col)?;
                let content = &self.chars[i + 1..close];
                if is_code(content) {
                    // RTC code: keep the brace, substitute inside.
                    self.emit('{');
                    i += 1;
                    col += 1;
                    continue;
                }
                let content: String = content.iter().collect();
                let replacement = self.evaluate(&content, line, col + 1)?;
                self.write_value(replacement);
                for &c in &self.chars[i..=close] {
                    if c == '\n' {
                        line += 1;
                        col = 1;
                    } else {
                        col += 1;
                    }
                }
                i = close + 1;
                continue;
            }
            self.step_state(c, i);
            self.emit(c);
            i += 1;
            if c == '\n' {
                line += 1;
                col = 1;
            } else {
                col += 1;
            }
        }
        Ok(())
    }

    /// Writes one character, keeping the output position.
    fn emit(&mut self, c: char) {
        self.out.push(c);
        if c == '\n' {
            self.out_line += 1;
            self.out_col = 1;
            self.last_significant = None;
        } else {
            self.out_col += 1;
            if !c.is_whitespace() {
                self.last_significant = Some(c);
            }
        }
    }

    /// Writes a substitution's value (see the module docs on formatting).
    fn write_value(&mut self, value: Replacement) {
        let text = match value {
            Replacement::Text(s) => s,
            Replacement::Number(v) => {
                let whole = v.fract() == 0.0 && v.abs() < 9_007_199_254_740_992.0;
                let digits = if whole {
                    format!("{}", v as i64)
                } else {
                    format!("{v:?}")
                };
                let after_operator = self
                    .last_significant
                    .is_some_and(|c| matches!(c, '+' | '-' | '*' | '/' | '%' | '^'));
                if v < 0.0 && after_operator {
                    format!("({digits})")
                } else {
                    if whole {
                        self.whole_numbers
                            .insert((self.out_line, self.out_col), digits.clone());
                    }
                    digits
                }
            }
        };
        for c in text.chars() {
            self.emit(c);
        }
        if self.state == State::Between {
            self.state = State::Plain;
        }
    }

    /// Follows quoting and comments (see [`State`]) for character `c` at index `i`.
    fn step_state(&mut self, c: char, i: usize) {
        if self.in_block {
            return;
        }
        let prev_blank = i == 0 || self.chars[i - 1].is_whitespace();
        let next = self.chars.get(i + 1).copied();
        let next_blank = next.is_none_or(char::is_whitespace);
        if c == '\n' {
            // A YAML quoted scalar may go on over several lines; nothing else does.
            if !(self.dialect == Dialect::Yaml
                && matches!(self.state, State::Single | State::Double))
            {
                self.state = State::Between;
            }
            return;
        }
        self.state = match (self.state, self.dialect) {
            (State::Comment, _) => State::Comment,
            (State::Double, _) => {
                if c == '"' && !self.escaped(i) {
                    State::Between
                } else {
                    State::Double
                }
            }
            (State::Single, _) => {
                // `''` inside is an escaped quote: the state flips twice.
                if c == '\'' {
                    State::Between
                } else {
                    State::Single
                }
            }
            (_, _) if c == '#' && prev_blank => State::Comment,
            (State::Between, Dialect::Yaml) => match c {
                '"' => State::Double,
                '\'' => State::Single,
                '-' | '?' | ':' if next_blank => State::Between,
                c if c.is_whitespace() || matches!(c, ',' | '[' | ']' | '{' | '}') => {
                    State::Between
                }
                _ => State::Plain,
            },
            (State::Plain, Dialect::Yaml) => {
                if matches!(c, ',' | '[' | ']' | '{' | '}') || (c == ':' && next_blank) {
                    State::Between
                } else {
                    State::Plain
                }
            }
            (_, Dialect::FreeFormat) => match c {
                '"' => State::Double,
                c if c.is_whitespace() => State::Between,
                _ => State::Plain,
            },
        };
    }

    /// Whether the character at `i` follows an odd number of backslashes.
    fn escaped(&self, i: usize) -> bool {
        let mut k = i;
        let mut odd = false;
        while k > 0 && self.chars[k - 1] == '\\' {
            odd = !odd;
            k -= 1;
        }
        odd
    }

    /// The index of the `}` that closes the `{` at `open` (nesting counted, `\{` `\}`
    /// skipped).
    fn matching_brace(&self, open: usize, line: usize, col: usize) -> Result<usize, DeckError> {
        let mut depth = 0usize;
        let mut k = open;
        while k < self.chars.len() && k - open <= MAX_GROUP_CHARS {
            match self.chars[k] {
                '\\' => k += 1,
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        return Ok(k);
                    }
                }
                _ => {}
            }
            k += 1;
        }
        Err(self.error(
            line,
            col,
            "this '{' is not closed; close it with '}', or write \\{ for a literal brace \
             (deck variables are on in this deck because it defines one)",
        ))
    }

    /// If the line starting at `start` is a definition line, evaluates its definitions and
    /// returns the index where its line break starts (or the end of the text).
    fn definition_line(&mut self, start: usize, line: usize) -> Result<Option<usize>, DeckError> {
        let end = self.chars[start..]
            .iter()
            .position(|&c| c == '\n')
            .map_or(self.chars.len(), |p| start + p);
        let end = if end > start && self.chars[end - 1] == '\r' {
            end - 1
        } else {
            end
        };
        let text: String = self.chars[start..end].iter().collect();
        let Some(first) = definition_start(&text) else {
            return Ok(None);
        };
        let hashed = text.trim_start().starts_with('#');
        let chars: Vec<char> = text.chars().collect();
        // The groups of the line: (index of '{', index of '}').
        let mut groups = Vec::new();
        let mut k = first;
        loop {
            let Some(close) = close_on_line(&chars, k) else {
                return Err(self.error(
                    line,
                    k + 1,
                    "this '{' is not closed on its line; a definition is one line, \
                     `#{NAME = expression}`",
                ));
            };
            groups.push((k, close));
            k = close + 1;
            while k < chars.len() && matches!(chars[k], ' ' | '\t') {
                k += 1;
            }
            if chars.get(k) == Some(&'#') && chars.get(k + 1) == Some(&'{') {
                k += 1;
            }
            if chars.get(k) != Some(&'{') {
                break;
            }
        }
        // After the groups: nothing, or a comment. On a `#` line the rest is a comment anyway.
        if !hashed && k < chars.len() && chars[k] != '#' {
            return Ok(None);
        }
        for (open, close) in groups {
            let content = &chars[open + 1..close];
            let content_col = open + 2;
            match split_definition(content) {
                Some((name, rhs)) => {
                    self.define(&name, &content[rhs..], line, content_col, content_col + rhs)?
                }
                None => {
                    // `#{EXPR}` on a definition line: checked, and its echo is a comment.
                    let s: String = content.iter().collect();
                    self.evaluate(&s, line, content_col)?;
                }
            }
        }
        Ok(Some(end))
    }

    /// Defines `name` from the right-hand side `rhs`; the definition's text starts at
    /// `line`:`name_col` and `rhs` at `line`:`col`.
    fn define(
        &mut self,
        name: &str,
        rhs: &[char],
        line: usize,
        name_col: usize,
        col: usize,
    ) -> Result<(), DeckError> {
        if name == "value" {
            return Err(self.error(
                line,
                name_col,
                "'value' cannot name a deck variable: it is the result of every function-language \
                 expression",
            ));
        }
        if Function::builtin_names().any(|b| b == name) {
            return Err(self.error(
                line,
                name_col,
                &format!("'{name}' cannot name a deck variable: it is a function of the function language"),
            ));
        }
        if let Err(e) = Function::compile("0", &[name]) {
            return Err(self.error(
                line,
                name_col,
                &format!("'{name}' cannot name a deck variable: {}", e.message),
            ));
        }
        let text: String = rhs.iter().collect();
        let trimmed = text.trim();
        if trimmed.len() >= 2
            && trimmed.starts_with('"')
            && trimmed.ends_with('"')
            && !trimmed[1..trimmed.len() - 1].contains('"')
        {
            let value = trimmed[1..trimmed.len() - 1].to_owned();
            self.forget(name);
            self.strings.push((name.to_owned(), value));
            return Ok(());
        }
        let Replacement::Number(v) = self.evaluate(&text, line, col)? else {
            return Err(self.error(
                line,
                col,
                &format!(
                    "'{}' is a string variable; a string cannot be copied into another \
                     variable, write the string again",
                    text.trim()
                ),
            ));
        };
        self.forget(name);
        self.names.push(name.to_owned());
        self.values.push(v);
        Ok(())
    }

    /// Removes an earlier definition of `name` (a redefinition replaces it).
    fn forget(&mut self, name: &str) {
        if let Some(i) = self.names.iter().position(|n| n == name) {
            self.names.remove(i);
            self.values.remove(i);
        }
        self.strings.retain(|(n, _)| n != name);
    }

    /// The value of the expression `expr`, which starts at `line`:`col` of the deck.
    fn evaluate(&self, expr: &str, line: usize, col: usize) -> Result<Replacement, DeckError> {
        let trimmed = expr.trim();
        if let Some((_, s)) = self.strings.iter().find(|(n, _)| n == trimmed) {
            return Ok(Replacement::Text(s.clone()));
        }
        if trimmed.is_empty() {
            return Err(self.error(
                line,
                col.saturating_sub(1),
                "empty braces: write an expression inside, e.g. {HORIZON}, or \\{\\} for literal \
                 braces",
            ));
        }
        // Parenthesised so that the whole text is one expression; 9 = "value = (".len().
        const PREFIX: usize = 9;
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        let f = Function::compile(&format!("value = ({expr})"), &names).map_err(|e| {
            let expr_len = expr.chars().count();
            let (l, c) = if e.line <= 1 {
                let inner = e.col.saturating_sub(PREFIX).clamp(1, expr_len + 1);
                (line, col + inner - 1)
            } else {
                (line + e.line - 1, e.col)
            };
            let mut message = format!("in {{{}}}: {}", expr.trim(), e.message);
            if let Some((s, _)) = self
                .strings
                .iter()
                .find(|(s, _)| e.message.contains(&format!("'{s}'")))
            {
                message.push_str(&format!(
                    "; '{s}' is a string variable, which can only be substituted alone, as {{{s}}}"
                ));
            }
            if expr.contains(':') {
                message.push_str(
                    "; deck variables are on in this deck (it defines one), so braces hold \
                     expressions: write \\{ and \\} for literal braces",
                );
            }
            self.error(l, c, &message)
        })?;
        let v = f.eval(&self.values);
        if !v.is_finite() {
            return Err(self.error(
                line,
                col.saturating_sub(1),
                &format!(
                    "{{{}}} is {v}, not a finite number (a division by zero, or a function \
                     outside its domain such as sqrt(-1))",
                    expr.trim()
                ),
            ));
        }
        Ok(Replacement::Number(v))
    }

    /// A syntax error at `line`:`col` of the deck, showing that line with a caret.
    fn error(&self, line: usize, col: usize, message: &str) -> DeckError {
        let col = col.max(1);
        DeckError::syntax(
            &Span::new(self.file.clone(), line, col),
            format!("{message}{}", caret_excerpt(self.src, line, col)),
        )
    }
}

/// A substitution's value.
enum Replacement {
    Number(f64),
    Text(String),
}

/// The `}` closing the `{` at `open` on this line, skipping double-quoted strings.
fn close_on_line(chars: &[char], open: usize) -> Option<usize> {
    let mut depth = 0usize;
    let mut quoted = false;
    for (k, &c) in chars.iter().enumerate().skip(open) {
        match c {
            '"' => quoted = !quoted,
            '{' if !quoted => depth += 1,
            '}' if !quoted => {
                depth -= 1;
                if depth == 0 {
                    return Some(k);
                }
            }
            _ => {}
        }
    }
    None
}

/// Whether a brace group's `content` is RTC code rather than an expression: it holds a `;`
/// or an assignment (`=` that is not part of `==`, `!=`, `<=`, `>=`), or nothing at all.
fn is_code(content: &[char]) -> bool {
    if content.iter().all(|c| c.is_whitespace()) {
        return true;
    }
    content.iter().enumerate().any(|(k, &c)| {
        c == ';'
            || (c == '='
                && content.get(k + 1) != Some(&'=')
                && !matches!(
                    k.checked_sub(1).map(|j| content[j]),
                    Some('=' | '!' | '<' | '>')
                ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sub(text: &str) -> Substituted<'_> {
        substitute(text, Path::new("d.yaml"), Dialect::Yaml)
            .unwrap_or_else(|e| panic!("{text:?}: {e}"))
    }

    fn err(text: &str) -> String {
        substitute(text, Path::new("d.yaml"), Dialect::Yaml)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn decks_without_definitions_are_untouched() {
        let deck =
            "Peridigm:\n  Value: \"if(t<=1){value=-y*1.0e-6*t;} else{value=0;}\"\n  A: {B: 1}\n";
        let s = sub(deck);
        assert!(matches!(s.text, Cow::Borrowed(_)));
        assert_eq!(s.text, deck);
        assert!(s.whole_numbers.is_empty());
    }

    #[test]
    fn users_guide_definitions_and_uses() {
        // Users Guide §2.2.4.3.
        let deck = "#{LENGTH=1.0}\n#{WIDTH=0.25}\n#{NUM_ELEM_ALONG_WIDTH=5}\n\
                    #{ELEMENT_SIZE=WIDTH/NUM_ELEM_ALONG_WIDTH}\n#{HORIZON=0.15}\n\
                    Peridigm:\n  Blocks:\n    Block_1:\n      Horizon: {HORIZON}\n      \
                    Size: {ELEMENT_SIZE}\n      N: {NUM_ELEM_ALONG_WIDTH*2}\n      L: {LENGTH}\n";
        let s = sub(deck);
        assert_eq!(
            s.text,
            "\n\n\n\n\nPeridigm:\n  Blocks:\n    Block_1:\n      Horizon: 0.15\n      \
             Size: 0.05\n      N: 10\n      L: 1\n"
        );
        let mut whole: Vec<_> = s.whole_numbers.into_iter().collect();
        whole.sort();
        assert_eq!(
            whole,
            [((11, 10), "10".to_owned()), ((12, 10), "1".to_owned())]
        );
    }

    #[test]
    fn ramp_then_constant_velocity() {
        // Users Guide §3.6.6.2, "Constant velocity after initial ramp".
        let deck = "#{UI=1}          # Displacement right before initial damage\n\
                    #{TI=1}          # Time right before initial damage\n\
                    #{VINFTY=1}      # Constant velocity during damage initiation\n\
                    Peridigm:\n  Value: \" if(t <= {TI})\\{ value = {UI}*{TI}^{-1/3}*t^{(1/3)}; \\} else\\{\n    \
                    value = {VINFTY}*(t-{TI})+{UI}; \\} \"\n";
        let s = sub(deck);
        assert_eq!(
            s.text,
            "\n\n\nPeridigm:\n  Value: \" if(t <= 1)\\{ value = 1*1^(-0.3333333333333333)*t^0.3333333333333333; \\} else\\{\n    \
             value = 1*(t-1)+1; \\} \"\n"
        );
        // Read as a deck and compiled as a BC value: u = t^(1/3) up to t = 1, then 1 + (t-1).
        let deck = crate::deck::parse_yaml(deck, Path::new("d.yaml")).unwrap();
        let g = Function::compile(deck.req_str("Value").unwrap(), &["x", "y", "z", "t"]).unwrap();
        let u = |t: f64| g.eval(&[0.0, 0.0, 0.0, t]);
        assert!((u(0.125) - 0.5).abs() < 1e-15);
        assert_eq!((u(1.0), u(2.5)), (1.0, 2.5));
    }

    #[test]
    fn rtc_braces_are_kept_and_their_inside_substituted() {
        let s =
            sub("#{V = 2}\nA: \"if(t<=1){value={V}*t;} else{ value = {V}; }\"\nB: \"{x = 1}\"\n");
        assert_eq!(
            s.text,
            "\nA: \"if(t<=1){value=2*t;} else{ value = 2; }\"\nB: \"{x = 1}\"\n"
        );
        // Multi-line RTC code in a quoted YAML scalar.
        let s = sub("#{V = 2}\nA: \"if (t > 0) {\n  value = {V};\n}\"\n");
        assert_eq!(s.text, "\nA: \"if (t > 0) {\n  value = 2;\n}\"\n");
    }

    #[test]
    fn formatting_and_negative_values() {
        let s = sub(
            "#{A = -1}\n#{B = 1/3}\n#{C = 1e-7}\n#{D=2^60}\nx: \"t-{A} {A} t*{A}\"\ny: {B}\nz: {C}\nw: {D}\n",
        );
        assert_eq!(
            s.text,
            "\n\n\n\nx: \"t-(-1) -1 t*(-1)\"\ny: 0.3333333333333333\nz: 1e-7\nw: 1.152921504606847e18\n"
        );
        let s = sub("#{D=2^53}\nw: {D}\n#{E = -0.0}\ne: {E}\n");
        assert_eq!(s.text, "\nw: 9007199254740992.0\n\ne: 0\n");
    }

    #[test]
    fn strings_comments_escapes_and_redefinition() {
        let s = sub("#{MESH = \"plate.g\"}  #{N = 3}\n\
             # a comment with {braces} stays\n\
             M: \"{MESH}\"  # and {this}\n\
             E: \"\\{ \\}\"\n\
             #{N = N + 1}\n\
             K: {N}\n");
        assert_eq!(
            s.text,
            "\n# a comment with {braces} stays\nM: \"plate.g\"  # and {this}\nE: \"\\{ \\}\"\n\nK: 4\n"
        );
        // A YAML block scalar is literal text: a quote or '#' in it is no quote or comment.
        let s = sub("#{A = 2}\nB: |\n  it's # {A}\nC: {A} # {x}\n");
        assert_eq!(s.text, "\nB: |\n  it's # 2\nC: 2 # {x}\n");
        // A bare `{NAME = expr}` line defines too; `# {X}` is an ordinary comment.
        let s = sub("{A = 2}\n# {junk\nB: {A}\n");
        assert_eq!(s.text, "\n# {junk\nB: 2\n");
        // Free format: `#` after a blank starts a comment, apostrophes are letters.
        let s = substitute(
            "#{A = 2}\nName's value {A} # {no}\n",
            Path::new("d.peridigm"),
            Dialect::FreeFormat,
        )
        .unwrap();
        assert_eq!(s.text, "\nName's value 2 # {no}\n");
    }

    #[test]
    fn errors_show_the_line_and_a_caret() {
        assert_eq!(
            err("#{RHO = 8000}\nPeridigm:\n  Density: {2*RH0}\n"),
            "d.yaml:3:15: syntax error: in {2*RH0}: unknown variable 'RH0' (did you mean \
             'RHO'?)\n      Density: {2*RH0}\n                  ^"
        );
        let e = err("#{A = 1}\nx: {sinn(A)}\n");
        assert!(
            e.starts_with("d.yaml:2:5: syntax error: in {sinn(A)}: unknown function 'sinn' (did you mean 'sin'?)"),
            "{e}"
        );
        assert!(e.ends_with("\n    x: {sinn(A)}\n        ^"), "{e}");
        assert_eq!(
            err("#{A = 1 +* 2}\n"),
            "d.yaml:1:10: syntax error: in {1 +* 2}: expected an expression, found '*'\n    \
             #{A = 1 +* 2}\n             ^"
        );
        assert!(err("#{A = 1/0}\n").contains("{1/0} is inf, not a finite number"));
        assert!(err("#{A = 0}\nx: {A/0*0}\n").contains("{A/0*0} is NaN"));
        assert!(
            err("#{A = 1}\nx: {A\n")
                .starts_with("d.yaml:2:4: syntax error: this '{' is not closed")
        );
        assert!(err("#{A = 1\n").contains("not closed on its line"));
        assert_eq!(sub("#{A = 1}\nx: {}\n").text, "\nx: {}\n");
        assert!(err("#{value = 1}\n").contains("'value' cannot name a deck variable"));
        assert!(err("#{sin = 1}\n").contains("it is a function"));
        assert!(err("#{if = 1}\n").contains("'if' cannot name a deck variable"));
        let e = err("#{M = \"a.g\"}\nx: {M + 1}\n");
        assert!(e.contains("'M' is a string variable"), "{e}");
        let e = err("#{A = 1}\nx: {a: 1}\n");
        assert!(e.contains("write \\{ and \\} for literal braces"), "{e}");
        assert!(err("#{A = 1}\n#{B = C}\n").contains("unknown variable 'C'"));
    }
}
