//! The register virtual machine that runs compiled programs.
//!
//! A program is a flat `Vec<Op>` over a register file laid out as
//! `[input variables | value + locals | constants | temporaries]`. The file is
//! a stack array whose size is one of a few power-of-two classes picked at
//! compile time, so [`Program::run`] never allocates. Register indices are
//! masked with `N - 1`, which removes bounds checks without `unsafe` (all
//! indices are `< N` by construction).

use super::builtins::{self, RandKind};

/// Total iterations (backward jumps of all loops) allowed in one evaluation;
/// beyond this the evaluation returns NaN.
pub const MAX_LOOP_ITERATIONS: u64 = 10_000_000;

/// Register-file size classes.
pub(crate) const CLASSES: [usize; 7] = [8, 16, 32, 64, 256, 1024, 4096];

/// Largest register file a program may use.
pub(crate) const MAX_REGISTERS: usize = 4096;

/// One VM instruction. Registers are `u16` indices.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Op {
    Mov {
        d: u16,
        a: u16,
    },
    Neg {
        d: u16,
        a: u16,
    },
    Not {
        d: u16,
        a: u16,
    },
    Trunc {
        d: u16,
        a: u16,
    },
    Add {
        d: u16,
        a: u16,
        b: u16,
    },
    Sub {
        d: u16,
        a: u16,
        b: u16,
    },
    Mul {
        d: u16,
        a: u16,
        b: u16,
    },
    Div {
        d: u16,
        a: u16,
        b: u16,
    },
    Mod {
        d: u16,
        a: u16,
        b: u16,
    },
    Pow {
        d: u16,
        a: u16,
        b: u16,
    },
    Lt {
        d: u16,
        a: u16,
        b: u16,
    },
    Le {
        d: u16,
        a: u16,
        b: u16,
    },
    Gt {
        d: u16,
        a: u16,
        b: u16,
    },
    Ge {
        d: u16,
        a: u16,
        b: u16,
    },
    Eq {
        d: u16,
        a: u16,
        b: u16,
    },
    Ne {
        d: u16,
        a: u16,
        b: u16,
    },
    And {
        d: u16,
        a: u16,
        b: u16,
    },
    Or {
        d: u16,
        a: u16,
        b: u16,
    },
    F1 {
        f: fn(f64) -> f64,
        d: u16,
        a: u16,
    },
    F2 {
        f: fn(f64, f64) -> f64,
        d: u16,
        a: u16,
        b: u16,
    },
    /// Arguments in registers `a .. a + n`.
    FN {
        f: fn(&[f64]) -> f64,
        d: u16,
        a: u16,
        n: u16,
    },
    Rand {
        kind: RandKind,
        d: u16,
        a: u16,
        b: u16,
    },
    Srand {
        d: u16,
        a: u16,
    },
    Jmp {
        t: u32,
    },
    /// Jump if register `c` is zero (C truthiness: NaN is true).
    Jz {
        c: u16,
        t: u32,
    },
    /// Backward jump of a loop; counts iterations.
    Loop {
        t: u32,
    },
    Halt,
}

/// RTC `%`: `(int)a % (int)b` (Trilinos `RTC_OperatorRTC.cpp`): operands are
/// truncated toward zero, the remainder has the sign of the dividend.
/// A zero divisor gives NaN (C would trap).
#[inline]
pub(crate) fn rtc_mod(a: f64, b: f64) -> f64 {
    let b = b.trunc();
    if b == 0.0 { f64::NAN } else { a.trunc() % b }
}

#[inline]
pub(crate) fn truth(x: f64) -> bool {
    x != 0.0
}

#[inline]
pub(crate) fn b2f(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// A compiled program.
#[derive(Debug, Clone)]
pub(crate) struct Program {
    pub code: Vec<Op>,
    pub n_inputs: usize,
    pub result: u16,
    pub seed: u64,
    /// Initial register file, padded to the size class: NaN for the inputs
    /// (missing arguments), 0 for `value`, locals and temporaries, then the
    /// constants. Copying it is a fixed-size move (no `memcpy` call).
    pub template: Vec<f64>,
}

/// Size class (register-file length) for a program with `n_regs` registers.
pub(crate) fn class_of(n_regs: usize) -> usize {
    CLASSES
        .iter()
        .copied()
        .find(|&c| n_regs <= c)
        .unwrap_or(MAX_REGISTERS)
}

/// Copies the arguments into the input registers; small counts are unrolled
/// so no `memcpy` call is made.
#[inline(always)]
fn load_args<const N: usize>(r: &mut [f64; N], args: &[f64], n: usize) {
    match (n, args) {
        (0, _) => {}
        (1, [a, ..]) => r[0] = *a,
        (2, [a, b, ..]) => {
            r[0] = *a;
            r[1] = *b;
        }
        (3, [a, b, c, ..]) => {
            r[0] = *a;
            r[1] = *b;
            r[2] = *c;
        }
        (4, [a, b, c, d, ..]) => {
            r[0] = *a;
            r[1] = *b;
            r[2] = *c;
            r[3] = *d;
        }
        _ => {
            let k = n.min(args.len()).min(N);
            r[..k].copy_from_slice(&args[..k]);
        }
    }
}

impl Program {
    pub(crate) fn run(&self, args: &[f64]) -> f64 {
        match self.template.len() {
            8 => self.run_n::<8>(args),
            16 => self.run_n::<16>(args),
            32 => self.run_n::<32>(args),
            64 => self.run_n::<64>(args),
            256 => self.run_n::<256>(args),
            1024 => self.run_n::<1024>(args),
            _ => self.run_n::<4096>(args),
        }
    }

    #[inline(never)]
    fn run_n<const N: usize>(&self, args: &[f64]) -> f64 {
        let mut r = [0.0f64; N];
        if let Some(t) = self.template.get(..N) {
            r.copy_from_slice(t);
        }
        let m = N - 1;
        let n_in = self.n_inputs.min(args.len());
        load_args(&mut r, args, self.n_inputs);
        let inputs = &args[..n_in];
        let mut seed = self.seed;
        let mut draws = 0u64;
        let mut iterations = 0u64;
        let mut pc = 0usize;
        macro_rules! bin {
            ($d:expr, $a:expr, $b:expr, |$x:ident, $y:ident| $e:expr) => {{
                let $x = r[$a as usize & m];
                let $y = r[$b as usize & m];
                r[$d as usize & m] = $e;
            }};
        }
        loop {
            let Some(&op) = self.code.get(pc) else {
                return r[self.result as usize & m];
            };
            pc += 1;
            match op {
                Op::Mov { d, a } => r[d as usize & m] = r[a as usize & m],
                Op::Neg { d, a } => r[d as usize & m] = -r[a as usize & m],
                Op::Not { d, a } => r[d as usize & m] = b2f(!truth(r[a as usize & m])),
                Op::Trunc { d, a } => r[d as usize & m] = r[a as usize & m].trunc(),
                Op::Add { d, a, b } => bin!(d, a, b, |x, y| x + y),
                Op::Sub { d, a, b } => bin!(d, a, b, |x, y| x - y),
                Op::Mul { d, a, b } => bin!(d, a, b, |x, y| x * y),
                Op::Div { d, a, b } => bin!(d, a, b, |x, y| x / y),
                Op::Mod { d, a, b } => bin!(d, a, b, |x, y| rtc_mod(x, y)),
                Op::Pow { d, a, b } => bin!(d, a, b, |x, y| x.powf(y)),
                Op::Lt { d, a, b } => bin!(d, a, b, |x, y| b2f(x < y)),
                Op::Le { d, a, b } => bin!(d, a, b, |x, y| b2f(x <= y)),
                Op::Gt { d, a, b } => bin!(d, a, b, |x, y| b2f(x > y)),
                Op::Ge { d, a, b } => bin!(d, a, b, |x, y| b2f(x >= y)),
                Op::Eq { d, a, b } => bin!(d, a, b, |x, y| b2f(x == y)),
                Op::Ne { d, a, b } => bin!(d, a, b, |x, y| b2f(x != y)),
                Op::And { d, a, b } => bin!(d, a, b, |x, y| b2f(truth(x) && truth(y))),
                Op::Or { d, a, b } => bin!(d, a, b, |x, y| b2f(truth(x) || truth(y))),
                Op::F1 { f, d, a } => r[d as usize & m] = f(r[a as usize & m]),
                Op::F2 { f, d, a, b } => bin!(d, a, b, |x, y| f(x, y)),
                Op::FN { f, d, a, n } => {
                    let a = a as usize;
                    let end = (a + n as usize).min(N);
                    let v = f(&r[a.min(end)..end]);
                    r[d as usize & m] = v;
                }
                Op::Rand { kind, d, a, b } => {
                    let (x, y) = (r[a as usize & m], r[b as usize & m]);
                    let v = builtins::sample(kind, x, y, || {
                        let u = builtins::draw_uniform(seed, inputs, draws);
                        draws = draws.wrapping_add(1);
                        u
                    });
                    r[d as usize & m] = v;
                }
                Op::Srand { d, a } => {
                    seed = builtins::seed_from(r[a as usize & m]);
                    draws = 0;
                    r[d as usize & m] = 0.0;
                }
                Op::Jmp { t } => pc = t as usize,
                Op::Jz { c, t } => {
                    if !truth(r[c as usize & m]) {
                        pc = t as usize;
                    }
                }
                Op::Loop { t } => {
                    iterations += 1;
                    if iterations > MAX_LOOP_ITERATIONS {
                        return f64::NAN;
                    }
                    pc = t as usize;
                }
                Op::Halt => return r[self.result as usize & m],
            }
        }
    }
}
