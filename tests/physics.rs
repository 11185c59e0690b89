//! Physics checks of the LPS (`Elastic`) and PMB (`Elastic Bond Based`) models, the Verlet
//! integrator and the output path, each against an analytic value with a stated tolerance.
//!
//! Every test runs a deck of `tests/decks/` through the library (`parse_yaml` →
//! `Simulation::prepare` → `run`) into a temporary directory and reads the Exodus output back.
//! All decks use PdQuickGrid unit cells (Δ = 1 m, V = 1 m³) and the steel constants of
//! Compression_2x1x1 (ρ = 7800 kg/m³, K = 130 GPa, G = 78 GPa), which the tests read from the
//! decks.
//!
//! Notation: ξ = X_j − X_i (a lattice offset o times Δ), ζ = |ξ|, n = ξ/ζ, δ the horizon,
//! m = Σ_j ζ² V_j (ω = 1), θ the dilatation, α = 15G/m, t_ij the scalar force state
//! (spec §3.1).
use std::path::{Path, PathBuf};

use components::DVec3;
use components::bonds::BondFamily;
use peridigm::deck::ParamList;
use peridigm::exodus::{ExodusFile, read_exodus};
use peridigm::run::Simulation;

/// Folder of the decks these tests run.
const DECKS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/decks");

/// ε of the stretch decks: the factor in their `Value: "1.0e-3*x"` (and `y`, `z`).
const STRETCH: f64 = 1.0e-3;

/// A deck of `tests/decks`, parsed.
fn load(name: &str) -> ParamList {
    let path = Path::new(DECKS).join(name);
    let text = std::fs::read_to_string(&path).expect("deck is readable");
    peridigm::deck::parse_yaml(&text, &path).expect("deck parses")
}

/// Prepares and runs `name`; returns the simulation (its world holds the final state), the
/// deck and the Exodus file it wrote. The temporary directory is gone when this returns; the
/// file has been read into memory.
fn run(name: &str) -> (Simulation, ParamList, ExodusFile) {
    let deck = load(name);
    let out = tempfile::tempdir().expect("temporary directory");
    let mut sim = Simulation::prepare(&deck, Path::new(DECKS), out.path()).expect("deck prepares");
    let summary = sim.run(&mut |_| {}).expect("run succeeds");
    let path: &PathBuf = &summary.outputs[0].0;
    let exo = read_exodus(path).expect("output reads back");
    (sim, deck, exo)
}

/// A number from the deck, by its list path.
fn deck_f64(deck: &ParamList, path: &[&str]) -> f64 {
    let (key, lists) = path.split_last().expect("non-empty path");
    let mut list = deck;
    for l in lists {
        list = list.req_sublist(l).expect("deck list exists");
    }
    list.req_f64(key).expect("deck number exists")
}

/// Density ρ and bulk modulus K of the decks' one material, `Steel`.
fn steel(deck: &ParamList) -> (f64, f64) {
    let m = |k: &str| deck_f64(deck, &["Materials", "Steel", k]);
    (m("Density"), m("Bulk Modulus"))
}

/// Shear modulus G of `Steel` (LPS decks only).
fn shear_modulus(deck: &ParamList) -> f64 {
    deck_f64(deck, &["Materials", "Steel", "Shear Modulus"])
}

/// The horizon of `block_1`, in cells (Δ = 1 in every deck).
fn horizon(deck: &ParamList) -> f64 {
    deck_f64(deck, &["Blocks", "Block", "Horizon"])
}

/// (X, Y, Z) lengths of the PdQuickGrid box.
fn box_lengths(deck: &ParamList) -> [f64; 3] {
    let g = |k: &str| deck_f64(deck, &["Discretization", "TensorProduct3DMeshGenerator", k]);
    [g("X Length"), g("Y Length"), g("Z Length")]
}

/// The neighbourhood of an interior point of a unit-cell PdQuickGrid with `Spherical`
/// neighbourhoods: every integer offset o ≠ 0 with |o|² − δ² < 0 (strict, spec §1.1).
fn lattice_offsets(delta: f64) -> Vec<DVec3> {
    let n = delta.ceil() as i32;
    let mut out = Vec::new();
    for i in -n..=n {
        for j in -n..=n {
            for k in -n..=n {
                let o = DVec3::new(i as f64, j as f64, k as f64);
                if o != DVec3::ZERO && o.length_squared() - delta * delta < 0.0 {
                    out.push(o);
                }
            }
        }
    }
    out
}

/// Distance from a point of the box [0, L] (origin 0 in every deck) to its nearest face.
fn distance_to_surface(x: [f64; 3], lengths: [f64; 3]) -> f64 {
    (0..3)
        .map(|d| x[d].min(lengths[d] - x[d]))
        .fold(f64::INFINITY, f64::min)
}

/// Index of an output variable by name.
fn var(names: &[String], name: &str) -> usize {
    names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("{name} not in {names:?}"))
}

/// The nodal vector `name` (X, Y, Z) of frame `step`.
fn nodal_vector(exo: &ExodusFile, step: usize, name: &str) -> Vec<DVec3> {
    let c = |s: &str| exo.nodal_values(step, var(&exo.nodal_var_names, &format!("{name}{s}")));
    let (x, y, z) = (c("X"), c("Y"), c("Z"));
    (0..exo.num_nodes())
        .map(|i| DVec3::new(x[i], y[i], z[i]))
        .collect()
}

/// The element scalar `name` of frame `step` (one block: every element holds it).
fn element_scalar(exo: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    exo.element_var(step, var(&exo.element_var_names, name))
        .into_iter()
        .map(|v| v.expect("the block holds the variable"))
        .collect()
}

/// Lattice sums of the interior neighbourhood for unit cells (V_j = 1): m = Σ ζ²,
/// L4 = Σ ξ_x⁴/ζ² (= m/5 for an isotropic neighbourhood), and ζ_max.
fn lattice_sums(delta: f64) -> (f64, f64, f64) {
    let offs = lattice_offsets(delta);
    let m: f64 = offs.iter().map(|o| o.length_squared()).sum();
    let l4: f64 = offs.iter().map(|o| o.x.powi(4) / o.length_squared()).sum();
    let zeta_max = offs.iter().map(|o| o.length()).fold(0.0, f64::max);
    (m, l4, zeta_max)
}

/// What [`check_stretch`] measured.
struct StretchReport {
    /// max |f|/F_b over the points farther than 2δ from every face.
    force_ratio: f64,
    /// max |θ − θ₀| over the checked points.
    dilatation_error: f64,
    /// max |W − W₀|/W₀ over the checked points.
    energy_error: f64,
}

/// The analytic values a stretch deck is checked against.
struct StretchExpectation {
    /// F_b, the largest single bond term |t V| of the force-density sum.
    bond_force: f64,
    /// θ₀.
    theta0: f64,
    /// Allowed |θ − θ₀|.
    theta_tol: f64,
    /// Whether θ and W are checked on every point (else: farther than δ from the surface).
    everywhere: bool,
    /// W₀.
    w0: f64,
    /// Allowed |W − W₀|/W₀.
    w_rel: f64,
}

/// Frame 0 of a stretch deck: |f| ≤ 1e-9 F_b on points farther than 2δ from every face,
/// |θ − θ₀| ≤ `theta_tol` and |W − W₀| ≤ `w_rel` W₀ on every point or on those farther than δ
/// from every face; m equals the lattice sum farther than δ from every face.
fn check_stretch(
    exo: &ExodusFile,
    lengths: [f64; 3],
    delta: f64,
    e: &StretchExpectation,
) -> StretchReport {
    let StretchExpectation {
        bond_force,
        theta0,
        theta_tol,
        everywhere,
        w0,
        w_rel,
    } = *e;
    // Frame 0 only: Final Time = Initial Time gives no step (spec §6.2, N = 0).
    assert_eq!(exo.times, vec![0.0], "one frame, at the initial time");
    let f = nodal_vector(exo, 0, "Force_Density");
    let theta = element_scalar(exo, 0, "Dilatation");
    let m = element_scalar(exo, 0, "Weighted_Volume");
    let w = element_scalar(exo, 0, "Stored_Elastic_Energy_Density");
    let (m_lattice, _, _) = lattice_sums(delta);
    let mut report = StretchReport {
        force_ratio: 0.0,
        dilatation_error: 0.0,
        energy_error: 0.0,
    };
    let (mut deep, mut checked) = (0, 0);
    for (i, x) in exo.coords.iter().enumerate() {
        let d = distance_to_surface(*x, lengths);
        if d > delta {
            // A full neighbourhood: m is the lattice sum (integers, exact in f64).
            assert_eq!(m[i], m_lattice, "weighted volume of point {i} at {x:?}");
        }
        // f_i = Σ_j (t_ij + t_ji) M V_j involves θ_j and m_j of the neighbours, which are
        // those of a full neighbourhood only when i is farther than 2δ from the surface.
        if d > 2.0 * delta {
            deep += 1;
            report.force_ratio = report.force_ratio.max(f[i].length() / bond_force);
        }
        if everywhere || d > delta {
            checked += 1;
            report.dilatation_error = report.dilatation_error.max((theta[i] - theta0).abs());
            report.energy_error = report.energy_error.max((w[i] - w0).abs() / w0);
        }
    }
    assert!(
        deep > 0 && checked > 0,
        "{deep} deep, {checked} checked points"
    );
    println!(
        "max |f|/F_b = {:e} over {deep} points (F_b = {bond_force:e}); max |θ − {theta0:e}| = {:e} \
         over {checked} points (tolerance {theta_tol:e}); max |W − W₀|/W₀ = {:e} (W₀ = {w0:e}, \
         tolerance {w_rel:e})",
        report.force_ratio, report.dilatation_error, report.energy_error
    );
    assert!(
        report.force_ratio <= 1.0e-9,
        "interior force density {} F_b, expected ≤ 1e-9 F_b",
        report.force_ratio
    );
    assert!(
        report.dilatation_error <= theta_tol,
        "dilatation off by {}, tolerance {theta_tol}",
        report.dilatation_error
    );
    assert!(
        report.energy_error <= w_rel,
        "energy density off by {} relative, tolerance {w_rel}",
        report.energy_error
    );
    report
}

/// (a) u = εX. Every bond stretches by e = |(1+ε)ξ| − ζ = εζ exactly, so for every point,
/// surface points included, θ = 3/m Σ ζ (εζ) V = 3ε, e^d = e − θζ/3 = 0 and
/// t_ij = 3Kθζ/m_i (spec §3.1). The largest single bond term of the force-density sum is
/// then F_b = t V = 9Kεζ_max V/m (ζ_max = 3Δ for δ = 3.015Δ, m = 708 Δ⁵). The true volume
/// change (1+ε)³ − 1 = 3ε + 3ε² + ε³ differs from the linear 3ε by 3ε² + O(ε³), so the
/// dilatation must match 3ε within 3ε² (measured: round-off only). The energy density is
/// W = ½Kθ² = ½K(3ε)² up to round-off (1e-9 relative). An interior point (farther than 2δ
/// from the surface) sees neighbours with identical m and θ, the force states of ξ and −ξ
/// cancel, so f = 0 up to round-off: ≤ 1e-9 F_b.
#[test]
fn lps_isotropic_stretch_has_no_interior_force_and_dilatation_three_eps() {
    let (_sim, deck, exo) = run("lps_isotropic_stretch.yaml");
    let (_, k) = steel(&deck);
    let delta = horizon(&deck);
    let (m, _, zeta_max) = lattice_sums(delta);
    let eps = STRETCH;
    // V = 1 (unit cells).
    let bond_force = 9.0 * k * eps * zeta_max / m;
    let theta0 = 3.0 * eps;
    check_stretch(
        &exo,
        box_lengths(&deck),
        delta,
        &StretchExpectation {
            bond_force,
            theta0,
            theta_tol: 3.0 * eps * eps,
            everywhere: true,
            w0: 0.5 * k * theta0 * theta0,
            w_rel: 1.0e-9,
        },
    );
}

/// (a) u_x = εx. e = ζ(√(1 + (2ε+ε²)n_x²) − 1) = εζn_x² + ε²ζ(n_x² − n_x⁴)/2 + O(ε³), and
/// 0 ≤ n_x² − n_x⁴ ≤ ¼. For a point farther than δ from the surface the neighbourhood has
/// the lattice's cubic symmetry, so Σ ξ_x² V = m/3 and θ = ε + r with
/// |r| ≤ 3/m Σ ζ (ε²ζ/8) V = 3ε²/8 (the tolerance; the exact volume change is ε).
/// The largest bond term, for n = (1, 0, 0) and ζ = ζ_max: t = θ(3K/m − α/3)ζ + αe
/// = εζ_max(3K + 10G)/m, F_b = t V. To first order
/// W = ½Kε² + ½α Σ ζ²(n_x² − ⅓)² ε² V = ½ε²[K + α(L4 − m/9)], L4 = Σ ξ_x⁴/ζ² V, which is
/// ½(K + 4G/3)ε² for an isotropic neighbourhood (L4 = m/5); the O(ε²) terms of e change Σ
/// (e^d)² by at most 2√(Σ e_d0²·Σ r²) + Σ r² with |r| ≤ ε²ζ/4 (Cauchy–Schwarz), i.e. by
/// ≤ 1.7ε relative here: tolerance 2ε.
#[test]
fn lps_uniaxial_stretch_has_no_interior_force_and_dilatation_eps() {
    let (_sim, deck, exo) = run("lps_uniaxial_stretch.yaml");
    let (_, k) = steel(&deck);
    let g = shear_modulus(&deck);
    let delta = horizon(&deck);
    let (m, l4, zeta_max) = lattice_sums(delta);
    let eps = STRETCH;
    let alpha = 15.0 * g / m;
    // V = 1 (unit cells).
    let bond_force = eps * zeta_max * (3.0 * k + 10.0 * g) / m;
    let w0 = 0.5 * eps * eps * (k + alpha * (l4 - m / 9.0));
    let report = check_stretch(
        &exo,
        box_lengths(&deck),
        delta,
        &StretchExpectation {
            bond_force,
            theta0: eps,
            theta_tol: 3.0 * eps * eps / 8.0,
            everywhere: false,
            w0,
            w_rel: 2.0 * eps,
        },
    );
    // The discrete neighbourhood of δ = 3.015Δ is not isotropic to fourth order
    // (L4 = 0.927 m/5): the uniaxial-strain modulus 2W/ε² is below K + 4G/3. Documented,
    // not asserted: it is a property of the model on this lattice, not of the code.
    println!(
        "uniaxial-strain modulus 2W₀/ε² = {:e} = {:.5} (K + 4G/3); L4/(m/5) = {:.5}; W error {:e}",
        2.0 * w0 / (eps * eps),
        2.0 * w0 / (eps * eps) / (k + 4.0 * g / 3.0),
        l4 / (m / 5.0),
        report.energy_error
    );
}

/// Peak position of a positive pulse sampled at unit spacing: the parabola through the
/// logarithms of the three samples around the largest one (exact for a Gaussian).
fn peak_position(x: &[f64], u: &[f64]) -> f64 {
    let i = (1..u.len() - 1)
        .max_by(|&a, &b| u[a].total_cmp(&u[b]))
        .expect("at least three samples");
    let (a, b, c) = (u[i - 1].ln(), u[i].ln(), u[i + 1].ln());
    x[i] + 0.5 * (a - c) / (a - 2.0 * b + c) * (x[i + 1] - x[i])
}

/// Least-squares slope of y against x.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// (b) A right-going Gaussian pulse u_x = A g(x − c_p t), g = exp(−((x − x0)/w)²), w = 6Δ,
/// started with u = A g and v = −c_p A g' (deck `lps_plane_wave.yaml`), in a block 41Δ wide
/// in y and z. On the central line the motion is that of a plane wave until the release
/// from the free lateral faces arrives: the faces disturb a layer 2δ deep at t = 0, which
/// reaches the axis at (20.5Δ − 2δ)/c_p; the peak is tracked (log-parabola, sub-cell) on
/// every output frame before 0.9 of that time and its speed fitted by least squares.
/// Expected: c_p = √((K + 4G/3)/ρ) = 5477.2 m/s within 3 %.
///
/// Why δ = 1.5Δ: on a cubic lattice the long-wave longitudinal modulus of LPS is the
/// uniaxial-strain modulus M = K + α(L4 − m/9) = K + 15G(L4/m − 1/9), L4 = Σ ξ_x⁴/ζ² V,
/// which is K + 4G/3 only when L4 = m/5 as for a continuous sphere. The 18-neighbour sphere
/// of δ = 1.5Δ has L4 = 6 = m/5 exactly (m = 30), so its only error is dispersion;
/// δ = 3.015Δ has L4 = 0.927 m/5 and a long-wave speed of √0.927 = 0.963 c_p, outside 3 %
/// (the model on this lattice, not the code; see `lps_uniaxial_stretch_*`). The linearised
/// lattice dispersion relation of a plane wave along x,
/// ρω² = (3K/m − α/3)(3/m)S² + 2α Σ n_x²(1 − cos kξ_x)V with S = Σ ξ_x sin(kξ_x) V, summed
/// over this pulse's spectrum, predicts a peak speed of 0.993 c_p for δ = 1.5Δ, w = 6Δ.
#[test]
fn lps_plane_wave_travels_at_p_wave_speed() {
    let (sim, deck, exo) = run("lps_plane_wave.yaml");
    let (rho, k) = steel(&deck);
    let g = shear_modulus(&deck);
    let c_p = ((k + 4.0 * g / 3.0) / rho).sqrt();
    let delta = horizon(&deck);
    let [_, ly, lz] = box_lengths(&deck);
    let (yc, zc) = (ly / 2.0, lz / 2.0);
    // The lateral release reaches the axis at (half width − 2δ)/c_p; keep 10 % margin.
    let half_width = yc.min(zc);
    let t_clean = 0.9 * (half_width - 2.0 * delta) / c_p;
    assert!(
        sim.plan().final_time >= t_clean,
        "the run covers the clean window"
    );
    // The central line y = z = 20.5 (cell centres (j + ½)Δ with j = 20), in x order.
    let mut line: Vec<usize> = (0..exo.num_nodes())
        .filter(|&i| {
            let c = exo.coords[i];
            (c[1] - yc).abs() < 1e-9 && (c[2] - zc).abs() < 1e-9
        })
        .collect();
    line.sort_by(|&a, &b| exo.coords[a][0].total_cmp(&exo.coords[b][0]));
    let xs: Vec<f64> = line.iter().map(|&i| exo.coords[i][0]).collect();
    // One point per x cell on the axis (Δ = 1, so the X Length is the cell count).
    assert_eq!(xs.len() as f64, box_lengths(&deck)[0], "axis points");
    let ux = var(&exo.nodal_var_names, "DisplacementX");
    let (mut ts, mut peaks) = (Vec::new(), Vec::new());
    for (step, &t) in exo.times.iter().enumerate() {
        if t > t_clean {
            break;
        }
        let all = exo.nodal_values(step, ux);
        let u: Vec<f64> = line.iter().map(|&i| all[i]).collect();
        ts.push(t);
        peaks.push(peak_position(&xs, &u));
    }
    assert!(ts.len() >= 10, "{} frames in the clean window", ts.len());
    let c = slope(&ts, &peaks);
    let error = c / c_p - 1.0;
    println!(
        "pulse speed {c:.2} m/s over {} frames (peak {:.3} → {:.3}), c_p = {c_p:.2} m/s, \
         error {:.3} %",
        ts.len(),
        peaks[0],
        peaks[peaks.len() - 1],
        100.0 * error
    );
    assert!(
        error.abs() < 0.03,
        "pulse speed {c} m/s vs c_p = {c_p} m/s: {:.2} %",
        100.0 * error
    );
}

/// The §6.3 critical time step of an interior point of the unit lattice:
/// Δt = √(2ρ / Σ_j c V_j/ζ), c = 18K/(πδ⁴).
fn critical_time_step(rho: f64, k: f64, delta: f64) -> f64 {
    let c = 18.0 * k / (std::f64::consts::PI * delta.powi(4));
    let sum: f64 = lattice_offsets(delta).iter().map(|o| c / o.length()).sum();
    (2.0 * rho / sum).sqrt()
}

/// Energy history (KE, SE per frame) of an energy deck; checks its plan first: 10,000 steps
/// of a `Fixed dt` at most 0.1 of the critical step, which is the §6.3 value of an interior
/// point (the most bonds, so the smallest step).
fn check_energy_plan(sim: &Simulation, deck: &ParamList) {
    let (rho, k) = steel(deck);
    let plan = sim.plan();
    let expected = critical_time_step(rho, k, horizon(deck));
    let rel = (plan.critical_dt.0 / expected - 1.0).abs();
    // The code sums the same terms in another order: round-off only.
    assert!(
        rel < 1e-12,
        "critical dt {} vs {expected}",
        plan.critical_dt.0
    );
    assert_eq!(plan.steps, 10_000, "10,000 steps");
    assert!(
        plan.dt <= 0.1 * plan.critical_dt.0,
        "dt {} is a safe fraction of {}",
        plan.dt,
        plan.critical_dt.0
    );
}

/// Relative energy error max_n |E_n − E_0| / E_0 and the largest share of E held as strain
/// energy (to show that energy moves between the two).
fn energy_drift(ke: &[f64], se: &[f64]) -> (f64, f64) {
    let e: Vec<f64> = ke.iter().zip(se).map(|(a, b)| a + b).collect();
    let drift = e
        .iter()
        .map(|x| (x - e[0]).abs() / e[0])
        .fold(0.0, f64::max);
    let share = se.iter().zip(&e).map(|(s, e)| s / e).fold(0.0, f64::max);
    (drift, share)
}

/// KE = Σ ½ρV|v|² of every frame.
fn kinetic_energies(exo: &ExodusFile, rho: f64) -> Vec<f64> {
    (0..exo.num_steps())
        .map(|s| {
            let v = nodal_vector(exo, s, "Velocity");
            let vol = element_scalar(exo, s, "Volume");
            v.iter()
                .zip(&vol)
                .map(|(v, vol)| 0.5 * rho * vol * v.length_squared())
                .sum()
        })
        .collect()
}

/// (c) A free, undamaged LPS block (deck `lps_energy.yaml`: 12³ cells, δ = 1.5Δ, smooth
/// initial velocity and shear displacement, no net momentum) conserves
/// E = KE + SE = Σ ½ρV|v|² + Σ `Stored_Elastic_Energy` over 10,000 Verlet steps of
/// Δt = 4e-6 s = 0.047 Δt_crit (about 18 transits of a P wave through the block). The LPS
/// force is the exact gradient of Σ W_i V_i (spec §3.1: ∂W/∂θ terms cancel because
/// Σ ζ e^d V = 0), velocity Verlet is symplectic (no drift), and its energy error oscillates:
/// for a mode of frequency ω it is (ωΔt)²/4 of that mode's strain energy. The slowest mode,
/// ω₁ ≈ πc_p/L = 1.4e3 rad/s for L = 12 m, gives (ω₁Δt)²/4 = 8e-6. Tolerance 1e-4 relative
/// (the brief), over the 101 frames written (every 100 steps).
#[test]
fn lps_energy_is_conserved_over_10000_steps() {
    let (sim, deck, exo) = run("lps_energy.yaml");
    check_energy_plan(&sim, &deck);
    let (rho, _) = steel(&deck);
    let ke = kinetic_energies(&exo, rho);
    let se: Vec<f64> = (0..exo.num_steps())
        .map(|s| {
            element_scalar(&exo, s, "Stored_Elastic_Energy")
                .iter()
                .sum()
        })
        .collect();
    assert_eq!(ke.len(), 101, "frames every 100 steps, 0 to 10,000");
    let (drift, share) = energy_drift(&ke, &se);
    println!(
        "LPS: E0 = {:e} J, max |E − E0|/E0 = {drift:e}, largest strain-energy share {share:.3}",
        ke[0] + se[0]
    );
    assert!(share > 0.2, "energy moves into strain energy ({share})");
    assert!(drift < 1.0e-4, "energy drift {drift:e}, tolerance 1e-4");
}

/// (c) The same block as PMB (`Elastic Bond Based`, deck `pmb_energy.yaml`). Its pair
/// potential: a bond of stretch s = (|η| − ζ)/ζ carries c s per pair (two copies of ½cs,
/// spec §3.2), the derivative in |η| of φ = ½ c s² ζ V_i V_j per pair. So
/// W_i = ½ Σ_j ½ c s² ζ V_j with c = 18K/(πδ⁴), SE = Σ_i W_i V_i, computed here from the
/// bond family and each frame's displacements (the code writes no energy for PMB).
/// PMB fixes ν = 1/4, so G = 0.6K = 78 GPa as in the LPS deck: same waves, same error
/// estimate. Tolerance 1e-4 relative as for LPS.
#[test]
fn pmb_energy_is_conserved_over_10000_steps() {
    let (sim, deck, exo) = run("pmb_energy.yaml");
    check_energy_plan(&sim, &deck);
    let (rho, k) = steel(&deck);
    let c = 18.0 * k / (std::f64::consts::PI * horizon(&deck).powi(4));
    let bonds = sim.world().resource::<BondFamily>();
    let x: Vec<DVec3> = exo.coords.iter().map(|c| DVec3::from_array(*c)).collect();
    let ke = kinetic_energies(&exo, rho);
    let se: Vec<f64> = (0..exo.num_steps())
        .map(|s| {
            let u = nodal_vector(&exo, s, "Displacement");
            let vol = element_scalar(&exo, s, "Volume");
            let y: Vec<DVec3> = x.iter().zip(&u).map(|(x, u)| *x + *u).collect();
            (0..x.len())
                .map(|i| {
                    let w: f64 = bonds
                        .range(i)
                        .map(|b| {
                            let j = bonds.neighbors[b] as usize;
                            let zeta = bonds.length[b];
                            let s = ((y[j] - y[i]).length() - zeta) / zeta;
                            0.25 * c * s * s * zeta * vol[j]
                        })
                        .sum();
                    w * vol[i]
                })
                .sum()
        })
        .collect();
    assert_eq!(ke.len(), 101, "frames every 100 steps, 0 to 10,000");
    let (drift, share) = energy_drift(&ke, &se);
    println!(
        "PMB: E0 = {:e} J, max |E − E0|/E0 = {drift:e}, largest strain-energy share {share:.3}",
        ke[0] + se[0]
    );
    assert!(share > 0.2, "energy moves into strain energy ({share})");
    assert!(drift < 1.0e-4, "energy drift {drift:e}, tolerance 1e-4");
}
