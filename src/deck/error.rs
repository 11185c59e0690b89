//! Errors produced while reading and querying an input deck (spec §11).
//!
//! Every message is meant to be shown to the person who wrote the deck as it is. It
//! names the place first (`file:line:col`, 1-based), then says what is wrong and what to
//! write instead. [`DeckError::Unsupported`] is the one exception to "place first": its
//! message starts with `unsupported: <keyword>` so that tools (and tests) can tell
//! unsupported features from plain mistakes.

use std::path::PathBuf;

use thiserror::Error;

use super::tree::Span;

/// Anything that can go wrong while reading an input deck or looking up one of its
/// parameters.
#[derive(Debug, Error)]
pub enum DeckError {
    /// The deck file is missing, unreadable, or not UTF-8.
    #[error("cannot read deck '{}': {source}", .path.display())]
    Io {
        /// The deck path as given.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },

    /// The file name does not end in an extension we know (spec §11: the text after the
    /// last `.` picks the format).
    #[error(
        "cannot read deck '{}': unknown deck format; name the file *.yaml (or *.yml) for a \
         YAML deck, *.xml for a Teuchos XML parameter list or *.peridigm for a free-format deck",
        .path.display()
    )]
    UnknownFormat {
        /// The deck path as given.
        path: PathBuf,
    },

    /// A YAML or XML syntax error, or a structure that cannot be a parameter list.
    #[error("{span}: syntax error: {message}")]
    Syntax {
        /// Where the parser stopped.
        span: Span,
        /// What the parser found wrong (and, where known, how to fix it).
        message: String,
    },

    /// A parameter name that the list does not accept.
    #[error(
        "{span}: unknown parameter '{key}' in '{list_path}'{}; valid parameters are {}",
        did_you_mean(.suggestion),
        quoted_list(.valid)
    )]
    UnknownKey {
        /// The offending entry.
        span: Span,
        /// The name as written.
        key: String,
        /// Slash-joined path of the list that holds it, e.g. `Peridigm/Solver`.
        list_path: String,
        /// The closest accepted name, if any is close.
        suggestion: Option<String>,
        /// Every accepted name.
        valid: Vec<String>,
    },

    /// A required parameter is absent.
    #[error("{span}: missing required parameter '{key}' in '{list_path}'; add it to this list")]
    MissingKey {
        /// The span of the list that should hold the parameter.
        span: Span,
        /// The parameter name.
        key: String,
        /// Slash-joined path of that list.
        list_path: String,
    },

    /// A parameter has the wrong type (spec §11: types are strict, an int is not a double).
    #[error("{span}: parameter '{key}' must be {}, found {}{}", article(.expected), article(.found), hint_suffix(.hint))]
    WrongType {
        /// The offending entry.
        span: Span,
        /// The parameter name.
        key: String,
        /// The type that was asked for (`"double"`, `"int"`, `"bool"`, `"string"`,
        /// `"parameter list"`).
        expected: &'static str,
        /// The type that was found, same vocabulary as `expected`.
        found: &'static str,
        /// How to write the value instead, e.g. `write 1.0 instead of 1`.
        hint: Option<String>,
    },

    /// A string parameter naming something (a material model, a solver, ...) that does not
    /// exist.
    #[error(
        "{span}: unknown {what} '{name}' (parameter '{key}'){}; valid names are {}",
        did_you_mean(.suggestion),
        quoted_list(.valid)
    )]
    UnknownName {
        /// The offending entry.
        span: Span,
        /// The parameter name.
        key: String,
        /// What kind of thing is named, e.g. `material model`.
        what: String,
        /// The name as written.
        name: String,
        /// The closest valid name, if any is close.
        suggestion: Option<String>,
        /// Every valid name.
        valid: Vec<String>,
    },

    /// A value of the right type that is not acceptable (out of range, malformed, ...).
    #[error("{span}: invalid value for parameter '{key}': {message}")]
    Invalid {
        /// The offending entry.
        span: Span,
        /// The parameter name.
        key: String,
        /// What is wrong and what to write instead.
        message: String,
    },

    /// A feature Peridigm (or this re-implementation) does not support.
    #[error("unsupported: {keyword} ({span}): {reason}")]
    Unsupported {
        /// Where the feature is used.
        span: Span,
        /// Short name of the feature, e.g. `YAML sequence`.
        keyword: String,
        /// Why, and what to do instead.
        reason: String,
    },
}

impl DeckError {
    /// A [`DeckError::Invalid`] for the entry at `span` named `key`.
    pub fn invalid(span: &Span, key: &str, message: impl Into<String>) -> Self {
        DeckError::Invalid {
            span: span.clone(),
            key: key.to_owned(),
            message: message.into(),
        }
    }

    /// A [`DeckError::Unsupported`] for the feature `keyword` used at `span`.
    pub fn unsupported(span: &Span, keyword: &str, reason: impl Into<String>) -> Self {
        DeckError::Unsupported {
            span: span.clone(),
            keyword: keyword.to_owned(),
            reason: reason.into(),
        }
    }

    /// A [`DeckError::Syntax`] at `span`.
    pub fn syntax(span: &Span, message: impl Into<String>) -> Self {
        DeckError::Syntax {
            span: span.clone(),
            message: message.into(),
        }
    }

    /// The deck location the error refers to, if it has one (`Io` and `UnknownFormat`
    /// only name a file).
    pub fn span(&self) -> Option<&Span> {
        match self {
            DeckError::Io { .. } | DeckError::UnknownFormat { .. } => None,
            DeckError::Syntax { span, .. }
            | DeckError::UnknownKey { span, .. }
            | DeckError::MissingKey { span, .. }
            | DeckError::WrongType { span, .. }
            | DeckError::UnknownName { span, .. }
            | DeckError::Invalid { span, .. }
            | DeckError::Unsupported { span, .. } => Some(span),
        }
    }
}

/// Points inside a value: line `line` (1-based) of `text` and, under it, a caret at column
/// `col` (1-based, in characters), each on its own line indented by four blanks, after a
/// line break. Used for expressions (`Value` strings, `{expr}` substitutions), whose
/// errors have a place inside the text rather than in the deck's structure. Control
/// characters (tabs) show as blanks so the caret lines up; a column past the end puts the
/// caret just after the text; a line that does not exist (0, or past the end) gives `""`.
pub fn caret_excerpt(text: &str, line: usize, col: usize) -> String {
    let Some(shown) = line.checked_sub(1).and_then(|i| text.split('\n').nth(i)) else {
        return String::new();
    };
    let shown: String = shown
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    let width = shown.chars().count();
    format!(
        "\n    {}\n    {}^",
        shown.trim_end(),
        " ".repeat(col.saturating_sub(1).min(width))
    )
}

/// The message for an expression (a `Value` string, a `{expr}` of a deck variable) that
/// does not compile: the function language's `message`, then the expression's line with a
/// caret under the offending character (`line`/`col` inside `source`, as
/// `systems::function::FunctionError` gives them; `0, 0` shows the whole source without a
/// caret).
pub fn expression_message(source: &str, message: &str, line: usize, col: usize) -> String {
    let lines = source.split('\n').count();
    if line == 0 {
        return format!(
            "cannot compile the expression: {message}\n    {}",
            source.trim()
        );
    }
    let which = if lines > 1 {
        format!(" (its line {line})")
    } else {
        String::new()
    };
    format!(
        "cannot compile the expression{which}: {message}{}",
        caret_excerpt(source, line, col)
    )
}

/// `"; did you mean 'x'?"` or nothing.
fn did_you_mean(suggestion: &Option<String>) -> String {
    match suggestion {
        Some(s) => format!("; did you mean '{s}'?"),
        None => String::new(),
    }
}

/// `'a', 'b', 'c'` (or `(none)` for an empty list).
fn quoted_list(items: &[String]) -> String {
    if items.is_empty() {
        return "(none)".to_owned();
    }
    items
        .iter()
        .map(|s| format!("'{s}'"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `"a double"`, `"an int"`, `"a parameter list"`.
fn article(type_name: &str) -> String {
    let an = type_name.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {type_name}", if an { "an" } else { "a" })
}

/// `"; <hint>"` or nothing.
fn hint_suffix(hint: &Option<String>) -> String {
    match hint {
        Some(h) => format!("; {h}"),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn caret_under_the_column() {
        assert_eq!(
            caret_excerpt("0.001*sinn(t)", 1, 7),
            "\n    0.001*sinn(t)\n          ^"
        );
        assert_eq!(caret_excerpt("a\n\tb + ", 2, 2), "\n     b +\n     ^");
        assert_eq!(caret_excerpt("ab", 1, 99), "\n    ab\n      ^");
        assert_eq!(caret_excerpt("ab", 0, 1), "");
        assert_eq!(caret_excerpt("ab", 2, 1), "");
    }

    #[test]
    fn expression_messages() {
        assert_eq!(
            expression_message("x +* 2", "expected an expression, found '*'", 1, 4),
            "cannot compile the expression: expected an expression, found '*'\n    x +* 2\n       ^"
        );
        assert_eq!(
            expression_message("a = 1;\nvalue = b", "unknown variable 'b'", 2, 9),
            "cannot compile the expression (its line 2): unknown variable 'b'\n    value = b\n            ^"
        );
        assert_eq!(
            expression_message(" x ", "duplicate variable", 0, 0),
            "cannot compile the expression: duplicate variable\n    x"
        );
    }
}
