//! The parameter tree that both deck formats parse into (spec §11).
//!
//! A deck is a tree of named parameter lists, as in Trilinos' `Teuchos::ParameterList`:
//! every entry is either a typed scalar ([`Value::Bool`], [`Value::Int`],
//! [`Value::Double`], [`Value::Str`]) or a nested list ([`Value::List`]). Entries keep
//! deck order, because Peridigm processes solver lists and output variables in file order
//! (spec §11), and every entry remembers where it was written ([`Span`]) so that errors
//! can point at it.
//!
//! Types are strict, as in Peridigm: a parameter read as a double must have been written
//! as a double (`Horizon: 1` is an int and is rejected; spec §11). The typed getters
//! ([`ParamList::f64`], [`ParamList::i64`], ...) enforce that and produce
//! [`DeckError::WrongType`] with a hint on how to write the value instead.
//!
//! Key lookup is ASCII case-insensitive (a deliberate relaxation of Peridigm, whose keys
//! are case-sensitive, spec §11): users mix cases and we would rather accept
//! `Fixed DT` than fail. Consequently two keys of one list that differ only by case are
//! a duplicate and are rejected when the tree is built.

use std::fmt;
use std::path::Path;
use std::sync::Arc;

use super::error::DeckError;

/// A place in a deck file: 1-based line and column (columns count characters).
/// Displays as `file:line:col`.
#[derive(Clone, Debug, PartialEq)]
pub struct Span {
    /// The deck file.
    pub file: Arc<Path>,
    /// Line, 1-based.
    pub line: usize,
    /// Column, 1-based, in characters.
    pub col: usize,
}

impl Span {
    /// A span in `file` at `line`:`col` (both 1-based).
    pub fn new(file: Arc<Path>, line: usize, col: usize) -> Self {
        Span { file, line, col }
    }
}

impl fmt::Display for Span {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.col)
    }
}

/// The value of one deck entry.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// XML `type="bool"`; YAML unquoted `true/yes/false/no` in any case.
    Bool(bool),
    /// XML `type="int"`; YAML unquoted scalar that parses completely as an integer.
    Int(i64),
    /// XML `type="double"`; YAML unquoted scalar that parses as a C double (`1.0`,
    /// `1.E-12`, `.5`, `1e5`).
    Double(f64),
    /// XML `type="string"`; YAML quoted scalar, or unquoted scalar that is none of the
    /// above.
    Str(String),
    /// A nested parameter list.
    List(ParamList),
}

impl Value {
    /// The type's name as used in messages: `bool`, `int`, `double`, `string`,
    /// `parameter list`.
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Bool(_) => "bool",
            Value::Int(_) => "int",
            Value::Double(_) => "double",
            Value::Str(_) => "string",
            Value::List(_) => "parameter list",
        }
    }

    /// The nested list, if this is one.
    pub fn as_list(&self) -> Option<&ParamList> {
        match self {
            Value::List(l) => Some(l),
            _ => None,
        }
    }
}

impl fmt::Display for Value {
    /// Scalars as a deck would write them (strings unquoted); lists as `[name]`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Bool(b) => write!(f, "{b}"),
            Value::Int(i) => write!(f, "{i}"),
            Value::Double(x) => write!(f, "{x:?}"),
            Value::Str(s) => f.write_str(s),
            Value::List(l) => write!(f, "[{}]", l.name),
        }
    }
}

/// One named entry of a parameter list.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// The key as written in the deck.
    pub name: String,
    /// Its value.
    pub value: Value,
    /// Where the key was written.
    pub span: Span,
}

/// A named, ordered list of parameters (a `Teuchos::ParameterList`).
#[derive(Clone, Debug, PartialEq)]
pub struct ParamList {
    /// The list's own name (the key it was stored under; the root is usually `Peridigm`).
    pub name: String,
    /// Slash-joined list names from the root, for messages, e.g.
    /// `Peridigm/Blocks/My Group of Blocks`.
    pub path: String,
    /// Where the list's key was written.
    pub span: Span,
    entries: Vec<Param>,
    /// Indices of the int entries that are one whole-number deck-variable substitution
    /// (`Density: {RHO}`, see [`super::variables`]); they also read as doubles.
    substituted: Vec<usize>,
}

impl ParamList {
    /// An empty list.
    pub fn new(name: impl Into<String>, path: impl Into<String>, span: Span) -> Self {
        ParamList {
            name: name.into(),
            path: path.into(),
            span,
            entries: Vec::new(),
            substituted: Vec::new(),
        }
    }

    /// Appends an entry. A key that already exists (compared ASCII case-insensitively)
    /// is an error that points at the second occurrence.
    pub fn push(&mut self, p: Param) -> Result<(), DeckError> {
        if let Some(first) = self.get(&p.name) {
            return Err(DeckError::syntax(
                &p.span,
                format!(
                    "duplicate parameter '{}' in '{}' (first given as '{}' at line {}); \
                     keep only one of them (names are compared ignoring case)",
                    p.name, self.path, first.name, first.span.line
                ),
            ));
        }
        self.entries.push(p);
        Ok(())
    }

    /// Like [`push`](Self::push), except that an exact repeat of an existing scalar entry
    /// (same spelling, same type, same value) is dropped instead of being an error.
    /// Teuchos simply sets a repeated parameter again, which for an identical value
    /// changes nothing, and an upstream regression deck relies on it
    /// (`Bar_TwoBlocks_TwoDifferentMaterial_QS/Bar.xml` repeats `Apply Shear Correction
    /// Factor`). Conflicting repeats stay errors.
    pub(super) fn push_or_repeat(&mut self, p: Param) -> Result<(), DeckError> {
        if let Some(first) = self.get(&p.name)
            && first.name == p.name
            && first.value == p.value
            && !matches!(p.value, Value::List(_))
        {
            return Ok(());
        }
        self.push(p)
    }

    /// Sets `p` the way Teuchos' `ParameterList::set` does when the free-format reader sets a
    /// name again: an entry of exactly that name is replaced in place (it keeps its position)
    /// and returned; otherwise `p` is appended as [`push`](Self::push) would. `substituted`
    /// is as for [`push_scalar`](Self::push_scalar).
    pub(super) fn set_replacing(
        &mut self,
        p: Param,
        substituted: bool,
    ) -> Result<Option<Param>, DeckError> {
        let Some(index) = self.entries.iter().position(|e| e.name == p.name) else {
            let index = self.entries.len();
            self.push(p)?;
            if substituted {
                self.substituted.push(index);
            }
            return Ok(None);
        };
        self.substituted.retain(|&i| i != index);
        if substituted {
            self.substituted.push(index);
        }
        Ok(Some(std::mem::replace(&mut self.entries[index], p)))
    }

    /// [`push_or_repeat`](Self::push_or_repeat), remembering whether the value is an int
    /// written by one whole-number substitution (see [`ParamList::substituted`]).
    pub(super) fn push_scalar(&mut self, p: Param, substituted: bool) -> Result<(), DeckError> {
        let index = self.entries.len();
        self.push_or_repeat(p)?;
        if substituted && self.entries.len() > index {
            self.substituted.push(index);
        }
        Ok(())
    }

    /// Whether entry `key` is an int that one deck-variable substitution produced, such as
    /// `Density: {RHO}` with `#{RHO = 8000}` (see [`super::variables`]). Such an entry is
    /// read as a double where a double is expected ([`ParamList::f64`]).
    pub fn substituted(&self, key: &str) -> bool {
        self.entries
            .iter()
            .position(|p| p.name.eq_ignore_ascii_case(key))
            .is_some_and(|i| self.substituted.contains(&i))
    }

    /// All entries, in deck order.
    pub fn entries(&self) -> &[Param] {
        &self.entries
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the list has no entries.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The entry named `key` (ASCII case-insensitive).
    pub fn get(&self, key: &str) -> Option<&Param> {
        self.entries
            .iter()
            .find(|p| p.name.eq_ignore_ascii_case(key))
    }

    /// Whether an entry named `key` exists (ASCII case-insensitive).
    pub fn contains(&self, key: &str) -> bool {
        self.get(key).is_some()
    }

    /// The span of entry `key`, or the list's own span if there is no such entry (so a
    /// message about a missing or defaulted key still points somewhere useful).
    pub fn span_of(&self, key: &str) -> &Span {
        self.get(key).map_or(&self.span, |p| &p.span)
    }

    /// The nested list `key`, `None` if absent; a scalar there is
    /// [`DeckError::WrongType`].
    pub fn sublist(&self, key: &str) -> Result<Option<&ParamList>, DeckError> {
        match self.get(key) {
            None => Ok(None),
            Some(Param {
                value: Value::List(l),
                ..
            }) => Ok(Some(l)),
            Some(p) => Err(wrong_type(p, "parameter list")),
        }
    }

    /// The nested list `key`; absent is [`DeckError::MissingKey`].
    pub fn req_sublist(&self, key: &str) -> Result<&ParamList, DeckError> {
        self.sublist(key)?.ok_or_else(|| self.missing(key))
    }

    /// The entries that are nested lists, in deck order.
    pub fn sublists(&self) -> impl Iterator<Item = &ParamList> {
        self.entries.iter().filter_map(|p| p.value.as_list())
    }

    /// Double `key`, `None` if absent. Only [`Value::Double`] is accepted: Peridigm
    /// rejects an int where a double is expected (spec §11), so `Horizon: 1` is a
    /// [`DeckError::WrongType`] with the hint `write 1.0 instead of 1`. The one exception is
    /// an int that a deck variable wrote (`Density: {RHO}` with `RHO = 8000`,
    /// [`ParamList::substituted`]): users mean a number there, so it is converted (Peridigm
    /// failed on it, see [`super::variables`]).
    pub fn f64(&self, key: &str) -> Result<Option<f64>, DeckError> {
        match self.get(key) {
            None => Ok(None),
            Some(Param {
                value: Value::Double(x),
                ..
            }) => Ok(Some(*x)),
            Some(Param {
                value: Value::Int(i),
                name,
                ..
            }) if self.substituted(name) => Ok(Some(*i as f64)),
            Some(p) => Err(wrong_type(p, "double")),
        }
    }

    /// Double `key`; absent is [`DeckError::MissingKey`].
    pub fn req_f64(&self, key: &str) -> Result<f64, DeckError> {
        self.f64(key)?.ok_or_else(|| self.missing(key))
    }

    /// Double `key` that must be finite and > 0 (densities, moduli, lengths, time steps),
    /// `None` if absent; zero, negative or non-finite values are [`DeckError::Invalid`].
    pub fn positive_f64(&self, key: &str) -> Result<Option<f64>, DeckError> {
        match self.f64(key)? {
            Some(v) if !(v.is_finite() && v > 0.0) => Err(DeckError::invalid(
                self.span_of(key),
                key,
                format!("must be positive, found {v}"),
            )),
            v => Ok(v),
        }
    }

    /// [`ParamList::positive_f64`] for a required key.
    pub fn req_positive_f64(&self, key: &str) -> Result<f64, DeckError> {
        self.positive_f64(key)?.ok_or_else(|| self.missing(key))
    }

    /// Integer `key`, `None` if absent. Only [`Value::Int`] is accepted
    /// (`Output Frequency: 100.0` is rejected, spec §11).
    pub fn i64(&self, key: &str) -> Result<Option<i64>, DeckError> {
        match self.get(key) {
            None => Ok(None),
            Some(Param {
                value: Value::Int(i),
                ..
            }) => Ok(Some(*i)),
            Some(p) => Err(wrong_type(p, "int")),
        }
    }

    /// Integer `key`; absent is [`DeckError::MissingKey`].
    pub fn req_i64(&self, key: &str) -> Result<i64, DeckError> {
        self.i64(key)?.ok_or_else(|| self.missing(key))
    }

    /// Boolean `key`, `None` if absent. Only [`Value::Bool`] is accepted.
    pub fn bool(&self, key: &str) -> Result<Option<bool>, DeckError> {
        match self.get(key) {
            None => Ok(None),
            Some(Param {
                value: Value::Bool(b),
                ..
            }) => Ok(Some(*b)),
            Some(p) => Err(wrong_type(p, "bool")),
        }
    }

    /// Boolean `key`; absent is [`DeckError::MissingKey`].
    pub fn req_bool(&self, key: &str) -> Result<bool, DeckError> {
        self.bool(key)?.ok_or_else(|| self.missing(key))
    }

    /// String `key`, `None` if absent. Only [`Value::Str`] is accepted (an unquoted YAML
    /// `Material: 5` is an int).
    pub fn str(&self, key: &str) -> Result<Option<&str>, DeckError> {
        match self.get(key) {
            None => Ok(None),
            Some(Param {
                value: Value::Str(s),
                ..
            }) => Ok(Some(s)),
            Some(p) => Err(wrong_type(p, "string")),
        }
    }

    /// String `key`; absent is [`DeckError::MissingKey`].
    pub fn req_str(&self, key: &str) -> Result<&str, DeckError> {
        self.str(key)?.ok_or_else(|| self.missing(key))
    }

    /// Checks every entry name against `allowed` (ASCII case-insensitively), the way Peridigm's
    /// parameter lists behave: Peridigm reads the keys it knows with `get` and never looks at
    /// the others, so a deck may carry keys a list does not read (PeriHub writes `Thickness`,
    /// `Stabilizaton Type`, `Only Tension`, … on every material and damage model). Such an entry
    /// is accepted with a `warning:` saying it has no effect (collected for
    /// [`take_ignored_entry_warnings`]). An entry that is a misspelling of a key the list does
    /// read ([`near_miss`]) is [`DeckError::UnknownKey`] instead: Peridigm would drop the
    /// setting silently, which misleads.
    pub fn check_keys(&self, allowed: &[&str]) -> Result<(), DeckError> {
        for p in &self.entries {
            self.check_entry(p, allowed)?;
        }
        Ok(())
    }

    /// The rule of [`ParamList::check_keys`] for one entry `p` of this list: accepted if
    /// `allowed` has it, an error if it misspells one of `allowed`, else ignored with a warning.
    pub fn check_entry(&self, p: &Param, allowed: &[&str]) -> Result<(), DeckError> {
        if allowed.iter().any(|a| a.eq_ignore_ascii_case(&p.name)) {
            return Ok(());
        }
        if let Some(suggestion) = near_miss(&p.name, allowed.iter().copied()) {
            return Err(DeckError::UnknownKey {
                span: p.span.clone(),
                key: p.name.clone(),
                list_path: self.path.clone(),
                suggestion: Some(suggestion.to_owned()),
                valid: allowed.iter().map(|s| (*s).to_owned()).collect(),
            });
        }
        note_ignored_entry(&p.span, &p.name, &self.path, allowed);
        Ok(())
    }

    /// As [`ParamList::check_keys`], for the lists Peridigm validates itself (the output list's
    /// `validateParameters`, NOX's lists; our own `Rerun` list): every entry name must be one of
    /// `allowed`, else [`DeckError::UnknownKey`] with the closest allowed key.
    pub fn check_keys_strict(&self, allowed: &[&str]) -> Result<(), DeckError> {
        for p in &self.entries {
            if !allowed.iter().any(|a| a.eq_ignore_ascii_case(&p.name)) {
                return Err(DeckError::UnknownKey {
                    span: p.span.clone(),
                    key: p.name.clone(),
                    list_path: self.path.clone(),
                    suggestion: suggest(&p.name, allowed.iter().copied()).map(str::to_owned),
                    valid: allowed.iter().map(|s| (*s).to_owned()).collect(),
                });
            }
        }
        Ok(())
    }

    /// String `key` that must be one of `choices` (ASCII case-insensitive); returns the
    /// canonical spelling from `choices`, `None` if absent. Anything else is
    /// [`DeckError::UnknownName`] with a did-you-mean. `what` names the kind of thing in
    /// the message, e.g. `"material model"`.
    pub fn choice(
        &self,
        key: &str,
        what: &str,
        choices: &[&'static str],
    ) -> Result<Option<&'static str>, DeckError> {
        let Some(p) = self.get(key) else {
            return Ok(None);
        };
        let Value::Str(name) = &p.value else {
            return Err(wrong_type(p, "string"));
        };
        if let Some(c) = choices.iter().find(|c| c.eq_ignore_ascii_case(name)) {
            return Ok(Some(c));
        }
        Err(DeckError::UnknownName {
            span: p.span.clone(),
            key: p.name.clone(),
            what: what.to_owned(),
            name: name.clone(),
            suggestion: suggest(name, choices.iter().copied()).map(str::to_owned),
            valid: choices.iter().map(|s| (*s).to_owned()).collect(),
        })
    }

    /// Whether `self` and `other` hold the same names, paths and values in the same
    /// order, with the same [`substituted`](ParamList::substituted) ints, ignoring every
    /// [`Span`] (e.g. the same deck written as YAML and as XML).
    pub fn same_content(&self, other: &ParamList) -> bool {
        self.name == other.name
            && self.path == other.path
            && self.entries.len() == other.entries.len()
            && self.substituted == other.substituted
            && self.entries.iter().zip(&other.entries).all(|(a, b)| {
                a.name == b.name
                    && match (&a.value, &b.value) {
                        (Value::List(x), Value::List(y)) => x.same_content(y),
                        (x, y) => x == y,
                    }
            })
    }

    /// [`DeckError::MissingKey`] for `key` in this list.
    fn missing(&self, key: &str) -> DeckError {
        DeckError::MissingKey {
            span: self.span.clone(),
            key: key.to_owned(),
            list_path: self.path.clone(),
        }
    }
}

/// [`DeckError::WrongType`] for entry `p`, with a hint on how to write it instead.
fn wrong_type(p: &Param, expected: &'static str) -> DeckError {
    let hint = match (&p.value, expected) {
        (Value::Int(i), "double") => Some(format!(
            "write {i}.0 instead of {i} (a double needs a decimal point or an exponent; \
             in XML use type=\"double\")"
        )),
        (Value::Double(x), "int") if x.fract() == 0.0 && x.abs() < 9.0e15 => Some(format!(
            "write {} instead of {x:?} (an int has no decimal point; in XML use type=\"int\")",
            *x as i64
        )),
        (Value::Double(_), "int") => Some("a whole number is required".to_owned()),
        (Value::Str(s), "bool") if is_bool_word(s) => {
            Some(format!("write {} without quotes", s.to_ascii_lowercase()))
        }
        (Value::Str(_), "bool") => Some("write true or false".to_owned()),
        (Value::Str(s), "double" | "int") if !s.is_empty() => Some(format!(
            "write the number without quotes, or check '{s}' for typos"
        )),
        (Value::Bool(_) | Value::Int(_) | Value::Double(_), "string") => Some(format!(
            "put the value in double quotes: \"{}\" (in XML use type=\"string\")",
            p.value
        )),
        (Value::List(l), _) if braced_name(l).is_some() => {
            let name = braced_name(l).unwrap_or_default();
            Some(format!(
                "{{{name}}} reads as a YAML map here; to use a deck variable, define it on a \
                 line above it, #{{{name} = ...}} (braces substitute only in a deck that \
                 defines a variable)"
            ))
        }
        (Value::List(_), _) => Some(format!(
            "'{}' is a list of parameters here; give it a single value instead",
            p.name
        )),
        (_, "parameter list") => Some(format!(
            "'{}' must hold nested parameters (indented keys in YAML, a <ParameterList> in XML)",
            p.name
        )),
        _ => None,
    };
    DeckError::WrongType {
        span: p.span.clone(),
        key: p.name.clone(),
        expected,
        found: p.value.type_name(),
        hint,
    }
}

/// `NAME` when `list` is what YAML makes of `{NAME}`: one entry without a value, which is
/// how a deck variable used without a definition reads.
fn braced_name(list: &ParamList) -> Option<&str> {
    match list.entries() {
        [e] if matches!(&e.value, Value::List(l) if l.entries().is_empty()) => Some(&e.name),
        _ => None,
    }
}

fn is_bool_word(s: &str) -> bool {
    ["true", "false", "yes", "no"]
        .iter()
        .any(|w| w.eq_ignore_ascii_case(s.trim()))
}

/// Folds a name for fuzzy comparison: ASCII lower case, `_` and `-` read as blanks,
/// runs of blanks collapsed.
fn fold(name: &str) -> String {
    name.split(|c: char| c.is_whitespace() || c == '_' || c == '-')
        .filter(|w| !w.is_empty())
        .map(str::to_ascii_lowercase)
        .collect::<Vec<_>>()
        .join(" ")
}

/// The candidate `name` is a misspelling of, if any: after folding (ASCII case, `_`/`-`/blanks),
/// at most two edits (Damerau–Levenshtein) and at most a quarter of the name's length
/// (`Bulk Modulous`, `Stabilization Type` for `Stabilizaton Type`, `Safety Factors`), or a
/// name cut short to at least three quarters of the key (`TensorProduct3DMeshGen`). Looser
/// likenesses (`Hourglass Coefficient` and `Thermal Expansion Coefficient`) are other keys, not
/// typos; [`suggest`] still offers them in messages.
pub fn near_miss<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let target = fold(name);
    let len = target.chars().count();
    candidates
        .into_iter()
        .filter_map(|c| {
            let folded = fold(c);
            let d = strsim::damerau_levenshtein(&target, &folded);
            // A name cut short (`TensorProduct3DMeshGen`) or run on: most of the longer one.
            let (short, long) = if len <= folded.chars().count() {
                (&target, &folded)
            } else {
                (&folded, &target)
            };
            let truncated = long.starts_with(short.as_str())
                && 4 * short.chars().count() >= 3 * long.chars().count();
            (d <= 2 && 4 * d <= len || truncated).then_some((c, d))
        })
        .min_by_key(|&(_, d)| d)
        .map(|(c, _)| c)
}

thread_local! {
    /// Warnings for entries no list reads (see [`ParamList::check_keys`]), collected while a
    /// deck is turned into a model and taken by whoever reports the model's warnings.
    static IGNORED_ENTRIES: std::cell::RefCell<Vec<String>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// Records the warning for an entry `name` of list `path` that the list does not read.
pub fn note_ignored_entry(span: &Span, name: &str, path: &str, reads: &[&str]) {
    let reads = reads
        .iter()
        .map(|k| format!("'{k}'"))
        .collect::<Vec<_>>()
        .join(", ");
    let warning = format!(
        "{span}: '{name}' is not a parameter of '{path}' and has no effect (Peridigm does not \
         read it there either); this list reads {reads}"
    );
    note_deck_warning(warning);
}

/// Records a `warning:` found while a deck is read where no warning list is at hand (taken
/// with the ignored entries' by [`take_ignored_entry_warnings`]).
pub fn note_deck_warning(warning: String) {
    IGNORED_ENTRIES.with(|w| {
        let mut w = w.borrow_mut();
        // A list checked twice (the same deck read for two solvers) warns once.
        if !w.contains(&warning) {
            w.push(warning);
        }
    });
}

/// The warnings for ignored entries recorded on this thread since the last call, in the order
/// they were found.
pub fn take_ignored_entry_warnings() -> Vec<String> {
    IGNORED_ENTRIES.with(|w| std::mem::take(&mut *w.borrow_mut()))
}

/// The candidate closest to `name`, or `None` if none is reasonably close.
///
/// Names are compared after folding (ASCII case, `_`/`-`/blanks ignored) by normalized
/// Damerau-Levenshtein similarity; a candidate that starts with the name (or the other
/// way round, at least three characters) also counts as close. The first best candidate
/// wins ties.
pub fn suggest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    const THRESHOLD: f64 = 0.5;
    let target = fold(name);
    let mut best: Option<(&'a str, f64)> = None;
    for cand in candidates {
        let folded = fold(cand);
        let mut score = strsim::normalized_damerau_levenshtein(&target, &folded);
        let (short, long) = if target.len() <= folded.len() {
            (&target, &folded)
        } else {
            (&folded, &target)
        };
        if short.len() >= 3 && long.starts_with(short.as_str()) {
            score = score.max(0.7);
        }
        if score >= THRESHOLD && best.is_none_or(|(_, s)| score > s) {
            best = Some((cand, score));
        }
    }
    best.map(|(c, _)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn span(line: usize, col: usize) -> Span {
        Span::new(Arc::from(Path::new("deck.yaml")), line, col)
    }

    fn param(name: &str, value: Value, line: usize) -> Param {
        Param {
            name: name.to_owned(),
            value,
            span: span(line, 5),
        }
    }

    fn sample() -> ParamList {
        let mut l = ParamList::new("Verlet", "Peridigm/Solver/Verlet", span(3, 3));
        l.push(param("Fixed dt", Value::Double(1e-5), 4)).unwrap();
        l.push(param("Safety Factor", Value::Int(1), 5)).unwrap();
        l.push(param("Verbose", Value::Bool(true), 6)).unwrap();
        l.push(param("Model", Value::Str("elastic".into()), 7))
            .unwrap();
        l.push(param("Steps", Value::Int(10), 8)).unwrap();
        l.push(param("Ratio", Value::Double(3.0), 9)).unwrap();
        let mut sub = ParamList::new("Sub", "Peridigm/Solver/Verlet/Sub", span(10, 5));
        sub.push(param("A", Value::Str("x".into()), 11)).unwrap();
        l.push(param("Sub", Value::List(sub), 10)).unwrap();
        l
    }

    #[test]
    fn span_display() {
        assert_eq!(span(12, 7).to_string(), "deck.yaml:12:7");
    }

    #[test]
    fn case_insensitive_lookup_and_order() {
        let l = sample();
        assert_eq!(l.req_f64("fixed DT").unwrap(), 1e-5);
        assert!(l.contains("VERBOSE"));
        assert!(!l.contains("Verbos"));
        assert_eq!(l.span_of("model").line, 7);
        assert_eq!(l.span_of("absent").line, 3);
        let names: Vec<_> = l.entries().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "Fixed dt",
                "Safety Factor",
                "Verbose",
                "Model",
                "Steps",
                "Ratio",
                "Sub"
            ]
        );
        assert_eq!(l.len(), 7);
        assert_eq!(
            l.sublists().map(|s| s.name.as_str()).collect::<Vec<_>>(),
            ["Sub"]
        );
        assert_eq!(l.req_sublist("sub").unwrap().req_str("a").unwrap(), "x");
        assert_eq!(l.sublist("nope").unwrap(), None);
        assert_eq!(l.f64("nope").unwrap(), None);
        assert_eq!(l.i64("steps").unwrap(), Some(10));
        assert_eq!(l.bool("verbose").unwrap(), Some(true));
        assert_eq!(l.str("model").unwrap(), Some("elastic"));
    }

    #[test]
    fn duplicate_key_is_rejected_case_insensitively() {
        let mut l = sample();
        let e = l
            .push(param("FIXED DT", Value::Double(1.0), 12))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "deck.yaml:12:5: syntax error: duplicate parameter 'FIXED DT' in \
             'Peridigm/Solver/Verlet' (first given as 'Fixed dt' at line 4); keep only one \
             of them (names are compared ignoring case)"
        );
    }

    #[test]
    fn int_is_not_a_double() {
        let l = sample();
        let e = l.req_f64("Safety Factor").unwrap_err();
        let DeckError::WrongType {
            expected,
            found,
            hint,
            ..
        } = &e
        else {
            panic!("{e:?}")
        };
        assert_eq!((*expected, *found), ("double", "int"));
        assert!(
            hint.as_deref()
                .unwrap()
                .starts_with("write 1.0 instead of 1")
        );
        assert_eq!(
            e.to_string(),
            "deck.yaml:5:5: parameter 'Safety Factor' must be a double, found an int; write \
             1.0 instead of 1 (a double needs a decimal point or an exponent; in XML use \
             type=\"double\")"
        );
    }

    #[test]
    fn other_wrong_types() {
        let l = sample();
        assert_eq!(
            l.req_i64("Ratio").unwrap_err().to_string(),
            "deck.yaml:9:5: parameter 'Ratio' must be an int, found a double; write 3 instead \
             of 3.0 (an int has no decimal point; in XML use type=\"int\")"
        );
        assert_eq!(
            l.req_str("Steps").unwrap_err().to_string(),
            "deck.yaml:8:5: parameter 'Steps' must be a string, found an int; put the value \
             in double quotes: \"10\" (in XML use type=\"string\")"
        );
        assert_eq!(
            l.req_bool("Model").unwrap_err().to_string(),
            "deck.yaml:7:5: parameter 'Model' must be a bool, found a string; write true or \
             false"
        );
        assert_eq!(
            l.sublist("Verbose").unwrap_err().to_string(),
            "deck.yaml:6:5: parameter 'Verbose' must be a parameter list, found a bool; \
             'Verbose' must hold nested parameters (indented keys in YAML, a <ParameterList> \
             in XML)"
        );
        assert_eq!(
            l.f64("Sub").unwrap_err().to_string(),
            "deck.yaml:10:5: parameter 'Sub' must be a double, found a parameter list; 'Sub' \
             is a list of parameters here; give it a single value instead"
        );
    }

    #[test]
    fn missing_key() {
        let l = sample();
        assert_eq!(
            l.req_f64("Final Time").unwrap_err().to_string(),
            "deck.yaml:3:3: missing required parameter 'Final Time' in \
             'Peridigm/Solver/Verlet'; add it to this list"
        );
        assert!(matches!(
            l.req_sublist("X"),
            Err(DeckError::MissingKey { .. })
        ));
    }

    #[test]
    fn check_keys_did_you_mean() {
        let l = sample();
        let allowed = [
            "Fixed dt",
            "Safety Factor",
            "Verbose",
            "Model",
            "Steps",
            "Ratio",
            "Sub",
        ];
        l.check_keys(&allowed).unwrap();
        take_ignored_entry_warnings();
        // Not close to any key the list reads: accepted with a warning, as Peridigm ignores it.
        l.check_keys(&allowed[..6]).unwrap();
        l.check_keys(&allowed[..6]).unwrap();
        assert_eq!(
            take_ignored_entry_warnings(),
            [
                "deck.yaml:10:5: 'Sub' is not a parameter of 'Peridigm/Solver/Verlet' and has no \
              effect (Peridigm does not read it there either); this list reads 'Fixed dt', \
              'Safety Factor', 'Verbose', 'Model', 'Steps', 'Ratio'"
            ]
        );
        assert!(take_ignored_entry_warnings().is_empty());
        let e = l
            .check_keys(&["Fixed Dt", "Safety Factors", "Verbose"])
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "deck.yaml:5:5: unknown parameter 'Safety Factor' in 'Peridigm/Solver/Verlet'; \
             did you mean 'Safety Factors'?; valid parameters are 'Fixed Dt', 'Safety \
             Factors', 'Verbose'"
        );
        let DeckError::UnknownKey {
            suggestion, key, ..
        } = e
        else {
            unreachable!()
        };
        assert_eq!(
            (key.as_str(), suggestion.as_deref()),
            ("Safety Factor", Some("Safety Factors"))
        );
    }

    #[test]
    fn choice_canonical_and_unknown() {
        let l = sample();
        let models = ["Elastic", "Elastic Plastic", "Viscoelastic"];
        assert_eq!(
            l.choice("model", "material model", &models).unwrap(),
            Some("Elastic")
        );
        assert_eq!(l.choice("absent", "material model", &models).unwrap(), None);
        let mut l2 = ParamList::new("M", "Peridigm/Materials/M", span(1, 1));
        l2.push(param(
            "Material Model",
            Value::Str("Elastc Plastic".into()),
            2,
        ))
        .unwrap();
        assert_eq!(
            l2.choice("Material Model", "material model", &models)
                .unwrap_err()
                .to_string(),
            "deck.yaml:2:5: unknown material model 'Elastc Plastic' (parameter 'Material \
             Model'); did you mean 'Elastic Plastic'?; valid names are 'Elastic', 'Elastic \
             Plastic', 'Viscoelastic'"
        );
        assert!(matches!(
            l.choice("Steps", "material model", &models),
            Err(DeckError::WrongType { .. })
        ));
    }

    #[test]
    fn suggest_examples() {
        let c = [
            "Density",
            "Bulk Modulus",
            "Shear Modulus",
            "Horizon",
            "Force_Density",
        ];
        assert_eq!(suggest("Densty", c), Some("Density"));
        assert_eq!(suggest("bulk modulus", c), Some("Bulk Modulus"));
        assert_eq!(suggest("Force Density", c), Some("Force_Density"));
        assert_eq!(suggest("Shear Modulu", c), Some("Shear Modulus"));
        assert_eq!(suggest("Horiz", c), Some("Horizon"));
        assert_eq!(suggest("Quux", c), None);
        assert_eq!(suggest("", c), None);
        assert_eq!(suggest("x", std::iter::empty()), None);
    }

    #[test]
    fn value_display_and_type_names() {
        assert_eq!(Value::Double(1e-5).to_string(), "1e-5");
        assert_eq!(Value::Double(2.0).to_string(), "2.0");
        assert_eq!(Value::Int(-3).to_string(), "-3");
        assert_eq!(Value::Str("a b".into()).to_string(), "a b");
        assert_eq!(Value::Bool(false).type_name(), "bool");
    }

    #[test]
    fn constructors() {
        let s = span(2, 4);
        assert_eq!(
            DeckError::invalid(&s, "Horizon", "must be positive").to_string(),
            "deck.yaml:2:4: invalid value for parameter 'Horizon': must be positive"
        );
        let e = DeckError::unsupported(&s, "Solver 'JFNK'", "use 'Verlet'");
        assert_eq!(
            e.to_string(),
            "unsupported: Solver 'JFNK' (deck.yaml:2:4): use 'Verlet'"
        );
        assert_eq!(e.span(), Some(&s));
    }
}
