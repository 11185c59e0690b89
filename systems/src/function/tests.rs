//! Tests of the public [`Function`] API.
// Deck literals such as 3.14159265359 are deliberate, not approximations of PI.
#![allow(clippy::approx_constant)]

use std::f64::consts::PI;

use super::{Function, FunctionError, MAX_LOOP_ITERATIONS};

const XYZT: &[&str] = &["x", "y", "z", "t"];

fn f(src: &str) -> Function {
    Function::compile(src, XYZT).unwrap_or_else(|e| panic!("{src:?}: {e}"))
}

/// Evaluates a program that does not read x, y, z, t.
fn k(src: &str) -> f64 {
    f(src).eval(&[0.0; 4])
}

fn compile_err(src: &str) -> FunctionError {
    match Function::compile(src, XYZT) {
        Ok(_) => panic!("{src:?} compiled"),
        Err(e) => e,
    }
}

#[test]
fn api_traits() {
    fn check<T: Clone + Send + Sync + std::fmt::Debug + 'static>() {}
    check::<Function>();
    fn error<T: std::error::Error + Send + Sync + Clone + PartialEq + 'static>() {}
    error::<FunctionError>();
    let g = f("x + 1").clone();
    assert_eq!(g.eval(&[1.0, 0.0, 0.0, 0.0]), 2.0);
    assert_eq!(g.source(), "x + 1");
    assert_eq!(g.variables(), &["x", "y", "z", "t"]);
}

#[test]
fn precedence_and_associativity() {
    let cases: &[(&str, f64)] = &[
        ("1+2*3", 7.0),
        ("(1+2)*3", 9.0),
        ("10-3-2", 5.0),
        ("100/10/5", 2.0),
        ("2*3/4", 1.5),
        ("2^3^2", 512.0),
        ("(2^3)^2", 64.0),
        ("2*3^2", 18.0),
        ("2^3*2", 16.0),
        // RTC: unary minus binds tighter than '^'.
        ("-2^2", 4.0),
        ("-(2^2)", -4.0),
        ("0-2^2", -4.0),
        ("2^-1", 0.5),
        ("2^-1^2", 2.0),
        ("2 * -3", -6.0),
        ("- -3", 3.0),
        ("+3", 3.0),
        ("-+-3", 3.0),
        ("1 + 2 < 4", 1.0),
        ("1 < 2 == 1", 1.0),
        ("2 > 1 > 0", 1.0),
        ("3 > 2 > 1", 0.0),
        ("!0 + 1", 2.0),
        ("!1 == 0", 1.0),
        ("!!5", 1.0),
        ("1 || 0 && 0", 1.0),
        ("(1 || 0) && 0", 0.0),
        ("0 && 1 || 1", 1.0),
        ("1 == 1 && 2 != 3", 1.0),
        ("1 <= 1", 1.0),
        ("1 >= 1.5", 0.0),
        ("2 != 2", 0.0),
        ("7 % 3", 1.0),
        ("-7 % 3", -1.0),
        ("7 % -3", 1.0),
        ("7.9 % 3.9", 1.0),
        ("2 + 7 % 4 * 2", 8.0),
        ("1.e-5 * 1e5", 1.0),
        (".5 + 1.", 1.5),
        ("[2.7] + [-2.7]", 0.0),
        ("[7.9]", 7.0),
    ];
    for &(src, want) in cases {
        let got = k(src);
        assert_eq!(got, want, "{src}");
    }
    assert!(k("5 % 0").is_nan());
    assert!(k("0/0").is_nan());
    assert_eq!(k("1/0"), f64::INFINITY);
    // NaN is true in C.
    assert_eq!(k("if (0/0) { value = 1; } else { value = 2; }"), 1.0);
    assert_eq!(k("!(0/0)"), 0.0);
    assert_eq!(k("(0/0) == (0/0)"), 0.0);
}

#[test]
fn precedence_with_variables_matches_folding() {
    // The same expressions through the VM (not constant folded).
    let srcs = [
        "x+y*z",
        "x^y^z",
        "-x^y",
        "x % y",
        "x - y - z",
        "x / y / z",
        "x < y == z",
        "!x + y",
        "x || y && z",
        "x^-y",
    ];
    let (x, y, z) = (2.0, 3.0, 2.0);
    for src in srcs {
        let folded = src.replace('x', "2").replace('y', "3").replace('z', "2");
        assert_eq!(f(src).eval(&[x, y, z, 0.0]), k(&folded), "{src}");
        assert!(f(src).constant_value().is_none());
    }
}

#[test]
fn value_prepend_and_semicolons() {
    assert_eq!(f("0.01*x").eval(&[2.0, 0.0, 0.0, 0.0]), 0.02);
    assert_eq!(f("0.01*x;").eval(&[2.0, 0.0, 0.0, 0.0]), 0.02);
    assert_eq!(f("value = 2*x").eval(&[2.0, 0.0, 0.0, 0.0]), 4.0);
    assert_eq!(f("value = 2*x;").eval(&[2.0, 0.0, 0.0, 0.0]), 4.0);
    assert_eq!(f("  value=2*x ; ; ").eval(&[2.0, 0.0, 0.0, 0.0]), 4.0);
    assert_eq!(f("a = 3; value = a").eval(&[0.0; 4]), 3.0);
    assert_eq!(
        f("if (x > 0) { value = 1 } else { value = 2 }").eval(&[1.0, 0.0, 0.0, 0.0]),
        1.0
    );
    // Contains "value", so nothing is prepended and value stays 0.
    assert_eq!(f("myvalue = 3").eval(&[0.0; 4]), 0.0);
    // `value` can be an input too (Peridigm passes it to RTC for BCs).
    let g = Function::compile("value = value + x", &["x", "value"]).unwrap();
    assert_eq!(g.eval(&[1.0, 10.0]), 11.0);
    assert!(g.uses("value"));
    // Missing semicolon only tolerated at the end.
    let e = compile_err("value = 1 x = 2");
    assert_eq!((e.line, e.col), (1, 11), "{e}");
}

#[test]
fn locals_and_assignment_forms() {
    assert_eq!(k("a = 2; b = a*3; value = b + 1;"), 7.0);
    assert_eq!(k("a = b = 3; value = a + b;"), 6.0);
    assert_eq!(k("a = 2; a += 3; a -= 1; a *= 6; a /= 4; value = a;"), 6.0);
    assert_eq!(k("i = 0; i++; ++i; value = i;"), 2.0);
    assert_eq!(k("i = 5; value = i++;"), 5.0);
    assert_eq!(k("i = 5; value = ++i;"), 6.0);
    assert_eq!(k("i = 5; i--; --i; value = i;"), 3.0);
    assert_eq!(k("i = 5; j = i-- + 10; value = j + i;"), 19.0);
    assert_eq!(k("value = (a = 4) * 2;"), 8.0);
    assert_eq!(k("double a = 1.5, b; b = a * 2; value = a + b;"), 4.5);
    assert_eq!(k("int n = 7.9; value = n;"), 7.0);
    assert_eq!(k("int n = 0; n = 2.5 * 3; value = n;"), 7.0);
    assert_eq!(k("int n = 1; n += 0.75; n += 0.75; value = n;"), 1.0);
    assert_eq!(k("int n = -2.5; value = n;"), -2.0);
    assert_eq!(k("float q = 0.25; value = q;"), 0.25);
    // Inputs can be reassigned.
    assert_eq!(
        f("x = x * 2; value = x + 1").eval(&[3.0, 0.0, 0.0, 0.0]),
        7.0
    );
    // A local assigned only in one branch is 0 on the other path.
    let g = f("if (x > 0) { a = 5; } value = a;");
    assert_eq!(g.eval(&[1.0, 0.0, 0.0, 0.0]), 5.0);
    assert_eq!(g.eval(&[-1.0, 0.0, 0.0, 0.0]), 0.0);
    // Locals are reset between evaluations.
    let g = f("if (x > 0) { acc = 1; } acc = acc + 1; value = acc;");
    assert_eq!(g.eval(&[1.0, 0.0, 0.0, 0.0]), 2.0);
    assert_eq!(g.eval(&[-1.0, 0.0, 0.0, 0.0]), 1.0);
    assert_eq!(g.eval(&[-1.0, 0.0, 0.0, 0.0]), 1.0);
}

#[test]
fn if_else_if_else() {
    let g = f(
        "if (x < 0) { value = -1; } else if (x < 1) { value = 10*x; } \
         else if (x == 1) { value = 99; } else { value = x*x; }",
    );
    let at = |x: f64| g.eval(&[x, 0.0, 0.0, 0.0]);
    assert_eq!(at(-3.0), -1.0);
    assert_eq!(at(0.5), 5.0);
    assert_eq!(at(1.0), 99.0);
    assert_eq!(at(3.0), 9.0);
    // if without else; nested ifs; constant conditions.
    let g = f("value = 1; if (x > 0) { if (y > 0) { value = 2; } else { value = 3; } }");
    assert_eq!(g.eval(&[1.0, 1.0, 0.0, 0.0]), 2.0);
    assert_eq!(g.eval(&[1.0, -1.0, 0.0, 0.0]), 3.0);
    assert_eq!(g.eval(&[-1.0, 1.0, 0.0, 0.0]), 1.0);
    assert_eq!(k("if (1) { value = 3; } else { value = 4; }"), 3.0);
    assert_eq!(
        k("if (0) { value = 3; } else if (0) { value = 5; } else { value = 4; }"),
        4.0
    );
    assert_eq!(
        k("if (0) { value = 3; } else if (2) { value = 5; } else { value = 4; }"),
        5.0
    );
    assert_eq!(k("if (0) { value = 3; }"), 0.0);
    // The brief's example.
    let g = f("if(x < 1.0){value = 1.0e-3*t;} else {value = 0.0;}");
    assert_eq!(g.eval(&[0.5, 0.0, 0.0, 2.0]), 2.0e-3);
    assert_eq!(g.eval(&[1.5, 0.0, 0.0, 2.0]), 0.0);
}

#[test]
fn loops() {
    assert_eq!(
        k("s = 0; for (i = 1; i <= 10; i = i + 1) { s = s + i; } value = s;"),
        55.0
    );
    assert_eq!(
        k("s = 0; for (int i = 1; i <= 10; i++) { s += i; } value = s;"),
        55.0
    );
    assert_eq!(
        k("n = 5; p = 1; while (n > 1) { p = p * n; n = n - 1; } value = p;"),
        120.0
    );
    assert_eq!(
        k("s = 0; for (i = 0; i < 4; i++) { for (j = 0; j < 3; j++) { s = s + 1; } } value = s;"),
        12.0
    );
    assert_eq!(
        k("s = 0; for (i = 0; i < 100; i++) { if (i == 5) { break; } s += i; } value = s;"),
        10.0
    );
    assert_eq!(
        k("s = 0; for (i = 0; i < 6; i++) { if (i % 2 == 0) { continue; } s += i; } value = s;"),
        9.0
    );
    assert_eq!(
        k("i = 0; s = 0; while (1) { i++; if (i > 3) { break; } s += i; } value = s;"),
        6.0
    );
    assert_eq!(
        k("i = 0; for (;;) { i++; if (i >= 7) { break; } } value = i;"),
        7.0
    );
    assert_eq!(k("for (i = 0; i < 0; i++) { value = 5; }"), 0.0);
    assert_eq!(k("while (0) { value = 5; }"), 0.0);
    // Loop depending on an input.
    let g = f("s = 0; for (i = 0; i < x; i++) { s += t; } value = s;");
    assert_eq!(g.eval(&[4.0, 0.0, 0.0, 0.5]), 2.0);
    assert_eq!(g.eval(&[0.0, 0.0, 0.0, 0.5]), 0.0);
}

#[test]
fn runaway_loops_return_nan() {
    assert!(k("while (1) { } value = 1;").is_nan());
    assert!(k("i = 0; for (;;) { i = i + 1; } value = i;").is_nan());
    assert!(k("i = 0; while (1) { i++; if (i > 5) { continue; } } value = i;").is_nan());
    let g = f("while (x > 0) { value = value + 1; }");
    assert!(g.eval(&[1.0, 0.0, 0.0, 0.0]).is_nan());
    assert_eq!(g.eval(&[-1.0, 0.0, 0.0, 0.0]), 0.0);
    // Just under the cap is fine.
    let n = MAX_LOOP_ITERATIONS;
    assert_eq!(
        k(&format!("i = 0; while (i < {n}) {{ i++; }} value = i;")),
        n as f64
    );
}

#[test]
fn constant_value_and_uses() {
    assert_eq!(f("0.0").constant_value(), Some(0.0));
    assert_eq!(f("-244.959").constant_value(), Some(-244.959));
    assert_eq!(f("2*3+sin(0)").constant_value(), Some(6.0));
    assert_eq!(
        f("a = 2; for (i = 0; i < 3; i++) { a *= 2; } value = a;").constant_value(),
        Some(16.0)
    );
    assert_eq!(f("if (1 > 0) { value = 3; }").constant_value(), Some(3.0));
    assert_eq!(f("x").constant_value(), None);
    // Conservative: any read of an input counts, even after it was overwritten.
    assert_eq!(f("x = 1; value = x").constant_value(), None);
    assert_eq!(f("x = 1; value = x").eval(&[5.0, 0.0, 0.0, 0.0]), 1.0);
    assert_eq!(f("rand(0, 1)").constant_value(), None);
    let g = f("0.001*y*t");
    assert!(g.uses("y") && g.uses("t"));
    assert!(!g.uses("x") && !g.uses("z"));
    assert!(!g.uses("nope"));
    let g = f("if (t <= 0.2) { value = 0.0; } else { value = 1000*(t-0.2); }");
    assert!(g.uses("t") && !g.uses("x"));
    // x += 1 reads x.
    assert!(f("x += 1; value = x").uses("x"));
    // Random programs depend on every input.
    let g = f("rand(0, 1)");
    assert!(g.is_random() && g.uses("x") && g.uses("t"));
}

/// Every `Value` / `Horizon` string in the example and regression decks
/// (`grep -rh 'Value\|Horizon' /work/shared/peridigm-*`, XML entities decoded),
/// checked against the same arithmetic written in Rust (same operation order,
/// so the results agree to the last bit).
#[test]
fn deck_expressions() {
    type R = fn(f64, f64, f64, f64) -> f64;
    let cases: &[(&str, R)] = &[
        (
            r" if(t <= 0.2)\{ value = -x*sin(1.5*t)+y*cos(1.5*t)-y; \} else\{ value = -x*sin(1.5*0.2)+y*cos(1.5*0.2)-y; \} ",
            |x, y, _, t| {
                if t <= 0.2 {
                    -x * (1.5 * t).sin() + y * (1.5 * t).cos() - y
                } else {
                    -x * (1.5f64 * 0.2).sin() + y * (1.5f64 * 0.2).cos() - y
                }
            },
        ),
        (
            r" if(t <= 0.2)\{ value = 0.0; \} else\{ value = -1000*(t-0.2); \} ",
            |_, _, _, t| if t <= 0.2 { 0.0 } else { -1000.0 * (t - 0.2) },
        ),
        (
            r" if(t <= 0.2)\{ value = 0.0; \} else\{ value = 1000*(t-0.2); \} ",
            |_, _, _, t| if t <= 0.2 { 0.0 } else { 1000.0 * (t - 0.2) },
        ),
        (
            r" if(t <= 0.2)\{ value = x*cos(1.5*t)+y*sin(1.5*t)-x; \} else\{ value = x*cos(1.5*0.2)+y*sin(1.5*0.2)-x; \} ",
            |x, y, _, t| {
                let a = if t <= 0.2 { 1.5 * t } else { 1.5 * 0.2 };
                x * a.cos() + y * a.sin() - x
            },
        ),
        (
            r" if(t <= 0.2)\{ value = x*cos(1.5*t)-y*sin(1.5*t)-x; \} else\{ value = x*cos(1.5*0.2)-y*sin(1.5*0.2)-x; \} ",
            |x, y, _, t| {
                let a = if t <= 0.2 { 1.5 * t } else { 1.5 * 0.2 };
                x * a.cos() - y * a.sin() - x
            },
        ),
        (
            r" if(t <= 0.2)\{ value = x*sin(1.5*t)+y*cos(1.5*t)-y; \} else\{ value = x*sin(1.5*0.2)+y*cos(1.5*0.2)-y; \} ",
            |x, y, _, t| {
                let a = if t <= 0.2 { 1.5 * t } else { 1.5 * 0.2 };
                x * a.sin() + y * a.cos() - y
            },
        ),
        // The same with the braces unescaped (as a YAML parser may deliver them).
        (
            " if(t <= 0.2){ value = 0.0; } else{ value = -1000*(t-0.2); } ",
            |_, _, _, t| if t <= 0.2 { 0.0 } else { -1000.0 * (t - 0.2) },
        ),
        ("(100*((z/0.05)-1))", |_, _, z, _| {
            100.0 * ((z / 0.05) - 1.0)
        }),
        ("(200 - 50*((z/0.05)-1)^2)*cos(atan2(y,x))", |x, y, z, _| {
            (200.0 - 50.0 * ((z / 0.05) - 1.0).powf(2.0)) * y.atan2(x).cos()
        }),
        ("(200 - 50*((z/0.05)-1)^2)*sin(atan2(y,x))", |x, y, z, _| {
            (200.0 - 50.0 * ((z / 0.05) - 1.0).powf(2.0)) * y.atan2(x).sin()
        }),
        ("-0.01*t", |_, _, _, t| -0.01 * t),
        ("-0.1*t/0.00005", |_, _, _, t| -0.1 * t / 0.00005),
        ("-0.1*x*t/(2.0e-8)", |x, _, _, t| -0.1 * x * t / 2.0e-8),
        ("0.001*y*t", |_, y, _, t| 0.001 * y * t),
        ("0.001*y*t/1.0e-8", |_, y, _, t| 0.001 * y * t / 1.0e-8),
        ("0.01*t", |_, _, _, t| 0.01 * t),
        ("0.01*x", |x, _, _, _| 0.01 * x),
        ("0.03*t", |_, _, _, t| 0.03 * t),
        ("0.1*x*t/(2.0e-8)", |x, _, _, t| 0.1 * x * t / 2.0e-8),
        ("0.1*y*t/(1.0e-8)", |_, y, _, t| 0.1 * y * t / 1.0e-8),
        ("0.1*y*t/(2.0e-8)", |_, y, _, t| 0.1 * y * t / 2.0e-8),
        ("0.18 + 0.05*(y+0.4)/0.8", |_, y, _, _| {
            0.18 + 0.05 * (y + 0.4) / 0.8
        }),
        (
            "10000.0 - 10000.0*0.5*(cos(3.14159265359 + t*3.14159265359/0.1) + 1.0)",
            |_, _, _, t| {
                10000.0 - 10000.0 * 0.5 * ((3.14159265359 + t * 3.14159265359 / 0.1).cos() + 1.0)
            },
        ),
        ("1e-4*y*t", |_, y, _, t| 1e-4 * y * t),
        ("273.0+1000.0*(t/3600.0)", |_, _, _, t| {
            273.0 + 1000.0 * (t / 3600.0)
        }),
        (
            "if(t<=1){value=-y*1.0e-6*t;} else{value=-y*1.0e-6*1;}",
            |_, y, _, t| {
                if t <= 1.0 {
                    -y * 1.0e-6 * t
                } else {
                    -y * 1.0e-6 * 1.0
                }
            },
        ),
        ("x*exp(0.0953*t/1.0e-8)", |x, _, _, t| {
            x * (0.0953 * t / 1.0e-8).exp()
        }),
        ("y*0.005*t", |_, y, _, t| y * 0.005 * t),
        ("y*0.01*t", |_, y, _, t| y * 0.01 * t),
        ("y*exp(-0.0953*t/1.0e-8)", |_, y, _, t| {
            y * (-0.0953 * t / 1.0e-8).exp()
        }),
        // The brief's benchmark expression.
        (
            "value = 0.001*sin(3.14159*t/2.0e-5)*(x > 0.5)",
            |x, _, _, t| 0.001 * (3.14159 * t / 2.0e-5).sin() * if x > 0.5 { 1.0 } else { 0.0 },
        ),
    ];
    let points = [
        [0.3, -0.7, 0.02, 0.15],
        [1.25, 2.5, 0.07, 0.35],
        [-2.0, 0.5, 0.05, 1.5],
        [0.75, 0.0, 0.0, 1.0e-8],
    ];
    for (src, reference) in cases {
        let g = f(src);
        for p in points {
            let got = g.eval(&p);
            let want = reference(p[0], p[1], p[2], p[3]);
            assert!(
                got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                "{src:?} at {p:?}: {got} vs {want}"
            );
        }
    }
    // Hand-computed spot values.
    let at = |src: &str, p: [f64; 4]| f(src).eval(&p);
    assert_eq!(at("0.01*x", [2.0, 0.0, 0.0, 0.0]), 0.02);
    assert_eq!(
        at("273.0+1000.0*(t/3600.0)", [0.0, 0.0, 0.0, 3600.0]),
        1273.0
    );
    assert!((at("0.18 + 0.05*(y+0.4)/0.8", [0.0; 4]) - 0.205).abs() < 1e-15);
    assert_eq!(at("(100*((z/0.05)-1))", [0.0, 0.0, 0.1, 0.0]), 100.0);
    assert_eq!(
        at(
            "(200 - 50*((z/0.05)-1)^2)*cos(atan2(y,x))",
            [1.0, 0.0, 0.1, 0.0]
        ),
        150.0
    );
    assert_eq!(
        at(
            "if(t<=1){value=-y*1.0e-6*t;} else{value=-y*1.0e-6*1;}",
            [0.0, 2.0, 0.0, 3.0]
        ),
        -2.0e-6
    );
    assert!(
        (at(
            "10000.0 - 10000.0*0.5*(cos(3.14159265359 + t*3.14159265359/0.1) + 1.0)",
            [0.0, 0.0, 0.0, 0.1]
        ) - 0.0)
            .abs()
            < 1e-6
    );
    assert!(
        (at(
            "10000.0 - 10000.0*0.5*(cos(3.14159265359 + t*3.14159265359/0.1) + 1.0)",
            [0.0; 4]
        ) - 10000.0)
            .abs()
            < 1e-6
    );
    // Pure constants from the decks.
    for c in [
        "-1.0",
        "-100.0",
        "-200.0",
        "-244.939",
        "-244.959",
        "0.0",
        "0.000301",
        "0.0031",
        "0.00417462",
        "0.16",
        "0.28285",
        "0.301",
        "0.3125",
        "0.751",
        "1.0",
        "100.0",
        "2.0",
        "200.0",
        "244.939",
        "244.959",
        "50.0",
    ] {
        let g = f(c);
        assert_eq!(g.constant_value(), Some(c.parse::<f64>().unwrap()), "{c}");
        assert_eq!(g.eval(&[1.0; 4]), c.parse::<f64>().unwrap());
    }
    // Horizon strings use x, y, z only.
    let h = Function::compile("0.18 + 0.05*(y+0.4)/0.8", &["x", "y", "z"]).unwrap();
    assert!((h.eval(&[0.0, 0.4, 0.0]) - 0.23).abs() < 1e-15);
}

/// Compiles every `Value`/`Horizon` string found in the shared decks, when the
/// decks are present on this machine.
#[test]
fn shared_decks_compile_if_present() {
    let roots = [
        "/work/shared/peridigm-cases",
        "/work/shared/peridigm-examples",
    ];
    let mut files = Vec::new();
    let mut stack: Vec<std::path::PathBuf> = roots.iter().map(Into::into).collect();
    while let Some(p) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&p) else {
            continue;
        };
        for e in rd.flatten() {
            let path = e.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|x| x == "xml" || x == "yaml") {
                files.push(path);
            }
        }
    }
    let mut n = 0;
    for file in files {
        let Ok(text) = std::fs::read_to_string(&file) else {
            continue;
        };
        for line in text.lines() {
            let l = line.trim();
            let src = if l.starts_with("<Parameter name=\"Value\"")
                || (l.starts_with("<Parameter name=\"Horizon\"") && l.contains("type=\"string\""))
            {
                let Some(i) = l.find("value=\"") else {
                    continue;
                };
                let rest = &l[i + 7..];
                let Some(j) = rest.find('"') else { continue };
                rest[..j]
                    .replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&amp;", "&")
            } else if let Some(v) = l.strip_prefix("Value:") {
                let v = v.trim();
                v.strip_prefix('"')
                    .and_then(|v| v.strip_suffix('"'))
                    .unwrap_or(v)
                    .to_string()
            } else {
                continue;
            };
            let g = Function::compile(&src, XYZT)
                .unwrap_or_else(|e| panic!("{}: {src:?}: {e}", file.display()));
            assert!(g.eval(&[0.1, 0.2, 0.03, 1e-9]).is_finite(), "{src:?}");
            n += 1;
        }
    }
    eprintln!("compiled {n} deck expressions");
}

#[test]
fn influence_function_strings() {
    let vars = ["zeta", "horizon"];
    let parabolic = Function::compile(
        "s = zeta/horizon; if (zeta > horizon) { value = 0.0; } else if (s < 0.5) { value = 1.0; } \
         else { value = -4.0*s*s + 4.0*s; }",
        &vars,
    )
    .unwrap();
    assert_eq!(parabolic.eval(&[0.2, 1.0]), 1.0);
    assert_eq!(
        parabolic.eval(&[0.75, 1.0]),
        -4.0 * 0.75 * 0.75 + 4.0 * 0.75
    );
    assert_eq!(parabolic.eval(&[1.5, 1.0]), 0.0);
    let gaussian = Function::compile("exp(-zeta*zeta/(0.16*horizon*horizon))", &vars).unwrap();
    assert_eq!(gaussian.eval(&[0.5, 1.0]), (-0.25f64 / 0.16).exp());
    let linear = Function::compile("1.0 - zeta/horizon", &vars).unwrap();
    assert_eq!(linear.eval(&[0.25, 1.0]), 0.75);
    assert!(!linear.uses("x"));
    // Time-dependent critical stretch / friction: variable t only.
    let cs = Function::compile("0.001 + 0.0005*t", &["t"]).unwrap();
    assert_eq!(cs.eval(&[2.0]), 0.002);
}

/// Reference values of the functions of Users Guide Table 2.5 (and the extra ones): exact
/// values of elementary functions, and for the special functions the values of C's libm /
/// Abramowitz & Stegun tables to the digits shown. `PI_VALUE` and `E_VALUE` stand for the
/// constants' decimal expansions.
const BUILTIN_VALUES: &[(&str, f64)] = &[
    ("abs(-2.5)", 2.5),
    ("fabs(-3)", 3.0),
    ("acos(0.5)", PI / 3.0),
    ("acosd(0.5)", 60.0),
    ("acosh(1)", 0.0),
    ("asin(1)", PI / 2.0),
    ("asind(0.5)", 30.000000000000004),
    ("asinh(0)", 0.0),
    ("atan(1)", PI / 4.0),
    ("atan2(1, 1)", PI / 4.0),
    ("atan2(1, -1)", 3.0 * PI / 4.0),
    ("atan2(0, -1)", PI),
    ("atan2d(1, 0)", 90.0),
    ("atand(1)", 45.0),
    ("atanh(0.5)", 0.5493061443340549),
    ("ceil(1.2)", 2.0),
    ("ceil(-1.2)", -1.0),
    ("cos(0)", 1.0),
    ("cosd(60)", 0.5000000000000001),
    ("cosh(0)", 1.0),
    ("d2r(180)", PI),
    ("r2d(PI_VALUE)", 180.0),
    ("dim(5, 3)", 2.0),
    ("dim(3, 5)", 0.0),
    ("dist(0, 0, 3, 4)", 5.0),
    ("erf(1)", 0.8427007929497149),
    ("erfc(2)", 0.004677734981047266),
    ("exp(1)", std::f64::consts::E),
    ("floor(-1.5)", -2.0),
    ("fmod(7.5, 2)", 1.5),
    ("fmod(-7.5, 2)", -1.5),
    ("gamma(5)", 24.0),
    ("gamma(0.5)", 1.772453850905516),
    ("hypot(3, 4)", 5.0),
    ("int(2.7)", 2.0),
    ("int(-2.7)", -2.0),
    ("j0(1)", 0.7651976865579666),
    ("j1(1)", 0.4400505857449335),
    ("i0(1)", 1.2660658777520084),
    ("i1(1)", 0.565159103992485),
    ("julday(1, 1, 2000)", 2451544.5),
    ("juldayhms(1, 1, 2000, 12, 0, 0)", 2451545.0),
    ("juldayhms(1, 1, 2000, 18, 30, 0)", 2451545.2708333335),
    ("lgamma(10)", 12.801827480081469),
    ("ln(E_VALUE)", 1.0),
    ("log(1)", 0.0),
    ("log10(1000)", 3.0),
    ("log1p(1e-20)", 1e-20),
    ("max(2, 3)", 3.0),
    ("min(2, 3)", 2.0),
    ("nint(2.5)", 3.0),
    ("nint(2.4999)", 2.0),
    ("nint(-2.5)", -3.0),
    ("nint(-2.4)", -2.0),
    ("polarX(2, 60)", 1.0000000000000002),
    ("polarY(2, 30)", 0.9999999999999999),
    ("pow(2, 10)", 1024.0),
    ("sign(3, -1)", -3.0),
    ("sign(-3, 2)", 3.0),
    ("sign(-3, 0)", 3.0),
    ("sin(0)", 0.0),
    ("sind(30)", 0.49999999999999994),
    ("sinh(0)", 0.0),
    ("sqrt(16)", 4.0),
    ("tan(0)", 0.0),
    ("tand(45)", 0.9999999999999999),
    ("tanh(0)", 0.0),
    ("Vangle(1, 0, 0, 1)", PI / 2.0),
    ("Vangled(1, 0, 1, 1)", 45.00000000000001),
    ("cbrt(27)", 3.0),
    ("expm1(0)", 0.0),
    ("log2(8)", 3.0),
    ("tgamma(4)", 6.0),
    ("trunc(-1.5)", -1.0),
    ("round(-2.5)", -3.0),
    ("strtod(\"1.5e3\")", 1500.0),
    ("strtod(\"  -2.25xyz\")", -2.25),
    ("word_count(\"a b  c\", \" \")", 3.0),
    ("word_count(\"1,2;3\", \",;\")", 3.0),
];

#[test]
fn builtins_known_values() {
    let close = |got: f64, want: f64, src: &str| {
        let ok = got == want
            || (got.is_nan() && want.is_nan())
            || ((got - want).abs() <= 1e-14 * want.abs().max(1e-300));
        assert!(ok, "{src}: {got} vs {want}");
    };
    for &(src, want) in BUILTIN_VALUES {
        let src = src
            .replace("PI_VALUE", "3.141592653589793")
            .replace("E_VALUE", "2.718281828459045");
        // Constant folded ...
        let folded = Function::compile(&src, XYZT).unwrap_or_else(|e| panic!("{src}: {e}"));
        let got = folded.eval(&[0.0; 4]);
        close(got, want, &src);
        assert!(folded.constant_value().is_some(), "{src}");
        // ... and through the VM with the arguments as variables.
        if !src.contains('"') {
            let open = src.find('(').unwrap();
            let name = &src[..open];
            let inner = &src[open + 1..src.len() - 1];
            let args: Vec<f64> = inner
                .split(',')
                .map(|a| a.trim().parse().unwrap())
                .collect();
            let names: Vec<String> = (0..args.len()).map(|i| format!("a{i}")).collect();
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            let call = format!("{name}({})", refs.join(", "));
            let g = Function::compile(&call, &refs).unwrap();
            assert!(g.constant_value().is_none());
            assert_eq!(
                g.eval(&args).to_bits(),
                got.to_bits(),
                "{call} with {args:?}"
            );
        }
    }
    // Domain errors give NaN like C.
    assert!(k("sqrt(-1)").is_nan());
    assert!(k("log(-1)").is_nan());
    assert!(k("acos(2)").is_nan());
    assert!(k("gamma(-2)").is_nan());
    // Arguments are full expressions.
    assert_eq!(k("max(1+2, 2*2) + min(-1, -2)"), 2.0);
    assert_eq!(f("dist(x, y, z, t)").eval(&[0.0, 0.0, 3.0, 4.0]), 5.0);
    assert_eq!(f("dist(x + 0, 0, 3, 4)").eval(&[0.0, 0.0, 0.0, 0.0]), 5.0);
    assert_eq!(f("sin(x)^2 + cos(x)^2").eval(&[0.3, 0.0, 0.0, 0.0]), 1.0);
}

#[test]
fn random_functions_are_reproducible() {
    let g = f("rand(0, 1)");
    let p = [0.1, 0.2, 0.3, 0.4];
    let a = g.eval(&p);
    assert_eq!(a, g.eval(&p));
    assert_eq!(a, g.clone().eval(&p));
    assert!((0.0..1.0).contains(&a));
    assert_ne!(a, g.eval(&[0.1, 0.2, 0.3, 0.5]), "new time, new draw");
    assert_ne!(a, g.clone().with_seed(1).eval(&p), "new seed");
    // Two calls in one program are independent draws.
    let two = f("a = rand(0, 1); b = rand(0, 1); value = a - b;");
    assert_ne!(two.eval(&p), 0.0);
    // srand restarts the stream.
    assert_eq!(
        f("srand(42); a = rand(0, 1); srand(42); b = rand(0, 1); value = a - b;").eval(&p),
        0.0
    );
    assert_ne!(
        f("srand(1); a = rand(0, 1); value = a;").eval(&p),
        f("srand(2); a = rand(0, 1); value = a;").eval(&p)
    );
    assert_eq!(f("srand(5)").eval(&p), 0.0);
    // Range and moments over many points.
    let n = 20_000;
    let uni = f("rand(2, 5)");
    let nor = f("rand_normal(1, 2)");
    let logn = f("rand_lognormal(0, 0.5)");
    let wei = f("rand_weibull(2, 3)");
    let (mut su, mut sn, mut sn2, mut sl, mut sw) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..n {
        let p = [i as f64 * 1e-3, 0.5, -0.25, 0.0];
        let u = uni.eval(&p);
        assert!((2.0..5.0).contains(&u));
        su += u;
        let v = nor.eval(&p);
        sn += v;
        sn2 += v * v;
        let l = logn.eval(&p);
        assert!(l > 0.0);
        sl += l;
        let w = wei.eval(&p);
        assert!(w >= 0.0);
        sw += w;
    }
    let nf = n as f64;
    assert!((su / nf - 3.5).abs() < 0.03, "uniform mean {}", su / nf);
    let mean = sn / nf;
    let var = sn2 / nf - mean * mean;
    assert!((mean - 1.0).abs() < 0.05, "normal mean {mean}");
    assert!((var - 4.0).abs() < 0.2, "normal var {var}");
    // E[lognormal(0, 0.5)] = exp(0.125); E[weibull(2, 3)] = 3 Gamma(1.5).
    assert!(
        (sl / nf - 0.125f64.exp()).abs() < 0.02,
        "lognormal mean {}",
        sl / nf
    );
    assert!(
        (sw / nf - 3.0 * 0.886226925452758).abs() < 0.03,
        "weibull mean {}",
        sw / nf
    );
}

#[test]
fn random_functions_do_not_depend_on_threads() {
    let g = f("rand_normal(0, 1) + rand(0, 1)");
    let points: Vec<[f64; 4]> = (0..4000).map(|i| [i as f64, 1.0, 2.0, 0.5]).collect();
    let serial: Vec<f64> = points.iter().map(|p| g.eval(p)).collect();
    let mut parallel = vec![0.0; points.len()];
    std::thread::scope(|s| {
        for (chunk_out, chunk_in) in parallel.chunks_mut(333).zip(points.chunks(333)).rev() {
            let g = &g;
            s.spawn(move || {
                for (o, p) in chunk_out.iter_mut().zip(chunk_in) {
                    *o = g.eval(p);
                }
            });
        }
    });
    assert_eq!(serial, parallel);
}

#[test]
fn error_messages_have_positions() {
    let e = compile_err("value = valeu*2");
    assert_eq!((e.line, e.col), (1, 9), "{e}");
    assert!(e.message.contains("did you mean 'value'"), "{e}");
    assert_eq!(e.to_string(), format!("line 1, col 9: {}", e.message));

    let e = compile_err("value = sinn(x)");
    assert_eq!((e.line, e.col), (1, 9));
    assert!(
        e.message
            .contains("unknown function 'sinn' (did you mean 'sin'?)"),
        "{e}"
    );

    let e = compile_err("a = 1;\nvalue = a + b2;");
    assert_eq!((e.line, e.col), (2, 13), "{e}");
    assert!(e.message.contains("unknown variable 'b2'"), "{e}");
    assert!(
        e.message.contains("known variables: x, y, z, t, value, a"),
        "{e}"
    );

    // Prepended programs report positions in the user's text.
    let e = compile_err("0.01*xx");
    assert_eq!((e.line, e.col), (1, 6), "{e}");
    assert!(e.message.contains("did you mean 'x'"), "{e}");

    let e = compile_err("value = (x + 1");
    assert_eq!((e.line, e.col), (1, 15), "{e}");
    assert!(e.message.contains("expected ')'"), "{e}");

    let e = compile_err("value = x +* 2");
    assert_eq!((e.line, e.col), (1, 12), "{e}");
    assert!(
        e.message.contains("expected an expression, found '*'"),
        "{e}"
    );

    let e = compile_err("value = atan2(x)");
    assert!(e.message.contains("takes 2 arguments, got 1"), "{e}");
    assert_eq!((e.line, e.col), (1, 9));

    let e = compile_err("if (x > 0)\n  value = 1;");
    assert_eq!((e.line, e.col), (2, 3), "{e}");
    assert!(e.message.contains("braces"), "{e}");

    let e = compile_err("value = sin");
    assert!(e.message.contains("'sin' is a function"), "{e}");
    let e = compile_err("value = x(2)");
    assert!(e.message.contains("'x' is a variable"), "{e}");
    let e = compile_err("value = strtod(x)");
    assert!(e.message.contains("string literal"), "{e}");
    let e = compile_err("value = \"abc\"");
    assert!(
        e.message.contains("string literals are only allowed"),
        "{e}"
    );
    let e = compile_err("value = 1; break;");
    assert!(e.message.contains("outside a loop"), "{e}");
    assert_eq!((e.line, e.col), (1, 12));
    let e = compile_err("value = 1 +");
    assert_eq!((e.line, e.col), (1, 12), "{e}");
    let e = compile_err("value = 2e");
    assert_eq!((e.line, e.col), (1, 9), "{e}");
    let e = compile_err("x + 1 = 2");
    assert!(e.message.contains("must be a variable"), "{e}");
    let e = compile_err("double x = 1; value = x");
    assert!(e.message.contains("input variable"), "{e}");
    let e = compile_err("value = i; for (i = 0; i < 3; i++) { }");
    assert!(e.message.contains("unknown variable 'i'"), "{e}");
    let e = compile_err("if (x) { value = 1; } else value = 2;");
    assert!(e.message.contains("braces"), "{e}");
    let e = compile_err("value = 1; }");
    assert!(e.message.contains("unmatched"), "{e}");
    let e = compile_err("value = 1; else { }");
    assert!(e.message.contains("'else' without"), "{e}");
    let e = compile_err("");
    assert_eq!((e.line, e.col), (1, 1), "{e}");
    let e = compile_err("if = 3");
    assert!(e.message.contains("keyword"), "{e}");

    // Errors in the variable list.
    let e = Function::compile("x", &["x", "x"]).unwrap_err();
    assert_eq!((e.line, e.col), (0, 0));
    assert!(Function::compile("x", &["1x"]).is_err());
    assert!(Function::compile("x", &["if"]).is_err());
    assert!(Function::compile("x", &[""]).is_err());
}

/// A tiny deterministic generator for the fuzz test.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0 >> 33
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

#[test]
fn garbage_never_panics() {
    let valid = [
        " if(t <= 0.2)\\{ value = -x*sin(1.5*t)+y*cos(1.5*t)-y; \\} else\\{ value = 0; \\} ",
        "(200 - 50*((z/0.05)-1)^2)*cos(atan2(y,x))",
        "s = 0; for (int i = 0; i < 10; i++) { if (i % 2 == 0) { continue; } s += i; } value = s;",
        "a = 1; while (a < 100) { a *= 2; if (a > 50) { break; } } value = a + rand(0,1);",
        "double q = 2, r; r = q++ + --q; value = [r] + dist(x, y, z, t) + julday(1,1,2000);",
        "value = strtod(\"1.5\") + word_count(\"a b\", \" \") /* c */ // d\n + !x || y && z;",
    ];
    let mut inputs: Vec<String> = Vec::new();
    for v in valid {
        let chars: Vec<char> = v.chars().collect();
        for cut in 0..=chars.len() {
            inputs.push(chars[..cut].iter().collect());
            inputs.push(chars[cut..].iter().collect());
        }
    }
    let pieces = [
        "x", "y", "t", "value", "=", "==", "+", "-", "*", "/", "^", "%", "(", ")", "{", "}", "[",
        "]", ";", ",", "if", "else", "for", "while", "break", "int", "double", "1", "2.5", ".5",
        "1e", "1e-3", "sin", "atan2", "rand", "srand", "strtod", "\"", "\"s\"", "&&", "||", "!",
        "<", ">=", "++", "--", "+=", " ", "\n", "\\", "\\{", "/*", "*/", "//", "é", "#", "@", "&",
        "|", "0/0", "q",
    ];
    let mut rng = Lcg(12345);
    for _ in 0..3000 {
        let n = 1 + rng.below(25);
        let s: String = (0..n).map(|_| pieces[rng.below(pieces.len())]).collect();
        inputs.push(s);
    }
    for _ in 0..500 {
        let n = rng.below(40);
        let s: String = (0..n)
            .map(|_| char::from_u32(rng.below(0x250) as u32).unwrap_or('?'))
            .collect();
        inputs.push(s);
    }
    let mut ok = 0;
    for src in &inputs {
        let r = std::panic::catch_unwind(|| {
            if let Ok(g) = Function::compile(src, XYZT) {
                let _ = g.eval(&[0.5, -1.0, 2.0, 0.25]);
                let _ = g.eval(&[]);
                let _ = g.constant_value();
                true
            } else {
                false
            }
        });
        match r {
            Ok(compiled) => ok += usize::from(compiled),
            Err(_) => panic!("panicked on {src:?}"),
        }
    }
    assert!(ok > 20, "some inputs should compile ({ok})");
}

#[test]
fn big_programs() {
    // Long flat chains, many constants and many locals compile and run.
    let sum = (1..=2000)
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join("+");
    assert_eq!(k(&sum), 2001000.0);
    let sumx = (1..=2000)
        .map(|i| format!("{i}*x"))
        .collect::<Vec<_>>()
        .join("+");
    assert_eq!(f(&sumx).eval(&[1.0, 0.0, 0.0, 0.0]), 2001000.0);
    let locals: String = (0..500)
        .map(|i| format!("v{i} = x + {i}; "))
        .collect::<String>()
        + "value = v499;";
    assert_eq!(f(&locals).eval(&[1.0, 0.0, 0.0, 0.0]), 500.0);
    // Deep but legal nesting.
    let nested = "(".repeat(40) + "x" + &")".repeat(40);
    assert_eq!(f(&nested).eval(&[3.0, 0.0, 0.0, 0.0]), 3.0);
    // Close to the nesting limit, through unary minus, parentheses and calls.
    let neg = "-(".repeat(45) + "x" + &")".repeat(45);
    assert_eq!(f(&neg).eval(&[3.0, 0.0, 0.0, 0.0]), -3.0);
    let calls = "abs(".repeat(90) + "x" + &")".repeat(90);
    assert_eq!(f(&calls).eval(&[-3.0, 0.0, 0.0, 0.0]), 3.0);
    let pows = "x^".repeat(60) + "1";
    assert_eq!(f(&pows).eval(&[1.0, 0.0, 0.0, 0.0]), 1.0);
    assert_eq!(f(&pows).eval(&[2.0, 0.0, 0.0, 0.0]), f64::INFINITY);
    // Too many registers is a clean error.
    let huge: String = (0..5000).map(|i| format!("v{i} = x + {i}; ")).collect();
    assert!(Function::compile(&huge, XYZT).is_err());
}

/// Every function of Users Guide Table 2.5 exists, and every one but the random ones has a
/// reference value in [`BUILTIN_VALUES`] (checked folded and through the VM by
/// `builtins_known_values`); the random ones are checked by
/// `random_functions_are_reproducible`.
#[test]
fn table_2_5_is_complete() {
    const TABLE_2_5: &[&str] = &[
        "abs",
        "acos",
        "acosd",
        "acosh",
        "asin",
        "asind",
        "asinh",
        "atan",
        "atan2",
        "atan2d",
        "atand",
        "atanh",
        "ceil",
        "cos",
        "cosd",
        "cosh",
        "d2r",
        "dim",
        "dist",
        "erf",
        "erfc",
        "exp",
        "fabs",
        "floor",
        "fmod",
        "gamma",
        "hypot",
        "int",
        "j0",
        "j1",
        "i0",
        "i1",
        "julday",
        "juldayhms",
        "lgamma",
        "ln",
        "log",
        "log10",
        "log1p",
        "max",
        "min",
        "nint",
        "polarX",
        "polarY",
        "pow",
        "r2d",
        "rand",
        "rand_lognormal",
        "rand_normal",
        "rand_weibull",
        "sign",
        "sin",
        "sind",
        "sinh",
        "sqrt",
        "srand",
        "strtod",
        "tan",
        "tand",
        "tanh",
        "Vangle",
        "Vangled",
        "word_count",
    ];
    const RANDOM: &[&str] = &[
        "rand",
        "rand_lognormal",
        "rand_normal",
        "rand_weibull",
        "srand",
    ];
    let builtins: Vec<&str> = Function::builtin_names().collect();
    for name in TABLE_2_5 {
        assert!(builtins.contains(name), "{name} is not a builtin");
        if RANDOM.contains(name) {
            let args = if *name == "srand" { "(1)" } else { "(1, 2)" };
            assert!(f(&format!("{name}{args}")).is_random(), "{name}");
        } else {
            assert!(
                BUILTIN_VALUES
                    .iter()
                    .any(|(src, _)| src.starts_with(&format!("{name}("))),
                "{name} has no reference value"
            );
        }
    }
    // `[x]` is the table's other spelling of int(x).
    assert_eq!(k("[-2.7]"), k("int(-2.7)"));
}

/// The function strings of the Users Guide, evaluated against values worked out by hand.
#[test]
fn users_guide_examples() {
    let t_only = |src: &str| Function::compile(src, &["t"]).unwrap();
    // §3.4.3.6: time-dependent critical stretch (BondBreakingInitialVelocity_TimeDependentCS).
    let cs = t_only(" if(t <= 7.0e-5){ value = 50.0; } else{ value = 0.015; } ");
    assert_eq!(cs.eval(&[0.0]), 50.0);
    assert_eq!(cs.eval(&[7.0e-5]), 50.0);
    assert_eq!(cs.eval(&[7.0001e-5]), 0.015);
    // §3.6.6.2: constant velocity, and the ramp-then-constant velocity with UI = TI = VINFTY
    // = 1 substituted as the deck-variable pass writes it (src/deck/variables.rs tests).
    assert_eq!(f("value = 5.0*t").eval(&[0.0, 0.0, 0.0, 2.0]), 10.0);
    let ramp = f(
        " if(t <= 1)\\{ value = 1*1^(-0.3333333333333333)*t^0.3333333333333333; \\} \
                  else\\{\n    value = 1*(t-1)+1; \\} ",
    );
    let at = |t: f64| ramp.eval(&[0.0, 0.0, 0.0, t]);
    assert!((at(0.125) - 0.5).abs() < 1e-15, "{}", at(0.125));
    assert_eq!(at(1.0), 1.0);
    assert_eq!(at(3.0), 3.0);
    // §3.6.7.5: prescribed acceleration.
    assert_eq!(f("value = 5.0*t^2").eval(&[0.0, 0.0, 0.0, 2.0]), 20.0);
    // §2.2.2.1: the XML example, with its line break inside the value.
    let xml = f("if(t <= 10.0e-6)\\{value\n=45.8216*t;\\} else \\{value=0;\\}");
    assert_eq!(xml.eval(&[0.0, 0.0, 0.0, 5.0e-6]), 45.8216 * 5.0e-6);
    assert_eq!(xml.eval(&[0.0, 0.0, 0.0, 2.0e-5]), 0.0);
    // §3.6.3.4: the fragmenting cylinder's initial velocity (examples/fragmenting_cylinder):
    // 200 m/s radially at mid-height, 150 m/s at the ends, axial velocity ±100 m/s.
    let vx = f("(200 - 50*((z/0.05)-1)^2)*cos(atan2(y,x))");
    let vy = f("(200 - 50*((z/0.05)-1)^2)*sin(atan2(y,x))");
    let vz = f("(100*((z/0.05)-1))");
    assert_eq!(vx.eval(&[0.025, 0.0, 0.05, 0.0]), 200.0);
    assert_eq!(vy.eval(&[0.025, 0.0, 0.05, 0.0]), 0.0);
    assert!((vy.eval(&[0.0, 0.0225, 0.0, 0.0]) - 150.0).abs() < 1e-12);
    assert!((vx.eval(&[-0.0225, 0.0, 0.1, 0.0]) + 150.0).abs() < 1e-12);
    assert_eq!(vz.eval(&[0.0, 0.0, 0.0, 0.0]), -100.0);
    assert_eq!(vz.eval(&[0.0, 0.0, 0.1, 0.0]), 100.0);
    // §3.6.6.5: the free-format prescribed displacement.
    assert_eq!(
        f("y*0.005*t").eval(&[0.0, 2.0, 0.0, 3.0]),
        2.0 * 0.005 * 3.0
    );
}
