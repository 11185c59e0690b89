//! `Time Dependent Critical Stretch` on BondBreakingInitialVelocity's four points (spec §4.3,
//! Users Guide §3.4.3): a constant function reproduces the Critical Stretch gold, and the
//! guide's switching function breaks no bond while s_c = 50 and both bond pairs once s_c drops
//! to 0.015 (their stretch then is about 0.0196, just below the peak 0.019999 of spec §4.1).
mod common;

use std::path::PathBuf;

/// Runs the case's deck with its critical stretch replaced by `function`; returns the output.
fn run(case: &std::path::Path, function: &str) -> (tempfile::TempDir, PathBuf) {
    let deck = std::fs::read_to_string(case.join("BondBreakingInitialVelocity.xml")).unwrap();
    let old = "<Parameter name=\"Damage Model\" type=\"string\" value=\"Critical Stretch\"/>";
    assert!(deck.contains(old));
    let deck = deck
        .replace(old, "<Parameter name=\"Damage Model\" type=\"string\" value=\"Time Dependent Critical Stretch\"/>")
        .replace(
            "<Parameter name=\"Critical Stretch\" type=\"double\" value=\"0.02\"/>",
            &format!("<Parameter name=\"Time Dependent Critical Stretch\" type=\"string\" value=\"{function}\"/>"),
        );
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_xml(&deck, std::path::Path::new("td.xml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .unwrap_or_else(|e| panic!("{e}"));
    sim.run(&mut |_| {}).unwrap();
    let out = dir.path().join("BondBreakingInitialVelocity.e");
    (dir, out)
}

#[test]
fn constant_time_dependent_critical_stretch_reproduces_the_gold() {
    let Some(case) = common::case("BondBreakingInitialVelocity") else {
        return;
    };
    let (_dir, out) = run(&case, "0.02");
    let report = peridigm::compare::compare_files(
        &out,
        &case.join("BondBreakingInitialVelocity_gold.e"),
        &case.join("BondBreakingInitialVelocity.comp"),
        &peridigm::compare::CompareOptions {
            last_step_only: false,
        },
    )
    .unwrap();
    assert!(report.passed, "{report}");
}

#[test]
fn switching_critical_stretch_breaks_bonds_only_after_the_switch() {
    let Some(case) = common::case("BondBreakingInitialVelocity") else {
        return;
    };
    let (_dir, out) = run(
        &case,
        "if(t &lt;= 4.0e-5){ value = 50.0; } else { value = 0.015; }",
    );
    let f = peridigm::exodus::read_exodus(&out).unwrap();
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == "Damage")
        .unwrap();
    for (step, &t) in f.times.iter().enumerate() {
        let d: Vec<f64> = f
            .element_var(step, k)
            .into_iter()
            .map(|v| v.unwrap())
            .collect();
        // Frames every 1e-5; the switch at 4e-5 is frame 4.
        let expected = if step <= 4 { 0.0 } else { 1.0 };
        assert_eq!(d, vec![expected; 4], "t = {t}");
    }
}
