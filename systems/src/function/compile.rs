//! AST → register bytecode, with name resolution, constant folding and a
//! small peephole (results are written straight into their target variable).

use std::collections::HashMap;

use super::FunctionError;
use super::builtins::{self, Imp, RandKind};
use super::parser::{BinOp, Expr, KEYWORDS, Pos, Stmt, UnOp};
use super::vm::{self, MAX_REGISTERS, Op, Program};

/// Virtual register before the final layout is known.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum VReg {
    Var(u16),
    Const(u16),
    Temp(u16),
}

/// A compiled sub-expression: a compile-time constant or a register.
#[derive(Debug, Clone, Copy)]
enum Val {
    K(f64),
    R(VReg),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Un {
    Mov,
    Neg,
    Not,
    Trunc,
}

#[derive(Debug, Clone, Copy)]
enum Ir {
    Un {
        op: Un,
        d: VReg,
        a: VReg,
    },
    Bin {
        op: BinOp,
        d: VReg,
        a: VReg,
        b: VReg,
    },
    F1 {
        f: fn(f64) -> f64,
        d: VReg,
        a: VReg,
    },
    F2 {
        f: fn(f64, f64) -> f64,
        d: VReg,
        a: VReg,
        b: VReg,
    },
    FN {
        f: fn(&[f64]) -> f64,
        d: VReg,
        a: VReg,
        n: u16,
    },
    Rand {
        kind: RandKind,
        d: VReg,
        a: VReg,
        b: VReg,
    },
    Srand {
        d: VReg,
        a: VReg,
    },
    Jmp {
        t: u32,
    },
    Jz {
        c: VReg,
        t: u32,
    },
    Loop {
        t: u32,
    },
    Halt,
}

impl Ir {
    fn dst(&self) -> Option<VReg> {
        match *self {
            Ir::Un { d, .. }
            | Ir::Bin { d, .. }
            | Ir::F1 { d, .. }
            | Ir::F2 { d, .. }
            | Ir::FN { d, .. }
            | Ir::Rand { d, .. }
            | Ir::Srand { d, .. } => Some(d),
            _ => None,
        }
    }

    fn set_dst(&mut self, new: VReg) {
        match self {
            Ir::Un { d, .. }
            | Ir::Bin { d, .. }
            | Ir::F1 { d, .. }
            | Ir::F2 { d, .. }
            | Ir::FN { d, .. }
            | Ir::Rand { d, .. }
            | Ir::Srand { d, .. } => *d = new,
            _ => {}
        }
    }
}

pub(crate) fn fold_bin(op: BinOp, x: f64, y: f64) -> f64 {
    match op {
        BinOp::Add => x + y,
        BinOp::Sub => x - y,
        BinOp::Mul => x * y,
        BinOp::Div => x / y,
        BinOp::Mod => vm::rtc_mod(x, y),
        BinOp::Pow => x.powf(y),
        BinOp::Lt => vm::b2f(x < y),
        BinOp::Le => vm::b2f(x <= y),
        BinOp::Gt => vm::b2f(x > y),
        BinOp::Ge => vm::b2f(x >= y),
        BinOp::Eq => vm::b2f(x == y),
        BinOp::Ne => vm::b2f(x != y),
        BinOp::And => vm::b2f(vm::truth(x) && vm::truth(y)),
        BinOp::Or => vm::b2f(vm::truth(x) || vm::truth(y)),
    }
}

struct VarInfo {
    name: String,
    input: bool,
    integer: bool,
}

#[derive(Default)]
struct LoopCtx {
    breaks: Vec<usize>,
    continues: Vec<usize>,
}

/// Result of compiling one program.
pub(crate) struct Compiled {
    pub program: Program,
    /// Per input variable: whether the program reads it.
    pub uses: Vec<bool>,
    /// Whether the program calls a random function.
    pub random: bool,
}

fn err(pos: Pos, message: impl Into<String>) -> FunctionError {
    FunctionError {
        message: message.into(),
        line: pos.line,
        col: pos.col,
    }
}

/// Levenshtein distance (two-row dynamic programme over chars).
pub(crate) fn levenshtein(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.iter().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The closest candidate to `name`, if it is close enough to be a plausible typo.
pub(crate) fn suggest<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let lower = name.to_lowercase();
    let len = name.chars().count();
    let limit = match len {
        0..=3 => 1,
        4..=6 => 2,
        _ => 3,
    };
    // Rank by distance, then by the longest common prefix ("sinn" -> "sin", not "sign").
    let mut best: Option<(usize, usize, &str)> = None;
    for c in candidates {
        if c == name {
            continue;
        }
        let cl = c.to_lowercase();
        let d = levenshtein(&lower, &cl);
        let prefix = lower
            .chars()
            .zip(cl.chars())
            .take_while(|(a, b)| a == b)
            .count();
        let better = best.is_none_or(|(bd, bp, _)| d < bd || (d == bd && prefix > bp));
        if d <= limit && (d < len || d == 0) && better {
            best = Some((d, prefix, c));
        }
    }
    best.map(|(_, _, c)| c)
}

pub(crate) struct Compiler {
    vars: Vec<VarInfo>,
    n_inputs: usize,
    value: u16,
    consts: Vec<f64>,
    const_map: HashMap<u64, u16>,
    code: Vec<Ir>,
    sp: u16,
    max_temps: u16,
    uses: Vec<bool>,
    random: bool,
    /// No peephole may look at instructions before this index (a jump target).
    barrier: usize,
    loops: Vec<LoopCtx>,
}

const PLACEHOLDER: u32 = u32::MAX;

impl Compiler {
    /// `variables` are the input names in argument order.
    pub(crate) fn new(variables: &[&str]) -> Result<Compiler, FunctionError> {
        let nowhere = |m: String| FunctionError {
            message: m,
            line: 0,
            col: 0,
        };
        if variables.len() > 1024 {
            return Err(nowhere("too many input variables (at most 1024)".into()));
        }
        let mut vars = Vec::new();
        for (i, &v) in variables.iter().enumerate() {
            let valid = v
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && v.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !valid || KEYWORDS.contains(&v) {
                return Err(nowhere(format!("invalid input variable name {v:?}")));
            }
            if variables[..i].contains(&v) {
                return Err(nowhere(format!("duplicate input variable name {v:?}")));
            }
            vars.push(VarInfo {
                name: v.to_string(),
                input: true,
                integer: false,
            });
        }
        let value = match variables.iter().position(|&v| v == "value") {
            Some(i) => i as u16,
            None => {
                vars.push(VarInfo {
                    name: "value".into(),
                    input: false,
                    integer: false,
                });
                (vars.len() - 1) as u16
            }
        };
        Ok(Compiler {
            n_inputs: variables.len(),
            uses: vec![false; variables.len()],
            vars,
            value,
            consts: Vec::new(),
            const_map: HashMap::new(),
            code: Vec::new(),
            sp: 0,
            max_temps: 0,
            random: false,
            barrier: 0,
            loops: Vec::new(),
        })
    }

    pub(crate) fn finish(mut self, program: &[Stmt]) -> Result<Compiled, FunctionError> {
        for s in program {
            self.stmt(s)?;
        }
        self.code.push(Ir::Halt);
        let nv = self.vars.len();
        let nc = self.consts.len();
        let n_regs = nv + nc + self.max_temps as usize;
        if n_regs > MAX_REGISTERS {
            return Err(FunctionError {
                message: format!(
                    "program too large: it needs {n_regs} registers (variables, constants and \
                     temporaries), at most {MAX_REGISTERS} are supported"
                ),
                line: 1,
                col: 1,
            });
        }
        let map = |r: VReg| -> u16 {
            match r {
                VReg::Var(i) => i,
                VReg::Const(i) => (nv + i as usize) as u16,
                VReg::Temp(i) => (nv + nc + i as usize) as u16,
            }
        };
        let code = self
            .code
            .iter()
            .map(|ins| match *ins {
                Ir::Un { op, d, a } => {
                    let (d, a) = (map(d), map(a));
                    match op {
                        Un::Mov => Op::Mov { d, a },
                        Un::Neg => Op::Neg { d, a },
                        Un::Not => Op::Not { d, a },
                        Un::Trunc => Op::Trunc { d, a },
                    }
                }
                Ir::Bin { op, d, a, b } => {
                    let (d, a, b) = (map(d), map(a), map(b));
                    match op {
                        BinOp::Add => Op::Add { d, a, b },
                        BinOp::Sub => Op::Sub { d, a, b },
                        BinOp::Mul => Op::Mul { d, a, b },
                        BinOp::Div => Op::Div { d, a, b },
                        BinOp::Mod => Op::Mod { d, a, b },
                        BinOp::Pow => Op::Pow { d, a, b },
                        BinOp::Lt => Op::Lt { d, a, b },
                        BinOp::Le => Op::Le { d, a, b },
                        BinOp::Gt => Op::Gt { d, a, b },
                        BinOp::Ge => Op::Ge { d, a, b },
                        BinOp::Eq => Op::Eq { d, a, b },
                        BinOp::Ne => Op::Ne { d, a, b },
                        BinOp::And => Op::And { d, a, b },
                        BinOp::Or => Op::Or { d, a, b },
                    }
                }
                Ir::F1 { f, d, a } => Op::F1 {
                    f,
                    d: map(d),
                    a: map(a),
                },
                Ir::F2 { f, d, a, b } => Op::F2 {
                    f,
                    d: map(d),
                    a: map(a),
                    b: map(b),
                },
                Ir::FN { f, d, a, n } => Op::FN {
                    f,
                    d: map(d),
                    a: map(a),
                    n,
                },
                Ir::Rand { kind, d, a, b } => Op::Rand {
                    kind,
                    d: map(d),
                    a: map(a),
                    b: map(b),
                },
                Ir::Srand { d, a } => Op::Srand {
                    d: map(d),
                    a: map(a),
                },
                Ir::Jmp { t } => Op::Jmp { t },
                Ir::Jz { c, t } => Op::Jz { c: map(c), t },
                Ir::Loop { t } => Op::Loop { t },
                Ir::Halt => Op::Halt,
            })
            .collect();
        let mut template = vec![0.0; vm::class_of(n_regs)];
        template[..self.n_inputs].fill(f64::NAN);
        template[nv..nv + nc].copy_from_slice(&self.consts);
        Ok(Compiled {
            program: Program {
                code,
                n_inputs: self.n_inputs,
                result: self.value,
                seed: 0,
                template,
            },
            uses: self.uses,
            random: self.random,
        })
    }

    // ----- registers -------------------------------------------------------

    fn find_var(&self, name: &str) -> Option<u16> {
        self.vars
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u16)
    }

    fn define_var(&mut self, name: &str, pos: Pos) -> Result<u16, FunctionError> {
        if let Some(i) = self.find_var(name) {
            return Ok(i);
        }
        if self.vars.len() >= MAX_REGISTERS {
            return Err(err(pos, "too many variables"));
        }
        self.vars.push(VarInfo {
            name: name.to_string(),
            input: false,
            integer: false,
        });
        Ok((self.vars.len() - 1) as u16)
    }

    fn read_var(&mut self, name: &str, pos: Pos) -> Result<u16, FunctionError> {
        if let Some(i) = self.find_var(name) {
            if (i as usize) < self.n_inputs {
                self.uses[i as usize] = true;
            }
            return Ok(i);
        }
        if builtins::lookup(name).is_some() {
            return Err(err(
                pos,
                format!("'{name}' is a function; call it as {name}(...)"),
            ));
        }
        let known: Vec<&str> = self.vars.iter().map(|v| v.name.as_str()).collect();
        let message = match suggest(name, known.iter().copied()) {
            Some(s) => format!("unknown variable '{name}' (did you mean '{s}'?)"),
            None => format!(
                "unknown variable '{name}' (known variables: {}); a local variable must be \
                 assigned before it is used",
                known.join(", ")
            ),
        };
        Err(err(pos, message))
    }

    fn intern(&mut self, c: f64) -> Result<VReg, FunctionError> {
        let key = c.to_bits();
        if let Some(&i) = self.const_map.get(&key) {
            return Ok(VReg::Const(i));
        }
        if self.consts.len() >= MAX_REGISTERS {
            return Err(err(Pos { line: 1, col: 1 }, "too many distinct constants"));
        }
        let i = self.consts.len() as u16;
        self.consts.push(c);
        self.const_map.insert(key, i);
        Ok(VReg::Const(i))
    }

    fn reg(&mut self, v: Val) -> Result<VReg, FunctionError> {
        match v {
            Val::K(c) => self.intern(c),
            Val::R(r) => Ok(r),
        }
    }

    fn temp(&mut self) -> Result<VReg, FunctionError> {
        if self.sp as usize >= MAX_REGISTERS {
            return Err(err(Pos { line: 1, col: 1 }, "expression too large"));
        }
        let t = VReg::Temp(self.sp);
        self.sp += 1;
        self.max_temps = self.max_temps.max(self.sp);
        Ok(t)
    }

    fn emit(&mut self, ins: Ir) -> usize {
        self.code.push(ins);
        self.code.len() - 1
    }

    /// Marks the current position as a jump target and returns it.
    fn label(&mut self) -> u32 {
        self.barrier = self.code.len();
        self.code.len() as u32
    }

    fn patch(&mut self, at: usize, target: u32) {
        match &mut self.code[at] {
            Ir::Jmp { t } | Ir::Jz { t, .. } | Ir::Loop { t } => *t = target,
            _ => {}
        }
    }

    /// Stores `v` into variable `t` (truncating for `int` variables).
    fn store(&mut self, t: u16, v: Val) -> Result<(), FunctionError> {
        let target = VReg::Var(t);
        match v {
            Val::R(r) if r == target => {}
            Val::R(r @ VReg::Temp(_))
                if self.code.len() > self.barrier
                    && self.code.last().and_then(Ir::dst) == Some(r) =>
            {
                if let Some(last) = self.code.last_mut() {
                    last.set_dst(target);
                }
            }
            _ => {
                let a = self.reg(v)?;
                self.emit(Ir::Un {
                    op: Un::Mov,
                    d: target,
                    a,
                });
            }
        }
        if self.vars[t as usize].integer {
            self.emit(Ir::Un {
                op: Un::Trunc,
                d: target,
                a: target,
            });
        }
        Ok(())
    }

    // ----- expressions -----------------------------------------------------

    fn expr(&mut self, e: &Expr) -> Result<Val, FunctionError> {
        match e {
            Expr::Num(v) => Ok(Val::K(*v)),
            Expr::Str(_, pos) => Err(err(
                *pos,
                "string literals are only allowed as arguments of strtod() and word_count()",
            )),
            Expr::Var(name, pos) => Ok(Val::R(VReg::Var(self.read_var(name, *pos)?))),
            Expr::Unary(op, inner) => {
                let mark = self.sp;
                let v = self.expr(inner)?;
                let un = match op {
                    UnOp::Plus => return Ok(v),
                    UnOp::Neg => Un::Neg,
                    UnOp::Not => Un::Not,
                };
                match v {
                    Val::K(c) => Ok(Val::K(if un == Un::Neg {
                        -c
                    } else {
                        vm::b2f(!vm::truth(c))
                    })),
                    Val::R(a) => {
                        self.sp = mark;
                        let d = self.temp()?;
                        self.emit(Ir::Un { op: un, d, a });
                        Ok(Val::R(d))
                    }
                }
            }
            Expr::Chain(first, rest) => {
                let mark = self.sp;
                let mut acc = self.expr(first)?;
                for (op, e) in rest {
                    let v = self.expr(e)?;
                    acc = self.binary(*op, acc, v, mark)?;
                }
                Ok(acc)
            }
            Expr::Pow(base, exp) => {
                let mark = self.sp;
                let a = self.expr(base)?;
                let b = self.expr(exp)?;
                self.binary(BinOp::Pow, a, b, mark)
            }
            Expr::IntPart(inner) => {
                let mark = self.sp;
                let v = self.expr(inner)?;
                self.unary_fn(f64::trunc, v, mark)
            }
            Expr::Call(name, pos, args) => self.call(name, *pos, args),
            Expr::Assign {
                name,
                pos,
                op,
                value,
            } => match op {
                None => {
                    let v = self.expr(value)?;
                    let t = self.define_var(name, *pos)?;
                    self.store(t, v)?;
                    Ok(Val::R(VReg::Var(t)))
                }
                Some(op) => {
                    let t = self.read_var(name, *pos)?;
                    let v = self.expr(value)?;
                    let b = self.reg(v)?;
                    let target = VReg::Var(t);
                    self.emit(Ir::Bin {
                        op: *op,
                        d: target,
                        a: target,
                        b,
                    });
                    self.store(t, Val::R(target))?;
                    Ok(Val::R(target))
                }
            },
            Expr::IncDec {
                name,
                pos,
                delta,
                prefix,
            } => {
                let t = self.read_var(name, *pos)?;
                let target = VReg::Var(t);
                let one = self.intern(*delta)?;
                let result = if *prefix {
                    Val::R(target)
                } else {
                    let d = self.temp()?;
                    self.emit(Ir::Un {
                        op: Un::Mov,
                        d,
                        a: target,
                    });
                    Val::R(d)
                };
                self.emit(Ir::Bin {
                    op: BinOp::Add,
                    d: target,
                    a: target,
                    b: one,
                });
                self.store(t, Val::R(target))?;
                Ok(result)
            }
        }
    }

    fn binary(&mut self, op: BinOp, a: Val, b: Val, mark: u16) -> Result<Val, FunctionError> {
        if let (Val::K(x), Val::K(y)) = (a, b) {
            return Ok(Val::K(fold_bin(op, x, y)));
        }
        let a = self.reg(a)?;
        let b = self.reg(b)?;
        self.sp = mark;
        let d = self.temp()?;
        self.emit(Ir::Bin { op, d, a, b });
        Ok(Val::R(d))
    }

    fn unary_fn(&mut self, f: fn(f64) -> f64, v: Val, mark: u16) -> Result<Val, FunctionError> {
        match v {
            Val::K(c) => Ok(Val::K(f(c))),
            Val::R(a) => {
                self.sp = mark;
                let d = self.temp()?;
                self.emit(Ir::F1 { f, d, a });
                Ok(Val::R(d))
            }
        }
    }

    fn string_arg(name: &str, pos: Pos, e: &Expr) -> Result<String, FunctionError> {
        match e {
            Expr::Str(s, _) => Ok(s.clone()),
            _ => Err(err(
                pos,
                format!("{name}() expects string literal arguments, e.g. {name}(\"1.5\")"),
            )),
        }
    }

    fn call(&mut self, name: &str, pos: Pos, args: &[Expr]) -> Result<Val, FunctionError> {
        let Some(builtin) = builtins::lookup(name) else {
            if self.find_var(name).is_some() {
                return Err(err(pos, format!("'{name}' is a variable, not a function")));
            }
            let names = builtins::BUILTINS.iter().map(|b| b.name);
            return Err(err(
                pos,
                match suggest(name, names) {
                    Some(s) => format!("unknown function '{name}' (did you mean '{s}'?)"),
                    None => format!("unknown function '{name}'"),
                },
            ));
        };
        if args.len() != builtin.arity {
            return Err(err(
                pos,
                format!(
                    "function '{name}' takes {} argument{}, got {}",
                    builtin.arity,
                    if builtin.arity == 1 { "" } else { "s" },
                    args.len()
                ),
            ));
        }
        let mark = self.sp;
        match builtin.imp {
            Imp::StrToD => Ok(Val::K(builtins::strtod(&Self::string_arg(
                name, pos, &args[0],
            )?))),
            Imp::WordCount => {
                let s = Self::string_arg(name, pos, &args[0])?;
                let d = Self::string_arg(name, pos, &args[1])?;
                Ok(Val::K(builtins::word_count(&s, &d)))
            }
            Imp::F1(f) => {
                let v = self.expr(&args[0])?;
                self.unary_fn(f, v, mark)
            }
            Imp::F2(f) => {
                let x = self.expr(&args[0])?;
                let y = self.expr(&args[1])?;
                if let (Val::K(x), Val::K(y)) = (x, y) {
                    return Ok(Val::K(f(x, y)));
                }
                let a = self.reg(x)?;
                let b = self.reg(y)?;
                self.sp = mark;
                let d = self.temp()?;
                self.emit(Ir::F2 { f, d, a, b });
                Ok(Val::R(d))
            }
            Imp::FN(f) => {
                let mut vals = Vec::with_capacity(args.len());
                for a in args {
                    vals.push(self.expr(a)?);
                }
                if vals.iter().all(|v| matches!(v, Val::K(_))) {
                    let ks: Vec<f64> = vals
                        .iter()
                        .map(|v| if let Val::K(c) = v { *c } else { 0.0 })
                        .collect();
                    return Ok(Val::K(f(&ks)));
                }
                // Arguments must sit in consecutive registers.
                let base = self.sp;
                for v in &vals {
                    let src = self.reg(*v)?;
                    let d = self.temp()?;
                    self.emit(Ir::Un {
                        op: Un::Mov,
                        d,
                        a: src,
                    });
                }
                self.sp = mark;
                let d = self.temp()?;
                self.emit(Ir::FN {
                    f,
                    d,
                    a: VReg::Temp(base),
                    n: vals.len() as u16,
                });
                Ok(Val::R(d))
            }
            Imp::Rand(kind) => {
                self.random = true;
                let x = self.expr(&args[0])?;
                let y = self.expr(&args[1])?;
                let a = self.reg(x)?;
                let b = self.reg(y)?;
                self.sp = mark;
                let d = self.temp()?;
                self.emit(Ir::Rand { kind, d, a, b });
                Ok(Val::R(d))
            }
            Imp::Srand => {
                self.random = true;
                let x = self.expr(&args[0])?;
                let a = self.reg(x)?;
                self.sp = mark;
                let d = self.temp()?;
                self.emit(Ir::Srand { d, a });
                Ok(Val::R(d))
            }
        }
    }

    // ----- statements ------------------------------------------------------

    fn body(&mut self, stmts: &[Stmt]) -> Result<(), FunctionError> {
        for s in stmts {
            self.stmt(s)?;
        }
        Ok(())
    }

    /// Emits the conditional exit of `cond`; returns the jump to patch, if any.
    fn branch_if_false(&mut self, cond: Option<&Expr>) -> Result<Option<usize>, FunctionError> {
        let mark = self.sp;
        let Some(cond) = cond else {
            return Ok(None);
        };
        let c = self.expr(cond)?;
        self.sp = mark;
        Ok(match c {
            Val::K(v) if vm::truth(v) => None,
            Val::K(_) => Some(self.emit(Ir::Jmp { t: PLACEHOLDER })),
            Val::R(r) => Some(self.emit(Ir::Jz {
                c: r,
                t: PLACEHOLDER,
            })),
        })
    }

    fn stmt(&mut self, s: &Stmt) -> Result<(), FunctionError> {
        let mark = self.sp;
        match s {
            Stmt::Expr(e) => {
                self.expr(e)?;
            }
            Stmt::Block(b) => self.body(b)?,
            Stmt::Decl { integer, vars } => {
                for (name, pos, init) in vars {
                    if let Some(i) = self.find_var(name)
                        && self.vars[i as usize].input
                    {
                        return Err(err(
                            *pos,
                            format!("'{name}' is an input variable and cannot be declared"),
                        ));
                    }
                    let v = match init {
                        Some(e) => self.expr(e)?,
                        None => Val::K(0.0),
                    };
                    let t = self.define_var(name, *pos)?;
                    self.vars[t as usize].integer = *integer;
                    self.store(t, v)?;
                    self.sp = mark;
                }
            }
            Stmt::If(arms, otherwise) => {
                let mut to_end = Vec::new();
                for (i, (cond, body)) in arms.iter().enumerate() {
                    let skip = self.branch_if_false(Some(cond))?;
                    self.body(body)?;
                    if i + 1 < arms.len() || otherwise.is_some() {
                        to_end.push(self.emit(Ir::Jmp { t: PLACEHOLDER }));
                    }
                    let next = self.label();
                    if let Some(j) = skip {
                        self.patch(j, next);
                    }
                }
                if let Some(b) = otherwise {
                    self.body(b)?;
                }
                let end = self.label();
                for j in to_end {
                    self.patch(j, end);
                }
            }
            Stmt::While(cond, body) => self.lower_loop(None, Some(cond), None, body)?,
            Stmt::For {
                init,
                cond,
                step,
                body,
            } => self.lower_loop(init.as_deref(), cond.as_ref(), step.as_ref(), body)?,
            Stmt::Break(pos) | Stmt::Continue(pos) => {
                let is_break = matches!(s, Stmt::Break(_));
                let j = self.emit(Ir::Jmp { t: PLACEHOLDER });
                let Some(ctx) = self.loops.last_mut() else {
                    let kw = if is_break { "break" } else { "continue" };
                    return Err(err(*pos, format!("'{kw}' outside a loop")));
                };
                if is_break {
                    ctx.breaks.push(j);
                } else {
                    ctx.continues.push(j);
                }
            }
        }
        self.sp = mark;
        Ok(())
    }

    fn lower_loop(
        &mut self,
        init: Option<&Stmt>,
        cond: Option<&Expr>,
        step: Option<&Expr>,
        body: &[Stmt],
    ) -> Result<(), FunctionError> {
        if let Some(init) = init {
            self.stmt(init)?;
        }
        let top = self.label();
        let exit = self.branch_if_false(cond)?;
        self.loops.push(LoopCtx::default());
        self.body(body)?;
        let ctx = self.loops.pop().unwrap_or_default();
        let cont = self.label();
        for j in ctx.continues {
            self.patch(j, cont);
        }
        if let Some(step) = step {
            let mark = self.sp;
            self.expr(step)?;
            self.sp = mark;
        }
        self.emit(Ir::Loop { t: top });
        let end = self.label();
        if let Some(j) = exit {
            self.patch(j, end);
        }
        for j in ctx.breaks {
            self.patch(j, end);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levenshtein_basics() {
        assert_eq!(levenshtein("", ""), 0);
        assert_eq!(levenshtein("abc", ""), 3);
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(levenshtein("valeu", "value"), 2);
        assert_eq!(levenshtein("sinn", "sin"), 1);
    }

    #[test]
    fn suggestions() {
        let names = ["x", "y", "z", "t", "value", "horizon"];
        assert_eq!(suggest("valeu", names), Some("value"));
        assert_eq!(suggest("Value", names), Some("value"));
        assert_eq!(suggest("horizn", names), Some("horizon"));
        assert_eq!(suggest("q", names), None);
        assert_eq!(suggest("completely_different", names), None);
    }
}
