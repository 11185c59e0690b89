//! `RKPM Kernels` and a block's `RKPM Kernel` (Peridigm `Peridigm.cpp` constructor,
//! `src/rkpm/Peridigm_RKPMKernelFactory.cpp` and the three kernel classes): the deck side of
//! `systems::rkpm`.
//!
//! A block names one entry of the top-level `RKPM Kernels` list; the entry has `RKPM Kernel`
//! (`Cubic Spline`, `Gaussian` or `User Defined` with `User Defined Kernel`, an RTC program of
//! `zeta` setting `phi`), `RKPM Support` (double) and `RKPM Basis Order` (int).
use components::bonds::{BondDamage, BondFamily};
use components::point::PointData;
use systems::material::MaterialModel;
use systems::rkpm::shapefunction::ShapeFunctionError;
use systems::rkpm::{Kernel, KernelFunction, RkpmSetup};

use super::blocks::ResolvedBlock;
use crate::deck::{DeckError, ParamList};

/// The top-level key.
pub const KERNELS_KEY: &str = "RKPM Kernels";
/// The block key.
pub const BLOCK_KEY: &str = "RKPM Kernel";
const KERNEL_KEYS: &[&str] = &[
    "RKPM Kernel",
    "RKPM Support",
    "RKPM Basis Order",
    "User Defined Kernel",
];
const KERNEL_TYPES: &[&str] = &["Cubic Spline", "Gaussian", "User Defined"];

/// The `Blocks` entry of block `name`: the one naming it, else `default`.
fn block_list<'a>(blocks: &'a ParamList, name: &str) -> Result<Option<&'a ParamList>, DeckError> {
    let names = |l: &ParamList| -> Result<Vec<String>, DeckError> {
        Ok(l.str("Block Names")?
            .unwrap_or("")
            .split_whitespace()
            .map(str::to_string)
            .collect())
    };
    let mut default = None;
    for l in blocks.sublists() {
        let n = names(l)?;
        if n.iter().any(|b| b.eq_ignore_ascii_case(name)) {
            return Ok(Some(l));
        }
        if default.is_none() && n.iter().any(|b| b.eq_ignore_ascii_case("default")) {
            default = Some(l);
        }
    }
    Ok(default)
}

fn kernel(list: &ParamList) -> Result<Kernel, DeckError> {
    list.check_keys(KERNEL_KEYS)?;
    let kind = list
        .choice("RKPM Kernel", "RKPM kernel", KERNEL_TYPES)?
        .ok_or_else(|| {
            DeckError::invalid(
                &list.span,
                "RKPM Kernel",
                "an RKPM kernel needs `RKPM Kernel`: \"Cubic Spline\", \"Gaussian\" or \"User Defined\"",
            )
        })?;
    let function = match kind {
        "Cubic Spline" => KernelFunction::CubicSpline,
        "Gaussian" => KernelFunction::Gaussian,
        _ => {
            let src = list.req_str("User Defined Kernel")?;
            let k = systems::rkpm::user_defined::UserKernel::compile(src).map_err(|e| {
                DeckError::invalid(
                    list.span_of("User Defined Kernel"),
                    "User Defined Kernel",
                    format!(
                        "a kernel is a program of zeta that sets phi (Peridigm stops too: its RTC `addBody` fails): {}",
                        crate::deck::error::expression_message(src, &e.message, e.line, e.col)
                    ),
                )
            })?;
            KernelFunction::UserDefined(k)
        }
    };
    let support = list.req_positive_f64("RKPM Support")?;
    let order = list.req_i64("RKPM Basis Order")?;
    // Order 6 already has 84 basis functions, far more than a horizon holds neighbours.
    if !(0..=6).contains(&order) {
        return Err(DeckError::invalid(
            list.span_of("RKPM Basis Order"),
            "RKPM Basis Order",
            format!("{order} is not a basis order from 0 to 6"),
        ));
    }
    Ok(Kernel {
        function,
        support,
        order: order as usize,
    })
}

/// The kernels of the blocks, their shape functions computed; `None` when no block names one.
///
/// # Errors
/// A block names a kernel `RKPM Kernels` does not have, a malformed kernel (exit 2, as
/// Peridigm); a kernel on a block with a damage model, or with a material other than `Elastic`
/// and `Elastic Bond Based` in the run (exit 3); shape functions that break
/// 0th-order consistency (exit 2, Peridigm stops there too).
pub fn read(
    deck: &ParamList,
    resolved: &[ResolvedBlock],
    points: &PointData,
    bonds: &BondFamily,
    damage: &BondDamage,
) -> Result<Option<RkpmSetup>, DeckError> {
    let blocks = deck.req_sublist("Blocks")?;
    let kernels = deck.sublist(KERNELS_KEY)?;
    let mut block_kernel = Vec::with_capacity(resolved.len());
    let mut spans = Vec::with_capacity(resolved.len());
    for r in resolved {
        let list = block_list(blocks, &r.name)?;
        let name = match list.map(|l| l.str(BLOCK_KEY)).transpose()?.flatten() {
            Some(n) if !n.eq_ignore_ascii_case("None") => n,
            _ => {
                block_kernel.push(None);
                spans.push(None);
                continue;
            }
        };
        let list = list.expect("a kernel name comes from a list");
        let span = list.span_of(BLOCK_KEY);
        let entry = kernels.and_then(|k| k.sublists().find(|l| l.name == name));
        let Some(entry) = entry else {
            return Err(DeckError::invalid(
                span,
                BLOCK_KEY,
                format!(
                    "`{name}` is not an entry of `{KERNELS_KEY}`; Peridigm stops here too (`sublist(\"{name}\", true)`)"
                ),
            ));
        };
        if r.damage_name.is_some() {
            return Err(DeckError::unsupported(
                span,
                "RKPM Kernel with a Damage Model",
                "not implemented: the shape functions would be recomputed from the bond damage every evaluation (upstream `computeRKPMShapeFunction`); run the block without damage",
            ));
        }
        block_kernel.push(Some(kernel(entry)?));
        spans.push(Some(entry.span.clone()));
    }
    let Some(first) = spans.iter().flatten().next().cloned() else {
        return Ok(None);
    };
    // The block-by-block force (`systems::rkpm`) keeps each block's bond force states and
    // dilatation; models with other per-point state would need that state per block too.
    for r in resolved {
        let plain = match &r.material {
            MaterialModel::Elastic(p) => !p.compute_partial_stress,
            MaterialModel::ElasticBondBased(_) => true,
            _ => false,
        };
        if !plain {
            return Err(DeckError::unsupported(
                &first,
                "RKPM Kernel",
                format!(
                    "implemented with the `Elastic` (without `Compute Partial Stress`) and `Elastic Bond Based` materials only; {} uses `{}`",
                    r.name, r.material_name
                ),
            ));
        }
    }
    RkpmSetup::new(block_kernel, points, bonds, &damage.np1).map_err(|e| {
        let ShapeFunctionError::Inconsistent(i, s) = e;
        let what = format!("its shape functions sum to {s}, not 1 (0th-order consistency)");
        let b = points.block[i] as usize;
        DeckError::invalid(
            spans[b].as_ref().unwrap_or(&first),
            "RKPM Support",
            format!(
                "the RKPM shape functions of point {} of {} cannot be formed: {what}; Peridigm stops here too (\"Calculated RKPM Shape Functions do not satisfy 0th order consistency condition\"): give a larger `RKPM Support` or a lower `RKPM Basis Order`",
                points.global_id[i] + 1,
                resolved[b].name
            ),
        )
    })
    .map(Some)
}
