//! The `Boundary Conditions` list: node-set definitions and conditions (spec §8).
//!
//! Every non-list entry whose normalised name contains `NODE_SET` defines a node set; every
//! list is a condition with `Type`, `Node Set`, `Coordinate` and `Value`. `Type` is normalised
//! like node-set names (`"Prescribed Displacement"` = `PRESCRIBED_DISPLACEMENT`).
use std::path::Path;

use systems::bc::{BcKind, BoundaryCondition, PERIDIGM_TYPES, SUPPORTED_TYPES};
use systems::function::Function;

use super::node_sets::{self, ALL_SETS, FULL_DOMAIN, NodeSet};
use crate::deck::{DeckError, ParamList, Value};

/// Variables a condition value may use, in the order `Function::eval` receives them.
pub const BC_VARIABLES: &[&str] = &["x", "y", "z", "t"];

const BC_KEYS: &[&str] = &["Type", "Node Set", "Coordinate", "Value"];

/// Node sets and conditions of the deck.
#[derive(Debug, Clone, Default)]
pub struct BoundaryConditionDeck {
    /// Node sets defined in the deck, in deck order.
    pub node_sets: Vec<NodeSet>,
    /// Conditions, in deck order.
    pub conditions: Vec<BoundaryCondition>,
}

/// Reads the list. `point_of` maps 1-based node numbers to point indices; `n_points` sizes
/// the `Full Domain` set; `mesh_sets` are the discretization's node sets (normalised names),
/// which deck-defined sets must not duplicate (spec §8.1).
///
/// # Errors
/// Malformed entries, unknown node sets and condition types, bad coordinates, values that do
/// not compile, condition types of later issues (`Unsupported`).
pub fn read(
    list: &ParamList,
    base: &Path,
    n_points: usize,
    point_of: &dyn Fn(i64) -> Option<u32>,
    mesh_sets: Vec<NodeSet>,
    warnings: &mut Vec<String>,
) -> Result<BoundaryConditionDeck, DeckError> {
    let mut out = BoundaryConditionDeck {
        node_sets: mesh_sets,
        conditions: Vec::new(),
    };
    for entry in list.entries() {
        if entry.value.as_list().is_some() {
            continue;
        }
        if entry
            .name
            .eq_ignore_ascii_case("Create Node Set For Rank Deficient Nodes")
        {
            continue;
        }
        if !node_sets::is_node_set_key(&entry.name) {
            return Err(DeckError::invalid(
                &entry.span,
                &entry.name,
                "a plain entry of `Boundary Conditions` must define a node set, so its name must contain \"Node Set\"; conditions are sublists",
            ));
        }
        let value = match &entry.value {
            Value::Str(s) => s.clone(),
            Value::Int(i) => i.to_string(),
            _ => {
                return Err(DeckError::invalid(
                    &entry.span,
                    &entry.name,
                    "a node set is a string: a list of node numbers or a file name",
                ));
            }
        };
        let name = node_sets::normalize(&entry.name);
        if out.node_sets.iter().any(|s| s.name == name) {
            return Err(DeckError::invalid(
                &entry.span,
                &entry.name,
                format!("node set {name} is defined twice"),
            ));
        }
        let points = node_sets::parse_value(&value, base, &entry.span, &entry.name, point_of)?;
        out.node_sets.push(NodeSet { name, points });
    }
    for bc in list.sublists() {
        let c = condition(bc, &out.node_sets, n_points)?;
        if c.kind == BcKind::ThermalFlux {
            warnings.push(format!(
                "{}: `Thermal Flux` \"{}\" holds its node set's temperature at 0, as Peridigm's \
                 NeumannBC does: that class never evaluates `Value` and writes nodal values \
                 that start at 0 and are never updated (no heat flux is applied)",
                bc.span_of("Type"),
                c.name
            ));
        }
        out.conditions.push(c);
    }
    Ok(out)
}

fn condition(
    bc: &ParamList,
    sets: &[NodeSet],
    n_points: usize,
) -> Result<BoundaryCondition, DeckError> {
    bc.check_keys(BC_KEYS)?;
    let ty = bc.req_str("Type")?;
    let norm = node_sets::normalize(ty);
    let canonical = PERIDIGM_TYPES
        .iter()
        .copied()
        .find(|t| node_sets::normalize(t) == norm);
    let Some(canonical) = canonical else {
        return Err(DeckError::UnknownName {
            span: bc.span_of("Type").clone(),
            key: "Type".into(),
            what: "boundary condition type".into(),
            name: ty.into(),
            suggestion: crate::deck::suggest(ty, PERIDIGM_TYPES.iter().copied())
                .map(str::to_string),
            valid: PERIDIGM_TYPES.iter().map(|s| s.to_string()).collect(),
        });
    };
    if !SUPPORTED_TYPES.contains(&canonical) {
        return Err(DeckError::unsupported(
            bc.span_of("Type"),
            &format!("Type: {canonical}"),
            "not implemented in this build",
        ));
    }
    let kind = match canonical {
        "Initial Displacement" => BcKind::InitialDisplacement,
        "Initial Velocity" => BcKind::InitialVelocity,
        "Prescribed Displacement" => BcKind::PrescribedDisplacement,
        "Initial Temperature" => BcKind::InitialTemperature,
        "Prescribed Temperature" => BcKind::PrescribedTemperature,
        "Thermal Flux" => BcKind::ThermalFlux,
        "Prescribed Fluid Pressure U" => BcKind::PrescribedFluidPressure,
        "Initial Fluid Pressure U" => BcKind::InitialFluidPressure,
        _ => BcKind::BodyForce,
    };
    let set_name = bc.req_str("Node Set")?;
    let norm_set = node_sets::normalize(set_name);
    let points: Vec<u32> = if norm_set == FULL_DOMAIN {
        (0..n_points as u32).collect()
    } else if norm_set == ALL_SETS {
        let mut all: Vec<u32> = sets.iter().flat_map(|s| s.points.iter().copied()).collect();
        all.sort_unstable();
        all.dedup();
        all
    } else {
        match sets.iter().find(|s| s.name == norm_set) {
            Some(s) => s.points.clone(),
            None => {
                let mut valid: Vec<String> = sets.iter().map(|s| s.name.clone()).collect();
                valid.extend(["Full Domain".to_string(), "All Sets".to_string()]);
                return Err(DeckError::UnknownName {
                    span: bc.span_of("Node Set").clone(),
                    key: "Node Set".into(),
                    what: "node set".into(),
                    name: set_name.into(),
                    suggestion: crate::deck::suggest(&norm_set, valid.iter().map(String::as_str))
                        .map(str::to_string),
                    valid,
                });
            }
        }
    };
    let coordinate = match bc.str("Coordinate")?.map(|c| c.trim().to_ascii_lowercase()) {
        None => 0,
        Some(c) => match c.as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => {
                return Err(DeckError::invalid(
                    bc.span_of("Coordinate"),
                    "Coordinate",
                    format!("must be x, y or z, found \"{c}\""),
                ));
            }
        },
    };
    if coordinate != 0
        && matches!(
            kind,
            BcKind::InitialTemperature | BcKind::PrescribedTemperature | BcKind::ThermalFlux
        )
    {
        return Err(DeckError::invalid(
            bc.span_of("Coordinate"),
            "Coordinate",
            "a temperature is a scalar: leave Coordinate out (or give x, as Peridigm allows)",
        ));
    }
    if coordinate != 0
        && matches!(
            kind,
            BcKind::InitialFluidPressure | BcKind::PrescribedFluidPressure
        )
    {
        // Peridigm adds the coordinate to the pressure's offset in the 4-unknown vector
        // (`applyKinematicBC_InsertZeros`), so y or z would pin the next point's x.
        return Err(DeckError::invalid(
            bc.span_of("Coordinate"),
            "Coordinate",
            "a fluid pressure is a scalar: leave Coordinate out or give x (Peridigm would apply y or z to the next point's displacement unknowns)",
        ));
    }
    let source = match bc.get("Value").map(|p| &p.value) {
        Some(Value::Str(s)) => s.clone(),
        // A number is its own expression. Peridigm rounds it to 6 significant digits first
        // (spec §8.2, Appendix A.23); we keep every digit the user wrote.
        Some(Value::Double(v)) => format!("{v:e}"),
        // A whole number that came from `{expr}` substitution stands for a double (issue 3).
        Some(Value::Int(i)) if bc.substituted("Value") => format!("{i}.0"),
        Some(Value::Int(i)) => {
            return Err(DeckError::WrongType {
                span: bc.span_of("Value").clone(),
                key: "Value".into(),
                expected: "string expression or double",
                found: "int",
                hint: Some(format!(
                    "write \"{i}\" or {i}.0 (Peridigm rejects integer values too)"
                )),
            });
        }
        Some(_) => {
            return Err(DeckError::invalid(
                bc.span_of("Value"),
                "Value",
                "must be a string expression or a number",
            ));
        }
        None => {
            return Err(DeckError::MissingKey {
                span: bc.span.clone(),
                key: "Value".into(),
                list_path: bc.path.clone(),
            });
        }
    };
    // Peridigm's NeumannBC reads `Value` (it must be there) but never compiles or evaluates
    // it: what a `Thermal Flux` writes is 0.
    let source = if kind == BcKind::ThermalFlux {
        "0.0".to_string()
    } else {
        source
    };
    let value = Function::compile(&source, BC_VARIABLES).map_err(|e| {
        DeckError::invalid(
            bc.span_of("Value"),
            "Value",
            crate::deck::error::expression_message(&source, &e.message, e.line, e.col),
        )
    })?;
    Ok(BoundaryCondition {
        name: bc.name.clone(),
        kind,
        points,
        coordinate,
        value,
    })
}
