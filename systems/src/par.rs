//! Parallel loops over points that keep every result independent of the thread count.
//!
//! Each point's value is computed by one closure call from data it only reads, so the
//! floating-point summation order inside a point never depends on how rayon splits the work
//! (DEVELOPERS.md: gather per point, no atomics on floats).
use rayon::prelude::*;

/// Points per rayon task; small enough to balance, large enough to amortise the split.
const GRAIN: usize = 256;

/// Calls `f(i, &mut data[offsets[i]..offsets[i+1]])` for every point `i`, in parallel.
///
/// `offsets` is a CSR offset array (`offsets.len() == n + 1`, `offsets[n] == data.len()`).
/// The slices are split recursively with `split_at_mut`, so nothing is allocated.
pub fn for_each_family_mut<T: Send, F>(offsets: &[usize], data: &mut [T], f: F)
where
    F: Fn(usize, &mut [T]) + Sync,
{
    fn recurse<T: Send, F: Fn(usize, &mut [T]) + Sync>(
        offsets: &[usize],
        first: usize,
        data: &mut [T],
        base: usize,
        f: &F,
    ) {
        let n = offsets.len() - 1;
        if n <= GRAIN {
            for k in 0..n {
                let (lo, hi) = (offsets[k] - base, offsets[k + 1] - base);
                f(first + k, &mut data[lo..hi]);
            }
            return;
        }
        let mid = n / 2;
        let split = offsets[mid] - base;
        let (left, right) = data.split_at_mut(split);
        rayon::join(
            || recurse(&offsets[..=mid], first, left, base, f),
            || recurse(&offsets[mid..], first + mid, right, offsets[mid], f),
        );
    }
    if offsets.len() < 2 {
        return;
    }
    debug_assert_eq!(offsets[offsets.len() - 1] - offsets[0], data.len());
    recurse(offsets, 0, data, offsets[0], &f);
}

/// Calls `f(i, &mut point[i], family_a(i), family_b(i))` for every point `i`, in parallel:
/// a model that writes a per-point value and two per-bond arrays in one pass (plasticity:
/// λ, the force state and the plastic extension). `offsets` is the CSR offset array of both
/// bond arrays; `point.len() == offsets.len() - 1`.
pub fn for_each_point_and_families_mut<P: Send, A: Send, B: Send, F>(
    offsets: &[usize],
    point: &mut [P],
    a: &mut [A],
    b: &mut [B],
    f: F,
) where
    F: Fn(usize, &mut P, &mut [A], &mut [B]) + Sync,
{
    fn recurse<P: Send, A: Send, B: Send, F: Fn(usize, &mut P, &mut [A], &mut [B]) + Sync>(
        offsets: &[usize],
        first: usize,
        point: &mut [P],
        a: &mut [A],
        b: &mut [B],
        base: usize,
        f: &F,
    ) {
        let n = offsets.len() - 1;
        if n <= GRAIN {
            for k in 0..n {
                let (lo, hi) = (offsets[k] - base, offsets[k + 1] - base);
                f(first + k, &mut point[k], &mut a[lo..hi], &mut b[lo..hi]);
            }
            return;
        }
        let mid = n / 2;
        let split = offsets[mid] - base;
        let (p_left, p_right) = point.split_at_mut(mid);
        let (a_left, a_right) = a.split_at_mut(split);
        let (b_left, b_right) = b.split_at_mut(split);
        rayon::join(
            || recurse(&offsets[..=mid], first, p_left, a_left, b_left, base, f),
            || {
                recurse(
                    &offsets[mid..],
                    first + mid,
                    p_right,
                    a_right,
                    b_right,
                    offsets[mid],
                    f,
                )
            },
        );
    }
    if offsets.len() < 2 {
        return;
    }
    debug_assert_eq!(point.len(), offsets.len() - 1);
    debug_assert_eq!(offsets[offsets.len() - 1] - offsets[0], a.len());
    debug_assert_eq!(a.len(), b.len());
    recurse(offsets, 0, point, a, b, offsets[0], &f);
}

/// Calls `f(i, &mut point[i], family(i))` for every point `i`, in parallel: a kernel that
/// writes a per-point value and one per-bond array in one pass (the pair-force path: f_i and
/// the bonds' damage). [`for_each_point_and_families_mut`] with a second array of `()`, which
/// occupies no memory.
pub fn for_each_point_and_family_mut<P: Send, A: Send, F>(
    offsets: &[usize],
    point: &mut [P],
    a: &mut [A],
    f: F,
) where
    F: Fn(usize, &mut P, &mut [A]) + Sync,
{
    let mut nothing = vec![(); a.len()];
    for_each_point_and_families_mut(offsets, point, a, &mut nothing, |i, p, a, _| f(i, p, a));
}

/// `dst ← src` in parallel chunks: a plain copy, so nothing depends on the split. The per-bond
/// damage copies of every step are 8 bytes a bond each, and done serially they were a tenth of
/// a two-thread PMB step.
pub fn copy<T: Copy + Send + Sync>(dst: &mut [T], src: &[T]) {
    const CHUNK: usize = 1 << 15;
    assert_eq!(
        dst.len(),
        src.len(),
        "copy between slices of different lengths"
    );
    dst.par_chunks_mut(CHUNK)
        .zip(src.par_chunks(CHUNK))
        .for_each(|(d, s)| d.copy_from_slice(s));
}

/// Calls `f(i, &mut out[i])` for every point, in parallel (a kernel that updates only some
/// points and leaves the others as they are).
pub fn for_each_point_mut<T: Send, F>(out: &mut [T], f: F)
where
    F: Fn(usize, &mut T) + Sync,
{
    out.par_iter_mut()
        .with_min_len(GRAIN)
        .enumerate()
        .for_each(|(i, o)| f(i, o));
}

/// Calls `out[i] = f(i)` for every point, in parallel.
pub fn fill_per_point<T: Send, F>(out: &mut [T], f: F)
where
    F: Fn(usize) -> T + Sync,
{
    out.par_iter_mut()
        .with_min_len(GRAIN)
        .enumerate()
        .for_each(|(i, o)| *o = f(i));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn for_each_family_mut_visits_every_family_once() {
        let counts: Vec<usize> = (0..1000).map(|i| i % 7).collect();
        let mut offsets = vec![0];
        for c in &counts {
            offsets.push(offsets.last().unwrap() + c);
        }
        let mut data = vec![usize::MAX; *offsets.last().unwrap()];
        for_each_family_mut(&offsets, &mut data, |i, s| {
            assert_eq!(s.len(), counts[i]);
            s.fill(i);
        });
        for i in 0..counts.len() {
            assert!(data[offsets[i]..offsets[i + 1]].iter().all(|&v| v == i));
        }
    }
}
