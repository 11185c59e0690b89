//! Builds the test user material routines of `tests/user_material/` (C, with the system's `cc`)
//! into shared libraries for `User Correspondence` decks.
use std::path::{Path, PathBuf};
use std::process::Command;

/// Compiles `tests/user_material/<name>.c` into `<target tmp>/user_material/lib<name>.so`
/// and returns its path. Each test binary compiles into a file of its own and renames it into
/// place, so concurrent builds never leave a half-written library.
///
/// # Errors
/// `cc` is missing or fails; the message has its output.
pub fn build(name: &str) -> Result<PathBuf, String> {
    let source_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/user_material");
    let out_dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("user_material");
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let library = out_dir.join(format!("lib{name}.so"));
    let partial = out_dir
        .join(format!(
            "lib{name}.{}.{:?}.so.part",
            std::process::id(),
            std::thread::current().id()
        ))
        .to_string_lossy()
        .replace(['(', ')'], "");
    let output = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()))
        .args(["-shared", "-fPIC", "-O2", "-ffp-contract=off", "-o"])
        .arg(&partial)
        .arg(source_dir.join(format!("{name}.c")))
        .output()
        .map_err(|e| format!("cannot run cc: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "cc failed on {name}.c: {}",
            String::from_utf8_lossy(&output.stderr)
        ));
    }
    std::fs::rename(&partial, &library).map_err(|e| format!("{}: {e}", library.display()))?;
    Ok(library)
}
