//! Live visualisation with [rerun](https://rerun.io): the `Rerun` deck section and the
//! `--rerun` / `--rerun-save FILE.rrd` flags stream the point cloud, coloured by a point
//! variable, and every global and compute-class value to a rerun viewer or an `.rrd` recording.
//!
//! This module reads the settings and takes each frame's data out of the world (in every
//! build, so a deck is checked the same way with or without the viewer); the `rerun` cargo
//! feature adds [`stream`], which hands the frames to a logging thread that calls the rerun
//! SDK. What is logged, with its entity paths, on the timelines `step` and `time`:
//!
//! - `/points`: positions X + u, radius (3V/4π)^(1/3), colour of the `Color By` variable
//!   (Damage by default) through `Color Map` over a range fixed for the whole run;
//! - `/fields/NAME`: the same cloud coloured by each further point scalar of `Variables`;
//! - `/arrows/NAME`: each point vector of `Variables` as arrows from the current positions;
//! - `/globals/NAME`, `/compute/LABEL`: each global and compute-class value as a scalar series;
//! - `/bonds/point_N`: the bonds of point `Bonds Of Point` as line strips, grey while intact
//!   and red once broken (to check families and bond filters);
//! - static: `/blocks/NAME` and `/node_sets/NAME` (reference positions of the members) and
//!   `/deck` (the deck text as a document).
use std::path::{Path, PathBuf};

use components::DVec3;
use components::blocks::Blocks;
use components::bonds::{BondDamage, BondFamily};
use components::point::PointData;

use super::fields::{FIELDS, Field, FrameData, Layout, Values};
use super::globals::GLOBALS;
use super::{ComputeClasses, Variable};
use crate::deck::{DeckError, ParamList, Span};
use crate::world::NodeSet;

pub mod colormap;
#[cfg(feature = "rerun")]
pub mod stream;

pub use colormap::{COLOR_MAPS, ColorMap, ColorScale};

/// Keys of the `Rerun` list.
pub const RERUN_KEYS: &[&str] = &[
    "Viewer",
    "Recording File",
    "Frequency",
    "Color By",
    "Color Map",
    "Color Minimum",
    "Color Maximum",
    "Variables",
    "Arrow Scale",
    "Bonds Of Point",
];

/// Frames are logged every `max(10, ⌈steps/200⌉)` steps unless the deck says otherwise: at
/// most about 200 frames per run (a recording of 10⁵ points stays near 0.5 GB), and never
/// more often than every tenth step, which keeps the logging cost under 10 % of the run.
pub fn default_frequency(steps: u64) -> u64 {
    steps.div_ceil(200).max(10)
}

/// Where the frames go.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RerunSinks {
    /// Spawn a viewer, or connect to the one already listening on rerun's default port.
    pub viewer: bool,
    /// Write an `.rrd` recording here.
    pub recording: Option<PathBuf>,
}

impl RerunSinks {
    /// Whether anything is logged at all.
    pub fn any(&self) -> bool {
        self.viewer || self.recording.is_some()
    }
}

/// The `Rerun` section of a deck (or its defaults), with the sinks the command line adds.
#[derive(Debug, Clone, PartialEq)]
pub struct RerunSettings {
    /// Where the section is, if the deck has one (for messages).
    pub span: Option<Span>,
    /// Viewer and recording.
    pub sinks: RerunSinks,
    /// Steps between frames; the initial state and the last step are always logged.
    pub frequency: u64,
    /// The variable that colours `/points` (a vector colours by its magnitude).
    pub color_by: Field,
    /// The colour map of every coloured cloud.
    pub color_map: ColorMap,
    /// `Color Minimum`/`Color Maximum` for `color_by`; without them, see
    /// [`RerunSettings::initial_range`].
    pub color_range: Option<(f64, f64)>,
    /// Point variables (further clouds and arrows), globals and compute classes to log.
    pub variables: Vec<Variable>,
    /// Arrow length per unit of the vector; `None`: fixed at the first frame with a non-zero
    /// vector so that the longest arrow is a tenth of the model's size.
    pub arrow_scale: Option<f64>,
    /// 0-based index of the point whose bonds are drawn.
    pub bonds_of_point: Option<usize>,
}

impl RerunSettings {
    /// The colour range a variable starts with: Damage is [0, 1]; any other is taken from the
    /// first frame where it varies, and kept for the rest of the run so that one colour means
    /// one value in every frame.
    pub fn initial_range(field: Field) -> Option<(f64, f64)> {
        (field == Field::Damage).then_some((0.0, 1.0))
    }

    /// The point scalars and tensors of `variables` (drawn as further clouds, a tensor
    /// coloured by its norm).
    pub fn extra_scalars(&self) -> impl Iterator<Item = Field> + '_ {
        self.variables.iter().filter_map(|v| match v {
            Variable::Point(f) | Variable::Component(f, _) if f.layout() != Layout::NodalVector => {
                Some(*f)
            }
            _ => None,
        })
    }

    /// The point vectors of `variables` (drawn as arrows).
    pub fn arrows(&self) -> impl Iterator<Item = Field> + '_ {
        self.variables.iter().filter_map(|v| match v {
            Variable::Point(f) | Variable::Component(f, _) if f.layout() == Layout::NodalVector => {
                Some(*f)
            }
            _ => None,
        })
    }

    /// The point fields a frame reads (a distributed run gathers them from the ranks).
    pub fn fields(&self) -> Vec<Field> {
        [Field::Displacement, self.color_by]
            .into_iter()
            .chain(self.variables.iter().filter_map(Variable::point_field))
            .collect()
    }

    /// Whether the frame after `step` steps is logged (`last`: the run's final step).
    pub fn logs(&self, step: u64, last: u64) -> bool {
        step.is_multiple_of(self.frequency) || step == last
    }
}

fn field_name(f: Field) -> &'static str {
    FIELDS
        .iter()
        .find(|(_, g)| *g == f)
        .map(|(n, _)| *n)
        .expect("invariant: every field has a name")
}

/// Reads the `Rerun` list (absent: the defaults, logging nowhere until a flag asks).
///
/// # Errors
/// Unknown keys, variables or colour maps, a colour range that is empty, a point number that
/// does not exist.
pub fn rerun_settings(
    deck: &ParamList,
    out_dir: &Path,
    computes: &ComputeClasses,
    points: &PointData,
    steps: u64,
) -> Result<RerunSettings, DeckError> {
    let all_globals = || {
        GLOBALS
            .iter()
            .map(|(_, g)| Variable::Global(*g))
            .chain((0..computes.0.len()).map(Variable::Compute))
            .collect::<Vec<_>>()
    };
    let mut s = RerunSettings {
        span: None,
        sinks: RerunSinks::default(),
        frequency: default_frequency(steps),
        color_by: Field::Damage,
        color_map: ColorMap::Viridis,
        color_range: None,
        variables: all_globals(),
        arrow_scale: None,
        bonds_of_point: None,
    };
    let Some(list) = deck.sublist("Rerun")? else {
        return Ok(s);
    };
    list.check_keys_strict(RERUN_KEYS)?;
    s.span = Some(list.span.clone());
    s.sinks.viewer = list.bool("Viewer")?.unwrap_or(false);
    s.sinks.recording = list.str("Recording File")?.map(|f| out_dir.join(f));
    if let Some(f) = list.i64("Frequency")? {
        if f < 1 {
            return Err(DeckError::invalid(
                list.span_of("Frequency"),
                "Frequency",
                format!("steps between rerun frames must be at least 1, found {f}"),
            ));
        }
        s.frequency = f as u64;
    }
    if let Some(name) = list.str("Color By")? {
        s.color_by = FIELDS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name.trim()))
            .map(|(_, f)| *f)
            .ok_or_else(|| DeckError::UnknownName {
                span: list.span_of("Color By").clone(),
                key: "Color By".into(),
                what: "point variable".into(),
                name: name.into(),
                suggestion: crate::deck::suggest(name, FIELDS.iter().map(|(n, _)| *n))
                    .map(str::to_string),
                valid: FIELDS.iter().map(|(n, _)| n.to_string()).collect(),
            })?;
    }
    let names: Vec<&'static str> = COLOR_MAPS.iter().map(|(n, _)| *n).collect();
    if let Some(name) = list.choice("Color Map", "colour map", &names)? {
        s.color_map = COLOR_MAPS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, m)| *m)
            .expect("invariant: choice returns a listed name");
    }
    match (list.f64("Color Minimum")?, list.f64("Color Maximum")?) {
        (None, None) => {}
        (Some(lo), Some(hi)) if lo < hi && lo.is_finite() && hi.is_finite() => {
            s.color_range = Some((lo, hi));
        }
        (Some(lo), Some(hi)) => {
            return Err(DeckError::invalid(
                list.span_of("Color Maximum"),
                "Color Maximum",
                format!("must be finite and above the Color Minimum ({lo}), found {hi}"),
            ));
        }
        (Some(_), None) | (None, Some(_)) => {
            let (given, missing) = if list.contains("Color Minimum") {
                ("Color Minimum", "Color Maximum")
            } else {
                ("Color Maximum", "Color Minimum")
            };
            return Err(DeckError::invalid(
                list.span_of(given),
                given,
                format!("a colour range needs both ends: add \"{missing}\""),
            ));
        }
    }
    if let Some(v) = list.sublist("Variables")? {
        // Rerun draws a component's whole field, so the output warning does not apply.
        s.variables = super::variables(v, computes, None, &mut Vec::new())?;
        if s.variables.contains(&Variable::BondDamage) {
            let key = v
                .entries()
                .iter()
                .find(|e| e.name.trim().eq_ignore_ascii_case("Bond_Damage"))
                .map_or(&v.span, |e| &e.span);
            return Err(DeckError::invalid(
                key,
                "Bond_Damage",
                "rerun draws bonds with `Bonds Of Point: N` (its bonds as line strips, red once broken), not as a variable",
            ));
        }
    }
    if let Some(a) = list.positive_f64("Arrow Scale")? {
        s.arrow_scale = Some(a);
    }
    if let Some(p) = list.i64("Bonds Of Point")? {
        let index = points.global_id.iter().position(|&g| g as i64 + 1 == p);
        let Some(index) = index else {
            return Err(DeckError::invalid(
                list.span_of("Bonds Of Point"),
                "Bonds Of Point",
                format!(
                    "no point {p}: points are numbered 1 to {} (Element_Id in the output)",
                    points.len()
                ),
            ));
        };
        s.bonds_of_point = Some(index);
    }
    Ok(s)
}

/// What is logged once, before the first frame.
#[derive(Debug, Clone, Default)]
pub struct RerunScene {
    /// The recording's name (the deck file's stem).
    pub name: String,
    /// Number of points.
    pub points: usize,
    /// Radius of every point: (3V/4π)^(1/3), the sphere of the point's volume.
    pub radii: Vec<f32>,
    /// Reference positions, for the membership clouds.
    pub reference: Vec<[f32; 3]>,
    /// Each block's name and its points.
    pub blocks: Vec<(String, Vec<u32>)>,
    /// Each node set's name and its points.
    pub node_sets: Vec<(String, Vec<u32>)>,
    /// The deck file name and its text.
    pub deck: Option<(String, String)>,
    /// Diagonal of the reference bounding box (sets the default arrow length).
    pub size: f64,
    /// Entity name of `/points`' colour variable, and of each extra cloud and arrow field.
    pub color_name: String,
    /// Names of the further clouds, in [`RerunSettings::extra_scalars`] order.
    pub scalar_names: Vec<String>,
    /// Names of the arrow fields, in [`RerunSettings::arrows`] order.
    pub arrow_names: Vec<String>,
    /// Entity paths of the scalar series, in the order of [`RerunFrame::series`].
    pub series_paths: Vec<String>,
    /// Element id (1-based) of the bond point.
    pub bond_point: Option<u64>,
}

impl RerunScene {
    /// The scene of a world about to run.
    pub fn new(
        settings: &RerunSettings,
        frame: &FrameData,
        computes: &ComputeClasses,
        node_sets: &[NodeSet],
        deck: Option<(String, String)>,
    ) -> Self {
        let world = frame.world;
        let points = world.resource::<PointData>();
        let blocks = world.resource::<Blocks>();
        let reference: Vec<[f32; 3]> = points.reference.iter().map(|x| f32x3(*x)).collect();
        let (lo, hi) = points.reference.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), x| (lo.min(*x), hi.max(*x)),
        );
        let size = if points.is_empty() {
            1.0
        } else {
            (hi - lo).length()
        };
        let mut by_block: Vec<Vec<u32>> = vec![Vec::new(); blocks.0.len()];
        for (i, &b) in points.block.iter().enumerate() {
            by_block[b as usize].push(i as u32);
        }
        let mut series_paths = Vec::new();
        for v in &settings.variables {
            match v {
                Variable::Global(g) => series_paths.push(format!("globals/{}", g.name())),
                Variable::Compute(c) => series_paths.extend(
                    computes.0[*c]
                        .names()
                        .into_iter()
                        .map(|n| format!("compute/{n}")),
                ),
                Variable::Point(_) | Variable::Component(..) | Variable::BondDamage => {}
            }
        }
        RerunScene {
            name: deck
                .as_ref()
                .and_then(|(n, _)| Path::new(n).file_stem())
                .map_or_else(
                    || "peridigm".to_string(),
                    |s| s.to_string_lossy().into_owned(),
                ),
            points: points.len(),
            radii: points
                .volume
                .iter()
                .map(|v| (0.238732414637843 * v).cbrt() as f32)
                .collect(),
            reference,
            blocks: blocks
                .0
                .iter()
                .zip(by_block)
                .map(|(b, p)| (b.name.clone(), p))
                .collect(),
            node_sets: node_sets
                .iter()
                .map(|s| (s.name.clone(), s.points.clone()))
                .collect(),
            deck,
            size,
            color_name: field_name(settings.color_by).to_string(),
            scalar_names: settings
                .extra_scalars()
                .map(|f| field_name(f).to_string())
                .collect(),
            arrow_names: settings
                .arrows()
                .map(|f| field_name(f).to_string())
                .collect(),
            series_paths,
            bond_point: settings.bonds_of_point.map(|i| points.global_id[i] + 1),
        }
    }
}

/// One bond drawn for `Bonds Of Point`: the two current positions and whether it is broken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawnBond {
    /// Current position of the point.
    pub from: [f32; 3],
    /// Current position of the neighbour.
    pub to: [f32; 3],
    /// Bond damage is 1.
    pub broken: bool,
}

/// One frame's data, copied out of the world so that the logging thread owns it.
#[derive(Debug, Clone, Default)]
pub struct RerunFrame {
    /// Steps done (the `step` timeline).
    pub step: u64,
    /// Simulation time (the `time` timeline).
    pub time: f64,
    /// Current positions X + u.
    pub positions: Vec<[f32; 3]>,
    /// The `Color By` variable (a vector's magnitude).
    pub color: Vec<f32>,
    /// The further point scalars, in [`RerunSettings::extra_scalars`] order.
    pub scalars: Vec<Vec<f32>>,
    /// The arrow vectors, in [`RerunSettings::arrows`] order.
    pub arrows: Vec<Vec<[f32; 3]>>,
    /// Every global and compute-class value, in [`RerunScene::series_paths`] order.
    pub series: Vec<f64>,
    /// The bonds of the chosen point.
    pub bonds: Vec<DrawnBond>,
}

fn f32x3(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn scalar_of(values: &Values) -> Vec<f32> {
    match values {
        Values::Scalar(v) => v.iter().map(|&x| x as f32).collect(),
        Values::Vector(v) => v.iter().map(|x| x.length() as f32).collect(),
        // A tensor colours by its Frobenius norm, as ParaView's "Magnitude" does.
        Values::Tensor(v) => v
            .iter()
            .map(|t| t.iter().map(|x| x * x).sum::<f64>().sqrt() as f32)
            .collect(),
    }
}

impl RerunFrame {
    /// The frame of `frame`'s state after `step` steps at time `time`.
    pub fn new(
        settings: &RerunSettings,
        frame: &FrameData,
        computes: &ComputeClasses,
        step: u64,
        time: f64,
    ) -> Self {
        let world = frame.world;
        let points = world.resource::<PointData>();
        // Through the frame, not the world's kinematics: a distributed run's frame holds the
        // ranks' gathered displacements on a world at rest.
        let displacement = frame.values(Field::Displacement);
        let Values::Vector(displacement) = &*displacement else {
            unreachable!("invariant: Displacement is a vector field")
        };
        let positions: Vec<[f32; 3]> = points
            .reference
            .iter()
            .zip(displacement)
            .map(|(x, u)| f32x3(*x + *u))
            .collect();
        let color = scalar_of(&frame.values(settings.color_by));
        let scalars = settings
            .extra_scalars()
            .map(|f| scalar_of(&frame.values(f)))
            .collect();
        let arrows = settings
            .arrows()
            .map(|f| match &*frame.values(f) {
                Values::Vector(v) => v.iter().map(|x| f32x3(*x)).collect(),
                Values::Scalar(_) | Values::Tensor(_) => {
                    unreachable!("invariant: arrows are vector fields")
                }
            })
            .collect();
        let mut series = Vec::new();
        for v in &settings.variables {
            match v {
                Variable::Global(g) => series.push(g.value(frame)),
                Variable::Compute(c) => series.extend(computes.0[*c].evaluate(frame)),
                Variable::Point(_) | Variable::Component(..) | Variable::BondDamage => {}
            }
        }
        let bonds = match settings.bonds_of_point {
            None => Vec::new(),
            Some(i) => {
                let family = world.resource::<BondFamily>();
                let damage = world.resource::<BondDamage>();
                family
                    .range(i)
                    .map(|b| DrawnBond {
                        from: positions[i],
                        to: positions[family.neighbors[b] as usize],
                        broken: damage.value(b) >= 1.0,
                    })
                    .collect()
            }
        };
        RerunFrame {
            step,
            time,
            positions,
            color,
            scalars,
            arrows,
            series,
            bonds,
        }
    }
}

/// The rerun side of a run: the settings and, in a build with the `rerun` feature, the stream.
pub struct RerunLogger {
    settings: RerunSettings,
    /// Frames logged so far.
    frames: usize,
    #[cfg(feature = "rerun")]
    stream: stream::RerunStream,
}

impl RerunLogger {
    /// Starts logging when the settings name a viewer or a recording (`None` otherwise) and
    /// logs the static scene.
    ///
    /// # Errors
    /// The build has no `rerun` feature ([`crate::Error::NotBuilt`]); the viewer cannot be
    /// spawned or the recording created ([`crate::Error::Rerun`]).
    pub fn start(
        settings: &RerunSettings,
        frame: &FrameData,
        computes: &ComputeClasses,
        node_sets: &[NodeSet],
        deck: Option<(String, String)>,
    ) -> Result<Option<Self>, crate::Error> {
        if !settings.sinks.any() {
            return Ok(None);
        }
        #[cfg(not(feature = "rerun"))]
        {
            let _ = (frame, computes, node_sets, deck);
            Err(crate::Error::NotBuilt {
                what: "rerun logging".into(),
                feature: "rerun",
            })
        }
        #[cfg(feature = "rerun")]
        {
            let scene = RerunScene::new(settings, frame, computes, node_sets, deck);
            let stream = stream::RerunStream::start(settings, scene)
                .map_err(|e| crate::Error::Rerun(e.to_string()))?;
            Ok(Some(RerunLogger {
                settings: settings.clone(),
                frames: 0,
                stream,
            }))
        }
    }

    /// Logs the state after `step` steps if the frequency asks for it (`last`: the final step).
    ///
    /// # Errors
    /// The logging thread stopped on an error.
    pub fn frame(
        &mut self,
        frame: &FrameData,
        computes: &ComputeClasses,
        step: u64,
        time: f64,
        last: u64,
    ) -> Result<(), crate::Error> {
        if !self.settings.logs(step, last) {
            return Ok(());
        }
        let data = RerunFrame::new(&self.settings, frame, computes, step, time);
        self.frames += 1;
        #[cfg(feature = "rerun")]
        self.stream
            .log(data)
            .map_err(|e| crate::Error::Rerun(e.to_string()))?;
        #[cfg(not(feature = "rerun"))]
        drop(data);
        Ok(())
    }

    /// Whether the frame after `step` steps is logged (`last`: the run's final step).
    pub fn logs(&self, step: u64, last: u64) -> bool {
        self.settings.logs(step, last)
    }

    /// The recording file, if one is written, with the number of frames logged so far.
    pub fn recording(&self) -> Option<(&Path, usize)> {
        self.settings
            .sinks
            .recording
            .as_deref()
            .map(|p| (p, self.frames))
    }

    /// Logs what is queued and closes the viewer connection and recording file.
    ///
    /// # Errors
    /// A queued frame could not be logged.
    pub fn finish(self) -> Result<(), crate::Error> {
        #[cfg(feature = "rerun")]
        self.stream
            .finish()
            .map_err(|e| crate::Error::Rerun(e.to_string()))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_frequency_bounds_frames_and_cost() {
        assert_eq!(default_frequency(0), 10);
        assert_eq!(default_frequency(277), 10);
        assert_eq!(default_frequency(2000), 10);
        assert_eq!(default_frequency(2001), 11);
        assert_eq!(default_frequency(100_000), 500);
    }

    #[test]
    fn the_initial_state_every_frequency_steps_and_the_last_step_are_logged() {
        let s = RerunSettings {
            span: None,
            sinks: RerunSinks::default(),
            frequency: 10,
            color_by: Field::Damage,
            color_map: ColorMap::Viridis,
            color_range: None,
            variables: vec![],
            arrow_scale: None,
            bonds_of_point: None,
        };
        let logged: Vec<u64> = (0..=25).filter(|&k| s.logs(k, 25)).collect();
        assert_eq!(logged, vec![0, 10, 20, 25]);
    }

    fn parse(section: &str) -> Result<RerunSettings, DeckError> {
        let deck = format!("Peridigm:\n  Rerun:\n{section}");
        let deck = crate::deck::parse_yaml(&deck, Path::new("deck.yaml")).unwrap();
        let points = PointData {
            reference: vec![DVec3::ZERO; 3],
            volume: vec![1.0; 3],
            block: vec![0; 3],
            global_id: vec![0, 1, 2],
            horizon: vec![1.0; 3],
            density: vec![1.0; 3],
        };
        rerun_settings(
            &deck,
            Path::new("out"),
            &ComputeClasses::default(),
            &points,
            5000,
        )
    }

    #[test]
    fn a_section_sets_sinks_frequency_colours_variables_and_the_bond_point() {
        let s = parse(
            "    Recording File: \"run.rrd\"\n    Viewer: true\n    Frequency: 7\n    Color By: \"velocity\"\n    Color Map: \"cool to warm\"\n    Color Minimum: 0.0\n    Color Maximum: 2.5\n    Bonds Of Point: 3\n    Variables:\n      Displacement: true\n      Volume: true\n      Global_Kinetic_Energy: true\n",
        )
        .unwrap();
        assert_eq!(s.sinks.recording, Some(PathBuf::from("out/run.rrd")));
        assert!(s.sinks.viewer);
        assert_eq!(s.frequency, 7);
        assert_eq!(s.color_by, Field::Velocity);
        assert_eq!(s.color_map, ColorMap::CoolToWarm);
        assert_eq!(s.color_range, Some((0.0, 2.5)));
        assert_eq!(s.bonds_of_point, Some(2));
        assert_eq!(s.arrows().collect::<Vec<_>>(), vec![Field::Displacement]);
        assert_eq!(s.extra_scalars().collect::<Vec<_>>(), vec![Field::Volume]);
        assert_eq!(
            s.variables[2],
            Variable::Global(super::super::GlobalQuantity::KineticEnergy)
        );
    }

    #[test]
    fn without_variables_every_global_is_logged_every_25th_step_here() {
        let s = parse("    Color Map: \"Turbo\"\n").unwrap();
        assert_eq!(s.variables.len(), GLOBALS.len());
        assert_eq!(s.frequency, 25);
        assert_eq!(s.color_by, Field::Damage);
        assert!(!s.sinks.any());
    }

    #[test]
    fn mistakes_name_the_key_and_line() {
        let e = parse("    Frequncy: 3\n").unwrap_err().to_string();
        assert!(
            e.contains("deck.yaml:3")
                && e.contains("'Frequncy'")
                && e.contains("did you mean 'Frequency'"),
            "{e}"
        );
        let e = parse("    Color By: \"Damages\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("Damage"), "{e}");
        let e = parse("    Color Map: \"jet\"\n").unwrap_err().to_string();
        assert!(e.contains("Viridis"), "{e}");
        let e = parse("    Color Minimum: 1.0\n").unwrap_err().to_string();
        assert!(e.contains("Color Maximum"), "{e}");
        let e = parse("    Color Minimum: 1.0\n    Color Maximum: 1.0\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("above the Color Minimum"), "{e}");
        let e = parse("    Bonds Of Point: 4\n").unwrap_err().to_string();
        assert!(e.contains("numbered 1 to 3"), "{e}");
        let e = parse("    Frequency: 0\n").unwrap_err().to_string();
        assert!(e.contains("at least 1"), "{e}");
        let e = parse("    Variables:\n      Bond_Damage: true\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("deck.yaml:4") && e.contains("Bonds Of Point"),
            "{e}"
        );
    }
}
