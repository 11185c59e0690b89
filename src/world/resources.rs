//! Resource checks before work (issue 12): the memory a run will need for its points, bonds and
//! output, estimated from the deck before the large arrays are allocated, and compared with the
//! machine's memory. A deck that cannot fit stops at once with the estimate, instead of
//! swapping for an hour or being killed by the kernel's out-of-memory killer halfway through.
//!
//! The estimate is an upper bound of the peak, which is reached at the end of preparation, when
//! the model (`super::Model`) and its copy in the ECS world both exist (a distributed run; a
//! serial run moves the model's bond family, ω and bond damage into the world, issue 24, so
//! its per-bond peak is about 28 bytes lower than the table's):
//!
//! | per point | bytes | what |
//! | --- | --- | --- |
//! | model and world `PointData`, twice | 2 × 60 | position 24, volume, horizon, density, global id 8 each, block 4 |
//! | discretization `Points` | 44 | position 24, volume 8, global id 8, block 4 |
//! | `Kinematics` | 168 | seven 3-vectors |
//! | entities, LPS state, point damage | 80 | four components (40) and entity rows (16); m, θ, φ (24) |
//! | bond family offsets, twice; neighbour-list headers | 56 | 2 × (8 + 8) + 24 |
//! | **state** | **468** | |
//! | output | 300 | one frame's field buffers (about 16 doubles) and a restart capture of the kinematics (168) |
//!
//! | per bond | bytes | what |
//! | --- | --- | --- |
//! | neighbour lists | 4 | dropped once the bond family is built |
//! | model `BondFamily` and influence | 28 | neighbour 4, length 8, reverse 4, incoming 4, ω 8 |
//! | world `BondFamily`, influence, damage N and N+1, bond force state | 52 | 28 + 16 + 8 |
//! | **total** | **84** | |
//!
//! Measured: a 40³ PdQuickGrid with δ = 3.015 (64,000 points, 7.15 M bonds; estimated 7.35 M)
//! is estimated at 666 MB and peaks at 381 MB resident (`ru_maxrss`), because zero-filled
//! arrays that a run never writes (bond damage without a damage model, the incoming-bond list
//! of symmetric families) take no pages. The estimate is what the run may touch, so it can refuse
//! a run that would have fitted only when that run is within about a factor 1.7 of the memory.
//!
//! The machine's memory is the smaller of the physical memory (`MemTotal` in `/proc/meminfo`)
//! and the cgroup limit (`/sys/fs/cgroup/memory.max`), where those exist; elsewhere no check is
//! made. `PERIDIGM_MEMORY_LIMIT` (bytes) replaces it, for shared machines, and
//! [`set_memory_limit`] replaces both within a process (the fuzz targets use it).
use std::sync::atomic::{AtomicU64, Ordering};

use crate::deck::{DeckError, Span};

/// The process-wide limit set by [`set_memory_limit`]; 0 when none is set.
static LIMIT_OVERRIDE: AtomicU64 = AtomicU64::new(0);

/// Makes every later check of this process compare with `bytes` instead of the machine's
/// memory (`0` restores the machine's).
pub fn set_memory_limit(bytes: u64) {
    LIMIT_OVERRIDE.store(bytes, Ordering::SeqCst);
}

/// Bytes of run state per point (see the module docs).
pub const BYTES_PER_POINT: u64 = 468;
/// Bytes of output buffers per point (see the module docs).
pub const OUTPUT_BYTES_PER_POINT: u64 = 300;
/// Bytes per (directed) bond (see the module docs).
pub const BYTES_PER_BOND: u64 = 84;

/// Environment variable that replaces the machine's memory in the check (bytes).
pub const MEMORY_LIMIT_VAR: &str = "PERIDIGM_MEMORY_LIMIT";

/// What a run will hold in memory, before it is allocated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemoryEstimate {
    /// Number of points (a float: a deck may ask for more than any integer type holds).
    pub points: f64,
    /// Number of directed bonds.
    pub bonds: f64,
}

impl MemoryEstimate {
    /// Bytes for the points' state.
    pub fn point_bytes(&self) -> f64 {
        self.points * BYTES_PER_POINT as f64
    }

    /// Bytes for the bonds.
    pub fn bond_bytes(&self) -> f64 {
        self.bonds * BYTES_PER_BOND as f64
    }

    /// Bytes for the output buffers.
    pub fn output_bytes(&self) -> f64 {
        self.points * OUTPUT_BYTES_PER_POINT as f64
    }

    /// Bytes in total.
    pub fn total_bytes(&self) -> f64 {
        self.point_bytes() + self.bond_bytes() + self.output_bytes()
    }

    /// The estimate of a PdQuickGrid of `points` cells of volume `cell_volume`, each bonded to
    /// the cells of its neighbourhood box of `box_cells` cells (itself included), or, with
    /// `Spherical`, to those inside the horizon ball (about (4/3)πδ³ / cell volume of them).
    pub fn quick_grid(
        points: f64,
        box_cells: f64,
        horizon: f64,
        cell_volume: f64,
        spherical: bool,
    ) -> Self {
        let mut per_point = (box_cells - 1.0).max(0.0);
        if spherical {
            per_point =
                per_point.min(4.0 / 3.0 * std::f64::consts::PI * horizon.powi(3) / cell_volume);
        }
        MemoryEstimate {
            points,
            bonds: points * per_point.min((points - 1.0).max(0.0)),
        }
    }

    /// The estimate for a point cloud before its neighbour search: point i has about
    /// (4/3)πδ_i³ / V_i neighbours, at most n − 1.
    pub fn point_cloud(volume: &[f64], horizon: &[f64]) -> Self {
        let n = volume.len() as f64;
        let bonds = volume
            .iter()
            .zip(horizon)
            .map(|(&v, &h)| (4.0 / 3.0 * std::f64::consts::PI * h.powi(3) / v).min(n - 1.0))
            .sum();
        MemoryEstimate { points: n, bonds }
    }

    /// Refuses a run that does not fit in the machine's memory ([`memory_limit`]), naming the
    /// deck entry at `span` (`key`) that sets its size.
    ///
    /// # Errors
    /// [`DeckError::Invalid`] with the estimate, its parts and the memory there is.
    pub fn check(&self, span: &Span, key: &str) -> Result<(), DeckError> {
        let Some((limit, source)) = memory_limit() else {
            return Ok(());
        };
        let need = self.total_bytes();
        if need.is_finite() && need <= limit as f64 {
            return Ok(());
        }
        Err(DeckError::invalid(
            span,
            key,
            format!(
                "the run would need about {} of memory ({} points: {} of point data and {} of \
                 output buffers; {} bonds: {}), more than the {} of {source}; use fewer points or \
                 a smaller horizon, or a machine with more memory",
                bytes(need),
                count(self.points),
                bytes(self.point_bytes()),
                bytes(self.output_bytes()),
                count(self.bonds),
                bytes(self.bond_bytes()),
                bytes(limit as f64),
            ),
        ))
    }
}

/// The memory a run may use, and where that number comes from; `None` where it is unknown.
pub fn memory_limit() -> Option<(u64, &'static str)> {
    match LIMIT_OVERRIDE.load(Ordering::SeqCst) {
        0 => {}
        b => return Some((b, "memory this process allows a run")),
    }
    if let Some(v) = std::env::var_os(MEMORY_LIMIT_VAR)
        && let Some(b) = v.to_str().and_then(|s| s.trim().parse::<u64>().ok())
    {
        return Some((b, "memory allowed by PERIDIGM_MEMORY_LIMIT"));
    }
    let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|s| {
        s.lines()
            .find_map(|l| l.strip_prefix("MemTotal:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            .map(|kib| kib * 1024)
    });
    let cgroup = std::fs::read_to_string("/sys/fs/cgroup/memory.max")
        .ok()
        .and_then(|s| s.trim().parse::<u64>().ok());
    match (total, cgroup) {
        (Some(t), Some(c)) if c < t => Some((c, "this process's cgroup memory limit")),
        (Some(t), _) => Some((t, "memory this machine has")),
        (None, Some(c)) => Some((c, "this process's cgroup memory limit")),
        (None, None) => None,
    }
}

/// `1.2 TB`-style size (decimal units).
fn bytes(b: f64) -> String {
    const UNITS: &[&str] = &["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut v = b;
    let mut k = 0;
    while v >= 1000.0 && k + 1 < UNITS.len() {
        v /= 1000.0;
        k += 1;
    }
    if v >= 1000.0 {
        return format!("{b:.1e} B");
    }
    format!("{v:.1} {}", UNITS[k])
}

/// A count written exactly below 10⁹ and as `1.0e12` above.
fn count(n: f64) -> String {
    if n < 1e9 {
        format!("{}", n.round() as u64)
    } else {
        format!("{n:.1e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_written_in_decimal_units() {
        assert_eq!(bytes(999.0), "999.0 B");
        assert_eq!(bytes(1.5e9), "1.5 GB");
        assert_eq!(bytes(8.52e14), "852.0 TB");
        assert_eq!(count(12.0), "12");
        assert_eq!(count(1e12), "1.0e12");
    }

    #[test]
    fn quick_grid_bonds_are_the_box_or_the_ball() {
        // 10 cells of volume 1, box of 27 cells: 26 bonds each without Spherical.
        let e = MemoryEstimate::quick_grid(1000.0, 27.0, 1.0, 1.0, false);
        assert_eq!(e.bonds, 1000.0 * 26.0);
        // With Spherical: (4/3)π·1³ ≈ 4.19 of them.
        let e = MemoryEstimate::quick_grid(1000.0, 27.0, 1.0, 1.0, true);
        assert!((e.bonds / 1000.0 - 4.0 / 3.0 * std::f64::consts::PI).abs() < 1e-12);
        // Never more than n − 1 per point.
        let e = MemoryEstimate::quick_grid(3.0, 27.0, 1.0, 1.0, false);
        assert_eq!(e.bonds, 6.0);
    }

    #[test]
    fn point_cloud_bonds_follow_horizon_and_volume() {
        // δ = 3 cells: (4/3)π·27 ≈ 113.1 neighbours, capped at n − 1 = 9.
        let e = MemoryEstimate::point_cloud(&[1.0; 10], &[3.0; 10]);
        assert_eq!(e.bonds, 90.0);
        let e = MemoryEstimate::point_cloud(&[1.0; 1000], &[3.0; 1000]);
        assert!((e.bonds / 1000.0 - 36.0 * std::f64::consts::PI).abs() < 1e-9);
    }

    #[test]
    fn a_run_larger_than_the_memory_is_refused_with_its_estimate() {
        if memory_limit().is_none() {
            return; // no /proc/meminfo: nothing to compare with
        }
        let span = Span::new(std::path::Path::new("deck.yaml").into(), 7, 5);
        let e = MemoryEstimate::quick_grid(1e12, 125.0, 1.0, 1.0, false);
        let msg = e.check(&span, "Number Points X").unwrap_err().to_string();
        assert!(msg.starts_with("deck.yaml:7:5: invalid value for parameter 'Number Points X'"));
        // 10¹² × (468 + 300) B = 768 TB of points, 1.24e14 bonds × 84 B = 10.4 PB.
        assert!(
            msg.contains("1.0e12 points: 468.0 TB of point data"),
            "{msg}"
        );
        assert!(msg.contains("1.2e14 bonds: 10.4 PB"), "{msg}");
    }
}
