//! Restart (Users Guide §3.10.1; spec §12): the complete state of a run, saved at its end (and
//! every `Restart Frequency` steps), from which a later run of the same model continues.
//!
//! Where: as in Peridigm, numbered directories `restart-000001`, `restart-000002`, … in the
//! output directory (the current directory by default), each holding `state.bin` (a
//! distributed run: one `state-part-NNNNNN.bin` per rank, each rank's owned points, which
//! [`read`] assembles, so a state resumes on any number of ranks) and, for
//! people, `currentTime.txt` (Peridigm's two lines `Current time is` / the time, here written
//! with every digit). A new directory is numbered one past the highest present, and appears
//! whole (it is written under a temporary name, synced, then renamed). A run writing every
//! `Restart Frequency` steps keeps only its newest such state, plus the one at its end.
//!
//! When: a deck with `Restart: true` resumes from the newest saved state whose time equals
//! the first solver's `Initial Time` (within a millionth of a step); without one it starts
//! afresh. Peridigm requires the times to agree exactly and otherwise aborts; here a deck
//! that starts at another time simply runs from its initial conditions (so the first run of a
//! pair can be repeated), with a note naming the saved times.
//!
//! What: `state.bin` is `PDRESTRT`, the format version (u32, little-endian), the header length
//! (u32) and header, the payload length (u64) and payload, both encoded with postcard, then the
//! SHA-256 of everything before it. The header holds the peridigm version, a SHA-256 of the
//! model (the deck's `Discretization`, `Materials`, `Damage Models`, `Blocks` and `Contact`
//! lists, and the points, volumes, blocks and bond families they produced), the point and bond
//! counts, the time, the step and the time step. The payload holds every state array of the run
//! by name (kinematics at N, bond damage N and NP1, bond force states, LPS weighted volume and
//! dilatation, point damage, temperatures, and every material state field N and NP1, e.g.
//! `Lambda`, `Deviatoric_Plastic_Extension`) and where each output stream stood. A file of another format
//! version, another model, or that is damaged is a clear error; conditions (`Boundary
//! Conditions`), the solver and the outputs may change between the runs, as in Peridigm.
use std::fs::{self, File};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondDamage, BondForces};
use components::point::Kinematics;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use systems::damage::PointDamage;
use systems::material::correspondence::{CorrespondencePoint, CorrespondenceState, N as CORR_N};
use systems::material::elastic::LpsState;
use systems::material::state::{MaterialState, Steps};

use crate::deck::{DeckError, ParamList, Value};
use crate::output::exodus::OutputResume;
use crate::world::Model;

/// Version of the `state.bin` layout; bump it whenever [`Header`] or [`Payload`] change.
pub const FORMAT_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"PDRESTRT";
/// The state file in a restart directory.
pub const STATE_FILE: &str = "state.bin";
/// Peridigm's time file in a restart directory.
pub const TIME_FILE: &str = "currentTime.txt";
/// Deck lists whose content defines the model (see the module docs).
const MODEL_LISTS: &[&str] = &[
    "Discretization",
    "Materials",
    "Damage Models",
    "Blocks",
    "Contact",
    crate::world::rkpm::KERNELS_KEY,
];

/// What the deck asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RestartSettings {
    /// `Restart Frequency`: also save every this many steps.
    pub frequency: Option<u64>,
}

/// Reads `Restart`: a top-level bool, or Peridigm's list with `Restart: true` (Users Guide
/// §3.10.1) and optionally `Restart Frequency` (steps; this build's addition). `Restart: false`
/// turns it off (Peridigm enables restart whenever the key is present, spec §12).
///
/// # Errors
/// Wrong types, unknown keys, a frequency below 1.
pub fn settings(deck: &ParamList) -> Result<Option<RestartSettings>, DeckError> {
    let Some(p) = deck.get("Restart") else {
        return Ok(None);
    };
    match &p.value {
        Value::Bool(b) => Ok(b.then_some(RestartSettings { frequency: None })),
        Value::List(l) => {
            l.check_keys(&["Restart", "Restart Frequency"])?;
            if l.bool("Restart")? == Some(false) {
                return Ok(None);
            }
            let frequency = match l.i64("Restart Frequency")? {
                None => None,
                Some(f) if f >= 1 => Some(f as u64),
                Some(f) => {
                    return Err(DeckError::invalid(
                        l.span_of("Restart Frequency"),
                        "Restart Frequency",
                        format!("must be a number of steps, 1 or more, found {f}"),
                    ));
                }
            };
            Ok(Some(RestartSettings { frequency }))
        }
        _ => Err(DeckError::invalid(
            &p.span,
            "Restart",
            "write `Restart: true`, or a `Restart` list holding `Restart: true`",
        )),
    }
}

/// Why a restart file cannot be used. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum RestartError {
    /// The operating system refused.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// What it said.
        #[source]
        source: std::io::Error,
    },
    /// Not a restart file of this program.
    #[error("{}: not a peridigm restart file", path.display())]
    NotRestart {
        /// The file.
        path: PathBuf,
    },
    /// Another format version.
    #[error(
        "{}: written in restart format version {found}, but this build (peridigm {}) reads version {FORMAT_VERSION}; repeat the earlier run with this build, or remove the directory to start afresh",
        path.display(), env!("CARGO_PKG_VERSION")
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u32,
    },
    /// Damaged or cut short.
    #[error("{}: the file is damaged or incomplete ({what}); remove the directory to start afresh", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What failed.
        what: String,
    },
    /// Written for another model.
    #[error(
        "{}: this restart state was written for another model ({what}); the deck's Discretization, Materials, Damage Models, Blocks and Contact, and the mesh, must be those of the run that wrote it",
        path.display()
    )]
    OtherModel {
        /// The file.
        path: PathBuf,
        /// What differs.
        what: String,
    },
}

/// The fixed-size part of a state file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// `CARGO_PKG_VERSION` of the writer.
    pub code_version: String,
    /// [`model_hash`] of the model.
    pub model_hash: [u8; 32],
    /// Points.
    pub points: u64,
    /// Directed bonds.
    pub bonds: u64,
    /// Time of the state.
    pub time: f64,
    /// The run's time origin: step k is at `origin + k·dt`.
    pub origin: f64,
    /// Steps since the origin.
    pub step: u64,
    /// Time step.
    pub dt: f64,
}

/// The state arrays and output positions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Payload {
    /// Every state array, by name.
    pub arrays: Vec<(String, Vec<f64>)>,
    /// Where each output stream stood.
    pub outputs: Vec<OutputResume>,
}

/// A state read back from a restart directory.
#[derive(Debug, Clone)]
pub struct RestartState {
    /// The directory it came from.
    pub dir: PathBuf,
    /// The header.
    pub header: Header,
    /// The data.
    pub payload: Payload,
}

impl RestartState {
    /// Where the output stream writing `file` (a file name in the output directory) stood.
    pub fn output(&self, file: &str) -> Option<&OutputResume> {
        self.payload.outputs.iter().find(|o| o.file == file)
    }
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> RestartError + '_ {
    move |source| RestartError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// SHA-256 of what defines the model (see the module docs).
pub fn model_hash(deck: &ParamList, model: &Model) -> [u8; 32] {
    let mut h = Sha256::new();
    h.update(b"peridigm model\n");
    for name in MODEL_LISTS {
        if let Some(p) = deck.get(name) {
            canonical(&mut h, &p.name, &p.value);
        }
    }
    let p = &model.points;
    for x in &p.reference {
        for c in x.to_array() {
            h.update(c.to_le_bytes());
        }
    }
    for v in &p.volume {
        h.update(v.to_le_bytes());
    }
    for b in &p.block {
        h.update(b.to_le_bytes());
    }
    for g in &p.global_id {
        h.update(g.to_le_bytes());
    }
    for o in &model.bonds.offsets {
        h.update((*o as u64).to_le_bytes());
    }
    for n in &model.bonds.neighbors {
        h.update(n.to_le_bytes());
    }
    h.finalize().into()
}

/// Feeds a deck entry to the hash: names folded to lower case (deck keys are matched without
/// regard to case), types tagged, values as the deck reader holds them, spans ignored.
fn canonical(h: &mut Sha256, name: &str, value: &Value) {
    h.update(name.to_ascii_lowercase().as_bytes());
    match value {
        Value::List(l) => {
            h.update(b"{");
            for e in l.entries() {
                canonical(h, &e.name, &e.value);
            }
            h.update(b"}");
        }
        v => {
            h.update(format!("={}:{v}\n", v.type_name()).as_bytes());
        }
    }
}

/// The state arrays of `world`, by name (see the module docs).
pub fn capture(world: &World) -> Vec<(String, Vec<f64>)> {
    let flat = |v: &[DVec3]| v.iter().flat_map(|x| x.to_array()).collect::<Vec<f64>>();
    let kin = world.resource::<Kinematics>();
    let damage = world.resource::<BondDamage>();
    let lps = world.resource::<LpsState>();
    let mut arrays: Vec<(String, Vec<f64>)> = vec![
        ("Displacement".into(), flat(&kin.displacement)),
        ("Coordinates".into(), flat(&kin.current)),
        ("Velocity".into(), flat(&kin.velocity)),
        ("Acceleration".into(), flat(&kin.acceleration)),
        ("Force_Density".into(), flat(&kin.force_density)),
        (
            "External_Force_Density".into(),
            flat(&kin.external_force_density),
        ),
        // The compact layout updates damage in place, as one byte per bond
        // (`pair_force::compact`): between steps d^N = d^NP1, written as f64 as a full-layout
        // run writes it (the file format does not depend on the layout).
        (
            "Bond_Damage_N".into(),
            if damage.n.is_empty() {
                damage.np1_values().into_owned()
            } else {
                damage.n.clone()
            },
        ),
        ("Bond_Damage_NP1".into(), damage.np1_values().into_owned()),
        (
            // The pair-force path keeps no force state (`run::take_pair_force_path`): the
            // state it would hold is written as zeros, what a fresh run starts with.
            "Bond_Force_State".into(),
            match &world.resource::<BondForces>().t {
                t if t.is_empty() => vec![0.0; damage.len()],
                t => t.clone(),
            },
        ),
        ("Weighted_Volume".into(), lps.weighted_volume.clone()),
        ("Dilatation".into(), lps.dilatation.clone()),
        ("Damage".into(), systems::damage::point_damage_values(world)),
    ];
    let temps = world.resource::<components::thermal::Temperatures>();
    arrays.push(("Temperature".into(), temps.temperature.clone()));
    arrays.push(("Temperature_Change".into(), temps.change.clone()));
    // Every material state field, in registration order (see `systems::material::state`).
    for f in world.resource::<MaterialState>().fields() {
        match &f.steps {
            Steps::Constant(v) => arrays.push((format!("Material_{}", f.name), v.clone())),
            Steps::TwoStep { n, np1 } => {
                arrays.push((format!("Material_{}_N", f.name), n.clone()));
                arrays.push((format!("Material_{}_NP1", f.name), np1.clone()));
            }
        }
    }
    // The correspondence state N (empty without a correspondence block): the next step
    // recomputes everything else from it.
    let corr = world.resource::<CorrespondenceState>();
    let tensors = |f: &dyn Fn(&CorrespondencePoint) -> &[f64; 9]| -> Vec<f64> {
        corr.points.iter().flat_map(|p| *f(p)).collect()
    };
    arrays.push((
        "Left_Stretch_Tensor_N".into(),
        tensors(&|p| &p.left_stretch[CORR_N]),
    ));
    arrays.push((
        "Rotation_Tensor_N".into(),
        tensors(&|p| &p.rotation[CORR_N]),
    ));
    arrays.push((
        "Unrotated_Cauchy_Stress_N".into(),
        tensors(&|p| &p.unrotated_cauchy_stress[CORR_N]),
    ));
    arrays.push((
        "Equivalent_Plastic_Strain_N".into(),
        corr.points
            .iter()
            .map(|p| p.equivalent_plastic_strain[CORR_N])
            .collect(),
    ));
    arrays
}

/// Puts the arrays of `payload` into `world`; every array [`capture`] writes must be there
/// with the length the world has.
///
/// # Errors
/// A missing, unknown or wrongly sized array (the message says which).
pub fn restore(world: &mut World, arrays: &[(String, Vec<f64>)]) -> Result<(), String> {
    let expected = capture(world);
    for (name, _) in arrays {
        if !expected.iter().any(|(n, _)| n == name) {
            return Err(format!(
                "it holds a state array this build does not know, {name}"
            ));
        }
    }
    let get = |name: &str, len: usize| -> Result<Vec<f64>, String> {
        let (_, v) = arrays
            .iter()
            .find(|(n, _)| n == name)
            .ok_or_else(|| format!("it lacks the state array {name}"))?;
        if v.len() != len {
            return Err(format!(
                "its {name} holds {} values where this model has {len}",
                v.len()
            ));
        }
        Ok(v.clone())
    };
    let vectors = |v: Vec<f64>| -> Vec<DVec3> {
        v.chunks_exact(3)
            .map(|c| DVec3::new(c[0], c[1], c[2]))
            .collect()
    };
    let len = |name: &str| {
        expected
            .iter()
            .find(|(n, _)| n == name)
            .map_or(0, |(_, v)| v.len())
    };
    let mut kin = world.resource_mut::<Kinematics>().clone();
    kin.displacement = vectors(get("Displacement", len("Displacement"))?);
    kin.current = vectors(get("Coordinates", len("Coordinates"))?);
    kin.velocity = vectors(get("Velocity", len("Velocity"))?);
    kin.acceleration = vectors(get("Acceleration", len("Acceleration"))?);
    kin.force_density = vectors(get("Force_Density", len("Force_Density"))?);
    kin.external_force_density = vectors(get(
        "External_Force_Density",
        len("External_Force_Density"),
    )?);
    // Restored in the storage the world's layout has: the compact layout keeps one damage
    // array (see `capture`), as bytes where every value is 0 or 1 (`BondDamage::make_binary`).
    let (keeps_n, binary) = {
        let d = world.resource::<BondDamage>();
        (!d.n.is_empty(), d.is_binary())
    };
    let n = get("Bond_Damage_N", len("Bond_Damage_N"))?;
    let mut damage = BondDamage {
        n: if keeps_n { n } else { Vec::new() },
        np1: get("Bond_Damage_NP1", len("Bond_Damage_NP1"))?,
        binary: Vec::new(),
    };
    if binary {
        damage.make_binary();
    }
    // The pair-force path keeps no force state (see `capture`): it stays released.
    let t = get("Bond_Force_State", len("Bond_Force_State"))?;
    let forces = BondForces {
        t: if world.resource::<BondForces>().t.is_empty() {
            Vec::new()
        } else {
            t
        },
    };
    let lps = LpsState {
        weighted_volume: get("Weighted_Volume", len("Weighted_Volume"))?,
        dilatation: get("Dilatation", len("Dilatation"))?,
    };
    let point_damage = PointDamage::stored(get("Damage", len("Damage"))?);
    let temps = components::thermal::Temperatures {
        temperature: get("Temperature", len("Temperature"))?,
        change: get("Temperature_Change", len("Temperature_Change"))?,
    };
    let mut state = world.resource::<MaterialState>().clone();
    for f in state.fields_mut() {
        match &mut f.steps {
            Steps::Constant(v) => {
                let name = format!("Material_{}", f.name);
                *v = get(&name, len(&name))?;
            }
            Steps::TwoStep { n, np1 } => {
                let name = format!("Material_{}_N", f.name);
                *n = get(&name, len(&name))?;
                let name = format!("Material_{}_NP1", f.name);
                *np1 = get(&name, len(&name))?;
            }
        }
    }
    world.insert_resource(temps);
    world.insert_resource(state);
    let mut corr = world.resource::<CorrespondenceState>().clone();
    let stretch = get("Left_Stretch_Tensor_N", len("Left_Stretch_Tensor_N"))?;
    let rotation = get("Rotation_Tensor_N", len("Rotation_Tensor_N"))?;
    let stress = get(
        "Unrotated_Cauchy_Stress_N",
        len("Unrotated_Cauchy_Stress_N"),
    )?;
    let eqps = get(
        "Equivalent_Plastic_Strain_N",
        len("Equivalent_Plastic_Strain_N"),
    )?;
    let tensor = |v: &[f64], k: usize| -> [f64; 9] {
        v[9 * k..9 * k + 9]
            .try_into()
            .expect("invariant: lengths checked above")
    };
    let change = &world.resource::<components::thermal::Temperatures>().change;
    for (k, p) in corr.points.iter_mut().enumerate() {
        // ΔT_N of the correspondence state is the accepted step's `Temperature_Change`,
        // which the restart holds (the next step's ΔT_{n+1} is set by its own BCs).
        p.temperature_change = [change[k]; 2];
        p.left_stretch = [tensor(&stretch, k); 2];
        p.rotation = [tensor(&rotation, k); 2];
        p.unrotated_cauchy_stress = [tensor(&stress, k); 2];
        p.equivalent_plastic_strain = [eqps[k]; 2];
    }
    world.insert_resource(corr);
    world.insert_resource(kin);
    world.insert_resource(damage);
    world.insert_resource(forces);
    world.insert_resource(lps);
    world.insert_resource(point_damage);
    Ok(())
}

/// The number of a directory name `restart-NNNNNN`.
fn number_of(name: &str) -> Option<u32> {
    let digits = name.strip_prefix("restart-")?;
    (digits.len() >= 6 && digits.bytes().all(|b| b.is_ascii_digit()))
        .then(|| digits.parse().ok())
        .flatten()
}

/// The restart directories in `dir` with their numbers, ascending.
///
/// # Errors
/// `dir` cannot be listed (a missing directory has none).
pub fn list(dir: &Path) -> Result<Vec<(u32, PathBuf)>, RestartError> {
    let entries = match fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(io(dir)(e)),
    };
    let mut out = Vec::new();
    for e in entries {
        let e = e.map_err(io(dir))?;
        if let Some(n) = e.file_name().to_str().and_then(number_of)
            && e.path().is_dir()
        {
            out.push((n, e.path()));
        }
    }
    out.sort();
    Ok(out)
}

/// The time a restart directory's `currentTime.txt` states.
pub fn saved_time(dir: &Path) -> Option<f64> {
    let text = fs::read_to_string(dir.join(TIME_FILE)).ok()?;
    text.lines().nth(1)?.trim().parse().ok()
}

/// What [`find`] found: the directory to resume from, and every other saved state with its
/// time.
pub type Found = (Option<PathBuf>, Vec<(PathBuf, f64)>);

/// The newest restart directory in `dir` saved at `t0` (within 1e-6 `dt`), and the times of
/// all the others (for a note when none matches).
///
/// # Errors
/// `dir` cannot be listed.
pub fn find(dir: &Path, t0: f64, dt: f64) -> Result<Found, RestartError> {
    let mut found = None;
    let mut others = Vec::new();
    for (_, d) in list(dir)?.into_iter().rev() {
        match saved_time(&d) {
            Some(t) if found.is_none() && (t - t0).abs() <= 1e-6 * dt => found = Some(d),
            Some(t) => others.push((d, t)),
            None => {}
        }
    }
    Ok((found, others))
}

/// Reads and checks the state of restart directory `dir`: its `state.bin`, or, as a
/// distributed run writes it, one `state-part-NNNNNN.bin` per rank, assembled into the state of
/// all the points (the same arrays a serial run's `state.bin` holds). Each file's magic,
/// version and checksum are checked, then the model hash and the point and bond counts against
/// `model_hash` and `model`.
///
/// # Errors
/// See [`RestartError`].
pub fn read(
    dir: &Path,
    model_hash: &[u8; 32],
    model: &Model,
) -> Result<RestartState, RestartError> {
    let whole = dir.join(STATE_FILE);
    if whole.exists() {
        let (header, payload) = read_file(&whole, model_hash, model)?;
        return Ok(RestartState {
            dir: dir.to_path_buf(),
            header,
            payload,
        });
    }
    let mut parts = Vec::new();
    let entries = fs::read_dir(dir).map_err(io(dir))?;
    for entry in entries {
        let path = entry.map_err(io(dir))?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        if name.is_some_and(|n| n.starts_with("state-part-") && n.ends_with(".bin")) {
            parts.push(path);
        }
    }
    if parts.is_empty() {
        // The error a missing state.bin gives.
        read_file(&whole, model_hash, model)?;
    }
    parts.sort();
    let mut read = Vec::with_capacity(parts.len());
    for path in &parts {
        read.push((path.clone(), read_file(path, model_hash, model)?));
    }
    assemble_parts(dir, read, model)
}

/// Name of rank `rank`'s state file in a restart directory of a distributed run.
pub fn part_file(rank: u32) -> String {
    format!("state-part-{rank:06}.bin")
}

/// The global indices (as f64) of the points a part of a distributed state holds.
pub const PART_POINTS: &str = "Part_Points";
/// Per array of a part (in order, the two `Part_` arrays excluded): the values per point, or
/// −1 for an array with one value per bond of the part's points.
pub const PART_LAYOUT: &str = "Part_Layout";

/// The state of all points from the parts of a distributed run's restart directory.
fn assemble_parts(
    dir: &Path,
    parts: Vec<(PathBuf, (Header, Payload))>,
    model: &Model,
) -> Result<RestartState, RestartError> {
    let n = model.points.len();
    let offsets = &model.bonds.offsets;
    let corrupt = |path: &Path, what: String| RestartError::Corrupt {
        path: path.to_path_buf(),
        what,
    };
    let mut arrays: Vec<(String, Vec<f64>)> = Vec::new();
    let mut outputs = Vec::new();
    let mut header = None;
    let mut covered = vec![false; n];
    for (path, (h, payload)) in parts {
        let get = |name: &str| {
            payload
                .arrays
                .iter()
                .find(|(k, _)| k == name)
                .map(|(_, v)| v.clone())
                .ok_or_else(|| corrupt(&path, format!("a part without {name}")))
        };
        let points = get(PART_POINTS)?;
        let layout = get(PART_LAYOUT)?;
        let data: Vec<&(String, Vec<f64>)> = payload
            .arrays
            .iter()
            .filter(|(k, _)| k != PART_POINTS && k != PART_LAYOUT)
            .collect();
        if layout.len() != data.len() {
            return Err(corrupt(&path, "layout length".into()));
        }
        if arrays.is_empty() {
            arrays = data
                .iter()
                .zip(&layout)
                .map(|((name, _), &w)| {
                    let len = if w < 0.0 {
                        model.bonds.n_bonds()
                    } else {
                        n * w as usize
                    };
                    (name.clone(), vec![0.0; len])
                })
                .collect();
        }
        if data.len() != arrays.len() || data.iter().zip(&arrays).any(|(a, b)| a.0 != b.0) {
            return Err(corrupt(&path, "parts hold different arrays".into()));
        }
        let ids: Vec<usize> = points.iter().map(|&g| g as usize).collect();
        if ids.iter().any(|&g| g >= n || covered[g]) {
            return Err(corrupt(
                &path,
                "a point out of range or in two parts".into(),
            ));
        }
        for &g in &ids {
            covered[g] = true;
        }
        for (((_, values), &w), (_, global)) in data.iter().zip(&layout).zip(arrays.iter_mut()) {
            let mut at = 0;
            for &g in &ids {
                let range = if w < 0.0 {
                    offsets[g]..offsets[g + 1]
                } else {
                    let w = w as usize;
                    g * w..(g + 1) * w
                };
                let len = range.len();
                if at + len > values.len() {
                    return Err(corrupt(&path, "an array shorter than its points".into()));
                }
                global[range].copy_from_slice(&values[at..at + len]);
                at += len;
            }
            if at != values.len() {
                return Err(corrupt(&path, "an array longer than its points".into()));
            }
        }
        outputs.extend(payload.outputs.iter().cloned());
        header.get_or_insert(h);
    }
    if let Some(g) = covered.iter().position(|&c| !c) {
        return Err(RestartError::Corrupt {
            path: dir.to_path_buf(),
            what: format!("no part holds point {}", g + 1),
        });
    }
    Ok(RestartState {
        dir: dir.to_path_buf(),
        header: header.expect("invariant: at least one part"),
        payload: Payload { arrays, outputs },
    })
}

/// Reads and checks one state file (see [`read`]).
fn read_file(
    path: &Path,
    model_hash: &[u8; 32],
    model: &Model,
) -> Result<(Header, Payload), RestartError> {
    let path = path.to_path_buf();
    let mut bytes = Vec::new();
    File::open(&path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .map_err(io(&path))?;
    if bytes.len() < 16 || &bytes[..8] != MAGIC {
        return Err(RestartError::NotRestart { path });
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(RestartError::Version {
            path,
            found: version,
        });
    }
    let corrupt = |what: &str| RestartError::Corrupt {
        path: path.clone(),
        what: what.into(),
    };
    if bytes.len() < 32 + 16 {
        return Err(corrupt("too short"));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 32);
    if Sha256::digest(body).as_slice() != sum {
        return Err(corrupt("checksum mismatch"));
    }
    let header_len = u32::from_le_bytes(body[12..16].try_into().expect("4 bytes")) as usize;
    let header_end = 16 + header_len;
    if body.len() < header_end + 8 {
        return Err(corrupt("header length"));
    }
    let header: Header =
        postcard::from_bytes(&body[16..header_end]).map_err(|e| corrupt(&e.to_string()))?;
    let payload_len = u64::from_le_bytes(
        body[header_end..header_end + 8]
            .try_into()
            .expect("8 bytes"),
    ) as usize;
    if body.len() != header_end + 8 + payload_len {
        return Err(corrupt("payload length"));
    }
    let payload: Payload =
        postcard::from_bytes(&body[header_end + 8..]).map_err(|e| corrupt(&e.to_string()))?;
    let other = |what: String| RestartError::OtherModel {
        path: path.clone(),
        what,
    };
    let points = model.points.len() as u64;
    let bonds = model.bonds.n_bonds() as u64;
    if header.points != points || header.bonds != bonds {
        return Err(other(format!(
            "{} points and {} bonds, this deck has {points} and {bonds}",
            header.points, header.bonds
        )));
    }
    if &header.model_hash != model_hash {
        return Err(other("the model hash differs".into()));
    }
    Ok((header, payload))
}

/// Writes a new restart directory `restart-<number>` in `dir` holding `header` and `payload`.
///
/// # Errors
/// A file cannot be written.
pub fn write(
    dir: &Path,
    number: u32,
    header: &Header,
    payload: &Payload,
) -> Result<PathBuf, RestartError> {
    let partial = begin_directory(dir, number)?;
    write_file(&partial.join(STATE_FILE), header, payload)?;
    finish_directory(dir, number, header.time)
}

/// The temporary directory restart directory `number` is written in, created empty.
///
/// # Errors
/// It cannot be created.
pub fn begin_directory(dir: &Path, number: u32) -> Result<PathBuf, RestartError> {
    let partial = partial_directory(dir, number);
    if partial.exists() {
        fs::remove_dir_all(&partial).map_err(io(&partial))?;
    }
    fs::create_dir_all(&partial).map_err(io(&partial))?;
    Ok(partial)
}

/// Where restart directory `number` is written before it appears whole.
pub fn partial_directory(dir: &Path, number: u32) -> PathBuf {
    dir.join(format!(".restart-{number:06}.partial"))
}

/// Writes one state file (`state.bin`, or a distributed run's part), synced.
///
/// # Errors
/// It cannot be written.
pub fn write_file(path: &Path, header: &Header, payload: &Payload) -> Result<(), RestartError> {
    let header_bytes = postcard::to_allocvec(header).expect("invariant: a header serialises");
    let payload_bytes = postcard::to_allocvec(payload).expect("invariant: a payload serialises");
    let mut body = Vec::with_capacity(header_bytes.len() + payload_bytes.len() + 64);
    body.extend_from_slice(MAGIC);
    body.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    body.extend_from_slice(&(header_bytes.len() as u32).to_le_bytes());
    body.extend_from_slice(&header_bytes);
    body.extend_from_slice(&(payload_bytes.len() as u64).to_le_bytes());
    body.extend_from_slice(&payload_bytes);
    let sum = Sha256::digest(&body);
    body.extend_from_slice(&sum);
    write_synced(path, &body)
}

fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), RestartError> {
    let mut f = File::create(path).map_err(io(path))?;
    f.write_all(bytes).map_err(io(path))?;
    f.sync_all().map_err(io(path))
}

/// Adds the time file to the partial directory of restart `number` and renames it into
/// place, replacing an older directory of that number.
///
/// # Errors
/// A file cannot be written or the directory renamed.
pub fn finish_directory(dir: &Path, number: u32, time: f64) -> Result<PathBuf, RestartError> {
    let partial = partial_directory(dir, number);
    let target = dir.join(format!("restart-{number:06}"));
    write_synced(
        &partial.join(TIME_FILE),
        format!("Current time is\n{time:?}\n").as_bytes(),
    )?;
    if target.exists() {
        fs::remove_dir_all(&target).map_err(io(&target))?;
    }
    fs::rename(&partial, &target).map_err(io(&target))?;
    // The rename is durable once the directory holding it is synced.
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(target)
}

/// Names of the arrays [`capture`] writes with one value per bond (the rest hold a fixed
/// number of values per point).
pub fn bond_arrays(world: &World) -> Vec<String> {
    let mut names: Vec<String> = ["Bond_Damage_N", "Bond_Damage_NP1", "Bond_Force_State"]
        .map(String::from)
        .to_vec();
    for f in world.resource::<MaterialState>().fields() {
        if f.relation == systems::material::state::Relation::Bond {
            match &f.steps {
                Steps::Constant(_) => names.push(format!("Material_{}", f.name)),
                Steps::TwoStep { .. } => {
                    names.push(format!("Material_{}_N", f.name));
                    names.push(format!("Material_{}_NP1", f.name));
                }
            }
        }
    }
    names
}

/// One past the highest restart number in `dir` (1 when there is none).
///
/// # Errors
/// `dir` cannot be listed.
pub fn next_number(dir: &Path) -> Result<u32, RestartError> {
    Ok(list(dir)?.last().map_or(1, |(n, _)| n + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directory_names_parse_like_peridigm_writes_them() {
        assert_eq!(number_of("restart-000001"), Some(1));
        assert_eq!(number_of("restart-1234567"), Some(1234567));
        assert_eq!(number_of("restart-01"), None);
        assert_eq!(number_of("restart-00000a"), None);
        assert_eq!(number_of(".restart-000001.partial"), None);
    }
}
