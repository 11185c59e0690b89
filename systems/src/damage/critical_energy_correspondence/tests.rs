use super::*;

fn params() -> CriticalEnergyCorrespondenceParams {
    CriticalEnergyCorrespondenceParams {
        critical_energy: 1.0,
        hourglass_coefficient: 0.5,
        degradation_factor: 1.0,
        plastic: false,
        detached_nodes_check: false,
        plane: false,
        thickness: 1.0,
        only_tension: false,
        stable_bond_difference: NO_STABLE_BOND_DIFFERENCE,
    }
}

fn diag(a: f64) -> Tensor {
    [a, 0.0, 0.0, 0.0, a, 0.0, 0.0, 0.0, a]
}

/// Two points one unit apart, the bond stretched by 0.1 along itself: T = A_i ξ = (2, 0, 0),
/// T_N = A_j ξ = (4, 0, 0) lie along η, so W = ¼ (0.2 + 0.4) = 0.15, and with δ = 1 the
/// bond breaks once W > G q, q = 4/π: at G = 0.15 π/4 exactly. The Wan et al. term with
/// H = 10 I and F = I adds s H η = (0.5, 0, 0) to both ends: W = ¼ (0.25 + 0.45) = 0.175.
#[test]
fn a_bond_breaks_exactly_when_its_energy_passes_the_forks_critical_energy() {
    let mut p = params();
    let bond = BondState {
        xi: DVec3::X,
        y: DVec3::new(1.1, 0.0, 0.0),
        increment: DVec3::new(0.1, 0.0, 0.0),
        a: [diag(2.0), diag(4.0)],
        f: IDENTITY,
        h: ZERO,
        omega: [1.0, 1.0],
        damage: 0.0,
        energy_n: 0.0,
    };
    let w = bond_energy(&p, &bond);
    assert!((w - 0.15).abs() < 1e-14, "{w}");
    let at = 0.15 * std::f64::consts::PI / 4.0;
    for (g, breaks) in [(at * (1.0 + 1e-10), false), (at * (1.0 - 1e-10), true)] {
        p.critical_energy = g;
        let r = critical_ratio(&p, w, 1.0, 1.0);
        assert_eq!(
            grown_damage(&p, 0.0, r).is_some(),
            breaks,
            "G = {g}, r = {r}"
        );
    }
    let hg = BondState {
        h: diag(10.0),
        ..bond
    };
    assert!((bond_energy(&p, &hg) - 0.175).abs() < 1e-14);
    // `Plastic`: no hourglass term, W_n carried, the step's increment only.
    p.plastic = true;
    let plastic = BondState {
        increment: DVec3::new(0.05, 0.0, 0.0),
        energy_n: 1.0,
        ..hg
    };
    assert!((bond_energy(&p, &plastic) - (1.0 + 0.25 * 0.3)).abs() < 1e-14);
    // Half-broken bonds store half; a plane model compares with 3/(δ³ h).
    p.plastic = false;
    let half = BondState {
        damage: 0.5,
        ..bond
    };
    assert!((bond_energy(&p, &half) - 0.075).abs() < 1e-14);
    p.plane = true;
    p.thickness = 0.5;
    p.critical_energy = 1.0;
    let r = critical_ratio(&p, 0.15, 2.0, 2.0);
    assert!((r - 0.15 / (3.0 / (8.0 * 0.5))).abs() < 1e-15);
}

/// `Degradation Factor` and the fork's count: damage grows by the factor up to 1, and a bond
/// already at 1 whose energy is still above G q counts again (trial 1 + f > 1).
#[test]
fn degradation_grows_damage_in_steps_and_a_broken_bond_can_count_again() {
    let mut p = params();
    p.degradation_factor = 0.4;
    assert_eq!(grown_damage(&p, 0.0, 2.0), Some(0.4));
    assert_eq!(grown_damage(&p, 0.8, 2.0), Some(1.0));
    assert_eq!(grown_damage(&p, 1.0, 2.0), Some(1.0));
    assert_eq!(grown_damage(&p, 0.0, 1.0), None);
    p.critical_energy = 0.0;
    assert_eq!(grown_damage(&p, 0.0, f64::INFINITY), None);
    // An unstretched bond stores nothing, whatever the stress.
    let none = BondState {
        xi: DVec3::X,
        y: DVec3::X,
        increment: DVec3::ZERO,
        a: [diag(2.0); 2],
        f: IDENTITY,
        h: ZERO,
        omega: [1.0; 2],
        damage: 0.0,
        energy_n: 5.0,
    };
    assert_eq!(bond_energy(&p, &none), 0.0);
}

/// (1, 1, 1) and (2, 1, 1) of [`centre_and_side_lattice`]: the lattice runs z fastest.
const CENTRE: usize = 13;
const SIDE: usize = 22;

/// The lattice of the two tests below and its bond damage: the centre keeps only its ±x
/// bonds, (2, 1, 1) its bond to the centre and those in its plane x = 2.
fn centre_and_side_lattice() -> (Vec<DVec3>, BondFamily, Vec<f64>, Vec<f64>) {
    let (x, bonds, volume, _) = crate::material::pair_force::test_lattice::lattice(3, 1.75);
    let mut d = vec![0.0; bonds.n_bonds()];
    for b in bonds.range(CENTRE) {
        let xi = x[bonds.neighbors[b] as usize] - x[CENTRE];
        if xi.y != 0.0 || xi.z != 0.0 {
            d[b] = 1.0;
        }
    }
    for b in bonds.range(SIDE) {
        let j = bonds.neighbors[b] as usize;
        if j != CENTRE && x[j].x != 2.0 {
            d[b] = 1.0;
        }
    }
    (x, bonds, volume, d)
}

/// A 3×3×3 lattice, horizon 1.75 (every point bonds to all lattice neighbours). The centre
/// keeps only its ±x bonds, so its shape tensor has only an xx entry (determinant exactly 0):
/// it is detached and every bond to it breaks. Point (2, 1, 1) keeps, besides its bond to the
/// centre, only bonds in its own plane x = 2, so once the centre's bond breaks (first pass)
/// its shape tensor is singular too and the second pass detaches it; nothing else is.
#[test]
fn the_detached_node_search_cuts_loose_singular_points_until_nothing_changes() {
    let (x, bonds, volume, mut d) = centre_and_side_lattice();
    let (centre, side) = (CENTRE, SIDE);
    let omega = vec![1.0; bonds.n_bonds()];
    let block: Vec<usize> = (0..x.len()).collect();
    let search = |d: &mut [f64]| {
        let mut detached = vec![0.0; x.len()];
        detach_points_in(
            &block,
            &|_| true,
            &bonds,
            &omega,
            &x,
            &volume,
            false,
            d,
            &mut detached,
        );
        detached
    };
    let detached = search(&mut d);
    for i in 0..x.len() {
        let expect = if i == centre || i == side { 1.0 } else { 0.0 };
        assert_eq!(detached[i], expect, "point {i}");
        for b in bonds.range(i) {
            let j = bonds.neighbors[b] as usize;
            if detached[i] == 1.0 || detached[j] == 1.0 {
                assert_eq!(d[b], 1.0, "bond {i} → {j}");
            }
        }
    }
    // Another point's bonds that touch neither stay as they were.
    let corner = 0;
    assert!(bonds.range(corner).all(|b| {
        let j = bonds.neighbors[b] as usize;
        j == centre || d[b] == 0.0
    }));
    // Without the search's cause nothing is detached.
    let mut d = vec![0.0; bonds.n_bonds()];
    let detached = search(&mut d);
    assert!(detached.iter().all(|&v| v == 0.0) && d.iter().all(|&v| v == 0.0));
}

/// The distributed search (`ranks`): two ranks, each sweeping its own points to a fixed point
/// and then taking the other's flags, until no flag changes, then breaking the other's
/// points' bonds from the final flags, end with the serial search's flags and bond damage,
/// for every split of the lattice by a plane x = c, y = c or z = c (the centre's detachment
/// reaches (2, 1, 1) across the split x = 1.5).
#[test]
fn the_search_split_over_two_ranks_ends_where_the_serial_search_ends() {
    let (x, bonds, volume, d0) = centre_and_side_lattice();
    let omega = vec![1.0; bonds.n_bonds()];
    let all: Vec<usize> = (0..x.len()).collect();
    let in_block = |_: usize| true;
    let sweep = |points: &[usize], d: &mut [f64], flags: &mut [f64]| {
        detach_points_in(
            points, &in_block, &bonds, &omega, &x, &volume, false, d, flags,
        );
    };
    let mut serial_d = d0.clone();
    let mut serial = vec![0.0; x.len()];
    sweep(&all, &mut serial_d, &mut serial);
    assert_eq!(serial.iter().sum::<f64>(), 2.0);
    for axis in 0..3 {
        for cut in [0.5, 1.5] {
            let rank = |i: usize| usize::from(x[i].to_array()[axis] > cut);
            let owned: [Vec<usize>; 2] =
                [0, 1].map(|r| all.iter().copied().filter(|&i| rank(i) == r).collect());
            let mut d = [d0.clone(), d0.clone()];
            let mut flags = [vec![0.0; x.len()], vec![0.0; x.len()]];
            loop {
                for ((o, d), f) in owned.iter().zip(&mut d).zip(&mut flags) {
                    sweep(o, d, f);
                }
                // Every point's flag from its owner.
                let owners: Vec<f64> = (0..x.len()).map(|i| flags[rank(i)][i]).collect();
                if flags.iter().all(|f| *f == owners) {
                    break;
                }
                flags = [owners.clone(), owners];
            }
            for r in 0..2 {
                break_detached_bonds(&owned[1 - r], &in_block, &bonds, &flags[r], &mut d[r]);
                assert_eq!(flags[r], serial, "axis {axis}, cut {cut}, rank {r}");
                assert_eq!(d[r], serial_d, "axis {axis}, cut {cut}, rank {r}");
            }
        }
    }
}
