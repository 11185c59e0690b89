//! Peridigm's function language: a re-implementation of the Trilinos run-time
//! compiler (`PG_RuntimeCompiler`, "RTC") used for boundary-condition `Value`
//! strings (variables `x, y, z, t`), block horizons (`x, y, z`), user
//! influence functions (`zeta, horizon`) and time-dependent critical stretch
//! and friction (`t`).
//!
//! References: Peridigm Users Guide §2.2.4 "Function parser" (operators,
//! control flow, Table 2.5 of math functions) and the specification
//! `peridigm-spec.md` §8.5 (expression syntax, `value = ` prepending) and §2
//! (influence-function strings).
//!
//! # Usage
//!
//! ```ignore
//! use systems::function::Function;
//! let f = Function::compile("0.001*sin(3.14159*t/2.0e-5)*(x > 0.5)", &["x", "y", "z", "t"])?;
//! let v = f.eval(&[1.0, 0.0, 0.0, 1.0e-5]);
//! assert!(f.uses("t") && !f.uses("y"));
//! ```
//!
//! The result of a program is the variable `value`. As in Peridigm, when the
//! source does not contain the substring `value`, `"value = "` is prepended,
//! so `"0.01*x"` means `value = 0.01*x;`. A missing final semicolon is
//! accepted (also before a closing `}`).
//!
//! # Grammar (EBNF)
//!
//! ```text
//! program    = { statement } ;
//! statement  = ";"
//!            | "{" { statement } "}"
//!            | "if" "(" expr ")" block { "else" "if" "(" expr ")" block } [ "else" block ]
//!            | "while" "(" expr ")" block
//!            | "for" "(" [ decl | expr ] ";" [ expr ] ";" [ expr ] ")" block
//!            | ( "break" | "continue" ) end
//!            | decl end
//!            | expr end ;
//! block      = "{" { statement } "}" ;              (* braces are mandatory, as in RTC *)
//! end        = ";" | (* nothing, before "}" or end of input *) ;
//! decl       = ( "double" | "float" | "int" | "long" | "char" )
//!              ident [ "=" expr ] { "," ident [ "=" expr ] } ;
//! expr       = ident ( "=" | "+=" | "-=" | "*=" | "/=" ) expr     (* right assoc *)
//!            | or ;
//! or         = and { "||" and } ;
//! and        = equality { "&&" equality } ;
//! equality   = relational { ( "==" | "!=" ) relational } ;
//! relational = additive { ( "<" | "<=" | ">" | ">=" ) additive } ;
//! additive   = multiplicative { ( "+" | "-" ) multiplicative } ;
//! multiplicative = power { ( "*" | "/" | "%" ) power } ;
//! power      = unary [ "^" power ] ;                              (* right assoc *)
//! unary      = ( "-" | "+" | "!" ) unary | postfix ;
//! postfix    = ident ( "++" | "--" ) | primary ;
//! primary    = number | string | ident | ident "(" [ expr { "," expr } ] ")"
//!            | "(" expr ")" | "[" expr "]" | ( "++" | "--" ) ident ;
//! ident      = ( letter | "_" ) { letter | digit | "_" } ;    (* not a keyword; `int(` is a call *)
//! string     = '"' { char | "\" char } '"' ;
//! number     = ( digits [ "." [ digits ] ] | "." digits ) [ ( "e" | "E" ) [ "+" | "-" ] digits ] ;
//! ```
//!
//! Comments `// ...` and `/* ... */` are skipped; a backslash before `{` or
//! `}` is ignored (YAML decks such as `twist_and_pull.yaml` write `\{ ... \}`).
//!
//! # Semantics (and where they follow RTC rather than C)
//!
//! * All values are `f64`. Comparisons and logical operators give `1.0`/`0.0`;
//!   any non-zero value (including NaN) is true.
//! * Precedence is that of Trilinos `RTC_OperatorRTC.hh` (lowest first):
//!   `=` < `||` < `&&` < `== !=` < `< <= > >=` < `+ -` < `* / %` < `^` <
//!   unary `- + !`. `^` is power and right-associative (`2^3^2 == 512`).
//!   **Unary minus binds tighter than `^`**, exactly as in RTC (negation has
//!   precedence 11, `^` 8): `-2^2 == 4` and `-x^2 == x*x`; write `-(x^2)`
//!   for the negated square. `2^-1 == 0.5`.
//! * `%` is RTC's `(int)a % (int)b` (`RTC_OperatorRTC.cpp`): both operands are
//!   truncated toward zero, the result has the sign of the dividend, and a
//!   zero divisor gives NaN. Use `fmod(a, b)` for the floating remainder.
//! * `&&` and `||` evaluate both operands (RTC evaluates postfix, there is no
//!   short circuit); with pure expressions this is unobservable.
//! * Variables: the inputs given to [`Function::compile`], `value` (initially
//!   0 unless it is itself an input), and locals. A local comes into
//!   existence at its first assignment (or declaration) in source order;
//!   reading a name before that is a compile error with a did-you-mean
//!   suggestion. Locals start at 0 in each evaluation and have function-wide
//!   scope. Variables declared `int`/`long`/`char` are truncated toward zero
//!   on every store; `double`/`float` declarations are optional.
//! * Inputs may be assigned to (they are ordinary registers initialised from
//!   the arguments); assignments are expressions (`a = b = 1`).
//! * Loops are capped at [`MAX_LOOP_ITERATIONS`] iterations in total per
//!   evaluation; a program that exceeds the cap evaluates to NaN.
//! * Functions: every entry of Users Guide Table 2.5 with the formulas of
//!   SEACAS APREPRO (`apr_builtin.cc`), plus `cbrt`, `expm1`, `log2`,
//!   `tgamma`, `trunc`, `round`. `[x]` is `int(x)`. Names are
//!   case-sensitive (`Vangle`, `polarX`). `erf`, `erfc`, `gamma`, `lgamma`,
//!   `j0`, `j1`, `i0`, `i1` are implemented here (see `special.rs`; `erf`/`erfc`
//!   to `1e-14` relative). `strtod("...")` and `word_count("...", "...")` take
//!   string literals (the only place strings may appear) and are evaluated at
//!   compile time.
//! * Random functions (`rand`, `rand_normal`, `rand_lognormal`,
//!   `rand_weibull`) are deterministic: the `k`-th draw of one evaluation is a
//!   hash of `(seed, all input values, k)` — no global state, so results do
//!   not depend on thread count or evaluation order. `srand(s)` replaces the
//!   seed and restarts `k` for the rest of that evaluation (and returns 0);
//!   the default seed is 0 and can be changed with [`Function::with_seed`]. A
//!   program that uses random functions is reported as depending on every
//!   input by [`Function::uses`] and is never constant.
//!
//! # Differences from Trilinos RTC
//!
//! Extensions (accepted here, possibly rejected by RTC): declarations are
//! optional (assignment defines a local); `+= -= *= /=`, `++`, `--`,
//! `break`, `continue`; `//` and `/* */` comments; `[x]`; string literals as
//! arguments of `strtod`/`word_count`; escaped braces `\{ \}`; a missing
//! `;` before `}` or at the end. Not supported: arrays (`double a[3]`),
//! `print`/`printf`, and RTC's other non-numeric features. Math functions
//! come from Table 2.5 (APREPRO) rather than RTC's own list. Division by
//! zero in `%` gives NaN instead of trapping. [`Function::uses`] is
//! syntactic and conservative: a read of an input counts even after the
//! program overwrote it.
//!
//! # Implementation
//!
//! Source → tokens (`lexer.rs`) → AST (`parser.rs`) → register bytecode with
//! constant folding (`compile.rs`) → a small VM over a fixed-size stack
//! register file (`vm.rs`). Evaluation never allocates. Nesting depth is
//! limited (96 levels) and no input makes the compiler panic.

mod builtins;
mod compile;
mod lexer;
mod parser;
mod special;
mod vm;

#[cfg(test)]
mod tests;

pub use vm::MAX_LOOP_ITERATIONS;

/// A compile error, with a 1-based position in the user's source.
///
/// `line == 0 && col == 0` marks errors in the variable list passed to
/// [`Function::compile`] rather than in the source.
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionError {
    /// What went wrong, e.g. `unknown variable 'valeu' (did you mean 'value'?)`.
    pub message: String,
    /// 1-based line in the user's source.
    pub line: usize,
    /// 1-based column (in characters) in the user's source.
    pub col: usize,
}

impl std::fmt::Display for FunctionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}, col {}: {}", self.line, self.col, self.message)
    }
}

impl std::error::Error for FunctionError {}

/// A compiled expression program. Cheap to evaluate from many threads at
/// once (`Send + Sync`); evaluation does not allocate.
#[derive(Debug, Clone)]
pub struct Function {
    source: String,
    variables: Vec<String>,
    program: vm::Program,
    uses: Vec<bool>,
    random: bool,
    constant: Option<f64>,
}

impl Function {
    /// Compiles `source` with the given input variable names (in the order
    /// [`eval`](Self::eval) receives them).
    pub fn compile(source: &str, variables: &[&str]) -> Result<Function, FunctionError> {
        let mut tokens = lexer::tokenize(source)?;
        if !source.contains("value") {
            // Peridigm prepends "value = "; the synthetic tokens sit at 1:1.
            let at = |tok| lexer::Token {
                tok,
                line: 1,
                col: 1,
            };
            tokens.splice(
                0..0,
                [
                    at(lexer::Tok::Ident("value".into())),
                    at(lexer::Tok::Assign),
                ],
            );
        }
        let ast = parser::Parser::new(tokens).program()?;
        let compiled = compile::Compiler::new(variables)?.finish(&ast)?;
        let mut f = Function {
            source: source.to_string(),
            variables: variables.iter().map(|v| v.to_string()).collect(),
            program: compiled.program,
            uses: compiled.uses,
            random: compiled.random,
            constant: None,
        };
        if !f.random && !f.uses.iter().any(|&u| u) {
            f.constant = Some(f.program.run(&[]));
        }
        Ok(f)
    }

    /// Runs the program and returns `value`. `args[i]` is the value of
    /// `variables[i]`; missing arguments read as NaN, extra ones are ignored.
    /// Never allocates.
    #[inline]
    pub fn eval(&self, args: &[f64]) -> f64 {
        match self.constant {
            Some(v) => v,
            None => self.program.run(args),
        }
    }

    /// `Some(v)` when the program reads no input variable and no random
    /// function (so callers can fold it).
    pub fn constant_value(&self) -> Option<f64> {
        self.constant
    }

    /// Whether the program reads input variable `name` (always true for every
    /// input when the program uses random functions, whose draws hash the
    /// inputs). Unknown names give `false`.
    pub fn uses(&self, name: &str) -> bool {
        match self.variables.iter().position(|v| v == name) {
            Some(i) => self.random || self.uses[i],
            None => false,
        }
    }

    /// The source exactly as given to [`compile`](Self::compile).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The input variable names, in argument order.
    pub fn variables(&self) -> &[String] {
        &self.variables
    }

    /// Whether the program calls `rand`, `rand_normal`, `rand_lognormal`,
    /// `rand_weibull` or `srand`.
    pub fn is_random(&self) -> bool {
        self.random
    }

    /// Returns the function with the base seed of its random functions set to
    /// `seed` (default 0). Has no effect on programs without random functions.
    pub fn with_seed(mut self, seed: u64) -> Function {
        self.program.seed = seed;
        self
    }

    /// Names of all builtin functions, for help texts.
    pub fn builtin_names() -> impl Iterator<Item = &'static str> {
        builtins::BUILTINS.iter().map(|b| b.name)
    }
}
