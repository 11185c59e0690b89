//! The `Contact` list: search settings, models and interactions (spec §5, Users Guide §3.7).
//!
//! What Peridigm does with the list (`src/core/Peridigm_ContactManager.cpp`), and so this
//! build: every block is a contact block, and every one of them gets the **first** model of
//! `Models` (`contactModelParams.begin()`, "for the initial implementation, assume that there
//! is only one contact model"), with the block's own horizon injected. The search pairs every
//! point with every point within the search radius that was not bonded to it in the reference
//! configuration, within and across blocks. `Interactions` are read
//! (`createContactInteractionsList`: `General Contact` for pairs of different blocks, `Self
//! Contact` for each block with itself, named lists with `First Block`, `Second Block` and
//! `Contact Model`), but the list they make is only printed; the code that would restrict
//! contact to them is behind the disabled `NEW_STUFF` macro. So a deck whose interactions
//! leave block pairs out, or name another model than the first, runs as Peridigm runs it, with
//! a `warning:` (file:line:col) saying what acts instead. Models after the first are never
//! built by Peridigm, so their parameters are not checked either (a warning says they are not
//! used).
use systems::contact::{CONTACT_MODELS, ContactSettings, Friction, ShortRangeForce};
use systems::function::Function;

use super::blocks::ResolvedBlock;
use crate::deck::{DeckError, ParamList, Span, Value};

/// The most block pairs a warning lists by name.
const LISTED_PAIRS: usize = 6;

/// Reads the `Contact` list against the resolved blocks (their order is the block index).
/// Returns the settings and the warnings for the deck (each naming its file:line:col).
///
/// # Errors
/// Missing or non-positive settings of the first model or the search, a `Horizon` inside it
/// (Peridigm injects each block's), a friction expression that does not compile, an
/// interaction without the keys Peridigm reads from it.
pub fn read(
    list: &ParamList,
    blocks: &[ResolvedBlock],
) -> Result<(ContactSettings, Vec<String>), DeckError> {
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
    let Some(first) = models_list.sublists().next() else {
        return Err(DeckError::invalid(
            &models_list.span,
            "Models",
            "names no contact model",
        ));
    };
    let model = model(first)?;
    if model.contact_radius > search_radius {
        return Err(DeckError::invalid(
            list.span_of("Search Radius"),
            "Search Radius",
            format!(
                "must be at least the Contact Radius of \"{}\" ({}), or contacts are never found",
                model.name, model.contact_radius
            ),
        ));
    }
    let mut warnings = Vec::new();
    let mut referenced = Vec::new();
    if let Some(inter) = list.sublist("Interactions")? {
        interactions(inter, blocks, &model.name, &mut referenced, &mut warnings)?;
    }
    for other in models_list.sublists().skip(1) {
        if !referenced.iter().any(|r| r == &other.name) {
            warnings.push(format!(
                "{}: contact model \"{}\" is not used: Peridigm uses only the first model of \
                 Models, \"{}\", for every pair of points (src/core/Peridigm_ContactManager.cpp); \
                 so does this build",
                other.span, other.name, model.name
            ));
        }
    }
    let n = blocks.len();
    Ok((
        ContactSettings {
            search_radius,
            search_frequency: search_frequency as u64,
            models: vec![model],
            interaction: vec![Some(0); n * n],
            n_blocks: n,
        },
        warnings,
    ))
}

/// Reads `Interactions` as Peridigm does (the keys it requires), and warns where the deck
/// names a pairing other than what acts: the first model, `first`, on every pair of blocks.
/// The model names the entries give go to `referenced`.
fn interactions(
    inter: &ParamList,
    blocks: &[ResolvedBlock],
    first: &str,
    referenced: &mut Vec<String>,
    warnings: &mut Vec<String>,
) -> Result<(), DeckError> {
    let n = blocks.len();
    // The block pairs the deck names, as Peridigm's `createContactInteractionsList` reads
    // them (General Contact: different blocks; Self Contact: a block with itself).
    let mut named = vec![false; n * n];
    let mut name_pair = |a: usize, b: usize| {
        named[a * n + b] = true;
        named[b * n + a] = true;
    };
    for entry in inter.entries() {
        // Peridigm reads only the sublists of Interactions (`isSublist`).
        let Value::List(l) = &entry.value else {
            warnings.push(format!(
                "{}: \"{}\" in Interactions is not a list; Peridigm ignores it, and so does this \
                 build",
                entry.span, entry.name
            ));
            continue;
        };
        let general = l.name.eq_ignore_ascii_case("General Contact");
        let self_contact = l.name.eq_ignore_ascii_case("Self Contact");
        if general || self_contact {
            l.check_keys(&["Contact Model"])?;
        } else {
            l.check_keys(&["First Block", "Second Block", "Contact Model"])?;
        }
        let m = l.req_str("Contact Model")?;
        referenced.push(m.to_string());
        if m != first {
            warnings.push(format!(
                "{}: interaction \"{}\" names contact model \"{m}\", but Peridigm uses the first \
                 model of Models, \"{first}\", for every pair of points \
                 (src/core/Peridigm_ContactManager.cpp); so does this build",
                l.span_of("Contact Model"),
                l.name
            ));
        }
        if general {
            for a in 0..n {
                for b in 0..n {
                    if a != b {
                        name_pair(a, b);
                    }
                }
            }
        } else if self_contact {
            for a in 0..n {
                name_pair(a, a);
            }
        } else {
            let a = block_index(l, "First Block", blocks, warnings)?;
            let b = block_index(l, "Second Block", blocks, warnings)?;
            if let (Some(a), Some(b)) = (a, b) {
                name_pair(a, b);
            }
        }
    }
    let left_out: Vec<String> = (0..n)
        .flat_map(|a| (a..n).map(move |b| (a, b)))
        .filter(|&(a, b)| !named[a * n + b])
        .map(|(a, b)| format!("{}–{}", blocks[a].name, blocks[b].name))
        .collect();
    if !left_out.is_empty() {
        let mut pairs = left_out[..left_out.len().min(LISTED_PAIRS)].join(", ");
        if left_out.len() > LISTED_PAIRS {
            pairs.push_str(&format!(" and {} more", left_out.len() - LISTED_PAIRS));
        }
        warnings.push(format!(
            "{}: the interactions leave the block pairs {pairs} out, but Peridigm makes every \
             pair of points that were not bonded in the reference configuration touch, within \
             and across all blocks, with the first contact model \"{first}\" (it reads \
             Interactions and does not use them, src/core/Peridigm_ContactManager.cpp); so does \
             this build. Write `General Contact` and `Self Contact` with Contact Model \
             \"{first}\" to say what happens",
            inter.span
        ));
    }
    Ok(())
}

/// The index of the block `key` names, or `None` with a warning where no block has that name
/// (Peridigm only turns the name into a number there, and never uses it).
fn block_index(
    l: &ParamList,
    key: &str,
    blocks: &[ResolvedBlock],
    warnings: &mut Vec<String>,
) -> Result<Option<usize>, DeckError> {
    let name = l.req_str(key)?;
    let found = blocks
        .iter()
        .position(|b| b.name.eq_ignore_ascii_case(name));
    if found.is_none() {
        let valid: Vec<&str> = blocks.iter().map(|b| b.name.as_str()).collect();
        let hint = crate::deck::suggest(name, valid.iter().copied())
            .map(|s| format!(" (did you mean '{s}'?)"))
            .unwrap_or_default();
        let span: &Span = l.span_of(key);
        warnings.push(format!(
            "{span}: {key} \"{name}\" is no block of the model{hint}; Peridigm does not check it, \
             as the interaction does not restrict contact"
        ));
    }
    Ok(found)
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
