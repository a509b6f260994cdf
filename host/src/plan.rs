//! `auvplan plan`: build a mission's tables (DFA, world, decomposition, vehicle,
//! planner settings), decode them back as the vehicle does, plan from the decoded
//! tables with the core planner in host-allocated storage, and write plan.json and an
//! SVG.

use std::time::Instant;

use auvplan_core::automaton::{Automaton, Interner, InternerStorage};
use auvplan_core::capacity::{LARGE, Profile};
use auvplan_core::composite::{Composite, Tuple};
use auvplan_core::decomposition::Decomposition;
use auvplan_core::dfa::Dfa;
use auvplan_core::planner::{
    Cost, PlanStep, Planner, PlannerSettings, PlannerStatus, Segment, Sizes, Stats, WorldEnv,
};
use auvplan_core::tables::MissionAutomaton;
use auvplan_core::vehicle::{VehicleParams, VehicleState};
use auvplan_core::world::{AreaBox, World};
use serde_json::{Value, json};

use crate::decompose::Decomp;
use crate::mission::{Mission, WorldModel};
use crate::pipeline::Pipeline;

pub use crate::error::PlanError;

pub use crate::pipeline::{BuiltTables, build_tables, settings_for};

/// Decoded tables, borrowed from the file bytes.
#[derive(Debug)]
pub struct Decoded<'a> {
    pub automaton: MissionAutomaton<'a>,
    /// The composite, decoded once (`None` for a single DFA).
    pub composite: Option<Composite<'a>>,
    pub world: World<'a>,
    pub dec: Decomposition<'a>,
    pub params: VehicleParams,
    pub settings: PlannerSettings,
}

impl<'a> Decoded<'a> {
    /// The single DFA, if that is what the tables carry.
    pub fn dfa(&self) -> Option<&Dfa<'a>> {
        self.automaton.dfa()
    }

    pub fn num_props(&self) -> usize {
        match (&self.composite, self.dfa()) {
            (Some(c), _) => c.num_props(),
            (None, Some(d)) => d.num_props(),
            (None, None) => 0,
        }
    }

    pub fn prop_name(&self, i: usize) -> Option<&'a str> {
        match (&self.composite, self.dfa()) {
            (Some(c), _) => c.prop_name(i),
            (None, Some(d)) => d.prop_name(i),
            (None, None) => None,
        }
    }

    /// Runs `f` on the automaton the planner steps: over a composite, with an
    /// interner of `capacity` tuples holding `tuples` first, in order (so the ids a
    /// plan of those tuples holds mean the same).
    pub fn with_automaton<R>(
        &self,
        tuples: &[u64],
        capacity: usize,
        f: impl FnOnce(Automaton<'_>) -> R,
    ) -> Result<R, PlanError> {
        match (&self.composite, self.dfa()) {
            (Some(c), _) => {
                let cap = capacity.max(tuples.len()).max(1);
                let mut store = vec![0u64; cap];
                let mut index = vec![0u16; (cap + 1).next_power_of_two()];
                let mut len = 0u32;
                let interner = Interner::new(InternerStorage {
                    tuples: &mut store,
                    index: &mut index,
                    len: &mut len,
                })
                .map_err(|e| PlanError::input(format!("composite interner: {e}")))?;
                for &t in tuples {
                    interner
                        .intern(Tuple(t))
                        .ok_or_else(|| PlanError::input("composite interner: full"))?;
                }
                Ok(f(Automaton::Composite(c, interner)))
            }
            (None, Some(d)) => Ok(f(Automaton::Single(d))),
            (None, None) => Err(PlanError::input("tables: no automaton")),
        }
    }
}

/// Re-verifies `steps` with the core's verifier against the decoded tables, from
/// `params.start` under `params` (the tables' own, or a variant a test probes): the
/// check a plan gets apart from the planner that made it.
pub fn verify_plan(
    d: &Decoded<'_>,
    params: &VehicleParams,
    steps: &[PlanStep],
) -> Result<(), auvplan_core::planner::VerifyError> {
    verify_plan_with(d, params, steps, &[])
}

/// [`verify_plan`] of a composite's plan whose steps name the interned `tuples`
/// ([`PlanRun::tuples`]): a fresh interner holds them in the same order.
pub fn verify_plan_with(
    d: &Decoded<'_>,
    params: &VehicleParams,
    steps: &[PlanStep],
    tuples: &[u64],
) -> Result<(), auvplan_core::planner::VerifyError> {
    let env = WorldEnv {
        world: &d.world,
        params,
        max_current_mps: d.settings.max_current_mps,
    };
    let wrong = Err(auvplan_core::planner::VerifyError {
        step: 0,
        kind: auvplan_core::planner::VerifyErrorKind::WrongDfaState,
    });
    d.with_automaton(tuples, tuples.len(), |aut| {
        auvplan_core::planner::verify(
            &env,
            aut,
            params,
            &params.start,
            steps,
            d.settings.reach_radius_m,
        )
    })
    .unwrap_or(wrong)
}

/// Decodes, validates and cross-checks every section, as the vehicle does.
pub fn decode_tables(bytes: &[u8]) -> Result<Decoded<'_>, PlanError> {
    let m = auvplan_core::tables::MissionTables::decode(bytes)
        .map_err(|e| PlanError::input(format!("tables: {e}")))?;
    Ok(Decoded {
        automaton: m.automaton,
        composite: m.automaton.composite(),
        world: m.world,
        dec: m.decomposition,
        params: m.vehicle,
        settings: m.planner,
    })
}

/// Planner storage in host memory: the core's one owner of planner buffers.
pub type PlannerBuffers = auvplan_core::planner::OwnedPlannerStorage;

/// Buffers for the tables' automaton x `dec` on a vehicle of `profile`: the
/// abstraction exactly (the fit is checked before), the search at the profile's
/// capacities, and the lead storage when `settings` ask for that guide.
pub fn planner_buffers(
    d: &Decoded<'_>,
    profile: &Profile,
    settings: &PlannerSettings,
) -> PlannerBuffers {
    let sizes = match (&d.composite, d.dfa()) {
        (Some(c), _) => Sizes::for_composite(c, &d.dec, profile),
        (None, Some(dfa)) => Sizes::for_tables(dfa, &d.dec, profile),
        (None, None) => Sizes::of(profile),
    };
    PlannerBuffers::new(if settings.guide == auvplan_core::planner::GUIDE_LEAD {
        sizes.with_lead()
    } else {
        sizes
    })
}

/// The automaton the planner steps over `d`, and a composite's fresh interner in
/// `storage` (the planner buffers' own, [`PlannerBuffers::split`]).
pub fn automaton<'b>(
    d: &'b Decoded<'_>,
    storage: InternerStorage<'b>,
) -> Result<(Automaton<'b>, Option<Interner<'b>>), PlanError> {
    match (&d.composite, d.dfa()) {
        (Some(c), _) => {
            let i = Interner::new(storage)
                .map_err(|e| PlanError::input(format!("composite interner: {e}")))?;
            Ok((Automaton::Composite(c, i), Some(i)))
        }
        (None, Some(dfa)) => Ok((Automaton::Single(dfa), None)),
        (None, None) => Err(PlanError::input("tables: no automaton")),
    }
}

/// What a planning run produced.
#[derive(Debug, Clone)]
pub struct PlanRun {
    pub status: PlannerStatus,
    pub steps: Vec<PlanStep>,
    pub segments: Vec<Segment>,
    pub cost: Cost,
    pub stats: Stats,
    /// Tree vertices `(x, y, parent x, parent y)` for plots.
    pub tree: Vec<[f32; 4]>,
    /// Seconds in the core planner (abstraction, heuristic, tree, improvement, verify).
    pub planner_s: f64,
    /// Roadmap distance from the start to the goal (the heuristic at the start), m.
    pub roadmap_bound_m: Option<f32>,
    pub timed_out: bool,
    /// Over a composite: the tuples the search interned, by id (a plan step's
    /// `dfa_state` names one); empty for a single DFA.
    pub tuples: Vec<u64>,
}

/// Plans from tables bytes. `seed` overrides the tables' planner seed; `time_limit_s`
/// caps the wall time (a safety cap: the plan itself is budgeted in iterations).
pub fn plan_tables(
    bytes: &[u8],
    seed: Option<u64>,
    time_limit_s: f64,
) -> Result<PlanRun, PlanError> {
    plan_tables_in(bytes, seed, time_limit_s, &LARGE)
}

/// [`plan_tables`] in the storage a vehicle of `profile` has.
pub fn plan_tables_in(
    bytes: &[u8],
    seed: Option<u64>,
    time_limit_s: f64,
    profile: &Profile,
) -> Result<PlanRun, PlanError> {
    let d = decode_tables(bytes)?;
    let mut settings = d.settings;
    if let Some(s) = seed {
        settings.seed = s;
    }
    let t0 = Instant::now();
    let env = WorldEnv {
        world: &d.world,
        params: &d.params,
        max_current_mps: settings.max_current_mps,
    };
    let mut buf = planner_buffers(&d, profile, &settings);
    let (storage, interner_storage) = buf.split();
    let (aut, interner) = automaton(&d, interner_storage)?;
    let empty = |status| PlanRun {
        status,
        steps: Vec::new(),
        segments: Vec::new(),
        cost: Cost::default(),
        stats: Stats::default(),
        tree: Vec::new(),
        planner_s: t0.elapsed().as_secs_f64(),
        roadmap_bound_m: None,
        timed_out: false,
        tuples: Vec::new(),
    };
    let mut planner = match Planner::new(&env, aut, &d.dec, &d.params, &settings, storage) {
        Ok(p) => p,
        Err(s) => return Ok(empty(s)),
    };
    let mut timed_out = false;
    let status = loop {
        let s = planner.step(256);
        if s.is_final() {
            break s;
        }
        if t0.elapsed().as_secs_f64() > time_limit_s {
            timed_out = true;
            break s;
        }
    };
    let planner_s = t0.elapsed().as_secs_f64();
    let t = planner.tree();
    let tree = t.vertices[..t.len]
        .iter()
        .filter_map(|v| {
            let p = t.vertex(v.parent)?;
            Some([v.state.x_m, v.state.y_m, p.state.x_m, p.state.y_m])
        })
        .collect();
    let root = t.vertex(0).copied();
    let bound = root.map(|r| planner.lower_bound_m(r.z, r.region));
    let (steps, segments, cost) = match planner.plan() {
        Some(p) => (p.steps.to_vec(), p.segments.to_vec(), p.cost),
        None => (Vec::new(), Vec::new(), Cost::default()),
    };
    Ok(PlanRun {
        status,
        steps,
        segments,
        cost,
        stats: planner.stats(),
        tree,
        planner_s,
        roadmap_bound_m: bound.filter(|b| b.is_finite()),
        timed_out,
        tuples: interner.map_or_else(Vec::new, |i| {
            (0..i.len())
                .filter_map(|z| i.tuple(z as u16).map(|t| t.0))
                .collect()
        }),
    })
}

/// The status as plan.json writes it.
pub fn status_text(run: &PlanRun) -> String {
    if run.timed_out {
        return "time limit reached".into();
    }
    if run.status == PlannerStatus::EnduranceExceeded && run.stats.endurance_cuts > 0 {
        return format!(
            "{} ({} tree extensions stopped where the rest of the mission could not fit in it)",
            status_message(run.status),
            run.stats.endurance_cuts
        );
    }
    if run.status == PlannerStatus::EnergyExceeded && run.stats.energy_cuts > 0 {
        return format!(
            "{} ({} tree extensions stopped where the rest of the mission could not fit in it)",
            status_message(run.status),
            run.stats.energy_cuts
        );
    }
    status_message(run.status)
}

/// A planner status in words, for people and for plan.json.
pub fn status_message(status: PlannerStatus) -> String {
    use auvplan_core::planner::StartProblem as S;
    match status {
        PlannerStatus::Solved => "solved".into(),
        PlannerStatus::BudgetExhausted | PlannerStatus::Improving => {
            "iteration budget exhausted".into()
        }
        PlannerStatus::IterationLimit => "iteration limit reached without a plan".into(),
        PlannerStatus::InfeasibleStart(S::Invalid) => {
            "infeasible start: the start state breaks a constraint (bounds, altitude band, obstacle)".into()
        }
        PlannerStatus::InfeasibleStart(S::OutsideRoadmap) => {
            "infeasible start: the start lies outside every roadmap region".into()
        }
        PlannerStatus::InfeasibleStart(S::DeadDfaState) => {
            "spec unsatisfiable from the start: the start's label already makes it false".into()
        }
        PlannerStatus::InfeasibleStart(S::RecoveryOutsideRoadmap) => {
            "the recovery point lies outside every roadmap region".into()
        }
        PlannerStatus::Unsatisfiable => {
            "unsatisfiable on this roadmap: no accepting abstract state is reachable from the start".into()
        }
        PlannerStatus::EnduranceExceeded => "no plan within the vehicle's endurance".into(),
        PlannerStatus::EnergyExceeded => {
            "no plan within the vehicle's energy budget (vehicle.energy_wh less its reserve)".into()
        }
        PlannerStatus::DeadlineMissed => {
            "no plan meets the deadlines (an area's `by` or vehicle.recovery.by)".into()
        }
        PlannerStatus::CapacityExhausted(c) => format!("capacity exhausted: {c}"),
        PlannerStatus::BadTables(p) => format!("tables do not fit together: {p:?}"),
        PlannerStatus::VerifyFailed(e) => {
            format!("the verifier rejected the plan (a planner bug, please report): {e:?}")
        }
        PlannerStatus::ExtractionFailed(e) => {
            format!("re-simulating the plan failed (a planner bug, please report): {e:?}")
        }
    }
}

/// Area names and boxes of decoded tables.
pub fn areas_of(d: &Decoded<'_>) -> Vec<(String, AreaBox)> {
    d.world
        .areas()
        .enumerate()
        .map(|(i, a)| (d.prop_name(i).unwrap_or("?").to_string(), a))
        .collect()
}

/// plan.json.
pub fn plan_json(
    mission: &str,
    origin: Option<(f64, f64)>,
    d: &Decoded<'_>,
    run: &PlanRun,
    planning_time_s: f64,
) -> Value {
    let areas = areas_of(d);
    let names_of = |l: u64| -> Vec<&str> {
        areas
            .iter()
            .enumerate()
            .filter(|(i, _)| l >> i & 1 == 1)
            .map(|(_, (n, _))| n.as_str())
            .collect()
    };
    let deg = |r: f32| f64::from(r).to_degrees().rem_euclid(360.0);
    let states: Vec<Value> = run
        .steps
        .iter()
        .map(|p| {
            json!({
                "t": p.state.t_s, "x": p.state.x_m, "y": p.state.y_m, "depth": p.state.depth_m,
                "heading": deg(p.state.heading_rad), "speed": p.state.speed_mps,
                "label": names_of(p.label),
                "dfa_state": run.tuples.get(usize::from(p.dfa_state)).copied()
                    .unwrap_or(u64::from(p.dfa_state)),
            })
        })
        .collect();
    // The helm schedule: a set-point per change (the last step has none of its own).
    let mut helm = Vec::new();
    let mut last: Option<[f32; 3]> = None;
    for p in run.steps.iter().take(run.steps.len().saturating_sub(1)) {
        let h = [p.helm.heading_rad, p.helm.speed_mps, p.helm.depth_m];
        if last != Some(h) {
            helm.push(
                json!({"t": p.state.t_s, "heading": deg(h[0]), "speed": h[1], "depth": h[2]}),
            );
            last = Some(h);
        }
    }
    let last_step = run.steps.len().saturating_sub(1);
    // Waypoints at the segments' ends, refined below until the route is safe.
    let mut wp_steps: Vec<usize> = (0..run.segments.len())
        .map(|i| {
            run.segments
                .get(i + 1)
                .map_or(last_step, |n| n.start_step as usize)
        })
        .filter(|&e| e < run.steps.len())
        .collect();
    let waypoints_of = |steps: &[usize]| -> Vec<Value> {
        steps
            .iter()
            .filter_map(|&e| run.steps.get(e))
            .map(|p| json!({"x": p.state.x_m, "y": p.state.y_m, "depth": p.state.depth_m}))
            .collect()
    };
    let best = d.params.max_speed_mps + d.settings.max_current_mps;
    let start = d.params.start;
    let straight = areas
        .iter()
        .map(|(_, a)| {
            let dx = (a.min_m[0] - start.x_m)
                .max(start.x_m - a.max_m[0])
                .max(0.0);
            let dy = (a.min_m[1] - start.y_m)
                .max(start.y_m - a.max_m[1])
                .max(0.0);
            (dx * dx + dy * dy).sqrt()
        })
        .fold(0.0f32, f32::max);
    let tour = tour_of(d, &areas);
    let mut v = json!({
        "mission": mission,
        "areas": areas.iter().map(|(n, a)| {
            let mut j = json!({"name": n, "min": a.min_m, "max": a.max_m});
            if let Some(f) = &a.footprint {
                // The true outline; min/max stay its bounding box for older readers.
                j["polygon"] = json!(f.vertices());
            }
            if a.dwell_s > 0.0 {
                j["dwell_s"] = json!(a.dwell_s);
            }
            if a.survey_spacing_m > 0.0 {
                // The pattern's lanes, for the exports and the drawings.
                let lanes = a
                    .footprint
                    .or_else(|| {
                        auvplan_core::world::Polygon::new(&[
                            [a.min_m[0], a.min_m[1]],
                            [a.max_m[0], a.min_m[1]],
                            [a.max_m[0], a.max_m[1]],
                            [a.min_m[0], a.max_m[1]],
                        ])
                        .ok()
                    })
                    .and_then(|f| {
                        auvplan_core::world::lanes::Lanes::along(
                            &f,
                            a.survey_spacing_m,
                            a.survey_heading_rad,
                        )
                        .ok()
                    });
                j["survey"] = json!({
                    "spacing_m": a.survey_spacing_m,
                    "heading_deg": a.survey_heading_rad.to_degrees(),
                    "lanes": lanes.map(|l| l.lanes().to_vec()).unwrap_or_default(),
                });
            }
            j
        }).collect::<Vec<_>>(),
        "status": status_text(run),
        "automaton": match (&d.composite, d.dfa()) {
            (Some(c), _) => json!({
                "kind": "composite", "parts": c.num_parts(), "tuple_bits": c.tuple_bits(),
                "tuples_reached": run.tuples.len(),
                "note": "dfa_state of each state is the packed tuple: part i's state in its bits",
            }),
            (None, Some(dfa)) => json!({"kind": "dfa", "states": dfa.num_states()}),
            (None, None) => Value::Null,
        },
        "planning_time_s": planning_time_s,
        "cost": {
            "duration_s": run.cost.duration_s,
            "length_m": run.cost.length_m,
            "tour_reference_m": tour.as_ref().map(|t| t.length_m),
            "length_over_tour": tour.as_ref()
                .filter(|t| t.length_m > 0.0 && !run.steps.is_empty())
                .map(|t| f64::from(run.cost.length_m) / t.length_m),
            "energy_wh": run.cost.energy_wh,
        },
        "tour_reference": tour.as_ref().map(|t| json!({
            "length_m": t.length_m,
            "order": t.order.iter().filter_map(|&i| areas.get(i).map(|(n, _)| n.as_str())).collect::<Vec<_>>(),
            "ends_at_recovery": d.params.recovery_m.is_some(),
            "note": "shortest open tour found from the start touching every area the spec needs, in an order it accepts, on straight horizontal lines (ignoring obstacles, currents and dynamics): a reference, not a lower bound",
        })),
        "lower_bound": {
            "length_m": straight,
            "duration_s": if best > 0.0 { straight / best } else { 0.0 },
            "roadmap_length_m": run.roadmap_bound_m,
            "note": "length_m: straight line to the farthest area; roadmap_length_m: a lower bound over the roadmap from the start (the abstraction's shortest path for a single DFA; the nearest area plus a spanning tree of the areas for a composite)",
        },
        "stats": {
            "iterations": run.stats.iterations, "vertices": run.stats.vertices,
            "classes": run.stats.classes, "improve_iterations": run.stats.improve_iterations,
            "improvements": run.stats.improvements,
            "visit_moves": run.stats.visit_moves, "visit_moves_kept": run.stats.visit_moves_kept,
        },
        "states": states,
        "helm": helm,
        "waypoints": waypoints_of(&wp_steps),
    });
    if let Some((lat, lon)) = origin {
        v["origin"] = json!({"lat": lat, "lon": lon});
    }
    let b = d.world.bounds();
    v["workspace"] = json!({"x": b.x_m, "y": b.y_m, "depth": b.depth_m});
    if d.params.surfacing.active() {
        v["surfacing"] = surfacing_json(&d.params, &run.steps);
    }
    if !run.steps.is_empty() {
        let route = match safe_route(d, &run.steps, &mut wp_steps, |steps| {
            v["waypoints"] = json!(waypoints_of(steps));
            crate::export::legs(&serde_json::from_value(v.clone()).unwrap_or_default())
        }) {
            Ok(legs) => json!({"safe": true, "legs": legs}),
            Err(problem) => json!({"safe": false, "problem": problem}),
        };
        v["route"] = route;
    }
    v
}

/// The areas of `mask` whose entry from DFA state `z` leaves the spec no way to hold:
/// every letter with the area's bit leads to a dead state.
fn forbidden_areas(
    dfa: &auvplan_core::dfa::Dfa<'_>,
    z: auvplan_core::dfa::StateId,
    mask: u64,
) -> u64 {
    let mut out = 0u64;
    let mut m = mask;
    while m != 0 {
        let bit = 1u64 << m.trailing_zeros();
        m &= m - 1;
        let fatal = (0..dfa.num_letters())
            .filter(|&l| dfa.letter(l).is_some_and(|label| label & bit != 0))
            .all(|l| dfa.step_letter(z, l).is_none_or(|n| dfa.is_dead(n)));
        if fatal {
            out |= bit;
        }
    }
    out
}

/// The tour reference of the decoded mission (see [`crate::tour`]).
fn tour_of(d: &Decoded<'_>, areas: &[(String, AreaBox)]) -> Option<crate::tour::TourReference> {
    use crate::tour::{DfaOrder, Rect, tour_reference};
    let rects: Vec<Rect> = areas
        .iter()
        .map(|(_, a)| Rect {
            min_m: [f64::from(a.min_m[0]), f64::from(a.min_m[1])],
            max_m: [f64::from(a.max_m[0]), f64::from(a.max_m[1])],
            polygon: a.footprint.map(|f| {
                f.vertices()
                    .iter()
                    .map(|v| [f64::from(v[0]), f64::from(v[1])])
                    .collect()
            }),
        })
        .collect();
    let start = [f64::from(d.params.start.x_m), f64::from(d.params.start.y_m)];
    let end = d
        .params
        .recovery_m
        .map(|[x, y]| [f64::from(x), f64::from(y)]);
    match (&d.composite, d.dfa()) {
        (Some(c), _) => {
            let order = crate::tour::CompositeOrder {
                comp: c,
                areas: rects.len(),
            };
            tour_reference(start, &rects, end, &order)
        }
        (None, Some(dfa)) => {
            let order = DfaOrder {
                dfa,
                areas: rects.len(),
            };
            tour_reference(start, &rects, end, &order)
        }
        (None, None) => None,
    }
}

/// Most refinement rounds of the exported route (each halves every failing leg).
const ROUTE_ROUNDS: usize = 64;

/// Makes the exported route safe: the straight legs from the start through the legs
/// `legs_for(waypoint steps)` gives (what every export format flies) each pass
/// [`World::check_leg`]. A failing leg gets the plan state halfway between its ends
/// as a new waypoint, until it is a chord of the plan's own (checked) steps. Returns
/// the number of legs, or what stays wrong (an area target ahead of the path, say).
fn safe_route(
    d: &Decoded<'_>,
    plan: &[PlanStep],
    wp_steps: &mut Vec<usize>,
    mut legs_for: impl FnMut(&[usize]) -> Vec<crate::export::Leg>,
) -> Result<usize, String> {
    let at = |x: f64, y: f64, depth: f64| VehicleState {
        x_m: x as f32,
        y_m: y as f32,
        depth_m: depth as f32,
        ..Default::default()
    };
    for _ in 0..ROUTE_ROUNDS {
        let legs = legs_for(wp_steps);
        let mut from = (d.params.start, 0usize);
        let mut mids = Vec::new();
        for (k, leg) in legs.iter().enumerate() {
            let to = at(leg.x, leg.y, leg.depth);
            // Keep-out areas (the spec's `G !p`, and lapsing guards while they bind
            // at the leg's start) are held off like obstacles.
            // A composite's keep-outs (`G !k` parts) bind for the whole mission.
            let binding = match (plan.get(from.1), d.dfa()) {
                (Some(p), Some(dfa)) => forbidden_areas(dfa, p.dfa_state, d.params.avoid_areas),
                _ => d.params.avoid_areas,
            };
            let keep_out = d
                .world
                .areas_near(&from.0, &to, d.params.obstacle_margin_m(), binding);
            let checked = d
                .world
                .check_leg(&d.params, &from.0, &to)
                .map_err(|e| e.to_string());
            let checked = checked.and_then(|()| match keep_out.trailing_zeros() {
                64 => Ok(()),
                i => Err(format!(
                    "it passes within {:.1} m of keep-out area `{}`",
                    d.params.obstacle_margin_m(),
                    d.prop_name(i as usize).unwrap_or("?")
                )),
            });
            if let Err(e) = checked {
                let (i0, i1) = (from.1, leg.state_index);
                let unsafe_leg = || {
                    format!(
                        "exported leg {} (to {:.1}, {:.1}, depth {:.1} m) is unsafe: {e}",
                        k + 1,
                        leg.x,
                        leg.y,
                        leg.depth
                    )
                };
                if i1 <= i0 + 1 {
                    return Err(unsafe_leg());
                }
                // Halfway; past waypoints the export dropped (those an area
                // target's look-ahead already passes), towards the leg's end.
                let mut m = (i0 + i1) / 2;
                while m < i1 && wp_steps.binary_search(&m).is_ok() {
                    m = (m + i1).div_ceil(2);
                }
                if m >= i1 {
                    return Err(unsafe_leg());
                }
                mids.push(m);
            }
            from = (to, leg.state_index);
        }
        if mids.is_empty() {
            return Ok(legs.len());
        }
        for mid in mids {
            if let Err(at) = wp_steps.binary_search(&mid) {
                wp_steps.insert(at, mid);
            }
        }
    }
    Err(format!(
        "the exported route is not safe after {ROUTE_ROUNDS} refinements"
    ))
}

/// A plot of the world (obstacles, areas), the roadmap, the tree and the path, from
/// the tables alone (no mission world to shade): [`crate::svg::tables_plan_svg`].
pub fn plan_svg(d: &Decoded<'_>, decomposition: Option<&Decomp>, run: &PlanRun) -> String {
    let roadmap: Vec<([f32; 2], [f32; 2])> = decomposition
        .map(|dec| {
            dec.edges()
                .map(|(a, c)| (dec.centers[a], dec.centers[c]))
                .collect()
        })
        .unwrap_or_default();
    let path: Vec<[f32; 2]> = run
        .steps
        .iter()
        .map(|p| [p.state.x_m, p.state.y_m])
        .collect();
    crate::svg::tables_plan_svg(&crate::svg::TablesView {
        world: &d.world,
        areas: &areas_of(d),
        roadmap: &roadmap,
        tree: &run.tree,
        path: &path,
    })
}

/// Reads and validates a mission file and its spec; errors name the file, line,
/// column and field. An unsatisfiable spec is exit status 1.
pub fn load_mission(path: &str) -> Result<Mission, PlanError> {
    Ok(Pipeline::for_command(path)?.into_mission())
}

/// Everything `auvplan plan` does, returning plan.json and the SVG.
#[derive(Debug)]
pub struct PlanOutput {
    pub json: Value,
    pub svg: String,
    pub run: PlanRun,
    pub planning_time_s: f64,
}

/// Plans a mission file (`.toml`) or a compiled tables file (`.auvt`).
pub fn plan_file(
    path: &str,
    seed: Option<u64>,
    time_limit_s: Option<f64>,
) -> Result<PlanOutput, PlanError> {
    plan_file_in(path, seed, time_limit_s, &LARGE)
}

/// [`plan_file`] within a vehicle profile's capacities: tables that do not fit it are
/// refused (exit 2), and the planner's storage is the profile's.
pub fn plan_file_in(
    path: &str,
    seed: Option<u64>,
    time_limit_s: Option<f64>,
    profile: &Profile,
) -> Result<PlanOutput, PlanError> {
    let t0 = Instant::now();
    let in_file = |e: PlanError| PlanError {
        exit_code: e.exit_code,
        message: format!("{path}: {}", e.message),
    };
    if path.ends_with(".auvt") {
        let bytes = std::fs::read(path).map_err(|e| PlanError::input(format!("{path}: {e}")))?;
        let name = std::path::Path::new(path)
            .file_stem()
            .map_or("mission".into(), |s| s.to_string_lossy().into_owned());
        crate::profile::check_fit(path, &bytes, profile)?;
        let run =
            plan_tables_in(&bytes, seed, time_limit_s.unwrap_or(10.0), profile).map_err(in_file)?;
        let planning_time_s = t0.elapsed().as_secs_f64();
        let d = decode_tables(&bytes).map_err(in_file)?;
        let json = plan_json(&name, None, &d, &run, planning_time_s);
        warn_unsafe_route(path, &json);
        let svg = plan_svg(&d, None, &run);
        return Ok(PlanOutput {
            json,
            svg,
            run,
            planning_time_s,
        });
    }
    let p = Pipeline::for_command(path)?.with_seed(seed);
    let m = p.mission();
    let built = p.tables()?;
    if let Some(w) = p.roadmap_warning() {
        eprintln!("warning: {path}: {w}");
    }
    let limit = time_limit_s.unwrap_or(m.planner.time_limit);
    crate::profile::check_fit(path, &built.bytes, profile)?;
    let run = plan_tables_in(&built.bytes, seed, limit, profile).map_err(in_file)?;
    let planning_time_s = t0.elapsed().as_secs_f64();
    let d = decode_tables(&built.bytes).map_err(in_file)?;
    let json = plan_json(&m.name, origin_of(m), &d, &run, planning_time_s);
    warn_unsafe_route(path, &json);
    let svg = plan_world_svg(m, p.world()?, Some(&built.decomposition), &run)?;
    Ok(PlanOutput {
        json,
        svg,
        run,
        planning_time_s,
    })
}

/// The mission's origin on the chart, for plan.json.
pub fn origin_of(m: &Mission) -> Option<(f64, f64)> {
    m.world
        .as_ref()
        .and_then(|w| w.origin.as_ref())
        .map(|o| (o.lat, o.lon))
}

fn warn_unsafe_route(path: &str, json: &Value) {
    if let Some(problem) = json["route"]["problem"].as_str() {
        eprintln!("warning: {path}: {problem}; exports will refuse this plan");
    }
}

/// The overlay of a plan run: roadmap, motion tree, path and waypoints.
pub fn plan_overlay(decomposition: Option<&Decomp>, run: &PlanRun) -> crate::plot::Overlay {
    let p = |a: [f32; 2]| [f64::from(a[0]), f64::from(a[1])];
    let mut o = crate::plot::Overlay::default();
    if let Some(dec) = decomposition {
        o.roadmap = dec
            .edges()
            .map(|(a, c)| (p(dec.centers[a]), p(dec.centers[c])))
            .collect();
    }
    o.tree = run
        .tree
        .iter()
        .map(|t| (p([t[0], t[1]]), p([t[2], t[3]])))
        .collect();
    o.planned = run
        .steps
        .iter()
        .map(|s| p([s.state.x_m, s.state.y_m]))
        .collect();
    o.waypoints = run
        .segments
        .iter()
        .filter_map(|seg| run.steps.get(seg.start_step as usize))
        .chain(run.steps.last())
        .map(|s| p([s.state.x_m, s.state.y_m]))
        .collect();
    o
}

/// The plan drawn over the mission's world (bathymetry, currents, obstacles, areas).
pub fn plan_world_svg(
    m: &Mission,
    world: &WorldModel,
    decomposition: Option<&Decomp>,
    run: &PlanRun,
) -> Result<String, PlanError> {
    let title = format!("{}: {}", m.name, m.spec);
    let overlay = plan_overlay(decomposition, run);
    crate::plot::mission_plot(m, world, &title, &overlay)
        .map_err(PlanError::input)?
        .ok_or_else(|| PlanError::input("the mission has no [world] to plot"))
}

/// The plan's GPS fixes (where each stay at the surface began, and its length) and
/// its longest time under water between them, from the plan's own fix accounting.
fn surfacing_json(p: &VehicleParams, steps: &[PlanStep]) -> Value {
    let mut fixes = Vec::new();
    let mut stay_from: Option<&PlanStep> = None;
    for w in steps.windows(2) {
        let [a, b] = w else { continue };
        if b.fix.surface_s > 0.0 && a.fix.surface_s == 0.0 {
            stay_from = Some(b);
        }
        if b.fix.complete(p) && !a.fix.complete(p) {
            let s0 = stay_from.unwrap_or(b);
            fixes.push(json!({
                "t_s": s0.state.t_s, "x": s0.state.x_m, "y": s0.state.y_m,
                "depth": s0.state.depth_m,
            }));
        }
    }
    let max_underwater_s = steps
        .iter()
        .map(|s| s.fix.underwater_s)
        .fold(0.0f32, f32::max);
    json!({
        "surface_every_s": p.surfacing.every_s,
        "surface_for_s": p.surfacing.for_s,
        "surface_depth_m": p.surfacing.depth_m,
        "nav_drift_mps": p.surfacing.nav_drift_mps,
        "fixes": fixes,
        "max_underwater_s": max_underwater_s,
        "max_drift_margin_m": p.surfacing.nav_drift_mps * max_underwater_s,
    })
}
