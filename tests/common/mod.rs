//! Shared by the integration tests that read Peridigm's cases.
use std::path::PathBuf;

/// The folder of shared case `name` (under `$PERIDIGM_CASES`, default
/// `../shared/peridigm-cases`), or `None` with a printed note when the cases are absent.
///
/// # Panics
/// When the cases are absent under `CI=true`: CI must run them.
pub fn case(name: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("PERIDIGM_CASES")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../shared/peridigm-cases"
            ))
        });
    let case = dir.join(name);
    if case.is_dir() {
        return Some(case);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "the Peridigm cases are missing at {} (set PERIDIGM_CASES)",
        dir.display()
    );
    eprintln!("skipped: no Peridigm cases at {}", dir.display());
    None
}
