//! The tangent stiffness K = ∂(f V)/∂y of the internal force (spec §6.9): its sparsity from the
//! bond families, the analytic tangent of `Elastic` and `Elastic Bond Based`, and a
//! finite-difference tangent for any material, probed with graph colouring.
//!
//! Every material writes the scalar force state t_b of each bond b = (o → j) it owns, and the
//! bond adds g_b V_j to f_o and −g_b V_o to f_j with g_b = t_b M_b (M the unit vector from y_o
//! to y_j; see `material`). For an ordinary state-based model g_b depends only on the owner's
//! family S_o = {o} ∪ H_o, so K is the sum over owners of dense blocks on S_o: row r couples
//! to S_r and to S_o of every o with r ∈ H_o (two hops). A bond-based model's g_b depends on
//! y_o and y_j only, so its rows couple to one hop.
//!
//! **Finite differences with colouring.** Peridigm builds a one-point problem per point and
//! perturbs each of its degrees of freedom in turn (`Material::computeJacobian`). Here columns
//! p and q get different colours whenever some family S_o holds both, i.e. whenever q is in
//! row p's pattern (a distance-2 colouring of the owner–family graph). Perturbing every point
//! of one colour at once changes each g_b through exactly one perturbed point, so one pair of
//! whole-model force evaluations (±ε, central differences as Peridigm) gives one column of
//! every owner's block: 6 × (number of colours) evaluations in all instead of 6N.
//!
//! Every row is assembled by one task in a fixed order (a gather over the bonds that touch
//! the row point), so the matrix does not depend on the thread count.
use std::sync::Arc;

use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondDamage, BondFamily, BondForces, NO_REVERSE};
use components::point::{Kinematics, PointData};

use super::sparse::{BlockMatrix, BlockPattern};
use crate::influence::BondInfluence;
use crate::material::elastic::LpsState;
use crate::material::{BlockMaterials, MaterialModel};
use crate::par;
use crate::schedule::InternalForceProbe;

/// Whether the model's bond forces depend on the owner's whole family (state-based) or only on
/// the two ends of the bond (bond-based). Unknown models count as state-based.
fn couples_family(model: &MaterialModel) -> bool {
    !matches!(model, MaterialModel::ElasticBondBased(_))
}

/// The bonds b = (o → r) held by other points o that act on point r: the reverse copies of
/// r's own bonds and r's incoming-only bonds, with their owners.
pub(super) fn incoming_bonds(
    bonds: &BondFamily,
    r: usize,
) -> impl Iterator<Item = (usize, usize)> + '_ {
    bonds
        .range(r)
        .filter_map(move |b| {
            let rev = bonds.reverse[b];
            (rev != NO_REVERSE).then(|| (rev as usize, bonds.neighbors[b] as usize))
        })
        .chain(
            bonds
                .incoming(r)
                .iter()
                .map(move |&b| (b as usize, bonds.owner(b as usize))),
        )
}

/// The block sparsity of K (see module docs). `state_based(o)` says whether owner o's bond
/// forces couple its whole family.
pub fn pattern(bonds: &BondFamily, state_based: impl Fn(usize) -> bool) -> BlockPattern {
    let n = bonds.n_points();
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0);
    let mut cols: Vec<u32> = Vec::new();
    let mut row: Vec<u32> = Vec::new();
    let family = |o: usize, row: &mut Vec<u32>| {
        row.push(o as u32);
        row.extend(bonds.neighbors[bonds.range(o)].iter().copied());
    };
    for r in 0..n {
        row.clear();
        family(r, &mut row);
        for (_, o) in incoming_bonds(bonds, r) {
            if state_based(o) {
                family(o, &mut row);
            } else {
                row.push(o as u32);
            }
        }
        row.sort_unstable();
        row.dedup();
        cols.extend_from_slice(&row);
        offsets.push(cols.len());
    }
    BlockPattern { offsets, cols }
}

/// The pattern of the world's bond families and materials.
pub fn pattern_of(world: &World) -> BlockPattern {
    let points = world.resource::<PointData>();
    let mats = world.resource::<BlockMaterials>();
    let bonds = world.resource::<BondFamily>();
    if let Some(two_ring) = two_ring_owners(world) {
        return super::tangent_reach::pattern_with_two_ring(bonds, &two_ring, |o| {
            couples_family(&mats.0[points.block[o] as usize])
        });
    }
    pattern(bonds, |o| couples_family(&mats.0[points.block[o] as usize]))
}

/// Which owners' bond force vectors depend on their two-ring (bond-associated models), or
/// `None` when no owner's do (the pattern and colouring are then the one-family ones).
pub fn two_ring_owners(world: &World) -> Option<Vec<bool>> {
    let points = world.resource::<PointData>();
    let mats = world.resource::<BlockMaterials>();
    let flags: Vec<bool> = (0..points.len())
        .map(|o| {
            crate::material::bond_associated_kinematics::reach(&mats.0[points.block[o] as usize])
                == Some(2)
        })
        .collect();
    flags.iter().any(|&f| f).then_some(flags)
}

/// The colouring the finite-difference tangent of the world needs: [`colouring`], or, with
/// owners that reach their two-ring, one in which every such two-ring holds distinct colours.
pub fn colouring_of(world: &World) -> (Vec<u32>, usize) {
    let bonds = world.resource::<BondFamily>();
    match two_ring_owners(world) {
        Some(two_ring) => colour_rows(&super::tangent_reach::conflict_rows(bonds, &two_ring)),
        None => colouring(bonds),
    }
}

/// A greedy distance-2 colouring of the bond graph: colour[p] is the smallest colour that no
/// point of p's two-hop neighbourhood already has, so no family S_o holds two points of one
/// colour, whatever the material (the finite-difference tangent attributes each bond's change
/// to the one perturbed point of its owner's family). Returns the colours and their number.
pub fn colouring(bonds: &BondFamily) -> (Vec<u32>, usize) {
    colour_rows(&pattern(bonds, |_| true))
}

/// Greedy colouring in which the columns of every row of `pattern` get distinct colours.
pub(crate) fn colour_rows(pattern: &BlockPattern) -> (Vec<u32>, usize) {
    let n = pattern.n_points();
    let mut colour = vec![u32::MAX; n];
    let mut used: Vec<usize> = Vec::new();
    let mut count = 0;
    for p in 0..n {
        let row = &pattern.cols[pattern.offsets[p]..pattern.offsets[p + 1]];
        for &q in row {
            let c = colour[q as usize];
            if c != u32::MAX {
                if used.len() <= c as usize {
                    used.resize(c as usize + 1, usize::MAX);
                }
                used[c as usize] = p;
            }
        }
        let c = (0..)
            .find(|&c| used.get(c).is_none_or(|&m| m != p))
            .unwrap_or(0);
        colour[p] = c as u32;
        count = count.max(c + 1);
    }
    (colour, count)
}

/// Whether [`assemble_analytic`] covers every material of the world.
pub fn analytic_available(world: &World) -> bool {
    world.resource::<BlockMaterials>().0.iter().all(|m| {
        matches!(
            m,
            MaterialModel::Elastic(_) | MaterialModel::ElasticBondBased(_)
        )
    })
}

fn outer(a: DVec3, b: DVec3, s: f64) -> [f64; 9] {
    [
        s * a.x * b.x,
        s * a.x * b.y,
        s * a.x * b.z,
        s * a.y * b.x,
        s * a.y * b.y,
        s * a.y * b.z,
        s * a.z * b.x,
        s * a.z * b.y,
        s * a.z * b.z,
    ]
}

#[inline]
fn add_scaled(dst: &mut [f64; 9], src: &[f64; 9], s: f64) {
    for (d, v) in dst.iter_mut().zip(src) {
        *d += s * v;
    }
}

/// What the analytic tangent reads of the evaluated state, and ∂θ_o/∂y_k = w_ok =
/// (3/m_o)(1−d_ok) ω_ok ζ_ok V_k M_ok of every bond (o → k) of an `Elastic` owner with their
/// sum per owner (∂θ_o/∂y_o = −Σ_k w_ok), computed once per assembly: every row that couples to
/// o reads them (two hops), so computing them in the bond loop repeated each about a family's
/// size times. A bond of zero current length has w = 0 (its M is undefined).
struct Analytic<'a> {
    points: &'a PointData,
    bonds: &'a BondFamily,
    y: &'a [DVec3],
    damage: &'a [f64],
    omega: &'a [f64],
    lps: &'a LpsState,
    mats: &'a BlockMaterials,
    w: Vec<DVec3>,
    w_sum: Vec<DVec3>,
}

/// What an LPS bond b = (o → j) contributes besides the dilatation gradients: g_b's
/// derivative is a M_b ⊗ ∂θ_o/∂y_p for every p of the family, plus `special` = dev M⊗M + t P
/// for y_j (and minus both for y_o).
struct LpsTerms {
    a: f64,
    special: [f64; 9],
}

impl<'a> Analytic<'a> {
    fn new(world: &'a World) -> Self {
        let points = world.resource::<PointData>();
        let bonds = world.resource::<BondFamily>();
        let y = &world.resource::<Kinematics>().current;
        let damage = &world.resource::<BondDamage>().np1;
        let omega = &world.resource::<BondInfluence>().0;
        let lps = world.resource::<LpsState>();
        let mats = world.resource::<BlockMaterials>();
        let mut w = vec![DVec3::ZERO; bonds.neighbors.len()];
        par::for_each_family_mut(&bonds.offsets, &mut w, |o, w_o| {
            let m = lps.weighted_volume.get(o).copied().unwrap_or(0.0);
            if !matches!(mats.0[points.block[o] as usize], MaterialModel::Elastic(_)) || m == 0.0 {
                return;
            }
            for (i, wb) in w_o.iter_mut().enumerate() {
                let bk = bonds.offsets[o] + i;
                let k = bonds.neighbors[bk] as usize;
                let ek = y[k] - y[o];
                let lk = ek.length();
                if lk == 0.0 {
                    continue;
                }
                *wb = 3.0 / m
                    * (1.0 - damage[bk])
                    * omega[bk]
                    * bonds.length[bk]
                    * points.volume[k]
                    * (ek / lk);
            }
        });
        let mut w_sum = vec![DVec3::ZERO; points.len()];
        par::fill_per_point(&mut w_sum, |o| bonds.range(o).map(|bk| w[bk]).sum());
        Analytic {
            points,
            bonds,
            y,
            damage,
            omega,
            lps,
            mats,
            w,
            w_sum,
        }
    }

    /// M_b = η/|η| of bond b = (o → j), |η| and P = (I − M⊗M)/|η| (the derivative of M with
    /// respect to y_j); `None` for a bond of zero length.
    fn geometry(&self, b: usize, o: usize) -> Option<(DVec3, f64, [f64; 9])> {
        let eta = self.y[self.bonds.neighbors[b] as usize] - self.y[o];
        let len = eta.length();
        if len == 0.0 {
            return None;
        }
        let m_dir = eta / len;
        let mut proj = outer(m_dir, m_dir, -1.0 / len);
        for k in 0..3 {
            proj[4 * k] += 1.0 / len;
        }
        Some((m_dir, len, proj))
    }

    /// [`LpsTerms`] of bond b = (o → j) with its geometry; `None` where the owner's weighted
    /// volume is 0 (no force).
    fn lps_terms(
        &self,
        b: usize,
        o: usize,
        (m_dir, len, proj): (DVec3, f64, &[f64; 9]),
        p: &crate::material::elastic::ElasticParams,
    ) -> Option<LpsTerms> {
        let m = self.lps.weighted_volume[o];
        if m == 0.0 {
            return None;
        }
        let (zeta, d, w) = (self.bonds.length[b], self.damage[b], self.omega[b]);
        let alpha = 15.0 * p.shear_modulus / m;
        let c1 = 3.0 * p.bulk_modulus / m - alpha / 3.0;
        let theta = self.lps.dilatation[o];
        let e = len - zeta;
        let t = (1.0 - d) * (w * theta * c1 * zeta + (1.0 - d) * w * alpha * e);
        let dev = (1.0 - d) * (1.0 - d) * w * alpha;
        let mut special = outer(m_dir, m_dir, dev);
        add_scaled(&mut special, proj, t);
        Some(LpsTerms {
            a: (1.0 - d) * w * c1 * zeta,
            special,
        })
    }

    /// ∂g_b/∂y_p for bond b = (o → j) of an analytic model, passed to `emit(p, block)` for
    /// every p it depends on (LPS: Silling et al. 2007 with Peridigm's force state of
    /// `elastic.cxx`; PMB: Silling 2000).
    fn bond_jacobian(&self, b: usize, o: usize, emit: &mut dyn FnMut(usize, &[f64; 9])) {
        let bonds = self.bonds;
        let j = bonds.neighbors[b] as usize;
        let Some((m_dir, len, proj)) = self.geometry(b, o) else {
            return;
        };
        match &self.mats.0[self.points.block[o] as usize] {
            MaterialModel::Elastic(p) => {
                let Some(lt) = self.lps_terms(b, o, (m_dir, len, &proj), p) else {
                    return;
                };
                // ∂θ_o/∂y_k = w_ok, and −Σ_k of those for y_o.
                for bk in bonds.range(o) {
                    let k = bonds.neighbors[bk] as usize;
                    let mut blk = outer(m_dir, self.w[bk], lt.a);
                    if k == j {
                        add_scaled(&mut blk, &lt.special, 1.0);
                    }
                    emit(k, &blk);
                }
                let mut blk = outer(m_dir, self.w_sum[o], -lt.a);
                add_scaled(&mut blk, &lt.special, -1.0);
                emit(o, &blk);
            }
            MaterialModel::ElasticBondBased(p) => {
                let (zeta, d) = (bonds.length[b], self.damage[b]);
                let c = p.micromodulus(self.points.horizon[o]);
                let s = (len - zeta) / zeta;
                let t = 0.5 * (1.0 - d) * c * s;
                let mut blk = outer(m_dir, m_dir, 0.5 * (1.0 - d) * c / zeta);
                add_scaled(&mut blk, &proj, t);
                emit(j, &blk);
                let neg = blk.map(|v| -v);
                emit(o, &neg);
            }
            #[allow(
                unreachable_patterns,
                reason = "models added later have no analytic tangent; they use the FD tangent"
            )]
            _ => {}
        }
    }

    /// Row r's own bonds of an `Elastic` owner, `add(p, block, s)` adding s·block to K_rp:
    /// Σ_b s_b a_b M_b ⊗ w_rk gathers into one vector G before the family loop
    /// (K_rk += G ⊗ w_rk), instead of a family loop per bond.
    fn own_lps_bonds(
        &self,
        r: usize,
        p: &crate::material::elastic::ElasticParams,
        add: &mut dyn FnMut(usize, &[f64; 9], f64),
    ) {
        let bonds = self.bonds;
        let vr = self.points.volume[r];
        let mut g = DVec3::ZERO;
        let mut diagonal = [0.0; 9];
        for b in bonds.range(r) {
            let j = bonds.neighbors[b] as usize;
            let Some((m_dir, len, proj)) = self.geometry(b, r) else {
                continue;
            };
            let Some(lt) = self.lps_terms(b, r, (m_dir, len, &proj), p) else {
                continue;
            };
            let s = vr * self.points.volume[j];
            g += (s * lt.a) * m_dir;
            add(j, &lt.special, s);
            add_scaled(&mut diagonal, &lt.special, -s);
        }
        for bk in bonds.range(r) {
            add(
                bonds.neighbors[bk] as usize,
                &outer(g, self.w[bk], 1.0),
                1.0,
            );
        }
        add(r, &outer(g, self.w_sum[r], -1.0), 1.0);
        add(r, &diagonal, 1.0);
    }
}

/// The analytic tangent at the world's current state (the last model evaluation's dilatation
/// and damage), for worlds where [`analytic_available`] holds.
pub fn assemble_analytic(world: &World, pattern: &Arc<BlockPattern>) -> BlockMatrix {
    let state = Analytic::new(world);
    let (points, bonds) = (state.points, state.bonds);
    let mut k = BlockMatrix::zeros(Arc::clone(pattern));
    let pat = &**pattern;
    par::for_each_family_mut(&pat.offsets, &mut k.values, |r, row| {
        let first = pat.offsets[r];
        let cols = &pat.cols[first..pat.offsets[r + 1]];
        let vr = points.volume[r];
        let mut add = |p: usize, blk: &[f64; 9], s: f64| {
            if let Ok(at) = cols.binary_search(&(p as u32)) {
                add_scaled(&mut row[at], blk, s);
            }
        };
        if let MaterialModel::Elastic(params) = &state.mats.0[points.block[r] as usize] {
            state.own_lps_bonds(r, params, &mut add);
        } else {
            for b in bonds.range(r) {
                let s = vr * points.volume[bonds.neighbors[b] as usize];
                state.bond_jacobian(b, r, &mut |p, blk| add(p, blk, s));
            }
        }
        for (b, o) in incoming_bonds(bonds, r) {
            let s = -vr * points.volume[o];
            state.bond_jacobian(b, o, &mut |p, blk| add(p, blk, s));
        }
    });
    k
}

/// Peridigm's default `Finite Difference Probe Length`: 10⁻⁶ r_min, r_min = min_i (3V_i/4π)^⅓.
pub fn default_probe_length(points: &PointData) -> f64 {
    let r_min = points
        .volume
        .iter()
        .map(|v| (3.0 * v / (4.0 * std::f64::consts::PI)).cbrt())
        .fold(f64::INFINITY, f64::min);
    if r_min.is_finite() {
        1.0e-6 * r_min
    } else {
        1.0e-6
    }
}

/// g_b = t_b M_b for every bond at positions `y`.
fn bond_vectors(bonds: &BondFamily, t: &[f64], y: &[DVec3], g: &mut [DVec3]) {
    par::for_each_family_mut(&bonds.offsets, g, |o, g_o| {
        for (k, gb) in g_o.iter_mut().enumerate() {
            let b = bonds.offsets[o] + k;
            let eta = y[bonds.neighbors[b] as usize] - y[o];
            let l = eta.length();
            *gb = if l == 0.0 || t[b] == 0.0 {
                DVec3::ZERO
            } else {
                t[b] * (eta / l)
            };
        }
    });
}

/// The finite-difference tangent at the world's current state: central differences of the
/// bond force vectors with probe length `epsilon`, every point of one colour of `colours`
/// perturbed at once (see module docs; `colours` must be a distance-2 colouring of the bond
/// graph, such as [`colouring`], or every point its own colour). Velocities are probed with ε/Δt
/// together with positions, as Peridigm does, so rate-dependent models see v = Δu/Δt.
/// Only the materials run (schedule [`InternalForceProbe`]): damage stays as evaluated.
pub fn assemble_finite_difference(
    world: &mut World,
    pattern: &Arc<BlockPattern>,
    colours: &[u32],
    n_colours: usize,
    epsilon: f64,
    dt: f64,
) -> BlockMatrix {
    let n_bonds = world.resource::<BondFamily>().n_bonds();
    let n = colours.len();
    let mut k = BlockMatrix::zeros(Arc::clone(pattern));
    let (y0, v0) = {
        let kin = world.resource::<Kinematics>();
        (kin.current.clone(), kin.velocity.clone())
    };
    let dv = if dt > 0.0 && dt.is_finite() {
        epsilon / dt
    } else {
        0.0
    };
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); n_colours];
    for (p, &c) in colours.iter().enumerate() {
        members[c as usize].push(p as u32);
    }
    let mut g_plus = vec![DVec3::ZERO; n_bonds];
    let mut g_minus = vec![DVec3::ZERO; n_bonds];
    let mut perturbed_of_owner = vec![u32::MAX; n];
    let two_ring = two_ring_owners(world);
    for (c, pts) in members.iter().enumerate() {
        if pts.is_empty() {
            continue;
        }
        {
            let bonds = world.resource::<BondFamily>();
            par::fill_per_point(&mut perturbed_of_owner, |o| {
                if colours[o] as usize == c {
                    return o as u32;
                }
                let in_family = bonds.neighbors[bonds.range(o)]
                    .iter()
                    .copied()
                    .find(|&q| colours[q as usize] as usize == c);
                match (in_family, &two_ring) {
                    (Some(q), _) => q,
                    (None, Some(flags)) if flags[o] => {
                        super::tangent_reach::perturbed_in_two_ring(bonds, colours, c, o)
                    }
                    _ => u32::MAX,
                }
            });
        }
        for d in 0..3 {
            for (sign, g) in [(1.0, &mut g_plus), (-1.0, &mut g_minus)] {
                {
                    let mut kin = world.resource_mut::<Kinematics>();
                    for &p in pts {
                        kin.current[p as usize][d] = y0[p as usize][d] + sign * epsilon;
                        kin.velocity[p as usize][d] = v0[p as usize][d] + sign * dv;
                    }
                }
                world.run_schedule(InternalForceProbe);
                let bonds = world.resource::<BondFamily>();
                let t = &world.resource::<BondForces>().t;
                let y = &world.resource::<Kinematics>().current;
                bond_vectors(bonds, t, y, g);
                // Correspondence bonds carry a vector force state (not along M): add it.
                crate::material::correspondence::add_bond_force_vectors(
                    world.resource::<PointData>(),
                    bonds,
                    &world.resource::<BondInfluence>().0,
                    world.resource::<BlockMaterials>(),
                    world.resource::<crate::material::correspondence::CorrespondenceState>(),
                    y,
                    g,
                );
                // So do the bond-associated models.
                crate::material::bond_associated_kinematics::add_bond_force_vectors(
                    world.resource::<PointData>(),
                    bonds,
                    world.resource::<BlockMaterials>(),
                    world.resource::<crate::material::bond_associated_kinematics::BondAssociatedState>(),
                    g,
                );
                // So do the hypoelastic ones (an owner-family approximation, see there).
                crate::material::hypoelastic::add_bond_force_vectors(
                    world.resource::<PointData>(),
                    bonds,
                    world.resource::<BlockMaterials>(),
                    world.resource::<crate::material::hypoelastic::HypoelasticState>(),
                    g,
                );
                // So do the partial-volume materials (their scalar states are 0).
                crate::material::partial_volume::add_bond_force_vectors(
                    world.resource::<crate::material::partial_volume::PartialVolumeForces>(),
                    g,
                );
            }
            {
                let mut kin = world.resource_mut::<Kinematics>();
                for &p in pts {
                    kin.current[p as usize][d] = y0[p as usize][d];
                    kin.velocity[p as usize][d] = v0[p as usize][d];
                }
            }
            let points = world.resource::<PointData>();
            let bonds = world.resource::<BondFamily>();
            let pv = world.resource::<crate::material::partial_volume::PartialVolumeForces>();
            let weights = |b: usize, o: usize| {
                crate::material::partial_volume::bond_weights(pv, points, bonds, b, o)
            };
            let pat = &**pattern;
            let inv = 1.0 / (2.0 * epsilon);
            let (gp, gm, owner_p) = (&g_plus, &g_minus, &perturbed_of_owner);
            par::for_each_family_mut(&pat.offsets, &mut k.values, |r, row| {
                let first = pat.offsets[r];
                let cols = &pat.cols[first..pat.offsets[r + 1]];
                let vr = points.volume[r];
                let mut add = |p: u32, dg: DVec3, s: f64| {
                    if p == u32::MAX {
                        return;
                    }
                    if let Ok(at) = cols.binary_search(&p) {
                        let blk = &mut row[at];
                        blk[d] += s * dg.x;
                        blk[3 + d] += s * dg.y;
                        blk[6 + d] += s * dg.z;
                    }
                };
                let p_own = owner_p[r];
                for b in bonds.range(r) {
                    add(p_own, (gp[b] - gm[b]) * inv, vr * weights(b, r).0);
                }
                for (b, o) in incoming_bonds(bonds, r) {
                    add(owner_p[o], (gp[b] - gm[b]) * inv, -vr * weights(b, o).1);
                }
            });
        }
    }
    // Leave the material state as it was at the unperturbed positions.
    world.run_schedule(InternalForceProbe);
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colouring_separates_the_points_of_every_family() {
        // A chain 0-1-2-3-4-5 with one-neighbour families.
        let x: Vec<DVec3> = (0..6).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        let lists: Vec<Vec<u32>> = (0..6u32)
            .map(|i| {
                [i.wrapping_sub(1), i + 1]
                    .into_iter()
                    .filter(|&j| j < 6)
                    .collect()
            })
            .collect();
        let bonds = BondFamily::from_lists(&lists, &x);
        let p = pattern(&bonds, |_| true);
        // Two hops: row 2 couples to 0..=4.
        assert_eq!(&p.cols[p.offsets[2]..p.offsets[3]], &[0, 1, 2, 3, 4]);
        let (c, n) = colouring(&bonds);
        // Every family S_o = {o} ∪ H_o holds distinct colours (what the FD attribution needs).
        for o in 0..6 {
            let mut family = vec![o as u32];
            family.extend_from_slice(&bonds.neighbors[bonds.range(o)]);
            for (a, &i) in family.iter().enumerate() {
                for &j in &family[a + 1..] {
                    assert_ne!(c[i as usize], c[j as usize], "family of {o}: {i} and {j}");
                }
            }
        }
        // A path needs three colours at distance two.
        assert_eq!(n, 3);
        let pb = pattern(&bonds, |_| false);
        assert_eq!(&pb.cols[pb.offsets[2]..pb.offsets[3]], &[1, 2, 3]);
    }
}
