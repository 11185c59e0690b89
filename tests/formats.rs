//! One problem written as YAML, as XML and in the free format (Users Guide §2.2.2), the YAML
//! and free-format decks with deck variables (§2.2.4.3), gives byte-identical Exodus files, and
//! so do the YAML decks `peridigm convert` makes of the XML and free-format ones.
//!
//! The problem uses the function language the way the Users Guide does: the ramp-then-constant
//! prescribed velocity of §3.6.6.2 (written with variables, as there), an initial velocity
//! field shaped like the fragmenting cylinder's (`examples/fragmenting_cylinder`), and a body
//! force. `SOURCE_DATE_EPOCH` fixes the date and time of the Exodus QA record (README), the one
//! thing that differs between two runs otherwise.
use std::path::Path;
use std::process::Command;

/// The binary under test.
const BIN: &str = env!("CARGO_BIN_EXE_peridigm");

const YAML: &str = r#"#{UI = 1.0e-4}   # displacement at the end of the ramp
#{TI = 2.0e-5}   # time at the end of the ramp
#{VINFTY = 2.0}  # velocity after the ramp
#{RHO = 7800}
#{N = 6}
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: {N}.0
      Y Length: 3.0
      Z Length: 3.0
      Number Points X: {N}
      Number Points Y: 3
      Number Points Z: 3
  Materials:
    Steel:
      Material Model: "Elastic"
      Density: {RHO}
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Damage Models:
    Brittle:
      Damage Model: "Critical Stretch"
      Critical Stretch: 0.00002
  Blocks:
    Bar:
      Block Names: "block_1"
      Material: "Steel"
      Damage Model: "Brittle"
      Horizon: {1.5 + 0.25}
  Boundary Conditions:
    Left Node Set: "1 7 13 19 25 31 37 43 49"
    Right Node Set: "6 12 18 24 30 36 42 48 54"
    Ramp:
      Type: "Prescribed Displacement"
      Node Set: "Right Node Set"
      Coordinate: "x"
      Value: " if(t <= {TI})\{ value = {UI}*{TI}^{-1/3}*t^{(1/3)}; \} else\{
        value = {VINFTY}*(t-{TI})+{UI}; \} "
    Swirl:
      Type: "Initial Velocity"
      Node Set: "Left Node Set"
      Coordinate: "y"
      Value: "(2 - 0.5*((z/1.5)-1)^2)*cos(atan2(y,x))"
    Gravity:
      Type: "Body Force"
      Node Set: "Full Domain"
      Coordinate: "z"
      Value: "-9.81*{RHO}"
  Solver:
    Final Time: 5.0e-5
    Verlet:
      Fixed dt: 1.0e-6
  Output:
    Output Filename: "bar"
    Output Frequency: 10
    Output Variables:
      Displacement: true
      Velocity: true
      Damage: true
      Dilatation: true
"#;

const XML: &str = r#"<ParameterList>
  <ParameterList name="Discretization">
    <Parameter name="Type" type="string" value="PdQuickGrid"/>
    <Parameter name="NeighborhoodType" type="string" value="Spherical"/>
    <ParameterList name="TensorProduct3DMeshGenerator">
      <Parameter name="X Origin" type="double" value="0.0"/>
      <Parameter name="Y Origin" type="double" value="0.0"/>
      <Parameter name="Z Origin" type="double" value="0.0"/>
      <Parameter name="X Length" type="double" value="6.0"/>
      <Parameter name="Y Length" type="double" value="3.0"/>
      <Parameter name="Z Length" type="double" value="3.0"/>
      <Parameter name="Number Points X" type="int" value="6"/>
      <Parameter name="Number Points Y" type="int" value="3"/>
      <Parameter name="Number Points Z" type="int" value="3"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Materials">
    <ParameterList name="Steel">
      <Parameter name="Material Model" type="string" value="Elastic"/>
      <Parameter name="Density" type="double" value="7800.0"/>
      <Parameter name="Bulk Modulus" type="double" value="130.0e9"/>
      <Parameter name="Shear Modulus" type="double" value="78.0e9"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Damage Models">
    <ParameterList name="Brittle">
      <Parameter name="Damage Model" type="string" value="Critical Stretch"/>
      <Parameter name="Critical Stretch" type="double" value="2.0e-5"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Blocks">
    <ParameterList name="Bar">
      <Parameter name="Block Names" type="string" value="block_1"/>
      <Parameter name="Material" type="string" value="Steel"/>
      <Parameter name="Damage Model" type="string" value="Brittle"/>
      <Parameter name="Horizon" type="double" value="1.75"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Boundary Conditions">
    <Parameter name="Left Node Set" type="string" value="1 7 13 19 25 31 37 43 49"/>
    <Parameter name="Right Node Set" type="string" value="6 12 18 24 30 36 42 48 54"/>
    <ParameterList name="Ramp">
      <Parameter name="Type" type="string" value="Prescribed Displacement"/>
      <Parameter name="Node Set" type="string" value="Right Node Set"/>
      <Parameter name="Coordinate" type="string" value="x"/>
      <Parameter name="Value" type="string" value="if(t &lt;= 2.0e-5)\{ value = 1.0e-4*2.0e-5^(-1/3)*t^(1/3); \} else\{ value = 2.0*(t-2.0e-5)+1.0e-4; \}"/>
    </ParameterList>
    <ParameterList name="Swirl">
      <Parameter name="Type" type="string" value="Initial Velocity"/>
      <Parameter name="Node Set" type="string" value="Left Node Set"/>
      <Parameter name="Coordinate" type="string" value="y"/>
      <Parameter name="Value" type="string" value="(2 - 0.5*((z/1.5)-1)^2)*cos(atan2(y,x))"/>
    </ParameterList>
    <ParameterList name="Gravity">
      <Parameter name="Type" type="string" value="Body Force"/>
      <Parameter name="Node Set" type="string" value="Full Domain"/>
      <Parameter name="Coordinate" type="string" value="z"/>
      <Parameter name="Value" type="string" value="-9.81*7800"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Solver">
    <Parameter name="Final Time" type="double" value="5.0e-5"/>
    <ParameterList name="Verlet">
      <Parameter name="Fixed dt" type="double" value="1.0e-6"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Output">
    <Parameter name="Output Filename" type="string" value="bar"/>
    <Parameter name="Output Frequency" type="int" value="10"/>
    <ParameterList name="Output Variables">
      <Parameter name="Displacement" type="bool" value="true"/>
      <Parameter name="Velocity" type="bool" value="true"/>
      <Parameter name="Damage" type="bool" value="true"/>
      <Parameter name="Dilatation" type="bool" value="true"/>
    </ParameterList>
  </ParameterList>
</ParameterList>
"#;

const FREE: &str = r#"# The same bar in the free format
#{UI = 1.0e-4}   # displacement at the end of the ramp
#{TI = 2.0e-5}   # time at the end of the ramp
#{VINFTY = 2.0}  # velocity after the ramp
#{RHO = 7800}
#{N = 6}
Discretization
  Type "PdQuickGrid"
  NeighborhoodType "Spherical"
  TensorProduct3DMeshGenerator
    X Origin 0.0
    Y Origin 0.0
    Z Origin 0.0
    X Length {N}.0
    Y Length 3.0
    Z Length 3.0
    Number Points X {N}
    Number Points Y 3
    Number Points Z 3
Materials
  Steel
    Material Model "Elastic"
    Density {RHO}
    Bulk Modulus 130.0e9
    Shear Modulus 78.0e9
Damage Models
  Brittle
    Damage Model "Critical Stretch"
    Critical Stretch 2.0e-5
Blocks
  Bar
    Block Names "block_1"
    Material "Steel"
    Damage Model "Brittle"
    Horizon 1.75
Boundary Conditions
  Left Node Set "1 7 13 19 25 31 37 43 49"
  Right Node Set "6 12 18 24 30 36 42 48 54"
  Ramp
    Type "Prescribed Displacement"
    Node Set "Right Node Set"
    Coordinate "x"
    Value " if(t <= {TI})\{ value = {UI}*{TI}^{-1/3}*t^{(1/3)}; \} else\{ value = {VINFTY}*(t-{TI})+{UI}; \} "
  Swirl
    Type "Initial Velocity"
    Node Set "Left Node Set"
    Coordinate "y"
    Value "(2 - 0.5*((z/1.5)-1)^2)*cos(atan2(y,x))"
  Gravity
    Type "Body Force"
    Node Set "Full Domain"
    Coordinate "z"
    Value "-9.81*{RHO}"
Solver
  Final Time 5.0e-5
  Verlet
    Fixed dt 1.0e-6
Output
  Output Filename "bar"
  Output Frequency 10
  Output Variables
    Displacement true
    Velocity true
    Damage true
    Dilatation true
"#;

/// Runs `peridigm args` in `dir` with a fixed QA clock; panics with stderr on failure.
fn peridigm(dir: &Path, args: &[&str]) -> Vec<u8> {
    let out = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .env("SOURCE_DATE_EPOCH", "1700000000")
        .output()
        .expect("the binary starts");
    assert!(
        out.status.success(),
        "peridigm {args:?} failed ({}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// Writes `deck` as `name` into a fresh folder, runs it there and returns the output bytes.
fn run(name: &str, deck: &str) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(name), deck).unwrap();
    peridigm(dir.path(), &[name]);
    std::fs::read(dir.path().join("bar.e")).unwrap()
}

/// `peridigm convert` of `deck` (written as `name`) to YAML.
fn converted(name: &str, deck: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(name), deck).unwrap();
    String::from_utf8(peridigm(dir.path(), &["convert", name, "--to", "yaml"])).unwrap()
}

#[test]
fn yaml_xml_and_free_format_give_byte_identical_output() {
    let yaml = run("bar.yaml", YAML);
    let xml = run("bar.xml", XML);
    let free = run("bar.peridigm", FREE);
    let from_xml = run("from_xml.yaml", &converted("bar.xml", XML));
    let free_yaml = converted("bar.peridigm", FREE);
    // The free-format deck's whole-number variables stay substitutions in its YAML.
    assert!(
        free_yaml.contains("\n      Density: {7800}\n"),
        "{free_yaml}"
    );
    let from_free = run("from_free.yaml", &free_yaml);
    assert!(yaml.len() > 10_000, "{} bytes", yaml.len());
    for (what, bytes) in [
        ("XML", &xml),
        ("free format", &free),
        ("converted XML", &from_xml),
        ("converted free format", &from_free),
    ] {
        assert!(bytes == &yaml, "{what} output differs from the YAML deck's");
    }
    // The run did something: the ramp moved the right face, the swirl and gravity the rest.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bar.e"), &yaml).unwrap();
    let file = peridigm::exodus::read_exodus(&dir.path().join("bar.e")).unwrap();
    assert_eq!(file.times.len(), 6);
    assert_eq!(file.qa_records[0][2..], ["11/14/23", "22:13:20"]);
    let var = |name: &str| {
        let k = file.nodal_var_names.iter().position(|n| n == name).unwrap();
        file.nodal_var(5, k)
    };
    // Point 6 is on the right face; the prescribed ramp moved it by about g(t) - g(0).
    let ux = var("DisplacementX");
    let g = 2.0 * (5.0e-5 - 2.0e-5) + 1.0e-4;
    assert!((ux[5] - g).abs() < 1e-3 * g, "{} vs {g}", ux[5]);
    assert!(var("VelocityY")[0] != 0.0 && var("VelocityZ")[2] < 0.0);
}
