//! The force densities of a run's last frame, read back from its Exodus file (shared by the
//! tests that compare bond forces end to end).
use peridigm::exodus::ExodusFile;

/// `Force_Density` (x, y, z) of every point in the last frame of `e`.
pub fn last_force_densities(e: &ExodusFile) -> Vec<[f64; 3]> {
    let last = e.num_steps() - 1;
    let comp = |c: &str| {
        let k = e.nodal_var_names.iter().position(|n| n == c).unwrap();
        e.nodal_var(last, k)
    };
    let (x, y, z) = (
        comp("Force_DensityX"),
        comp("Force_DensityY"),
        comp("Force_DensityZ"),
    );
    (0..x.len()).map(|i| [x[i], y[i], z[i]]).collect()
}
