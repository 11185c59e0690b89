//! Property test of everything that reads user text: at least 10⁵ generated inputs go to the
//! function compiler (and the VM when they compile), the deck-variable pass, and the YAML, XML
//! and free-format readers; none may panic or hang. Every tree a reader accepts must also
//! survive `peridigm convert`: its YAML reads back into the same tree (or conversion refuses
//! with an error). Random parameter trees are checked the same way.
//!
//! The inputs are deterministic (a seeded xorshift generator): random token soup, random
//! characters, and mutations of real decks and expressions (deleted, inserted and replaced
//! characters and tokens, duplicated, dropped, swapped and re-indented lines, truncations).
//! The seed decks are the Users Guide's examples below plus, when the shared regression cases
//! are present (`PERIDIGM_CASES`, default `../shared/peridigm-cases`), their YAML and XML
//! decks.
//! The work runs on a second thread; the test fails if one input takes more than
//! [`HANG_LIMIT`], naming the input.
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use peridigm::deck::variables::{self, Dialect};
use peridigm::deck::{
    Param, ParamList, Span, Value, convert, parse_free_format, parse_xml, parse_yaml,
};
use systems::function::Function;

/// Longest time one input may take before the test calls it a hang.
const HANG_LIMIT: Duration = Duration::from_secs(10);

/// Inputs per family.
const EXPRESSIONS: usize = 80_000;
const YAML_DECKS: usize = 40_000;
const XML_DECKS: usize = 24_000;
const FREE_DECKS: usize = 40_000;
const SUBSTITUTIONS: usize = 12_000;
const TREES: usize = 6_000;

const XYZT: &[&str] = &["x", "y", "z", "t"];

/// xorshift64* (Vigna), seeded: the same inputs on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

const EXPRESSION_SEEDS: &[&str] = &[
    " if(t <= 7.0e-5){ value = 50.0; } else{ value = 0.015; } ",
    " if(t <= 1)\\{ value = 1*1^(-0.3333333333333333)*t^0.3333333333333333; \\} else\\{ value = 1*(t-1)+1; \\} ",
    "(200 - 50*((z/0.05)-1)^2)*cos(atan2(y,x))",
    "value = 5.0*t^2",
    "if(t <= 10.0e-6)\\{value\n=45.8216*t;\\} else \\{value=0;\\}",
    "s = 0; for (int i = 0; i < 10; i++) { if (i % 2 == 0) { continue; } s += i; } value = s;",
    "a = 1; while (a < 100) { a *= 2; if (a > 50) { break; } } value = a + rand(0,1);",
    "double q = 2, r; r = q++ + --q; value = [r] + dist(x, y, z, t) + julday(1,1,2000);",
    "value = strtod(\"1.5\") + word_count(\"a b\", \" \") /* c */ // d\n + !x || y && z;",
    "erf(x) + gamma(y) + j0(z) - i1(t) + Vangled(x, y, z, t) + nint(-2.5) % 3",
];

const EXPRESSION_PIECES: &[&str] = &[
    "x",
    "y",
    "t",
    "value",
    "=",
    "==",
    "+",
    "-",
    "*",
    "/",
    "^",
    "%",
    "(",
    ")",
    "{",
    "}",
    "[",
    "]",
    ";",
    ",",
    "if",
    "else",
    "for",
    "while",
    "break",
    "continue",
    "int",
    "double",
    "1",
    "2.5",
    ".5",
    "1e",
    "1e-3",
    "1e308",
    "sin",
    "atan2",
    "rand",
    "srand",
    "strtod",
    "\"",
    "\"s\"",
    "&&",
    "||",
    "!",
    "<",
    ">=",
    "++",
    "--",
    "+=",
    " ",
    "\n",
    "\\",
    "\\{",
    "/*",
    "*/",
    "//",
    "é",
    "#",
    "@",
    "&",
    "|",
    "0/0",
    "q",
    "while(1){}",
    "for(;;){}",
];

const YAML_SEED: &str = r#"#{UI = 1.0e-4}   # displacement at the end of the ramp
#{TI = 2.0e-5}
#{RHO = 7800}
#{MESH = "bar.g"}
#{N = 6}
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    Input Mesh File: "{MESH}"
    TensorProduct3DMeshGenerator:
      X Length: {N}.0
      Number Points X: {N}
  Materials:
    Steel:
      Material Model: 'Elastic'
      Density: {RHO}
      Bulk Modulus: 130.0e9
      Apply Shear Correction Factor: false
  Boundary Conditions:
    Left Node Set: "1 7 13"
    Ramp:
      Type: "Prescribed Displacement"
      Value: " if(t <= {TI})\{ value = {UI}*{TI}^{-1/3}*t^{(1/3)}; \} else\{
        value = 2*(t-{TI})+{UI}; \} "
      Code: "if(t<=1){value=-y*1.0e-6*t;} else{value={-2*UI};}"
      Block: |
        line one {N}
        line two
  Output:
    Output Variables:
"#;

const YAML_PLAIN_SEED: &str = r#"Peridigm:
  Verbose: no
  Solver:
    Final Time: 0.00005
    Verlet: {Fixed dt: 1.E-5, Safety Factor: .5}
  Names: 'block_1 block_2'
  Expr: "if(t <= 0.2)\{ value = 0.0; \} else\{ value = 1; \}"
  Esc: "a\"b\\c"
"#;

const XML_SEED: &str = r#"<?xml version="1.0"?>
<!-- a comment -->
<ParameterList>
  <Parameter name="Verbose" type="bool" value="false"/>
  <ParameterList name="Discretization">
    <Parameter name="Type" type="string" value="PdQuickGrid"/>
    <Parameter name="X Origin" type="double" value="-2.0"/>
    <Parameter name="Number Points X" type="int" value="2"/>
  </ParameterList>
  <ParameterList name="Boundary Conditions">
    <Parameter name="Min X Node Set" type="string" value="1"/>
    <ParameterList name="BC">
      <Parameter name="Value" type="string" value="if(t &lt;= 10.0e-6)\{value=45.8216*t;\} else \{value=0;\}"/>
      <Parameter name="Lines" type="string" value="a&#10;b&#13;"/>
    </ParameterList>
  </ParameterList>
</ParameterList>
"#;

const FREE_SEED: &str = r#"# free format
#{MAT_DENSITY=8.05}
#{MODEL_ESIZE_FIBRE=0.5}
Materials
  testadhesivematerial
    Material Model "Pals"
    Density {MAT_DENSITY}
    Bulk Modulus 3202.81124497992
Boundary Conditions
  nset_NSET-BC_BOT_SIDE Node Set "nset_NSET-BC_BOT_SIDE.txt"
  Initial Velocity Min X Face
    Type "Initial Velocity"
    Value " if(t <= {MODEL_ESIZE_FIBRE})\{ value = 1; \} else\{ value = 0; \} "
Contact
  Verbose "true"
  Search Radius {0.8*MODEL_ESIZE_FIBRE}
  Search Frequency 1
Output
  Output Variables
    Displacement true # a comment
"#;

/// Characters and tokens that matter to some reader.
const DECK_PIECES: &[&str] = &[
    " ",
    "  ",
    "\t",
    "\n",
    ":",
    ": ",
    "#",
    "# ",
    "\"",
    "'",
    "\\",
    "{",
    "}",
    "\\{",
    "\\}",
    "[",
    "]",
    ",",
    "-",
    "- ",
    "&",
    "*",
    "!",
    "|",
    ">",
    "?",
    "%",
    ".",
    "0",
    "1",
    "e",
    "=",
    "#{A=1}",
    "#{B = A/0}\n",
    "{A}",
    "{A+}",
    "{1/3}",
    "{-1}",
    "{\"s\"}",
    "{x = 1; }",
    "<",
    ">",
    "/>",
    "<Parameter name=\"q\" type=\"int\" value=\"1\"/>",
    "<ParameterList name=\"L\">",
    "</ParameterList>",
    "&lt;",
    "&amp;",
    "&#10;",
    "type=\"double\"",
    "value=\"",
    "true",
    "false",
    "\u{feff}",
    "é",
    "\r\n",
];

/// A random mutation of `seed` (see the module docs).
fn mutate(rng: &mut Rng, seed: &str) -> String {
    let mut lines: Vec<String> = seed.split('\n').map(str::to_owned).collect();
    for _ in 0..1 + rng.below(4) {
        let n = lines.len();
        let l = rng.below(n);
        match rng.below(10) {
            0 => {
                let copy = lines[l].clone();
                lines.insert(rng.below(n + 1), copy);
            }
            1 if n > 1 => {
                lines.remove(l);
            }
            2 => {
                let m = rng.below(n);
                lines.swap(l, m);
            }
            3 => {
                let k = rng.below(4);
                if rng.below(2) == 0 {
                    lines[l].insert_str(0, &" ".repeat(k));
                } else {
                    let cut = lines[l].len() - lines[l].trim_start().len();
                    lines[l].drain(..cut.min(k));
                }
            }
            _ => {
                let mut chars: Vec<char> = lines[l].chars().collect();
                let at = rng.below(chars.len() + 1);
                match rng.below(4) {
                    0 if at < chars.len() => {
                        chars.remove(at);
                    }
                    1 if at < chars.len() => {
                        let piece = rng.pick(DECK_PIECES);
                        chars.splice(at..at + 1, piece.chars());
                    }
                    2 => {
                        let c = char::from_u32(rng.below(0x3000) as u32).unwrap_or('?');
                        chars.insert(at, c);
                    }
                    _ => {
                        let piece = rng.pick(DECK_PIECES);
                        chars.splice(at..at, piece.chars());
                    }
                }
                lines[l] = chars.into_iter().collect();
            }
        }
    }
    let mut text = lines.join("\n");
    if rng.below(10) == 0 {
        let chars: Vec<char> = text.chars().collect();
        text = chars[..rng.below(chars.len() + 1)].iter().collect();
    }
    text
}

/// Random characters, weighted towards ASCII.
fn random_text(rng: &mut Rng, max_len: usize) -> String {
    (0..rng.below(max_len))
        .map(|_| match rng.below(4) {
            0 => char::from_u32(rng.below(0x2800) as u32).unwrap_or('?'),
            _ => (0x09 + rng.below(0x76) as u8) as char,
        })
        .collect()
}

/// The property that every accepted tree must have: `peridigm convert` writes YAML that
/// reads back into the same tree, or says why it cannot.
fn converts_back(tree: &ParamList) -> Result<(), String> {
    let Ok(yaml) = convert::to_yaml(tree, Path::new("fuzz.xml")) else {
        return Ok(());
    };
    match parse_yaml(&yaml, Path::new("converted.yaml")) {
        Ok(back) if tree.same_content(&back) => Ok(()),
        Ok(back) => Err(format!(
            "converted tree differs:\n{yaml}\n{tree:#?}\n{back:#?}"
        )),
        Err(e) => Err(format!("converted YAML does not read back: {e}\n{yaml}")),
    }
}

/// A random parameter tree, `depth` levels at most.
fn random_tree(rng: &mut Rng, name: &str, path: &str, depth: usize) -> ParamList {
    const NAME_PIECES: &[&str] = &[
        "Horizon", "Node Set", "a", "Z", "_", "1", "-", " ", ":", "#", "\"", "'", "\\", "{", "}",
        "é", "true", "12", "~", "\t", "@", "x: y", " #c",
    ];
    const STRING_PIECES: &[&str] = &[
        "x",
        " ",
        "  ",
        "\"",
        "\\",
        "\\{",
        "{",
        "}",
        "{N}",
        "#",
        "# ",
        "\n",
        "\n\n",
        "\t",
        "'",
        ": ",
        "é",
        "value = 1;",
        "|",
        ">",
        "-",
        "true",
        "1.5",
        "&",
        "*",
        "#{A = 1}",
    ];
    let span = Span::new(Arc::from(Path::new("tree")), 1, 1);
    let mut list = ParamList::new(name, path, span.clone());
    for _ in 0..rng.below(6) {
        let key: String = (0..1 + rng.below(4))
            .map(|_| *rng.pick(NAME_PIECES))
            .collect();
        let value = match rng.below(if depth == 0 { 4 } else { 6 }) {
            0 => Value::Bool(rng.below(2) == 0),
            1 => Value::Int(*rng.pick(&[0, -1, 7, i64::MAX, i64::MIN, 123_456_789_012])),
            2 => Value::Double(*rng.pick(&[
                0.0,
                -0.0,
                1.5,
                -2.5e-300,
                5e-324,
                1.7976931348623157e308,
                1e16,
                0.1,
                130e9,
            ])),
            3 => Value::Str(
                (0..rng.below(6))
                    .map(|_| *rng.pick(STRING_PIECES))
                    .collect(),
            ),
            _ => Value::List(random_tree(rng, &key, &format!("{path}/{key}"), depth - 1)),
        };
        // Repeated (case-insensitive) names are rejected by push; that is fine here.
        let _ = list.push(Param {
            name: key,
            value,
            span: span.clone(),
        });
    }
    list
}

/// The YAML and the XML decks of the shared regression cases, in path order, if present.
fn shared_decks() -> (Vec<String>, Vec<String>) {
    let root = std::env::var_os("PERIDIGM_CASES")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/peridigm-cases").into());
    let mut paths = Vec::new();
    let mut stack = vec![root];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                paths.push(p);
            }
        }
    }
    paths.sort();
    let read = |ext: &str| -> Vec<String> {
        paths
            .iter()
            .filter(|p| p.extension().is_some_and(|e| e == ext))
            .filter_map(|p| std::fs::read_to_string(p).ok())
            .collect()
    };
    (read("yaml"), read("xml"))
}

/// Where the worker is: inputs done, and the one it is on.
struct Progress {
    done: AtomicU64,
    current: Mutex<String>,
}

/// Runs `check` on `input` with the progress record updated; a panic fails with the input.
fn one(progress: &Progress, what: &str, input: &str, check: impl FnOnce() -> Result<(), String>) {
    *progress.current.lock().unwrap() = format!("{what}: {input:?}");
    match catch_unwind(AssertUnwindSafe(check)) {
        Ok(Ok(())) => {}
        Ok(Err(e)) => panic!("{what} on {input:?}: {e}"),
        Err(_) => panic!("{what} panicked on {input:?}"),
    }
    progress.done.fetch_add(1, Ordering::Relaxed);
}

fn run_all(progress: &Progress) -> [usize; 6] {
    // `FUZZ_SEED=n` explores other inputs; the default keeps CI deterministic.
    let seed = std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .unwrap_or(0x9E37_79B9_7F4A_7C15);
    let mut rng = Rng(seed | 1);
    let mut accepted = [0usize; 6];
    for i in 0..EXPRESSIONS {
        let src = match i % 3 {
            0 => (0..1 + rng.below(25))
                .map(|_| *rng.pick(EXPRESSION_PIECES))
                .collect(),
            1 => random_text(&mut rng, 40),
            _ => {
                let seed = *rng.pick(EXPRESSION_SEEDS);
                mutate(&mut rng, seed)
            }
        };
        one(progress, "Function::compile", &src, || {
            if let Ok(f) = Function::compile(&src, XYZT) {
                accepted[0] += 1;
                let _ = f.eval(&[0.5, -1.0, 2.0, 0.25]);
                let _ = f.eval(&[]);
            }
            Ok(())
        });
    }
    let mut deck_family = |count: usize,
                           seeds: &[&str],
                           what: &str,
                           parse: &dyn Fn(&str) -> Result<ParamList, peridigm::deck::DeckError>,
                           slot: usize,
                           rng: &mut Rng| {
        for i in 0..count {
            let text = if i % 20 == 0 {
                random_text(rng, 200)
            } else {
                mutate(rng, seeds[i % seeds.len()])
            };
            one(progress, what, &text, || match parse(&text) {
                Ok(tree) => {
                    accepted[slot] += 1;
                    converts_back(&tree)
                }
                Err(e) => {
                    // Every error is a message with a place, never empty.
                    let msg = e.to_string();
                    if msg.is_empty() {
                        Err("empty error message".into())
                    } else {
                        Ok(())
                    }
                }
            });
        }
    };
    let (shared_yaml, shared_xml) = shared_decks();
    let mut yaml_seeds = vec![YAML_SEED, YAML_PLAIN_SEED];
    yaml_seeds.extend(shared_yaml.iter().map(String::as_str));
    let mut xml_seeds = vec![XML_SEED];
    xml_seeds.extend(shared_xml.iter().map(String::as_str));
    deck_family(
        YAML_DECKS,
        &yaml_seeds,
        "parse_yaml",
        &|t| parse_yaml(t, Path::new("f.yaml")),
        1,
        &mut rng,
    );
    deck_family(
        XML_DECKS,
        &xml_seeds,
        "parse_xml",
        &|t| parse_xml(t, Path::new("f.xml")),
        2,
        &mut rng,
    );
    deck_family(
        FREE_DECKS,
        &[FREE_SEED],
        "parse_free_format",
        &|t| parse_free_format(t, Path::new("f.peridigm")),
        3,
        &mut rng,
    );
    for i in 0..SUBSTITUTIONS {
        let seed = if i % 2 == 0 { YAML_SEED } else { FREE_SEED };
        let mut text = mutate(&mut rng, seed);
        for _ in 0..rng.below(4) {
            let at = rng.below(text.len() + 1);
            if text.is_char_boundary(at) {
                const PIECES: &[&str] = &["{", "}", "{A", "\\{", "{{A}}", "#{C=2}\n"];
                let piece = *rng.pick(PIECES);
                text.insert_str(at, piece);
            }
        }
        let dialect = if i % 2 == 0 {
            Dialect::Yaml
        } else {
            Dialect::FreeFormat
        };
        one(progress, "variables::substitute", &text, || {
            if variables::substitute(&text, Path::new("f"), dialect).is_ok() {
                accepted[4] += 1;
            }
            Ok(())
        });
    }
    for i in 0..TREES {
        let tree = random_tree(&mut rng, "Peridigm", "Peridigm", 1 + i % 4);
        one(progress, "random tree", &format!("{tree:?}"), || {
            if convert::to_yaml(&tree, Path::new("t")).is_ok() {
                accepted[5] += 1;
            }
            converts_back(&tree)
        });
    }
    accepted
}

#[test]
fn readers_never_panic_or_hang_and_accepted_decks_convert_back() {
    let total = (EXPRESSIONS + YAML_DECKS + XML_DECKS + FREE_DECKS + SUBSTITUTIONS + TREES) as u64;
    assert!(total >= 100_000);
    let progress = Arc::new(Progress {
        done: AtomicU64::new(0),
        current: Mutex::new(String::new()),
    });
    let start = Instant::now();
    let worker = {
        let progress = progress.clone();
        std::thread::spawn(move || run_all(&progress))
    };
    let (mut last, mut since) = (0, Instant::now());
    while !worker.is_finished() {
        std::thread::sleep(Duration::from_millis(50));
        let done = progress.done.load(Ordering::Relaxed);
        if done != last {
            (last, since) = (done, Instant::now());
        } else if since.elapsed() > HANG_LIMIT {
            panic!(
                "no progress for {HANG_LIMIT:?} on input {done}: {}",
                progress.current.lock().unwrap()
            );
        }
    }
    let accepted = match worker.join() {
        Ok(a) => a,
        Err(e) => std::panic::resume_unwind(e),
    };
    assert_eq!(progress.done.load(Ordering::Relaxed), total);
    eprintln!(
        "{total} inputs in {:.1} s; accepted: {} expressions of {EXPRESSIONS}, {} YAML decks of \
         {YAML_DECKS}, {} XML of {XML_DECKS}, {} free-format of {FREE_DECKS}, {} substitutions \
         of {SUBSTITUTIONS}, {} trees converted of {TREES}",
        start.elapsed().as_secs_f64(),
        accepted[0],
        accepted[1],
        accepted[2],
        accepted[3],
        accepted[4],
        accepted[5]
    );
    // The generators reach past the first syntax check often enough to mean something.
    for (n, of) in accepted.iter().zip([
        EXPRESSIONS,
        YAML_DECKS,
        XML_DECKS,
        FREE_DECKS,
        SUBSTITUTIONS,
        TREES,
    ]) {
        assert!(*n * 20 > of, "only {n} of {of} inputs accepted");
    }
}
