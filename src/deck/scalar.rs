//! Scalar spelling rules shared by the YAML and XML readers (spec §11).
//!
//! Peridigm reads decks through Trilinos Teuchos, which types an unquoted YAML scalar as
//! bool if it is `true/yes/false/no` in any case, else int if it parses completely as an
//! integer, else double if it parses as a double, else string. Numbers are read with C++
//! streams, so doubles follow the C decimal grammar: `1.0`, `1.`, `.5`, `1.E-12`,
//! `130.0e9`, `-0.00005`, `+2e3`. Rust's `f64::from_str` also takes `inf`, `nan` and
//! `infinity`, which C++ streams do not, so the grammar is checked here before
//! converting.

use super::tree::Value;

/// `true/yes` → `true`, `false/no` → `false`, any ASCII case; else `None`.
pub(super) fn bool_word(s: &str) -> Option<bool> {
    if s.eq_ignore_ascii_case("true") || s.eq_ignore_ascii_case("yes") {
        Some(true)
    } else if s.eq_ignore_ascii_case("false") || s.eq_ignore_ascii_case("no") {
        Some(false)
    } else {
        None
    }
}

/// A complete decimal integer with optional sign (`12`, `-3`, `+007`), in `i64` range.
pub(super) fn int(s: &str) -> Option<i64> {
    let digits = s.strip_prefix(['+', '-']).unwrap_or(s);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    s.parse().ok()
}

/// A complete C decimal floating-point number:
/// `[+-] (digits [. digits*] | . digits) [(e|E) [+-] digits]`, finite.
pub(super) fn double(s: &str) -> Option<f64> {
    let b = s.as_bytes();
    let mut i = 0;
    if matches!(b.first(), Some(b'+' | b'-')) {
        i += 1;
    }
    let int_start = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let mut mantissa_digits = i - int_start;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        let frac_start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        mantissa_digits += i - frac_start;
    }
    if mantissa_digits == 0 {
        return None;
    }
    if i < b.len() && matches!(b[i], b'e' | b'E') {
        i += 1;
        if i < b.len() && matches!(b[i], b'+' | b'-') {
            i += 1;
        }
        let exp_start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        if i == exp_start {
            return None;
        }
    }
    if i != b.len() {
        return None;
    }
    s.parse::<f64>().ok().filter(|x| x.is_finite())
}

/// Teuchos typing of an unquoted YAML scalar (spec §11): bool, else int, else double,
/// else string.
pub(super) fn type_plain(s: &str) -> Value {
    if let Some(b) = bool_word(s) {
        Value::Bool(b)
    } else if let Some(i) = int(s) {
        Value::Int(i)
    } else if let Some(x) = double(s) {
        Value::Double(x)
    } else {
        Value::Str(s.to_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bools_any_case() {
        for (s, v) in [
            ("true", true),
            ("TRUE", true),
            ("Yes", true),
            ("false", false),
            ("No", false),
            ("nO", false),
        ] {
            assert_eq!(type_plain(s), Value::Bool(v), "{s}");
        }
        for s in ["on", "off", "y", "n", "1", "t"] {
            assert_ne!(bool_word(s), Some(true), "{s}");
            assert_eq!(bool_word(s), None, "{s}");
        }
    }

    #[test]
    fn ints() {
        assert_eq!(type_plain("2"), Value::Int(2));
        assert_eq!(type_plain("-17"), Value::Int(-17));
        assert_eq!(type_plain("+007"), Value::Int(7));
        assert_eq!(type_plain("0"), Value::Int(0));
        assert_eq!(type_plain("9223372036854775807"), Value::Int(i64::MAX));
        // Too big for an int: still a valid double.
        assert_eq!(
            type_plain("9223372036854775808"),
            Value::Double(9223372036854775808.0)
        );
    }

    #[test]
    fn c_doubles() {
        for (s, v) in [
            ("1.E-12", 1e-12),
            ("130.0e9", 130.0e9),
            (".5", 0.5),
            ("1e5", 1e5),
            ("-0.00005", -0.00005),
            ("0.00001", 0.00001),
            ("2.", 2.0),
            ("+2e+3", 2000.0),
            ("-.5E-1", -0.05),
            ("7800.0", 7800.0),
        ] {
            assert_eq!(type_plain(s), Value::Double(v), "{s}");
        }
    }

    #[test]
    fn strings() {
        for s in [
            "inf",
            "nan",
            "NaN",
            "infinity",
            "-inf",
            ".",
            "-",
            "+",
            "e5",
            "1e",
            "1e+",
            "1.2.3",
            "0x10",
            "1_000",
            "1,5",
            "1 2",
            "PdQuickGrid",
            "",
            "1e999",
            "1d0",
            "~",
        ] {
            assert_eq!(type_plain(s), Value::Str(s.to_owned()), "{s}");
        }
    }
}
