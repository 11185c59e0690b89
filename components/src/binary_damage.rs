//! One byte of bond damage per bond where damage is binary (issues 24, 25).
//!
//! [`BondDamage`] holds d^NP1 either as `f64` (`np1`, any value in [0, 1], with d^N in `n`
//! where the layout keeps it) or as one byte per bond (`binary`, 0 intact or 1 broken, with
//! `n` and `np1` empty): the pair-force path's compact layout, which updates damage in place
//! and whose damage is only ever 0 or 1 (`systems::material::pair_force::compact`).
//!
//! Readers go through the accessors here, so that no reader has a copy per storage:
//! - the hot kernels take the storage once ([`BondDamage::np1_storage`], [`with_storage!`])
//!   and run one generic body over `&[f64]` or `&[u8]` ([`DamageValue`]);
//! - per-bond readers (the stop checks, rerun's bonds, the distributed gathers) read
//!   [`BondDamage::get`] / [`BondDamage::value`];
//! - outputs and restart files, whose format is f64, read [`BondDamage::np1_values`] (the
//!   bytes converted at that boundary); a restored state is held as bytes again through
//!   [`BondDamage::make_binary`], which keeps `f64` for any value a byte cannot hold.
//!
//! A byte converts to exactly the `f64` it stands for (`f64::from(1u8) == 1.0`), so every
//! reader computes with the same `f64` it read from the `f64` storage: the bits do not change.
use std::borrow::Cow;

use crate::bonds::BondDamage;

/// One bond's stored damage: `f64` (any value) or `u8` (0 or 1).
pub trait DamageValue: Copy + Send + Sync + 'static {
    /// A broken bond, d = 1.
    const BROKEN: Self;
    /// The damage as the kernels compute with it (a byte gives exactly 0.0 or 1.0).
    fn value(self) -> f64;
}

impl DamageValue for f64 {
    const BROKEN: f64 = 1.0;
    #[inline(always)]
    fn value(self) -> f64 {
        self
    }
}

impl DamageValue for u8 {
    const BROKEN: u8 = 1;
    #[inline(always)]
    fn value(self) -> f64 {
        f64::from(self)
    }
}

/// d^NP1 as stored: [`Storage::Real`] (`f64` per bond) or [`Storage::Binary`] (a byte per
/// bond); `R` and `B` are shared or mutable slices.
#[derive(Debug)]
pub enum Storage<R, B> {
    /// `BondDamage::np1`.
    Real(R),
    /// `BondDamage::binary`.
    Binary(B),
}

/// Runs `$body` with `$d` bound to the slice of a [`Storage`] value (`&[f64]` or `&[u8]`, or
/// their `mut` forms): one body, compiled once per storage, so the inner loops see a plain
/// slice and do not branch on the storage per bond.
#[macro_export]
macro_rules! with_storage {
    ($storage:expr, |$d:ident| $body:expr) => {
        match $storage {
            $crate::binary_damage::Storage::Real($d) => $body,
            $crate::binary_damage::Storage::Binary($d) => $body,
        }
    };
}

/// Whether `d` is exactly 0.0 (not −0.0) or 1.0: what a byte holds without changing a bit.
fn is_binary(d: f64) -> bool {
    d.to_bits() == 0.0f64.to_bits() || d == 1.0
}

impl BondDamage {
    /// The number of bonds whose d^NP1 is held.
    pub fn len(&self) -> usize {
        self.np1.len() + self.binary.len()
    }

    /// Whether no bond's damage is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether d^NP1 is held as one byte per bond.
    pub fn is_binary(&self) -> bool {
        !self.binary.is_empty()
    }

    /// d^NP1 as stored.
    #[inline]
    pub fn np1_storage(&self) -> Storage<&[f64], &[u8]> {
        if self.binary.is_empty() {
            Storage::Real(&self.np1)
        } else {
            Storage::Binary(&self.binary)
        }
    }

    /// d^NP1 as stored, to update in place.
    #[inline]
    pub fn np1_storage_mut(&mut self) -> Storage<&mut [f64], &mut [u8]> {
        if self.binary.is_empty() {
            Storage::Real(&mut self.np1)
        } else {
            Storage::Binary(&mut self.binary)
        }
    }

    /// d^NP1 of bond `b`, `None` past the last bond.
    #[inline]
    pub fn get(&self, b: usize) -> Option<f64> {
        with_storage!(self.np1_storage(), |d| d.get(b).map(|x| x.value()))
    }

    /// d^NP1 of bond `b`.
    ///
    /// # Panics
    /// `b` is past the last bond.
    #[inline]
    pub fn value(&self, b: usize) -> f64 {
        with_storage!(self.np1_storage(), |d| d[b].value())
    }

    /// d^NP1 of every bond as `f64` (borrowed from `f64` storage, converted from bytes): what
    /// outputs, restart files and the distributed gathers write.
    pub fn np1_values(&self) -> Cow<'_, [f64]> {
        match self.np1_storage() {
            Storage::Real(d) => Cow::Borrowed(d),
            Storage::Binary(d) => Cow::Owned(d.iter().map(|&x| x.value()).collect()),
        }
    }

    /// Holds d^NP1 as one byte per bond where no d^N is kept and every value is exactly 0 or
    /// 1; otherwise leaves the storage as it is. Returns whether it holds bytes.
    pub fn make_binary(&mut self) -> bool {
        if self.n.is_empty() && !self.np1.is_empty() && self.np1.iter().all(|&d| is_binary(d)) {
            self.binary = self.np1.iter().map(|&d| u8::from(d == 1.0)).collect();
            self.np1 = Vec::new();
        }
        self.is_binary()
    }

    /// Holds d^NP1 as `f64` again (the bytes' exact values).
    pub fn make_real(&mut self) {
        if self.is_binary() {
            self.np1 = self.binary.iter().map(|&x| x.value()).collect();
            self.binary = Vec::new();
        }
    }

    /// Heap bytes of the damage arrays (their capacities).
    pub fn heap_bytes(&self) -> usize {
        8 * (self.n.capacity() + self.np1.capacity()) + self.binary.capacity()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn in_place(np1: Vec<f64>) -> BondDamage {
        BondDamage {
            n: Vec::new(),
            np1,
            binary: Vec::new(),
        }
    }

    /// Binary damage becomes one byte per bond and reads back as the same f64 bits; what a
    /// byte cannot hold stays f64.
    #[test]
    fn bytes_hold_exactly_zero_and_one() {
        let d = vec![0.0, 1.0, 1.0, 0.0, 0.0];
        let mut b = in_place(d.clone());
        assert!(b.make_binary());
        assert_eq!((b.np1.capacity(), b.binary.capacity()), (0, 5));
        assert_eq!(b.heap_bytes(), 5, "one byte a bond");
        assert_eq!(b.len(), 5);
        assert_eq!(b.np1_values().as_ref(), &d[..]);
        assert_eq!((b.get(1), b.get(5), b.value(3)), (Some(1.0), None, 0.0));
        assert!(matches!(b.np1_storage(), Storage::Binary(_)));
        // −0.0, 0.5 and a kept d^N stay f64.
        for mut other in [in_place(vec![-0.0, 1.0]), in_place(vec![0.5])] {
            assert!(!other.make_binary());
        }
        let mut kept = BondDamage::intact(3);
        assert!(!kept.make_binary());
        // Back to f64: the same values.
        let mut b = in_place(d.clone());
        b.make_binary();
        b.make_real();
        assert!(!b.is_binary());
        assert_eq!(b.np1, d);
        assert_eq!(b.heap_bytes(), 8 * 5);
    }

    /// The storage macro runs one body on either slice.
    #[test]
    fn one_body_reads_either_storage() {
        let mut b = in_place(vec![1.0, 0.0, 1.0]);
        let sum = |b: &BondDamage| {
            with_storage!(b.np1_storage(), |d| d
                .iter()
                .map(|x| x.value())
                .sum::<f64>())
        };
        assert_eq!(sum(&b), 2.0);
        b.make_binary();
        assert_eq!(sum(&b), 2.0);
        fn break_second<D: DamageValue>(d: &mut [D]) {
            d[1] = D::BROKEN;
        }
        with_storage!(b.np1_storage_mut(), |d| break_second(d));
        assert_eq!(sum(&b), 3.0);
    }
}
