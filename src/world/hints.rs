//! Start-up checks of a model that warn but never stop the run: things Peridigm accepts as
//! they are, where the answer is nevertheless likely not what the deck means.
//!
//! - a planar `Elastic Bond Based` block whose `Height` is far from the thickness of its one
//!   layer of points (the planar micromodulus 12K/(πhδ³) is applied to the point volumes, so
//!   the layer is t/h times as stiff as `Bulk Modulus` says);
//! - a `Verlet` step above the stable bound of a planar bond-based model (Peridigm's estimate,
//!   `src/core/Peridigm_CriticalTimeStep.cpp`, uses the 3-D micromodulus whatever the model);
//! - bonds as long as the horizon to within rounding (a horizon of exactly m lattice spacings),
//!   whose presence depends on how the coordinates were rounded.
use crate::deck::{ParamList, Span};

use super::Model;
use super::blocks::{Horizon, block_entries, entry_for};
use systems::material::MaterialModel;
use systems::material::elastic_bond_based::ElasticBondBasedParams;
use systems::solver::critical_time_step::planar_time_step;

/// A bond is "as long as the horizon" when |ζ − δ| ≤ TIE · δ: far above the rounding of
/// coordinates (about 1e-16 of their magnitude), far below any spacing a mesh has on purpose.
const TIE: f64 = 1e-9;

/// `Height` is "far" from the layer thickness outside [1/FAR, FAR] times it.
const FAR: f64 = 2.0;

/// Every warning about the model (not the solver).
pub fn model_warnings(deck: &ParamList, model: &Model) -> Vec<String> {
    let mut out = height_warnings(deck, model);
    out.extend(horizon_tie_warnings(deck, model));
    out
}

/// Where the material entry `name`'s `key` is, if the deck has it.
fn material_span<'a>(deck: &'a ParamList, name: &str, key: &str) -> Option<&'a Span> {
    let list = deck.sublist("Materials").ok().flatten()?;
    let m = list.sublist(name).ok().flatten()?;
    m.contains(key).then(|| m.span_of(key))
}

fn at(span: Option<&Span>) -> String {
    span.map_or_else(String::new, |s| format!("{s}: "))
}

/// The thickness of a block's one layer of points, as the median over its points of volume /
/// (nearest-neighbour distance)² (the layer thickness of a square lattice exactly); `None` when
/// the points are not one layer (their z differ by more than 1e-6 of the horizon) or have no
/// bonds.
pub fn layer_thickness(model: &Model, block: usize) -> Option<f64> {
    let p = &model.points;
    let members: Vec<usize> = (0..p.len())
        .filter(|&i| p.block[i] as usize == block)
        .collect();
    let (lo, hi) = members
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &i| {
            (a.min(p.reference[i].z), b.max(p.reference[i].z))
        });
    let delta = members.iter().map(|&i| p.horizon[i]).fold(0.0, f64::max);
    if members.is_empty() || hi - lo > 1e-6 * delta {
        return None;
    }
    let mut t: Vec<f64> = members
        .iter()
        .filter_map(|&i| {
            let s = model
                .bonds
                .range(i)
                .map(|b| model.bonds.length[b])
                .fold(f64::INFINITY, f64::min);
            (s.is_finite() && s > 0.0).then(|| p.volume[i] / (s * s))
        })
        .collect();
    if t.is_empty() {
        return None;
    }
    t.sort_by(f64::total_cmp);
    Some(t[t.len() / 2])
}

fn height_warnings(deck: &ParamList, model: &Model) -> Vec<String> {
    let mut out = Vec::new();
    for (b, block) in model.blocks.0.iter().enumerate() {
        let Some(MaterialModel::ElasticBondBased(ElasticBondBasedParams {
            thickness: Some(h),
            ..
        })) = model.materials.0.get(b)
        else {
            continue;
        };
        let Some(t) = layer_thickness(model, b) else {
            continue;
        };
        let ratio = h / t;
        if (1.0 / FAR..=FAR).contains(&ratio) {
            continue;
        }
        out.push(format!(
            "{}block `{}`: `Height` {h:.4e} of material `{}` is {ratio:.3} times the thickness of \
             its one layer of points ({t:.4e}, point volume / nearest-neighbour spacing²); the \
             planar micromodulus 12K/(πhδ³) multiplies those volumes, so the layer is {:.3} \
             times as stiff as its elastic constants say (Peridigm does the same): give `Height: \
             {t:.4e}` or points of volume spacing² × Height",
            at(material_span(deck, &block.material_name, "Height")),
            block.name,
            block.material_name,
            1.0 / ratio,
        ));
    }
    out
}

/// The warning for a `Verlet` step `dt` above the stable bound of the planar bond-based blocks
/// (see [`planar_time_step`]); `verlet` is where the solver's `Verlet` list is, `critical`
/// Peridigm's estimate the step was made from.
pub fn planar_step_warning(
    model: &Model,
    dt: f64,
    critical: f64,
    verlet: &Span,
    fixed_dt: bool,
) -> Option<String> {
    let (bound, _) =
        planar_time_step(&model.points, &model.bonds, &model.blocks, &model.materials)?;
    if dt <= bound {
        return None;
    }
    let fix = step_fix(bound * 0.999, critical, fixed_dt);
    Some(format!(
        "{verlet}: the time step {dt:e} is {:.3} times the stable step {bound:e} of the planar \
         `Elastic Bond Based` model (its micromodulus 12K/(πhδ³)); Peridigm's estimate \
         {critical:e} takes the 3-D micromodulus 18K/(πδ⁴) with the point volumes, which over a \
         layer of thickness h is sqrt(2δ/(3h)) times too large, and a step above the bound can \
         blow up or break bonds that should hold: use {fix}",
        dt / bound
    ))
}

/// What to write instead of a step above `safe`: a `Safety Factor` with two digits that keeps
/// Peridigm's estimate `critical` times it under `safe` (and the `Fixed dt`), or only the
/// `Fixed dt` when the deck gives one.
fn step_fix(safe: f64, critical: f64, fixed_dt: bool) -> String {
    let factor = (safe / critical * 100.0).floor() / 100.0;
    if fixed_dt || factor <= 0.0 {
        format!("`Fixed dt: {safe:.3e}`")
    } else {
        format!("`Safety Factor: {factor}` (or `Fixed dt: {safe:.3e}`)")
    }
}

/// Whether some `Elastic` (LPS) block of the model is one layer of points, where Peridigm's
/// estimate can exceed the model's stable step (see [`layer_step_warning`]).
pub fn has_lps_layer(model: &Model) -> bool {
    (0..model.blocks.0.len()).any(|b| {
        matches!(model.materials.0.get(b), Some(MaterialModel::Elastic(_)))
            && layer_thickness(model, b).is_some()
    })
}

/// The warning for a `Verlet` step `dt` above `bound`, the stable step of the model's own
/// linearised stiffness (`systems::solver::critical_time_step::spectral_time_step`), for a
/// model with an `Elastic` block of one layer of points ([`has_lps_layer`]); `critical` is
/// Peridigm's estimate.
pub fn layer_step_warning(
    dt: f64,
    bound: f64,
    critical: f64,
    verlet: &Span,
    fixed_dt: bool,
) -> Option<String> {
    if dt <= bound {
        return None;
    }
    // The bound comes from a Rayleigh quotient, which approaches λ_max from below: the safe
    // value keeps a margin of 5 %.
    let fix = step_fix(bound * 0.95, critical, fixed_dt);
    Some(format!(
        "{verlet}: the time step {dt:e} is {:.3} times the stable step {bound:e} of the model's \
         own stiffness (2/√λ_max of its linearised stiffness over the lumped masses): an \
         `Elastic` block is one layer of points, where Peridigm's estimate {critical:e}, made \
         with the bond-based micromodulus 18K/(πδ⁴) and the point volumes, grows as the layer \
         thins while the LPS force does not, and a step above the bound blows up: use {fix}",
        dt / bound
    ))
}

fn horizon_tie_warnings(deck: &ParamList, model: &Model) -> Vec<String> {
    let entries = deck
        .sublist("Blocks")
        .ok()
        .flatten()
        .and_then(|l| block_entries(l).ok())
        .unwrap_or_default();
    let p = &model.points;
    let bonds = &model.bonds;
    let mut ties = vec![0usize; model.blocks.0.len()];
    let mut total = vec![0usize; model.blocks.0.len()];
    for i in 0..p.len() {
        let b = p.block[i] as usize;
        let r = bonds.range(i);
        total[b] += r.len();
        let delta = p.horizon[i];
        ties[b] += r
            .filter(|&k| (bonds.length[k] - delta).abs() <= TIE * delta)
            .count();
    }
    let mut out = Vec::new();
    for (b, block) in model.blocks.0.iter().enumerate() {
        if ties[b] == 0 {
            continue;
        }
        let entry = entry_for(&entries, &block.name);
        let suggestion = match entry.map(|e| &e.horizon) {
            Some(Horizon::Constant(d)) => format!("e.g. `Horizon: {:.3e}`", d * 1.0025),
            _ => "e.g. 1.0025 times it".to_string(),
        };
        out.push(format!(
            "{}block `{}`: {} of its {} bonds are as long as the horizon to within {TIE:e} relative \
             (a horizon of a whole number of lattice spacings); whether such a bond exists \
             depends on the rounding of the coordinates, so the same points from another \
             discretization (PdQuickGrid, a text file, an Exodus mesh) can give other bonds: \
             take a horizon slightly larger, {suggestion}",
            at(entry.map(|e| &e.horizon_span)),
            block.name,
            ties[b],
            total[b],
        ));
    }
    out
}
