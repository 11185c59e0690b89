//! Node sets of the `Boundary Conditions` list (Peridigm
//! `src/core/Peridigm_BoundaryAndInitialConditionManager.cpp`; spec §8.1).
//!
//! Names are normalised as Peridigm's `tidy_string` does: trimmed, upper-cased, blanks → `_`,
//! so `"Node Set One"` and `"NODE_SET_ONE"` are one set, and the upper-case form is what the
//! output file holds. A value is an inline list of 1-based node numbers when, trimmed, it holds
//! a blank or tab, or parses as an integer; otherwise it is a file of whitespace-separated
//! numbers (lines starting with `#`, `/`, `*` skipped), relative to the current directory.
use std::path::Path;

use crate::deck::{DeckError, Span};

/// The `Full Domain` and `All Sets` application regions of Users Guide §3.6.
pub const FULL_DOMAIN: &str = "FULL_DOMAIN";
/// See [`FULL_DOMAIN`]; `All Sets` is the union of every node set defined.
pub const ALL_SETS: &str = "ALL_SETS";

/// A named set of points.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeSet {
    /// Normalised name (upper case, `_` for blanks).
    pub name: String,
    /// 0-based point indices, in the order given.
    pub points: Vec<u32>,
}

/// Peridigm's `tidy_string`.
pub fn normalize(name: &str) -> String {
    name.trim()
        .chars()
        .map(|c| {
            if c == ' ' || c == '\t' {
                '_'
            } else {
                c.to_ascii_uppercase()
            }
        })
        .collect()
}

/// Whether an entry name of `Boundary Conditions` defines a node set.
pub fn is_node_set_key(name: &str) -> bool {
    normalize(name).contains("NODE_SET")
}

/// Whether a node-set value is an inline id list rather than a file name.
pub fn is_inline(value: &str) -> bool {
    let v = value.trim();
    v.contains([' ', '\t']) || v.parse::<i64>().is_ok()
}

/// Reads one node-set value into 0-based point indices. `point_of(n)` maps a 1-based node
/// number to a point index, or `None` when no such point exists.
///
/// # Errors
/// A message when the file cannot be read, a number is not an integer, is 0, or names no point.
pub fn parse_value(
    value: &str,
    base: &Path,
    span: &Span,
    key: &str,
    point_of: &dyn Fn(i64) -> Option<u32>,
) -> Result<Vec<u32>, DeckError> {
    let (text, source) = if is_inline(value) {
        (value.to_string(), None)
    } else {
        let path = base.join(value.trim());
        let text = std::fs::read_to_string(&path).map_err(|e| {
            DeckError::invalid(
                span,
                key,
                format!("cannot read node-set file '{}': {e}", path.display()),
            )
        })?;
        (text, Some(path))
    };
    let mut out = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with(['#', '/', '*']) {
            continue;
        }
        let at = || match &source {
            Some(p) => format!("{}:{}: ", p.display(), k + 1),
            None => String::new(),
        };
        for word in line.split_whitespace() {
            let n: i64 = word.parse().map_err(|_| {
                DeckError::invalid(span, key, format!("{}'{word}' is not a node number", at()))
            })?;
            if n < 1 {
                return Err(DeckError::invalid(
                    span,
                    key,
                    format!("{}node numbers start at 1, found {n}", at()),
                ));
            }
            let p = point_of(n).ok_or_else(|| {
                DeckError::invalid(
                    span,
                    key,
                    format!("{}node {n} does not exist in the discretization", at()),
                )
            })?;
            out.push(p);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalize_matches_tidy_string() {
        assert_eq!(normalize(" Node Set One "), "NODE_SET_ONE");
        assert_eq!(normalize("nodelist_1"), "NODELIST_1");
        assert!(is_node_set_key("Min X Node Set"));
        assert!(!is_node_set_key("Initial Velocity"));
    }

    #[test]
    fn inline_values_are_recognised() {
        assert!(is_inline("1"));
        assert!(is_inline("1 2 3"));
        assert!(is_inline(" 0 "));
        assert!(!is_inline("nodeset_1.txt"));
    }
}
