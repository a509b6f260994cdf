//! One pass through a mission: validated mission -> world -> DFA -> decomposition ->
//! tables. Each artefact is built once, on first use, and handed to the commands
//! (`plan`, `run`, `compile`, `check`, `bench`, the plots) from here.

use std::cell::OnceCell;
use std::path::Path;
use std::time::Instant;

use auvplan_core::capacity::Capacity;
use auvplan_core::error::Section;
use auvplan_core::planner::PlannerSettings;
use auvplan_core::tables;

use crate::decompose::{Decomp, Free, Unreached, grid, prm, unreached_areas};
use crate::error::PlanError;
use crate::ltl::{self, AlphabetDfa, DenseDfa, Formula, LtlError};
use crate::mission::{CheckedMission, MissionError, MissionFile, WorldModel, load_valid_mission};
use crate::schema::{DecompositionKind, GuideKind, Mission, ObjectiveKind};
use crate::sink::VecSink;
use crate::world::{WorldData, vehicle_params, vehicle_section};

/// A compiled tables file and how long its parts took.
#[derive(Debug, Clone)]
pub struct BuiltTables {
    pub bytes: Vec<u8>,
    /// The decomposition (PRM or grid) alone.
    pub decomposition_s: f64,
    /// DFA, world, decomposition and emitting, together.
    pub build_s: f64,
    pub decomposition: Decomp,
    /// The areas the roadmap does not reach from the start.
    pub unreached: Unreached,
}

/// The spec compiled over the world's alphabet, with what the vehicle section takes
/// from it.
#[derive(Debug, Clone)]
pub struct Spec {
    pub formula: Formula,
    /// Area names in proposition order (the file order of `[areas]`).
    pub names: Vec<String>,
    /// The automaton the tables carry: the single DFA, or the parts of a composite.
    pub automaton: SpecAutomaton,
    /// Areas the formula mentions only positively (bit `i` = area `i`).
    pub visit_areas: u64,
    /// Areas labelled within the margin: the automaton's keep-outs and the areas the
    /// formula mentions only negatively (lapsing guards).
    pub avoid_areas: u64,
    /// Areas the automaton keeps the vehicle out of for good: the decomposition holds
    /// them off like obstacles.
    pub keep_out_areas: u64,
    /// Seconds to compile the DFA (and its dense table).
    pub compile_s: f64,
}

/// The automaton a spec compiles to (the compiler picks, see `ltl::compile_over`).
#[derive(Debug, Clone)]
pub enum SpecAutomaton {
    Single {
        /// The minimal DFA over the world's letters.
        dfa: AlphabetDfa,
        /// Its dense table for the `dfa` section, or why it does not fit the core.
        dense: Result<DenseDfa, LtlError>,
    },
    /// Past the single DFA's limits, a conjunction of parts over disjoint
    /// propositions: the `composite` section.
    Composite {
        section: Vec<u8>,
        /// Why the single DFA was not taken.
        why: LtlError,
    },
}

impl SpecAutomaton {
    /// The single DFA, if the spec compiled to one.
    pub fn dfa(&self) -> Option<&AlphabetDfa> {
        match self {
            SpecAutomaton::Single { dfa, .. } => Some(dfa),
            SpecAutomaton::Composite { .. } => None,
        }
    }
}

/// The keep-out areas of a composite (see `ltl::keep_out_areas`), part by part: an
/// area whose every letter leads each live state of its part to a dead one.
fn composite_keep_outs(c: &auvplan_core::composite::Composite<'_>) -> u64 {
    let mut mask = 0u64;
    for i in 0..c.num_parts() {
        let Some((props, d)) = c.part(i) else {
            continue;
        };
        let mut m = props;
        while m != 0 {
            let bit = 1u64 << m.trailing_zeros();
            m &= m - 1;
            let with: Vec<usize> = (0..d.num_letters())
                .filter(|&l| d.letter(l).is_some_and(|x| x & bit != 0))
                .collect();
            let all_dead = (0..d.num_states() as u16)
                .filter(|&z| !d.is_dead(z))
                .all(|z| {
                    with.iter()
                        .all(|&l| d.step_letter(z, l).is_none_or(|n| d.is_dead(n)))
                });
            if !with.is_empty() && all_dead {
                mask |= bit;
            }
        }
    }
    mask
}

/// Planner settings from the mission's `[planner]` table (`seed` overrides its seed).
pub fn settings_for(m: &Mission, seed: Option<u64>, max_current_mps: f32) -> PlannerSettings {
    let mut s = PlannerSettings {
        seed: seed.unwrap_or(m.planner.seed),
        max_current_mps,
        ..PlannerSettings::default()
    };
    if let Some(n) = m.planner.improve_iterations {
        s.improve_iterations = n;
    }
    s.guide = match m.planner.guide {
        GuideKind::Classes => auvplan_core::planner::GUIDE_CLASSES,
        GuideKind::Lead => auvplan_core::planner::GUIDE_LEAD,
    };
    if let Some(n) = m.planner.lead_every {
        // Validated to 1..=u16::MAX by the mission checks.
        s.lead_every = u16::try_from(n).unwrap_or(u16::MAX);
    }
    s.objective = match objective_of(m) {
        ObjectiveKind::Time => auvplan_core::planner::OBJECTIVE_TIME,
        ObjectiveKind::Energy => auvplan_core::planner::OBJECTIVE_ENERGY,
    };
    s
}

/// The mission's objective: `[planner] objective`, else `energy` when the vehicle has
/// a battery (`energy_wh`), else `time` (the planner's behaviour before energy).
pub fn objective_of(m: &Mission) -> ObjectiveKind {
    let battery = m.vehicle.as_ref().is_some_and(|v| v.energy_wh.is_some());
    match m.planner.objective {
        Some(o) => o,
        None if battery => ObjectiveKind::Energy,
        None => ObjectiveKind::Time,
    }
}

/// A mission on its way to tables; see the module documentation.
#[derive(Debug)]
pub struct Pipeline {
    mission: Mission,
    /// The file the mission came from, for errors located in it.
    file: Option<MissionFile>,
    /// Overrides the mission's planner seed (roadmap samples and the planner).
    seed: Option<u64>,
    world: OnceCell<Result<WorldModel, PlanError>>,
    /// Seconds spent building the world.
    world_s: f64,
    spec: OnceCell<Result<Spec, LtlError>>,
    tables: OnceCell<Result<BuiltTables, PlanError>>,
}

impl Pipeline {
    /// A mission that did not come from a file (generated, or already loaded); its
    /// world is built on first use.
    pub fn from_mission(mission: Mission) -> Self {
        Pipeline {
            mission,
            file: None,
            seed: None,
            world: OnceCell::new(),
            world_s: 0.0,
            spec: OnceCell::new(),
            tables: OnceCell::new(),
        }
    }

    /// Loads and validates a mission file, building its world (once) on the way.
    pub fn load(path: &Path) -> Result<Self, MissionError> {
        let t0 = Instant::now();
        let CheckedMission { file, world } = load_valid_mission(path)?;
        let world_s = t0.elapsed().as_secs_f64();
        let cell = OnceCell::new();
        if let Some(w) = world {
            let _ = cell.set(Ok(w));
        }
        Ok(Pipeline {
            mission: file.mission.clone(),
            file: Some(file),
            seed: None,
            world: cell,
            world_s,
            spec: OnceCell::new(),
            tables: OnceCell::new(),
        })
    }

    /// What `plan`, `run` and `compile` start from: a valid mission file whose spec
    /// is satisfiable over its world (exit 1 if not), its warnings printed.
    pub fn for_command(path: &str) -> Result<Self, PlanError> {
        let p = Pipeline::load(Path::new(path)).map_err(|e| PlanError::input(e.to_string()))?;
        if !p.satisfiable()? {
            return Err(PlanError::no_plan(format!(
                "{path}: spec: unsatisfiable over this world: no trace is accepted"
            )));
        }
        // Approximations and import gaps are the operator's to know, not errors.
        for w in &p.mission.warnings {
            eprintln!("warning: {w}");
        }
        Ok(p)
    }

    /// The same pipeline with the planner seed overridden (before any tables).
    pub fn with_seed(mut self, seed: Option<u64>) -> Self {
        if self.seed != seed {
            self.seed = seed;
            self.tables = OnceCell::new();
        }
        self
    }

    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    pub fn into_mission(self) -> Mission {
        self.mission
    }

    /// The file the mission was loaded from, when it was.
    pub fn file(&self) -> Option<&MissionFile> {
        self.file.as_ref()
    }

    /// The mission with its built world, as the validation left it.
    pub fn into_checked(self) -> Option<CheckedMission> {
        let world = self.world.into_inner().and_then(Result::ok);
        self.file.map(|file| CheckedMission { file, world })
    }

    /// The built world: grids, the core's view and the largest current.
    pub fn world(&self) -> Result<&WorldModel, PlanError> {
        self.world
            .get_or_init(|| {
                WorldModel::build(&self.mission).map_err(|e| PlanError::input(e.to_string()))
            })
            .as_ref()
            .map_err(Clone::clone)
    }

    /// The labels the world's areas can produce together.
    fn letters(data: &WorldData) -> Result<Vec<u64>, LtlError> {
        let boxes: Vec<([f64; 3], [f64; 3])> = data
            .areas
            .iter()
            .map(|a| (a.min_m.map(f64::from), a.max_m.map(f64::from)))
            .collect();
        ltl::world_alphabet(&boxes)
    }

    /// When the spec's single DFA over the world is past the limits and the spec
    /// splits into parts over disjoint propositions: the report on the composite
    /// automaton the compiler takes instead. `None` when that does not apply.
    pub fn composite_spec(&self, names: &[&str]) -> Option<Result<ltl::SpecReport, LtlError>> {
        let data = &self.world().ok()?.data;
        let why = match self.spec_result(data) {
            Err(e @ LtlError::Product { .. }) => e,
            Ok(Spec {
                automaton: SpecAutomaton::Composite { why, .. },
                ..
            }) => why.clone(),
            _ => return None,
        };
        let letters = Self::letters(data).ok()?;
        let formula = ltl::parse(&self.mission.spec).ok()?;
        Some(ltl::composite_report(&formula, names, &letters, why))
    }

    fn spec_result(&self, data: &WorldData) -> Result<&Spec, LtlError> {
        let built = self.spec.get_or_init(|| {
            let t = Instant::now();
            let names: Vec<&str> = data.area_names.iter().map(String::as_str).collect();
            let letters = Self::letters(data)?;
            let formula = ltl::parse(&self.mission.spec)?;
            let visit_areas = ltl::positive_only_areas(&formula, &names)?;
            // A single DFA the compiler holds but the core does not (2^13..2^15
            // states for 13 to 15 visits) goes to the parts too, when the spec
            // splits; otherwise its capacity error is the tables'.
            let compiled = ltl::compile_over(&formula, &names, &letters, &Default::default())
                .and_then(|dfa| match dfa.dense_parts() {
                    Err(e @ LtlError::Capacity { .. }) => {
                        match ltl::too_large_product(&formula, &names, e) {
                            p @ LtlError::Product { .. } => Err(p),
                            e => Ok((dfa, Err(e))),
                        }
                    }
                    dense => Ok((dfa, dense)),
                });
            let (automaton, keep_out_areas) = match compiled {
                Ok((dfa, dense)) => {
                    let keep_out = ltl::keep_out_areas(&dfa, names.len());
                    (SpecAutomaton::Single { dfa, dense }, keep_out)
                }
                // Past the single DFA's limits: the parts, when the spec splits.
                Err(why @ LtlError::Product { .. }) => {
                    let section =
                        ltl::section_over(&formula, &names, &letters, &Default::default())?;
                    let core =
                        auvplan_core::composite::Composite::decode(&section).map_err(|e| {
                            LtlError::Alphabet {
                                reason: format!("the composite section does not decode: {e}"),
                            }
                        })?;
                    let keep_out = composite_keep_outs(&core);
                    drop(core);
                    (SpecAutomaton::Composite { section, why }, keep_out)
                }
                Err(e) => return Err(e),
            };
            let avoid_areas = keep_out_areas | ltl::negative_only_areas(&formula, &names)?;
            Ok(Spec {
                formula,
                names: data.area_names.clone(),
                automaton,
                visit_areas,
                avoid_areas,
                keep_out_areas,
                compile_s: t.elapsed().as_secs_f64(),
            })
        });
        built.as_ref().map_err(Clone::clone)
    }

    /// A spec error as a `PlanError`, located in the mission file when there is one.
    fn spec_plan_error(&self, e: &LtlError) -> PlanError {
        match &self.file {
            Some(file) => PlanError::input(located_spec_error(file, e).to_string()),
            None => PlanError::input(format!("spec: {e}")),
        }
    }

    /// The spec over the world's alphabet (the mission needs a world).
    pub fn spec(&self) -> Result<&Spec, PlanError> {
        let world = self.world()?;
        self.spec_result(&world.data)
            .map_err(|e| self.spec_plan_error(&e))
    }

    /// [`Pipeline::spec`] with its errors as problems located in `file` (`check`).
    pub fn spec_in_file(&self, file: &MissionFile) -> Result<&Spec, MissionError> {
        let world = self.world().map_err(|e| MissionError::Invalid {
            path: file.path.clone(),
            problems: vec![file.problem("world", e.message)],
        })?;
        self.spec_result(&world.data)
            .map_err(|e| located_spec_error(file, &e))
    }

    /// Some trace of the world's labels (every letter, without a world) is accepted.
    pub fn satisfiable(&self) -> Result<bool, PlanError> {
        if self.mission.world.is_some() {
            return Ok(match &self.spec()?.automaton {
                SpecAutomaton::Single { dfa, .. } => dfa.is_satisfiable(),
                // Part by part (the world can still couple parts; the planner's
                // heuristic, infinite there, catches that).
                SpecAutomaton::Composite { section, .. } => {
                    auvplan_core::composite::Composite::decode(section).is_ok_and(|c| {
                        (0..c.num_parts()).all(|i| {
                            c.part(i)
                                .is_some_and(|(_, d)| d.distance(d.initial()).is_some())
                        })
                    })
                }
            });
        }
        let names: Vec<&str> = self.mission.areas.keys().map(String::as_str).collect();
        let report = ltl::check_spec(&self.mission.spec, &names, None)
            .map_err(|e| self.spec_plan_error(&e))?;
        Ok(report.satisfiable)
    }

    /// Whether some accepted trace never enters the areas of `mask` (over the world's
    /// alphabet; a composite part by part).
    pub fn satisfiable_avoiding(&self, mask: u64) -> Result<bool, PlanError> {
        Ok(match &self.spec()?.automaton {
            SpecAutomaton::Single { dfa, .. } => accepts_avoiding(
                dfa.num_states(),
                dfa.initial(),
                dfa.letters(),
                |z, l| dfa.step(z, l),
                |z| dfa.is_accepting(z),
                mask,
            ),
            SpecAutomaton::Composite { section, .. } => {
                auvplan_core::composite::Composite::decode(section).is_ok_and(|c| {
                    (0..c.num_parts()).all(|i| {
                        c.part(i).is_some_and(|(_, d)| {
                            let letters: Vec<u64> =
                                (0..d.num_letters()).filter_map(|k| d.letter(k)).collect();
                            accepts_avoiding(
                                d.num_states(),
                                u32::from(d.initial()),
                                &letters,
                                |z, l| {
                                    u16::try_from(z)
                                        .ok()
                                        .and_then(|z| d.step(z, l).ok())
                                        .map(u32::from)
                                },
                                |z| u16::try_from(z).is_ok_and(|z| d.is_accepting(z)),
                                mask,
                            )
                        })
                    })
                })
            }
        })
    }

    /// A warning when every accepted trace enters an area the roadmap does not reach
    /// from the start: the search will fail, and its guide, blind to the wall, cannot
    /// say why. `None` when the tables do not build (their error is said elsewhere).
    pub fn roadmap_warning(&self) -> Option<String> {
        let u = self.tables().ok()?.unreached;
        if u.any() == 0 || self.satisfiable_avoiding(u.any()).ok()? {
            return None;
        }
        // Name the areas needed one by one (each `F a`); a choice among them (`F a |
        // F b`) names them all.
        let mut needed = 0u64;
        for i in 0..64 {
            let bit = 1u64 << i;
            if u.any() & bit != 0 && !self.satisfiable_avoiding(bit).ok()? {
                needed |= bit;
            }
        }
        let u = if needed == 0 {
            u
        } else {
            Unreached {
                cut_off: u.cut_off & needed,
                no_free_point: u.no_free_point & needed,
            }
        };
        let names = &self.spec().ok()?.names;
        let list = |mask: u64| quoted_areas(names, mask);
        let mut why = Vec::new();
        if u.cut_off != 0 {
            why.push(format!(
                "the roadmap from the start reaches no point of {} (cut off by a keep-out, \
                 the seafloor or an obstacle; raise [planner] samples if a passage exists)",
                list(u.cut_off)
            ));
        }
        if u.no_free_point != 0 {
            why.push(format!(
                "{} has no point a vehicle holding its altitude band may be in",
                list(u.no_free_point)
            ));
        }
        Some(format!(
            "the spec needs an area the vehicle cannot reach: {}; the search will fail",
            why.join("; ")
        ))
    }

    /// Planner settings for these tables.
    pub fn settings(&self) -> Result<PlannerSettings, PlanError> {
        Ok(settings_for(
            &self.mission,
            self.seed,
            self.world()?.max_current_mps(),
        ))
    }

    /// Every section of the tables through `auvplan_core::tables::emit`.
    pub fn tables(&self) -> Result<&BuiltTables, PlanError> {
        self.tables
            .get_or_init(|| self.build_tables())
            .as_ref()
            .map_err(Clone::clone)
    }

    /// [`Pipeline::tables`], owned.
    pub fn into_tables(self) -> Result<BuiltTables, PlanError> {
        self.tables()?;
        self.tables
            .into_inner()
            .unwrap_or_else(|| Err(PlanError::input("tables not built")))
    }

    fn build_tables(&self) -> Result<BuiltTables, PlanError> {
        let t0 = Instant::now();
        let m = &self.mission;
        let model = self.world()?;
        let vspec = m
            .vehicle
            .as_ref()
            .ok_or_else(|| PlanError::input("missing [vehicle] table"))?;
        let mut params = vehicle_params(vspec).map_err(|e| PlanError::input(e.to_string()))?;
        let spec = self.spec()?;
        params.visit_areas = spec.visit_areas;
        params.avoid_areas = spec.avoid_areas;
        let ltl_err = |e: &LtlError| PlanError::input(format!("spec: {e}"));
        let world_letters;
        let (automaton_section, letters, needs) = match &spec.automaton {
            SpecAutomaton::Single { dfa, dense } => {
                let dense = dense.as_ref().map_err(ltl_err)?;
                let needs = [
                    (Capacity::Props, spec.names.len() as u32),
                    (Capacity::DfaStates, dfa.num_states() as u32),
                    (Capacity::Letters, dense.letters().len() as u32),
                    (Capacity::DfaTransitions, dense.next().len() as u32),
                ];
                ((Section::Dfa, dense.emit_section()), dense.letters(), needs)
            }
            SpecAutomaton::Composite { section, .. } => {
                let c = auvplan_core::composite::Composite::decode(section)
                    .map_err(|e| PlanError::input(format!("spec: composite section: {e}")))?;
                let (states, letters, transitions) = (0..c.num_parts())
                    .filter_map(|i| c.part(i))
                    .fold((0, 0, 0), |(s, l, t), (_, d)| {
                        (
                            s.max(d.num_states()),
                            l.max(d.num_letters()),
                            t + d.num_states() * d.num_letters(),
                        )
                    });
                let needs = [
                    (Capacity::Props, spec.names.len() as u32),
                    (Capacity::DfaStates, states as u32),
                    (Capacity::Letters, letters as u32),
                    (Capacity::DfaTransitions, transitions as u32),
                ];
                world_letters = Self::letters(&model.data).map_err(|e| ltl_err(&e))?;
                (
                    (Section::Composite, section.clone()),
                    world_letters.as_slice(),
                    needs,
                )
            }
        };

        let core_world = model
            .compiled()
            .world()
            .map_err(|e| PlanError::input(e.to_string()))?;
        // The roadmap holds off only the keep-outs: a lapsing guard's area may be
        // crossed once the guard lapses (the steps' labels keep its margin before).
        let roadmap_params = auvplan_core::vehicle::VehicleParams {
            avoid_areas: spec.keep_out_areas,
            ..params
        };
        let free = Free {
            world: &core_world,
            params: &roadmap_params,
            letters,
        };
        let settings = self.settings()?;
        let td = Instant::now();
        let start = [params.start.x_m, params.start.y_m];
        let mut anchors = vec![start];
        if let Some(r) = params.recovery_m {
            anchors.push(r);
        }
        let dec = match m.planner.decomposition {
            DecompositionKind::Prm => prm::build(
                &free,
                &anchors,
                &prm::PrmOptions {
                    samples: m.planner.samples as usize,
                    neighbors: m.planner.neighbors as usize,
                    seed: settings.seed,
                    per_area: 4,
                },
            ),
            DecompositionKind::Grid => grid::build(
                &free,
                start,
                m.planner.grid_cells.map_or_else(
                    || (m.planner.samples as f64).sqrt().ceil() as usize,
                    |c| c as usize,
                ),
            ),
        }
        .map_err(|e| PlanError::input(format!("decomposition: {e}")))?;
        let decomposition_s = td.elapsed().as_secs_f64();
        let unreached = unreached_areas(&free, &dec);

        let mut planner_section = VecSink(Vec::new());
        settings
            .emit(&mut planner_section)
            .map_err(|_| PlanError::input("planner section too large"))?;
        let sections = [
            automaton_section,
            (Section::World, model.compiled().bytes().to_vec()),
            (Section::Decomposition, dec.section()),
            (Section::Vehicle, vehicle_section(&params)),
            (Section::Planner, planner_section.0),
        ];
        let refs: Vec<(Section, &[u8])> =
            sections.iter().map(|(s, b)| (*s, b.as_slice())).collect();
        let mut out = VecSink(Vec::new());
        tables::emit(&mut out, &needs, &refs).map_err(|_| PlanError::input("tables too large"))?;
        Ok(BuiltTables {
            bytes: out.0,
            decomposition_s,
            build_s: self.world_s + spec.compile_s + t0.elapsed().as_secs_f64(),
            decomposition: dec,
            unreached,
        })
    }
}

/// Builds every section of `m`'s tables; `seed` overrides the mission's planner seed.
pub fn build_tables(m: &Mission, seed: Option<u64>) -> Result<BuiltTables, PlanError> {
    Pipeline::from_mission(m.clone())
        .with_seed(seed)
        .into_tables()
}

/// A spec error as a problem at the `spec` key, pointing at the offending character
/// of the formula in the file when it has one.
pub fn located_spec_error(file: &MissionFile, e: &LtlError) -> MissionError {
    let mut problem = file.problem("spec", e.to_string());
    let column = match e {
        LtlError::Parse { column, .. } | LtlError::UnknownProp { column, .. } => Some(*column),
        _ => None,
    };
    if let Some(at) = column.and_then(|c| file.locations.in_string("spec", c)) {
        problem.at = Some(at);
    }
    MissionError::Invalid {
        path: file.path.clone(),
        problems: vec![problem],
    }
}

/// The areas of `mask` (bit `i` = `names[i]`), each in backquotes, comma-separated.
pub fn quoted_areas<S: AsRef<str>>(names: &[S], mask: u64) -> String {
    names
        .iter()
        .enumerate()
        .filter(|(i, _)| *i < 64 && mask & (1u64 << i) != 0)
        .map(|(_, n)| format!("`{}`", n.as_ref()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Whether an accepting state is reachable from `initial` on letters outside `mask`
/// (`step` by letter).
fn accepts_avoiding(
    num_states: usize,
    initial: u32,
    letters: &[u64],
    step: impl Fn(u32, u64) -> Option<u32>,
    accepting: impl Fn(u32) -> bool,
    mask: u64,
) -> bool {
    let mut seen = vec![false; num_states];
    let mut stack = vec![initial];
    while let Some(z) = stack.pop() {
        match seen.get_mut(z as usize) {
            Some(v) if !*v => *v = true,
            _ => continue,
        }
        if accepting(z) {
            return true;
        }
        stack.extend(
            letters
                .iter()
                .filter(|&&l| l & mask == 0)
                .filter_map(|&l| step(z, l)),
        );
    }
    false
}
