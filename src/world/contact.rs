//! The `Contact` list: search settings, models and interactions (spec §5, Users Guide §3.7).
//!
//! `Interactions` decide which block pairs touch and with which model: `General Contact` (every
//! pair of blocks, including a block with itself), `Self Contact` (each block with itself), or
//! named lists with `First Block`, `Second Block` and `Contact Model`. Later entries override
//! earlier ones for the same pair. A deck without `Interactions` gets Peridigm's behaviour: its
//! first model for every pair.
use systems::contact::{CONTACT_MODELS, ContactSettings, Friction, ShortRangeForce};
use systems::function::Function;

use super::blocks::ResolvedBlock;
use crate::deck::{DeckError, ParamList, Value};

/// Reads the `Contact` list against the resolved blocks (their order is the block index).
///
/// # Errors
/// Missing or non-positive settings, unknown models or blocks (with suggestions), a `Horizon`
/// inside a model (Peridigm injects each block's), friction expressions that do not compile.
pub fn read(list: &ParamList, blocks: &[ResolvedBlock]) -> Result<ContactSettings, DeckError> {
    list.check_keys(&[
        "Search Radius",
        "Search Frequency",
        "Verbose",
        "Models",
        "Interactions",
    ])?;
    list.bool("Verbose")?;
    let search_radius = list.req_positive_f64("Search Radius")?;
    let search_frequency = list.req_i64("Search Frequency")?;
    if search_frequency < 1 {
        return Err(DeckError::invalid(
            list.span_of("Search Frequency"),
            "Search Frequency",
            format!("must be at least 1, found {search_frequency}"),
        ));
    }
    let models_list = list.req_sublist("Models")?;
    let mut models = Vec::new();
    for m in models_list.sublists() {
        models.push(model(m)?);
    }
    if models.len() > systems::contact::short_range_force::MAX_MODELS {
        return Err(DeckError::invalid(
            &models_list.span,
            "Models",
            format!(
                "defines {} contact models; at most {} are supported",
                models.len(),
                systems::contact::short_range_force::MAX_MODELS
            ),
        ));
    }
    if models.is_empty() {
        return Err(DeckError::invalid(
            &models_list.span,
            "Models",
            "names no contact model",
        ));
    }
    for m in &models {
        if m.contact_radius > search_radius {
            return Err(DeckError::invalid(
                list.span_of("Search Radius"),
                "Search Radius",
                format!(
                    "must be at least the Contact Radius of \"{}\" ({}), or contacts are never found",
                    m.name, m.contact_radius
                ),
            ));
        }
    }
    let n = blocks.len();
    let mut interaction = vec![None; n * n];
    let model_index = |span: &crate::deck::Span, name: &str| -> Result<u16, DeckError> {
        models
            .iter()
            .position(|m| m.name == name)
            .map(|k| k as u16)
            .ok_or_else(|| {
                let valid: Vec<String> = models.iter().map(|m| m.name.clone()).collect();
                DeckError::UnknownName {
                    span: span.clone(),
                    key: "Contact Model".into(),
                    what: "contact model".into(),
                    name: name.into(),
                    suggestion: crate::deck::suggest(name, valid.iter().map(String::as_str))
                        .map(str::to_string),
                    valid,
                }
            })
    };
    let block_index = |l: &ParamList, key: &str| -> Result<usize, DeckError> {
        let name = l.req_str(key)?;
        blocks
            .iter()
            .position(|b| b.name.eq_ignore_ascii_case(name))
            .ok_or_else(|| {
                let valid: Vec<String> = blocks.iter().map(|b| b.name.clone()).collect();
                DeckError::UnknownName {
                    span: l.span_of(key).clone(),
                    key: key.into(),
                    what: "block".into(),
                    name: name.into(),
                    suggestion: crate::deck::suggest(name, valid.iter().map(String::as_str))
                        .map(str::to_string),
                    valid,
                }
            })
    };
    match list.sublist("Interactions")? {
        None => interaction.fill(Some(0)),
        Some(inter) => {
            for entry in inter.entries() {
                let Value::List(l) = &entry.value else {
                    return Err(DeckError::invalid(
                        &entry.span,
                        &entry.name,
                        "an interaction is a list with Contact Model (and First Block, Second Block)",
                    ));
                };
                let m = model_index(l.span_of("Contact Model"), l.req_str("Contact Model")?)?;
                if l.name.eq_ignore_ascii_case("General Contact") {
                    l.check_keys(&["Contact Model"])?;
                    interaction.fill(Some(m));
                } else if l.name.eq_ignore_ascii_case("Self Contact") {
                    l.check_keys(&["Contact Model"])?;
                    for b in 0..n {
                        interaction[b * n + b] = Some(m);
                    }
                } else {
                    l.check_keys(&["First Block", "Second Block", "Contact Model"])?;
                    let (a, b) = (
                        block_index(l, "First Block")?,
                        block_index(l, "Second Block")?,
                    );
                    interaction[a * n + b] = Some(m);
                    interaction[b * n + a] = Some(m);
                }
            }
        }
    }
    Ok(ContactSettings {
        search_radius,
        search_frequency: search_frequency as u64,
        models,
        interaction,
        n_blocks: n,
    })
}

fn model(m: &ParamList) -> Result<ShortRangeForce, DeckError> {
    let kind = m
        .choice("Contact Model", "contact model", CONTACT_MODELS)?
        .ok_or_else(|| DeckError::MissingKey {
            span: m.span.clone(),
            key: "Contact Model".into(),
            list_path: m.path.clone(),
        })?;
    if m.contains("Horizon") {
        return Err(DeckError::invalid(
            m.span_of("Horizon"),
            "Horizon",
            "a contact model takes each block's horizon; remove Horizon here (Peridigm rejects it too)",
        ));
    }
    m.check_keys(&[
        "Contact Model",
        "Contact Radius",
        "Spring Constant",
        "Friction Coefficient",
    ])?;
    let friction = match (kind, m.get("Friction Coefficient").map(|p| &p.value)) {
        (_, None) => Friction::Constant(0.0),
        ("Time Dependent Short Range Force", Some(Value::Str(src))) => {
            let f = Function::compile(src, &["t"]).map_err(|e| {
                DeckError::invalid(
                    m.span_of("Friction Coefficient"),
                    "Friction Coefficient",
                    format!(
                        "a time-dependent friction coefficient is a function of t: {}",
                        crate::deck::error::expression_message(src, &e.message, e.line, e.col)
                    ),
                )
            })?;
            Friction::OfTime(f)
        }
        _ => {
            let mu = m.req_f64("Friction Coefficient")?;
            if !(mu.is_finite() && mu >= 0.0) {
                return Err(DeckError::invalid(
                    m.span_of("Friction Coefficient"),
                    "Friction Coefficient",
                    format!("must be zero or positive, found {mu}"),
                ));
            }
            Friction::Constant(mu)
        }
    };
    Ok(ShortRangeForce {
        name: m.name.clone(),
        contact_radius: m.req_positive_f64("Contact Radius")?,
        spring_constant: m.req_positive_f64("Spring Constant")?,
        friction,
    })
}
