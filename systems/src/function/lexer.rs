//! Tokenizer for the RTC function language (see the module docs of
//! [`crate::function`] for the grammar).
//!
//! Positions are 1-based `(line, col)` pairs counted in Unicode scalar values
//! of the user's source. A backslash immediately before `{` or `}` is ignored,
//! because some YAML decks (e.g. `examples/twist_and_pull/twist_and_pull.yaml`)
//! escape the braces of an `if` block as `\{ ... \}`.

use super::FunctionError;

/// One lexical token kind.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Tok {
    Num(f64),
    Ident(String),
    Str(String),
    LParen,
    RParen,
    LBrace,
    RBrace,
    LBracket,
    RBracket,
    Comma,
    Semi,
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Percent,
    Lt,
    Le,
    Gt,
    Ge,
    EqEq,
    Ne,
    AndAnd,
    OrOr,
    Not,
    Assign,
    PlusAssign,
    MinusAssign,
    StarAssign,
    SlashAssign,
    PlusPlus,
    MinusMinus,
    Eof,
}

impl Tok {
    /// How the token is shown in error messages.
    pub(crate) fn describe(&self) -> String {
        let s = match self {
            Tok::Num(v) => return format!("number {v}"),
            Tok::Ident(name) => return format!("'{name}'"),
            Tok::Str(_) => return "string literal".to_string(),
            Tok::LParen => "(",
            Tok::RParen => ")",
            Tok::LBrace => "{",
            Tok::RBrace => "}",
            Tok::LBracket => "[",
            Tok::RBracket => "]",
            Tok::Comma => ",",
            Tok::Semi => ";",
            Tok::Plus => "+",
            Tok::Minus => "-",
            Tok::Star => "*",
            Tok::Slash => "/",
            Tok::Caret => "^",
            Tok::Percent => "%",
            Tok::Lt => "<",
            Tok::Le => "<=",
            Tok::Gt => ">",
            Tok::Ge => ">=",
            Tok::EqEq => "==",
            Tok::Ne => "!=",
            Tok::AndAnd => "&&",
            Tok::OrOr => "||",
            Tok::Not => "!",
            Tok::Assign => "=",
            Tok::PlusAssign => "+=",
            Tok::MinusAssign => "-=",
            Tok::StarAssign => "*=",
            Tok::SlashAssign => "/=",
            Tok::PlusPlus => "++",
            Tok::MinusMinus => "--",
            Tok::Eof => return "end of input".to_string(),
        };
        format!("'{s}'")
    }
}

/// A token with its 1-based source position.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Token {
    pub tok: Tok,
    pub line: usize,
    pub col: usize,
}

struct Cursor<'a> {
    chars: std::iter::Peekable<std::str::Chars<'a>>,
    line: usize,
    col: usize,
}

impl Cursor<'_> {
    fn peek(&mut self) -> Option<char> {
        self.chars.peek().copied()
    }

    fn peek2(&self) -> Option<char> {
        let mut it = self.chars.clone();
        it.next();
        it.next()
    }

    fn bump(&mut self) -> Option<char> {
        let c = self.chars.next()?;
        if c == '\n' {
            self.line += 1;
            self.col = 1;
        } else {
            self.col += 1;
        }
        Some(c)
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(c) {
            self.bump();
            true
        } else {
            false
        }
    }
}

fn err(line: usize, col: usize, message: impl Into<String>) -> FunctionError {
    FunctionError {
        message: message.into(),
        line,
        col,
    }
}

/// Splits `src` into tokens; the last token is always [`Tok::Eof`].
pub(crate) fn tokenize(src: &str) -> Result<Vec<Token>, FunctionError> {
    let mut cur = Cursor {
        chars: src.chars().peekable(),
        line: 1,
        col: 1,
    };
    let mut out = Vec::new();
    loop {
        // Whitespace and comments.
        while let Some(c) = cur.peek() {
            if c.is_whitespace() {
                cur.bump();
            } else if c == '/' && cur.peek2() == Some('/') {
                while let Some(c) = cur.peek() {
                    if c == '\n' {
                        break;
                    }
                    cur.bump();
                }
            } else if c == '/' && cur.peek2() == Some('*') {
                let (line, col) = (cur.line, cur.col);
                cur.bump();
                cur.bump();
                let mut closed = false;
                while let Some(c) = cur.bump() {
                    if c == '*' && cur.peek() == Some('/') {
                        cur.bump();
                        closed = true;
                        break;
                    }
                }
                if !closed {
                    return Err(err(line, col, "unterminated comment '/*'"));
                }
            } else if c == '\\' && matches!(cur.peek2(), Some('{') | Some('}')) {
                // YAML-escaped brace: drop the backslash.
                cur.bump();
            } else {
                break;
            }
        }
        let (line, col) = (cur.line, cur.col);
        let Some(c) = cur.peek() else {
            out.push(Token {
                tok: Tok::Eof,
                line,
                col,
            });
            return Ok(out);
        };
        let tok = if c.is_ascii_digit()
            || (c == '.' && cur.peek2().is_some_and(|d| d.is_ascii_digit()))
        {
            lex_number(&mut cur, line, col)?
        } else if c.is_ascii_alphabetic() || c == '_' {
            let mut name = String::new();
            while let Some(c) = cur.peek() {
                if c.is_ascii_alphanumeric() || c == '_' {
                    name.push(c);
                    cur.bump();
                } else {
                    break;
                }
            }
            Tok::Ident(name)
        } else if c == '"' {
            lex_string(&mut cur, line, col)?
        } else {
            cur.bump();
            match c {
                '(' => Tok::LParen,
                ')' => Tok::RParen,
                '{' => Tok::LBrace,
                '}' => Tok::RBrace,
                '[' => Tok::LBracket,
                ']' => Tok::RBracket,
                ',' => Tok::Comma,
                ';' => Tok::Semi,
                '^' => Tok::Caret,
                '%' => Tok::Percent,
                '+' => {
                    if cur.eat('+') {
                        Tok::PlusPlus
                    } else if cur.eat('=') {
                        Tok::PlusAssign
                    } else {
                        Tok::Plus
                    }
                }
                '-' => {
                    if cur.eat('-') {
                        Tok::MinusMinus
                    } else if cur.eat('=') {
                        Tok::MinusAssign
                    } else {
                        Tok::Minus
                    }
                }
                '*' => {
                    if cur.eat('=') {
                        Tok::StarAssign
                    } else {
                        Tok::Star
                    }
                }
                '/' => {
                    if cur.eat('=') {
                        Tok::SlashAssign
                    } else {
                        Tok::Slash
                    }
                }
                '<' => {
                    if cur.eat('=') {
                        Tok::Le
                    } else {
                        Tok::Lt
                    }
                }
                '>' => {
                    if cur.eat('=') {
                        Tok::Ge
                    } else {
                        Tok::Gt
                    }
                }
                '=' => {
                    if cur.eat('=') {
                        Tok::EqEq
                    } else {
                        Tok::Assign
                    }
                }
                '!' => {
                    if cur.eat('=') {
                        Tok::Ne
                    } else {
                        Tok::Not
                    }
                }
                '&' => {
                    if cur.eat('&') {
                        Tok::AndAnd
                    } else {
                        return Err(err(line, col, "unexpected '&' (logical and is '&&')"));
                    }
                }
                '|' => {
                    if cur.eat('|') {
                        Tok::OrOr
                    } else {
                        return Err(err(line, col, "unexpected '|' (logical or is '||')"));
                    }
                }
                other => {
                    return Err(err(line, col, format!("unexpected character {other:?}")));
                }
            }
        };
        out.push(Token { tok, line, col });
    }
}

/// C floating literal: `digits [. digits] [e [+-] digits]` or `. digits [...]`
/// (`1.`, `.5`, `1.e-5`, `2E3` are all accepted).
fn lex_number(cur: &mut Cursor<'_>, line: usize, col: usize) -> Result<Tok, FunctionError> {
    let mut text = String::new();
    while let Some(c) = cur.peek().filter(char::is_ascii_digit) {
        text.push(c);
        cur.bump();
    }
    if cur.peek() == Some('.') {
        cur.bump();
        text.push('.');
        while let Some(c) = cur.peek().filter(char::is_ascii_digit) {
            text.push(c);
            cur.bump();
        }
    }
    if matches!(cur.peek(), Some('e') | Some('E')) {
        let after = cur.peek2();
        let signed = matches!(after, Some('+') | Some('-'));
        let digit_follows = if signed {
            let mut it = cur.chars.clone();
            it.next();
            it.next();
            it.next().is_some_and(|d| d.is_ascii_digit())
        } else {
            after.is_some_and(|d| d.is_ascii_digit())
        };
        if !digit_follows {
            return Err(err(
                line,
                col,
                format!("malformed number '{text}e': the exponent has no digits"),
            ));
        }
        cur.bump();
        text.push('e');
        if signed && let Some(s) = cur.bump() {
            text.push(s);
        }
        while let Some(c) = cur.peek().filter(char::is_ascii_digit) {
            text.push(c);
            cur.bump();
        }
    }
    if let Some(c) = cur
        .peek()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == '.')
    {
        return Err(err(
            line,
            col,
            format!("malformed number: unexpected {c:?} after '{text}'"),
        ));
    }
    // Rust's parser wants a digit on both sides of '.'.
    let mut norm = String::with_capacity(text.len() + 2);
    if text.starts_with('.') {
        norm.push('0');
    }
    for (i, ch) in text.char_indices() {
        norm.push(ch);
        if ch == '.' && !text[i + 1..].starts_with(|d: char| d.is_ascii_digit()) {
            norm.push('0');
        }
    }
    norm.parse::<f64>()
        .map(Tok::Num)
        .map_err(|_| err(line, col, format!("malformed number '{text}'")))
}

fn lex_string(cur: &mut Cursor<'_>, line: usize, col: usize) -> Result<Tok, FunctionError> {
    cur.bump(); // opening quote
    let mut s = String::new();
    loop {
        match cur.bump() {
            None => return Err(err(line, col, "unterminated string literal")),
            Some('"') => return Ok(Tok::Str(s)),
            Some('\\') => match cur.bump() {
                Some('n') => s.push('\n'),
                Some('t') => s.push('\t'),
                Some('r') => s.push('\r'),
                Some('0') => s.push('\0'),
                Some(c) => s.push(c),
                None => return Err(err(line, col, "unterminated string literal")),
            },
            Some(c) => s.push(c),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(src: &str) -> Vec<Tok> {
        tokenize(src).unwrap().into_iter().map(|t| t.tok).collect()
    }

    #[test]
    #[allow(clippy::approx_constant)]
    fn c_number_syntax() {
        let cases = [
            ("1", 1.0),
            ("1.", 1.0),
            (".5", 0.5),
            ("1.e-5", 1.0e-5),
            ("2.0e-5", 2.0e-5),
            ("1e4", 1.0e4),
            ("1E+4", 1.0e4),
            ("3.14159265359", 3.14159265359),
            ("0.0", 0.0),
            ("007", 7.0),
        ];
        for (src, v) in cases {
            assert_eq!(kinds(src), vec![Tok::Num(v), Tok::Eof], "{src}");
        }
    }

    #[test]
    fn malformed_numbers() {
        for src in ["1e", "1e+", "2x", "1.2.3", "1.e", "3_"] {
            let e = tokenize(src).unwrap_err();
            assert_eq!((e.line, e.col), (1, 1), "{src}: {e}");
        }
    }

    #[test]
    fn operators_and_positions() {
        let toks = tokenize("a<=b\n  && !c != d += ++e").unwrap();
        let got: Vec<_> = toks
            .iter()
            .map(|t| (t.tok.clone(), t.line, t.col))
            .collect();
        assert_eq!(
            got,
            vec![
                (Tok::Ident("a".into()), 1, 1),
                (Tok::Le, 1, 2),
                (Tok::Ident("b".into()), 1, 4),
                (Tok::AndAnd, 2, 3),
                (Tok::Not, 2, 6),
                (Tok::Ident("c".into()), 2, 7),
                (Tok::Ne, 2, 9),
                (Tok::Ident("d".into()), 2, 12),
                (Tok::PlusAssign, 2, 14),
                (Tok::PlusPlus, 2, 17),
                (Tok::Ident("e".into()), 2, 19),
                (Tok::Eof, 2, 20),
            ]
        );
    }

    #[test]
    fn comments_and_escaped_braces() {
        assert_eq!(
            kinds("if(t)\\{ x; \\} // c\n/* multi\nline */ y"),
            vec![
                Tok::Ident("if".into()),
                Tok::LParen,
                Tok::Ident("t".into()),
                Tok::RParen,
                Tok::LBrace,
                Tok::Ident("x".into()),
                Tok::Semi,
                Tok::RBrace,
                Tok::Ident("y".into()),
                Tok::Eof
            ]
        );
        assert!(tokenize("/* open").is_err());
        assert!(tokenize("a \\ b").is_err());
    }

    #[test]
    fn strings() {
        assert_eq!(
            kinds(r#""a b\"c""#),
            vec![Tok::Str("a b\"c".into()), Tok::Eof]
        );
        assert!(tokenize("\"open").is_err());
    }

    #[test]
    fn bad_characters() {
        for (src, col) in [
            ("a & b", 3),
            ("a | b", 3),
            ("x @ 2", 3),
            ("é", 1),
            ("1 $", 3),
        ] {
            let e = tokenize(src).unwrap_err();
            assert_eq!((e.line, e.col), (1, col), "{src}: {e}");
        }
    }
}
