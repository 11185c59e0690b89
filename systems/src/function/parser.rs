//! Recursive-descent parser producing the AST of an RTC program.
//!
//! Precedence follows Trilinos `RTC_OperatorRTC.hh` (lowest first):
//! `=` (right) < `||` < `&&` < `== !=` < `< <= > >=` < `+ -` < `* / %` <
//! `^` (right) < unary `- + !`. Note that in RTC unary minus binds *tighter*
//! than `^`, so `-2^2 == 4` (see the module docs).
//!
//! Left-associative chains (`a+b-c+...`) are stored flat in [`Expr::Chain`]
//! so that long sums do not produce deep trees; nesting through parentheses,
//! unary operators, `^`, assignments and blocks is limited to
//! [`MAX_NESTING`] levels so no input can overflow the stack.

use super::FunctionError;
use super::lexer::{Tok, Token};

/// Maximum nesting depth of parentheses, unary operators, `^` chains,
/// assignments, calls and blocks.
pub(crate) const MAX_NESTING: usize = 96;

/// Source position (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Pos {
    pub line: usize,
    pub col: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Mod,
    Pow,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum UnOp {
    Neg,
    Plus,
    Not,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Expr {
    Num(f64),
    Str(String, Pos),
    Var(String, Pos),
    Unary(UnOp, Box<Expr>),
    /// `first (op operand)*`, evaluated left to right.
    Chain(Box<Expr>, Vec<(BinOp, Expr)>),
    /// `lhs ^ rhs` (right associative, so a chain nests to the right).
    Pow(Box<Expr>, Box<Expr>),
    /// `[expr]`: integer part (APREPRO notation from Users Guide Table 2.5).
    IntPart(Box<Expr>),
    Call(String, Pos, Vec<Expr>),
    /// `name = value` or `name op= value`.
    Assign {
        name: String,
        pos: Pos,
        op: Option<BinOp>,
        value: Box<Expr>,
    },
    /// `++name`, `name++`, `--name`, `name--`.
    IncDec {
        name: String,
        pos: Pos,
        delta: f64,
        prefix: bool,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Stmt {
    Expr(Expr),
    /// `(condition, body)` pairs for `if` / `else if`, then the `else` body.
    If(Vec<(Expr, Vec<Stmt>)>, Option<Vec<Stmt>>),
    While(Expr, Vec<Stmt>),
    For {
        init: Option<Box<Stmt>>,
        cond: Option<Expr>,
        step: Option<Expr>,
        body: Vec<Stmt>,
    },
    Block(Vec<Stmt>),
    /// `double a = 1, b;` — `int`/`long`/`char` declarations truncate on store.
    Decl {
        integer: bool,
        vars: Vec<(String, Pos, Option<Expr>)>,
    },
    Break(Pos),
    Continue(Pos),
}

pub(crate) const KEYWORDS: &[&str] = &[
    "if", "else", "for", "while", "break", "continue", "double", "float", "int", "long", "char",
];

fn is_type_keyword(name: &str) -> (bool, bool) {
    match name {
        "double" | "float" => (true, false),
        "int" | "long" | "char" => (true, true),
        _ => (false, false),
    }
}

pub(crate) struct Parser {
    toks: Vec<Token>,
    pos: usize,
    depth: usize,
}

impl Parser {
    pub(crate) fn new(toks: Vec<Token>) -> Parser {
        debug_assert!(matches!(toks.last().map(|t| &t.tok), Some(Tok::Eof)));
        Parser {
            toks,
            pos: 0,
            depth: 0,
        }
    }

    fn peek(&self) -> &Tok {
        self.toks
            .get(self.pos)
            .or(self.toks.last())
            .map_or(&Tok::Eof, |t| &t.tok)
    }

    fn peek_at(&self, k: usize) -> &Tok {
        self.toks
            .get(self.pos + k)
            .or(self.toks.last())
            .map_or(&Tok::Eof, |t| &t.tok)
    }

    fn here(&self) -> Pos {
        self.toks
            .get(self.pos)
            .or(self.toks.last())
            .map_or(Pos { line: 1, col: 1 }, |t| Pos {
                line: t.line,
                col: t.col,
            })
    }

    fn bump(&mut self) -> Tok {
        let t = self.peek().clone();
        if self.pos < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    fn error_here(&self, message: impl Into<String>) -> FunctionError {
        let p = self.here();
        FunctionError {
            message: message.into(),
            line: p.line,
            col: p.col,
        }
    }

    fn expect(&mut self, tok: Tok, context: &str) -> Result<(), FunctionError> {
        if *self.peek() == tok {
            self.bump();
            Ok(())
        } else {
            Err(self.error_here(format!(
                "expected {} {context}, found {}",
                tok.describe(),
                self.peek().describe()
            )))
        }
    }

    fn enter(&mut self) -> Result<(), FunctionError> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            Err(self.error_here(format!(
                "program nested too deeply (more than {MAX_NESTING} levels)"
            )))
        } else {
            Ok(())
        }
    }

    fn leave(&mut self) {
        self.depth -= 1;
    }

    /// program := statement* EOF
    pub(crate) fn program(&mut self) -> Result<Vec<Stmt>, FunctionError> {
        let mut out = Vec::new();
        while *self.peek() != Tok::Eof {
            if *self.peek() == Tok::RBrace {
                return Err(self.error_here("unmatched '}'"));
            }
            if let Some(s) = self.statement()? {
                out.push(s);
            }
        }
        Ok(out)
    }

    /// `{ statement* }`
    fn block(&mut self, what: &str) -> Result<Vec<Stmt>, FunctionError> {
        if *self.peek() != Tok::LBrace {
            return Err(self.error_here(format!(
                "expected '{{' to open the body of '{what}' (RTC requires braces), found {}",
                self.peek().describe()
            )));
        }
        self.bump();
        self.enter()?;
        let mut out = Vec::new();
        loop {
            match self.peek() {
                Tok::RBrace => {
                    self.bump();
                    break;
                }
                Tok::Eof => return Err(self.error_here("missing '}' before end of input")),
                _ => {
                    if let Some(s) = self.statement()? {
                        out.push(s);
                    }
                }
            }
        }
        self.leave();
        Ok(out)
    }

    /// Statement terminator: `;`, or nothing before `}` / end of input.
    fn terminator(&mut self) -> Result<(), FunctionError> {
        match self.peek() {
            Tok::Semi => {
                self.bump();
                Ok(())
            }
            Tok::Eof | Tok::RBrace => Ok(()),
            other => Err(self.error_here(format!(
                "expected ';' after the statement, found {}",
                other.describe()
            ))),
        }
    }

    fn statement(&mut self) -> Result<Option<Stmt>, FunctionError> {
        let start = self.here();
        match self.peek().clone() {
            Tok::Semi => {
                self.bump();
                Ok(None)
            }
            Tok::LBrace => Ok(Some(Stmt::Block(self.block("{")?))),
            Tok::Ident(name) => match name.as_str() {
                "if" => self.if_statement().map(Some),
                "while" => {
                    self.bump();
                    self.expect(Tok::LParen, "after 'while'")?;
                    let cond = self.expr()?;
                    self.expect(Tok::RParen, "to close the 'while' condition")?;
                    let body = self.block("while")?;
                    Ok(Some(Stmt::While(cond, body)))
                }
                "for" => self.for_statement().map(Some),
                "else" => Err(self.error_here("'else' without a matching 'if'")),
                "break" | "continue" => {
                    self.bump();
                    self.terminator()?;
                    Ok(Some(if name == "break" {
                        Stmt::Break(start)
                    } else {
                        Stmt::Continue(start)
                    }))
                }
                _ if is_type_keyword(&name).0 && matches!(self.peek_at(1), Tok::Ident(_)) => {
                    let s = self.declaration()?;
                    self.terminator()?;
                    Ok(Some(s))
                }
                _ => {
                    let e = self.expr()?;
                    self.terminator()?;
                    Ok(Some(Stmt::Expr(e)))
                }
            },
            _ => {
                let e = self.expr()?;
                self.terminator()?;
                Ok(Some(Stmt::Expr(e)))
            }
        }
    }

    /// `double a = 1, b` (without the terminator).
    fn declaration(&mut self) -> Result<Stmt, FunctionError> {
        let Tok::Ident(kw) = self.bump() else {
            return Err(self.error_here("expected a type name"));
        };
        let integer = is_type_keyword(&kw).1;
        let mut vars = Vec::new();
        loop {
            let pos = self.here();
            let name = match self.bump() {
                Tok::Ident(n) if !KEYWORDS.contains(&n.as_str()) => n,
                other => {
                    self.pos -= 1;
                    return Err(self.error_here(format!(
                        "expected a variable name after '{kw}', found {}",
                        other.describe()
                    )));
                }
            };
            let init = if *self.peek() == Tok::Assign {
                self.bump();
                Some(self.expr()?)
            } else {
                None
            };
            vars.push((name, pos, init));
            if *self.peek() == Tok::Comma {
                self.bump();
            } else {
                break;
            }
        }
        Ok(Stmt::Decl { integer, vars })
    }

    fn if_statement(&mut self) -> Result<Stmt, FunctionError> {
        let mut arms = Vec::new();
        let mut otherwise = None;
        self.bump(); // if
        loop {
            self.expect(Tok::LParen, "after 'if'")?;
            let cond = self.expr()?;
            self.expect(Tok::RParen, "to close the 'if' condition")?;
            let body = self.block("if")?;
            arms.push((cond, body));
            if *self.peek() == Tok::Ident("else".into()) {
                self.bump();
                if *self.peek() == Tok::Ident("if".into()) {
                    self.bump();
                    continue;
                }
                otherwise = Some(self.block("else")?);
            }
            break;
        }
        Ok(Stmt::If(arms, otherwise))
    }

    fn for_statement(&mut self) -> Result<Stmt, FunctionError> {
        self.bump(); // for
        self.expect(Tok::LParen, "after 'for'")?;
        let init = match self.peek().clone() {
            Tok::Semi => None,
            Tok::Ident(n) if is_type_keyword(&n).0 && matches!(self.peek_at(1), Tok::Ident(_)) => {
                Some(Box::new(self.declaration()?))
            }
            _ => Some(Box::new(Stmt::Expr(self.expr()?))),
        };
        self.expect(Tok::Semi, "after the 'for' initializer")?;
        let cond = if *self.peek() == Tok::Semi {
            None
        } else {
            Some(self.expr()?)
        };
        self.expect(Tok::Semi, "after the 'for' condition")?;
        let step = if *self.peek() == Tok::RParen {
            None
        } else {
            Some(self.expr()?)
        };
        self.expect(Tok::RParen, "to close the 'for' header")?;
        let body = self.block("for")?;
        Ok(Stmt::For {
            init,
            cond,
            step,
            body,
        })
    }

    /// expr := IDENT assign_op expr | or
    pub(crate) fn expr(&mut self) -> Result<Expr, FunctionError> {
        self.enter()?;
        let r = self.assignment();
        self.leave();
        r
    }

    fn assignment(&mut self) -> Result<Expr, FunctionError> {
        if let Tok::Ident(name) = self.peek().clone() {
            let op = match self.peek_at(1) {
                Tok::Assign => Some(None),
                Tok::PlusAssign => Some(Some(BinOp::Add)),
                Tok::MinusAssign => Some(Some(BinOp::Sub)),
                Tok::StarAssign => Some(Some(BinOp::Mul)),
                Tok::SlashAssign => Some(Some(BinOp::Div)),
                _ => None,
            };
            if let Some(op) = op {
                let pos = self.here();
                if KEYWORDS.contains(&name.as_str()) {
                    return Err(self.error_here(format!("cannot assign to keyword '{name}'")));
                }
                self.bump();
                self.bump();
                let value = self.expr()?;
                return Ok(Expr::Assign {
                    name,
                    pos,
                    op,
                    value: Box::new(value),
                });
            }
        }
        let e = self.or()?;
        if matches!(
            self.peek(),
            Tok::Assign | Tok::PlusAssign | Tok::MinusAssign | Tok::StarAssign | Tok::SlashAssign
        ) {
            return Err(self.error_here("the left side of an assignment must be a variable name"));
        }
        Ok(e)
    }

    fn chain(
        &mut self,
        next: fn(&mut Parser) -> Result<Expr, FunctionError>,
        ops: fn(&Tok) -> Option<BinOp>,
    ) -> Result<Expr, FunctionError> {
        let first = next(self)?;
        let mut rest = Vec::new();
        while let Some(op) = ops(self.peek()) {
            self.bump();
            rest.push((op, next(self)?));
        }
        Ok(if rest.is_empty() {
            first
        } else {
            Expr::Chain(Box::new(first), rest)
        })
    }

    fn or(&mut self) -> Result<Expr, FunctionError> {
        self.chain(Parser::and, |t| (*t == Tok::OrOr).then_some(BinOp::Or))
    }

    fn and(&mut self) -> Result<Expr, FunctionError> {
        self.chain(Parser::equality, |t| {
            (*t == Tok::AndAnd).then_some(BinOp::And)
        })
    }

    fn equality(&mut self) -> Result<Expr, FunctionError> {
        self.chain(Parser::relational, |t| match t {
            Tok::EqEq => Some(BinOp::Eq),
            Tok::Ne => Some(BinOp::Ne),
            _ => None,
        })
    }

    fn relational(&mut self) -> Result<Expr, FunctionError> {
        self.chain(Parser::additive, |t| match t {
            Tok::Lt => Some(BinOp::Lt),
            Tok::Le => Some(BinOp::Le),
            Tok::Gt => Some(BinOp::Gt),
            Tok::Ge => Some(BinOp::Ge),
            _ => None,
        })
    }

    fn additive(&mut self) -> Result<Expr, FunctionError> {
        self.chain(Parser::multiplicative, |t| match t {
            Tok::Plus => Some(BinOp::Add),
            Tok::Minus => Some(BinOp::Sub),
            _ => None,
        })
    }

    fn multiplicative(&mut self) -> Result<Expr, FunctionError> {
        self.chain(Parser::power, |t| match t {
            Tok::Star => Some(BinOp::Mul),
            Tok::Slash => Some(BinOp::Div),
            Tok::Percent => Some(BinOp::Mod),
            _ => None,
        })
    }

    /// power := unary ('^' power)?
    fn power(&mut self) -> Result<Expr, FunctionError> {
        let base = self.unary()?;
        if *self.peek() == Tok::Caret {
            self.bump();
            self.enter()?;
            let exp = self.power();
            self.leave();
            Ok(Expr::Pow(Box::new(base), Box::new(exp?)))
        } else {
            Ok(base)
        }
    }

    /// unary := ('-' | '+' | '!') unary | postfix
    fn unary(&mut self) -> Result<Expr, FunctionError> {
        let op = match self.peek() {
            Tok::Minus => UnOp::Neg,
            Tok::Plus => UnOp::Plus,
            Tok::Not => UnOp::Not,
            _ => return self.postfix(),
        };
        self.bump();
        self.enter()?;
        let e = self.unary();
        self.leave();
        Ok(Expr::Unary(op, Box::new(e?)))
    }

    fn postfix(&mut self) -> Result<Expr, FunctionError> {
        let e = self.primary()?;
        if let Expr::Var(name, pos) = &e {
            let delta = match self.peek() {
                Tok::PlusPlus => 1.0,
                Tok::MinusMinus => -1.0,
                _ => return Ok(e),
            };
            self.bump();
            return Ok(Expr::IncDec {
                name: name.clone(),
                pos: *pos,
                delta,
                prefix: false,
            });
        }
        Ok(e)
    }

    fn primary(&mut self) -> Result<Expr, FunctionError> {
        let pos = self.here();
        match self.bump() {
            Tok::Num(v) => Ok(Expr::Num(v)),
            Tok::Str(s) => Ok(Expr::Str(s, pos)),
            Tok::LParen => {
                let e = self.expr()?;
                self.expect(Tok::RParen, "to close '('")?;
                Ok(e)
            }
            Tok::LBracket => {
                let e = self.expr()?;
                self.expect(Tok::RBracket, "to close '['")?;
                Ok(Expr::IntPart(Box::new(e)))
            }
            t @ (Tok::PlusPlus | Tok::MinusMinus) => {
                let npos = self.here();
                match self.bump() {
                    Tok::Ident(name) if !KEYWORDS.contains(&name.as_str()) => Ok(Expr::IncDec {
                        name,
                        pos: npos,
                        delta: if t == Tok::PlusPlus { 1.0 } else { -1.0 },
                        prefix: true,
                    }),
                    _ => Err(FunctionError {
                        message: format!("{} must be followed by a variable name", t.describe()),
                        line: pos.line,
                        col: pos.col,
                    }),
                }
            }
            Tok::Ident(name) => {
                // `int(x)` is a function (Table 2.5) although `int` is also a type.
                let int_call = name == "int" && *self.peek() == Tok::LParen;
                if KEYWORDS.contains(&name.as_str()) && !int_call {
                    return Err(FunctionError {
                        message: format!("unexpected keyword '{name}' in an expression"),
                        line: pos.line,
                        col: pos.col,
                    });
                }
                if *self.peek() == Tok::LParen {
                    self.bump();
                    let mut args = Vec::new();
                    if *self.peek() != Tok::RParen {
                        loop {
                            args.push(self.expr()?);
                            if *self.peek() == Tok::Comma {
                                self.bump();
                            } else {
                                break;
                            }
                        }
                    }
                    self.expect(Tok::RParen, &format!("to close the call of '{name}'"))?;
                    Ok(Expr::Call(name, pos, args))
                } else {
                    Ok(Expr::Var(name, pos))
                }
            }
            other => {
                self.pos -= 1;
                Err(FunctionError {
                    message: format!("expected an expression, found {}", other.describe()),
                    line: pos.line,
                    col: pos.col,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::lexer::tokenize;
    use super::*;

    fn parse(src: &str) -> Result<Vec<Stmt>, FunctionError> {
        Parser::new(tokenize(src)?).program()
    }

    #[test]
    fn chains_are_flat() {
        let p = parse("a+b-c+d;").unwrap();
        let Stmt::Expr(Expr::Chain(_, rest)) = &p[0] else {
            panic!("{p:?}")
        };
        assert_eq!(rest.len(), 3);
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let src = "(".repeat(10_000) + "1" + &")".repeat(10_000);
        assert!(
            parse(&src)
                .unwrap_err()
                .message
                .contains("nested too deeply")
        );
        let src = "-".repeat(10_000) + "1";
        assert!(parse(&src).is_err());
        let src = "2^".repeat(10_000) + "1";
        assert!(parse(&src).is_err());
        let src = "{".repeat(10_000);
        assert!(parse(&src).is_err());
        let src = "a=".repeat(10_000) + "1";
        assert!(parse(&src).is_err());
        // A long flat chain is fine.
        let src = "1".to_string() + &"+1".repeat(20_000);
        assert!(parse(&src).is_ok());
    }

    #[test]
    fn braces_are_required() {
        let e = parse("if (x) value = 1;").unwrap_err();
        assert!(e.message.contains("requires braces"), "{e}");
        assert_eq!((e.line, e.col), (1, 8));
    }

    #[test]
    fn else_if_chain() {
        let p = parse("if(a){b=1;} else if(c){b=2;} else if(d){b=3;} else {b=4;}").unwrap();
        let Stmt::If(arms, Some(_)) = &p[0] else {
            panic!()
        };
        assert_eq!(arms.len(), 3);
    }
}
