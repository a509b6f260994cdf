//! The vehicle computer's mission logic, independent of the transport.
//!
//! [`cycle`] is the body of the main loop: serve at most one upload request, read the
//! navigation, track the DFA, plan or follow the plan, answer with a helm set-point and
//! publish the status. It works on storage allocated once at start ([`Buffers`]) and
//! allocates nothing itself, which the `no_alloc` integration test checks.
//!
//! Modes (see [`Mode`]):
//! - `idle`: no mission; every navigation message is answered with the hold set-point.
//! - `planning`: a mission is loaded and the planner runs in slices, one a cycle, each
//!   bounded in work (`Slicer`); every navigation message is still answered.
//! - `executing`: the follower turns the plan into set-points; leaving the plan by more
//!   than `replan_cross_track_m`, or a DFA state the plan does not expect there, starts
//!   a re-plan. If the vehicle model, following the old plan from the navigated state
//!   through the forecast, stays valid for `commit_horizon_s` ([`horizon::predict`]),
//!   the vehicle flies the old plan on while the search runs from that predicted state
//!   and DFA state, and the new plan is spliced in when the vehicle reaches the commit
//!   time. A commit point that passes first is pushed forward along the old plan
//!   (`commit_pushes` times). Otherwise, and when the old plan can no longer be flown,
//!   the search starts from the current state and the vehicle keeps heading, depth and
//!   cruise speed until its plan is accepted (never stopped under water). Once the
//!   spec has held on the navigation and the plan's end (the recovery point, when the
//!   mission has one) is reached, the final ascent takes over: circling the recovery
//!   point (or the plan's end) at cruise speed up to the surface
//!   (`auvplan_core::planner::ascent`).
//! - `safe`: stale navigation (a silence longer than `nav_gap_s`, see below), no plan
//!   found, or a dead DFA state. Set-point: an ascent at
//!   cruise speed on the heading nearest the current one whose ascent, flown through
//!   the forecast with the vehicle model, keeps the ascent rule (never deeper, bounds,
//!   seafloor and obstacle clearance; the band's ceiling exempt); stopped at the
//!   surface. Navigation coming back (or, after "no plan", `retry_s` of vehicle time)
//!   re-plans; a dead DFA stays safe.
//! - `float`: no powered ascent is clear (or no final one): thrusters stopped, the
//!   vehicle rises on its buoyancy (`[vehicle] buoyancy_rate`).
//! - `done`: the spec held, the vehicle is at the surface, and at the recovery point
//!   (within the planner's reach radius plus the final circle) when there is one.
//! - `aborted`: by the operator; zero speed and ascend to the surface (depth 0).
//!
//! Navigation gaps: while no message comes, the vehicle model dead-reckons the vehicle
//! along the plan (one `dt` per `dt` of vehicle time, estimated from the rate the two
//! clocks have kept) and its set-points are sent, up to `[vehicle] nav_gap_s`
//! (`stale_nav_s` for spec-only tables). A longer silence is stale navigation once it
//! has also lasted `stale_wall_s` of wall clock. A message arriving after a gap longer
//! than `nav_gap_s` (or back in time: the simulator restarted) means the vehicle was
//! unobserved, so the plan is dropped and re-planned from the new state.
//!
//! Rules for a faulty link (tested in `tests/tests/faults.rs`):
//! - Navigation is used in sequence-number order. A message whose `seq` is not above
//!   the last one used (a duplicate, or an older message delivered late after a newer
//!   one) is ignored: it neither steps the DFA nor is answered. Only after
//!   `stale_wall_s` of wall clock without a usable message is a lower `seq` taken as
//!   a restarted sender and used.
//! - Invalid messages are dropped (`last_error` = bad navigation); they never reach
//!   the DFA or the follower.
//! - At most `max_nav_per_cycle` messages are read per cycle (the transport's
//!   subscriber buffer), so a flooding peer cannot stall the loop; only the newest
//!   usable one is answered.
//! - A plan is followed only after the firmware has accepted it, whatever
//!   [`MissionPlanner`] produced it ([`accept_plan`]): it starts at the state the
//!   search started from, every state and set-point is finite and within the helm
//!   limits, and it passes the core verifier (`auvplan_core::planner::verify`)
//!   against the mission's world, vehicle and the DFA re-rooted at the search's DFA
//!   state. A refused plan counts as a failed search (`plan_attempts`, then `safe`
//!   with "no plan"). Until the first plan is accepted the vehicle waits at its launch
//!   point.
//! - Every helm set-point is clamped to the helm limits before it is sent ([`HelmLimits`]:
//!   speed in `[0, max_speed]`, depth within the world's depth range, heading finite
//!   in `[0, 2pi)`), a last line of defence behind the verifier.

use auvplan_core::automaton::Automaton;
use auvplan_core::capacity::{LARGE, Profile};
use auvplan_core::composite::Composite;
use auvplan_core::dfa::UNREACHABLE;
use auvplan_core::link::{
    Command, HelmMode, HelmMsg, Mode, Nav, NavMsg, StatusError, StatusMsg, UploadAck,
    UploadRequest, mission_id,
};
use auvplan_core::planner::ascent::{self, Ascent, SURFACE_DEPTH_M};
use auvplan_core::planner::{Env, Verifier, VerifyError, WorldEnv};
use auvplan_core::tables::{MissionAutomaton, MissionTables, Tables, crc32};
use auvplan_core::vehicle::{Fix, Helm, MAX_SPEED_LIMIT_MPS, VehicleState, wrap_heading_rad};
use auvplan_core::world::Task;
use auvplan_core::{DecodeError, Section};

use crate::checkpoint::{Checkpoint, Progress};
use crate::follow::{FollowSettings, PlanPoint, follow};
use crate::timing::thread_cpu_s;

/// Outcome of one planner call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanProgress {
    /// More budget needed.
    Working,
    /// A plan is ready in `plan()`.
    Found,
    /// No plan from this start (the budget or the search is exhausted).
    Failed,
}

/// The planner as the firmware drives it: one mission's tables, storage held inside.
pub trait MissionPlanner {
    /// Starts a search from `start`. `dfa_before` is the DFA state before reading the
    /// label at `start` (the DFA's initial state at the first message); `attempt`
    /// counts searches this mission, to vary the seed; `endurance_left_s` is the
    /// endurance the plan must fit in (`None`: no limit).
    fn begin(
        &mut self,
        start: &VehicleState,
        dfa_before: AutState,
        attempt: u32,
        endurance_left_s: Option<f32>,
    );
    /// The energy the next [`MissionPlanner::begin`]'s plan must fit in, J: the
    /// budget less what the vehicle used (`None`: no energy limit, as on the way home
    /// after abandoning). Kept for later searches until set again.
    fn set_energy_left_j(&mut self, _energy_left_j: Option<f32>) {}
    /// The fix accounting at the next [`MissionPlanner::begin`]'s start (the vehicle's
    /// own count, carried along the old plan to a commit point). Kept until set again.
    fn set_start_fix(&mut self, _fix: Fix) {}
    /// The task accounting at the next [`MissionPlanner::begin`]'s start: a re-plan
    /// in the middle of a dwell or a survey goes on from there. Kept until set again.
    fn set_start_task(&mut self, _task: Task) {}
    /// Whether the last search failed because no plan fits in the endurance (in time
    /// or in energy).
    fn failed_on_endurance(&self) -> bool {
        false
    }
    /// Whether the last search failed because its start state is invalid (a current
    /// pushed the vehicle below the band, say): another attempt from there is futile.
    fn failed_on_start(&self) -> bool {
        false
    }
    /// Runs one slice of the search: at most `budget` iterations (search or
    /// improvement), then `Working` to be called again next cycle, or the result.
    fn step(&mut self, budget: u32) -> PlanProgress;
    /// The last plan found (empty before). The firmware follows it only after
    /// [`accept_plan`] accepted it, and [`MissionPlanner::adopt`] made it the followed
    /// plan.
    fn plan(&self) -> &[PlanPoint];

    /// The plan being followed: the last one adopted. While a re-plan searches and is
    /// verified, the vehicle keeps flying this one.
    fn followed(&self) -> &[PlanPoint] {
        self.plan()
    }

    /// Makes the found plan the followed one (the splice).
    fn adopt(&mut self) {}

    /// The found plan and the automaton its steps' states are ids of, rooted where
    /// its search started: a composite's tuples are interned by the search. `None`:
    /// the states are the mission's single DFA's, checked against it rooted there.
    fn found(&mut self) -> (&[PlanPoint], Option<Automaton<'_>>) {
        (self.plan(), None)
    }

    /// The automaton state ([`AutState`]) the followed plan expects at step `k`.
    fn followed_state(&self, k: usize) -> Option<AutState> {
        self.followed().get(k).map(|p| AutState::from(p.dfa_state))
    }

    /// Work units the last [`MissionPlanner::step`] did (see `planning`).
    fn last_units(&self) -> u32 {
        0
    }
}

/// What the firmware reads from the mission's tables.
pub trait MissionModel {
    fn tables(&self) -> &Tables<'_>;
    /// The mission's automaton: the single DFA or the composite.
    fn automaton(&self) -> &MissionAut<'_>;
    /// The areas holding a position.
    fn label(&self, s: &VehicleState) -> u64;
    /// The navigation margin of visits: `(nav_uncertainty_m, visit_areas, dt_s)`
    /// (see `VehicleParams::visit_areas`); `None` without one.
    fn visit_margin(&self) -> Option<(f32, u64, f32)> {
        None
    }
    /// The areas of `mask` whose footprint shrunk by `inset_m` holds a position.
    fn label_inset(&self, _s: &VehicleState, _inset_m: f32, _mask: u64) -> u64 {
        0
    }
    /// The limits every helm set-point is clamped to; `None` without a vehicle.
    fn helm_limits(&self) -> Option<HelmLimits>;
    /// The world and vehicle (ascents are flown and checked against them); `None` for a
    /// spec-only file.
    fn env(&self) -> Option<WorldEnv<'_>>;
    /// How near the recovery point counts as there, m (the planner's reach radius plus
    /// the final ascent's circle).
    fn recovery_radius_m(&self) -> f32;
    /// Checks `plan`, searched from `start` over `aut` (the automaton rooted where the
    /// search started) and `endurance_left_s`, with the core verifier against the
    /// mission's world and vehicle, at most `max_steps` more plan steps this call (`v`
    /// holds where the last call stopped): `Ok(true)` once all of it verified.
    fn verify_plan_slice(
        &self,
        plan: &[PlanPoint],
        start: &VehicleState,
        aut: Automaton<'_>,
        endurance_left_s: Option<f32>,
        v: &mut Verifier,
        max_steps: usize,
    ) -> Result<bool, PlanRejected>;
}

/// Endurance left at vehicle time `t_s`, counted from the mission's start; `None`
/// without an endurance.
pub fn endurance_left_s(params: &auvplan_core::vehicle::VehicleParams, t_s: f32) -> Option<f32> {
    params.endurance_s.map(|e| e - (t_s - params.start.t_s))
}

mod buffers;
mod fix_watch;
mod gate;
pub mod horizon;
mod slices;

pub use auvplan_core::automaton::{AutState, MissionAut};
pub use buffers::{Buffers, TablesBuf};
pub use gate::{HelmLimits, PlanRejected, accept_plan, accept_plan_slice};
pub use slices::Slicer;

/// A decoded mission: the tables and, for a full mission, every section the planner
/// needs, cross-checked by the core ([`MissionTables`]).
#[derive(Debug, Clone)]
pub struct Mission<'t> {
    pub tables: Tables<'t>,
    /// The automaton the tables carry.
    pub automaton: MissionAut<'t>,
    /// `None` only for a spec-only file accepted under `Settings::accept_spec_only`.
    pub full: Option<MissionTables<'t>>,
}

impl<'t> Mission<'t> {
    /// Decodes and validates every section the vehicle reads. With `accept_spec_only`,
    /// a file holding only the DFA is accepted too (every position is then outside
    /// every area, and no plan can be made: for link tests).
    pub fn decode(bytes: &'t [u8], accept_spec_only: bool) -> Result<Self, DecodeError> {
        let tables = Tables::decode(bytes)?;
        let automaton = match &tables.automaton {
            MissionAutomaton::Dfa(d) => MissionAut::Dfa(*d),
            MissionAutomaton::Composite(body) => MissionAut::Composite(Composite::decode(body)?),
        };
        let spec_only = tables
            .container
            .sections()
            .all(|(s, _)| s == Section::Dfa || s == Section::Composite);
        let full = if accept_spec_only && spec_only {
            None
        } else {
            Some(tables.mission()?)
        };
        Ok(Mission {
            tables,
            automaton,
            full,
        })
    }
}

impl MissionModel for Mission<'_> {
    fn tables(&self) -> &Tables<'_> {
        &self.tables
    }
    fn automaton(&self) -> &MissionAut<'_> {
        &self.automaton
    }
    fn label(&self, s: &VehicleState) -> u64 {
        self.full
            .as_ref()
            // Late visits (past an area's `by`) do not count, as the planner labels.
            .map_or(0, |m| {
                m.world.label(s.x_m, s.y_m, s.depth_m) & !m.world.late_areas(s.t_s)
            })
    }
    fn visit_margin(&self) -> Option<(f32, u64, f32)> {
        let v = &self.full.as_ref()?.vehicle;
        (v.nav_uncertainty_m > 0.0 && v.visit_areas != 0).then_some((
            v.nav_uncertainty_m,
            v.visit_areas,
            v.dt_s,
        ))
    }
    fn label_inset(&self, s: &VehicleState, inset_m: f32, mask: u64) -> u64 {
        self.full.as_ref().map_or(0, |m| {
            m.world.label_inset(s.x_m, s.y_m, s.depth_m, inset_m, mask)
        })
    }
    fn helm_limits(&self) -> Option<HelmLimits> {
        self.full.as_ref().map(|m| HelmLimits {
            speed_mps: [0.0, m.vehicle.max_speed_mps],
            depth_m: m.world.bounds().depth_m,
        })
    }
    fn env(&self) -> Option<WorldEnv<'_>> {
        self.full.as_ref().map(|m| WorldEnv {
            world: &m.world,
            params: &m.vehicle,
            max_current_mps: m.planner.max_current_mps,
        })
    }
    fn recovery_radius_m(&self) -> f32 {
        self.full.as_ref().map_or(0.0, |m| {
            let orbit = match Ascent::orbit(&m.vehicle, [0.0, 0.0]).course {
                ascent::Course::Orbit { radius_m, .. } => radius_m,
                ascent::Course::Heading { .. } => 0.0,
            };
            m.planner.reach_radius_m + orbit
        })
    }
    /// A spec-only file (link tests under `accept_spec_only` only; a vehicle refuses
    /// it) has no world to verify against: only [`accept_plan`]'s own checks apply.
    fn verify_plan_slice(
        &self,
        plan: &[PlanPoint],
        start: &VehicleState,
        aut: Automaton<'_>,
        endurance_left_s: Option<f32>,
        v: &mut Verifier,
        max_steps: usize,
    ) -> Result<bool, PlanRejected> {
        let Some(full) = &self.full else {
            return Ok(true);
        };
        // As the vehicle planner searched: the vehicle's start is the search's start.
        let mut params = full.vehicle;
        params.start = *start;
        params.endurance_s = endurance_left_s;
        // The time under water counts on from the search's start (the firmware checked
        // the plan's first step carries the search's own count).
        params.start_fix = plan.first().map_or(params.start_fix, |p| p.fix);
        params.start_task = plan.first().map_or(params.start_task, |p| p.task);
        let env = WorldEnv {
            world: &full.world,
            params: &params,
            max_current_mps: full.planner.max_current_mps,
        };
        v.step(
            &env,
            aut,
            &params,
            start,
            plan,
            full.planner.reach_radius_m,
            max_steps,
        )
        .map_err(PlanRejected::Verify)
    }
}

/// The process's side of the link, as the loop body needs it.
pub trait Io {
    /// Seconds of wall clock since start.
    fn wall_s(&self) -> f64;
    /// The next navigation message, oldest first.
    fn recv_nav(&mut self) -> Option<NavMsg>;
    /// Answers at most one waiting upload request with `f`.
    fn serve_request(&mut self, f: &mut dyn FnMut(&UploadRequest, &[u8]) -> UploadAck);
    fn send_helm(&mut self, m: &HelmMsg);
    fn send_status(&mut self, m: &StatusMsg);
}

/// Tunables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Largest gap in the vehicle clock between navigation messages, s.
    pub stale_nav_s: f32,
    /// Wall-clock silence after which navigation is stale, s.
    pub stale_wall_s: f64,
    /// Distance from the plan that triggers a re-plan, m.
    pub replan_cross_track_m: f32,
    /// Planner work units per loop cycle without a deadline (lock-step); with one, the
    /// budget follows `plan_share` of it (see [`Slicer`]).
    pub plan_budget: u32,
    /// Share of the answer deadline (`dt / K`) a planning slice may use.
    pub plan_share: f64,
    /// A re-plan while following a plan searches from the state the vehicle model
    /// predicts this far ahead along it (vehicle s), and splices its plan in there.
    pub commit_horizon_s: f32,
    /// How many times a commit point that passed before its plan was ready is pushed
    /// forward along the old plan (one more horizon each) before the re-plan falls
    /// back to planning from where the vehicle is, keeping speed.
    pub commit_pushes: u32,
    /// Searches per start before giving up to `safe`.
    pub plan_attempts: u32,
    /// Vehicle time in `safe` after "no plan" before trying again, s.
    pub retry_s: f32,
    /// Status publication period, wall s (also published with every helm).
    pub status_period_s: f64,
    /// Accept tables holding only a DFA (link tests); a vehicle needs a full mission.
    pub accept_spec_only: bool,
    /// Navigation messages read per cycle at most (the subscriber buffer's size).
    pub max_nav_per_cycle: usize,
    pub follow: FollowSettings,
    /// The capacities this vehicle computer was started for: uploads needing more are
    /// refused, naming the capacity and the limit.
    pub profile: &'static Profile,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            stale_nav_s: 5.0,
            stale_wall_s: 2.0,
            replan_cross_track_m: 40.0,
            plan_budget: 500,
            plan_share: 0.2,
            commit_horizon_s: 10.0,
            commit_pushes: 2,
            plan_attempts: 3,
            retry_s: 30.0,
            status_period_s: 0.1,
            accept_spec_only: false,
            max_nav_per_cycle: 64,
            follow: FollowSettings::default(),
            profile: &LARGE,
        }
    }
}

/// Plan steps the gate re-simulates per work unit of a slice: the planner's unit.
const GATE_STEPS_PER_UNIT: usize = auvplan_core::planner::STEPS_PER_UNIT as usize;

/// Slack on the commit time: navigation times are sums of `dt`.
const COMMIT_TOLERANCE_S: f32 = 1.0e-2;

/// What one planning slice ended with.
enum Slice {
    /// More slices to come: the search goes on, or the gate is verifying its plan.
    Working,
    /// The gate's verdict on the plan found.
    Verdict(Result<(), PlanRejected>),
    /// The search ended without a plan.
    Failed,
}

/// What the outer loop must do after a cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cycle {
    Continue,
    /// An upload was accepted into staging: promote it and start the new mission.
    NewMission,
}

/// What the vehicle counts and reports (status messages, `summary.json`).
#[derive(Debug, Clone, Default)]
struct Counters {
    replans: u32,
    uploads_accepted: u32,
    uploads_rejected: u32,
    restarts: u32,
    /// Plans the planner reported found that [`accept_plan`] refused.
    plans_rejected: u32,
    last_rejection: Option<PlanRejected>,
    /// Navigation messages ignored as duplicated or out of order.
    navs_ignored: u32,
    /// Longest cycle in thread CPU time, s, as the main loop reports it.
    cycle_cpu_max_s: f32,
    /// Longest vehicle time from a re-plan's trigger to its plan being followed, s.
    replan_latency_max_s: f32,
    /// Set-points sent from dead reckoning in navigation gaps.
    dead_reckoned: u32,
}

/// The search in progress and the attempts of the current start.
#[derive(Debug, Clone, Default)]
struct SearchState {
    /// A search is running (stepped a slice a cycle).
    active: bool,
    /// Where and in which DFA state the running search started (what its plan is
    /// checked against).
    start: VehicleState,
    dfa_before: AutState,
    /// The fix accounting the running search started from (the plan's first step must
    /// carry it: the gate counts the time under water on from there).
    start_fix: Fix,
    /// The task accounting it started from (the plan's first step must carry it: the
    /// gate counts the task on from there).
    start_task: Task,
    /// The endurance the running search's plan must fit in (what the gate checks).
    endurance_s: Option<f32>,
    attempt: u32,
    /// Plan search failures since the last success.
    failures: u32,
    retry_at_s: f32,
    /// Vehicle time of the navigation that triggered the re-plan in progress.
    replan_from_t_s: Option<f32>,
    /// The planner found a plan: the gate verifies it in slices, from here.
    gate: Option<Verifier>,
    /// The re-plan was started while a plan was being followed: the vehicle flies that
    /// plan on while the search runs from a commit point ahead on it.
    spliceable: bool,
    /// The running search starts at the commit point reached at this vehicle time.
    commit_t_s: Option<f32>,
    /// Commit points that passed before their plan was ready, this re-plan.
    pushes: u32,
    /// The found plan passed the gate and waits for the commit time to be spliced in.
    ready: bool,
    /// `safe` after a search from an invalid start: re-plan once navigation is valid
    /// for the planner again, not only after `retry_s`.
    retry_when_valid: bool,
}

/// The firmware's state between cycles.
#[derive(Debug)]
pub struct Firmware {
    pub settings: Settings,
    checkpoint: Option<Checkpoint>,
    mode: Mode,
    last_error: StatusError,
    mission_id: u32,
    /// The automaton state the navigated trace is in.
    dfa_state: AutState,
    /// The state before the last label read (what a re-plan roots the automaton at).
    dfa_before: AutState,
    dfa_started: bool,
    dfa_distance: u16,
    /// Per area, the navigation time since when the vehicle has been the navigation
    /// margin inside its footprint (NaN when it is not): a visit counts after a full
    /// step there, as the planner counts it.
    inside_since_s: [f32; 64],
    /// The task accounting over the navigated trace ([`Task`]), by the vehicle's rule
    /// (the world's own): a re-plan mid-task starts from it.
    task: Task,
    nav: Option<Nav>,
    nav_wall_s: f64,
    /// Sequence number of the navigation message still owed a helm answer.
    owed: Option<u64>,
    step_index: usize,
    plan_len: usize,
    cross_track_m: f32,
    hold: Helm,
    /// The set-point last sent (what dead reckoning moves the vehicle model with).
    sent: Helm,
    /// Vehicle seconds per wall second, as navigation messages have kept them.
    nav_rate: f64,
    /// The state dead reckoning reached since the last navigation message.
    dead_reckoned: Option<VehicleState>,
    helm_seq: u64,
    status_seq: u64,
    status_wall_s: f64,
    /// Vehicle time at which `mode` was entered.
    mode_since_t_s: f32,
    /// The spec has held on the navigated trace: what is left is recovery and surfacing.
    accepted: bool,
    /// The ascent being flown: the final one (in `executing`) or the safe one.
    ascent: Option<Ascent>,
    /// The endurance watch gave up the remaining tasks: plans go to recovery only.
    abandoned: bool,
    /// Energy the vehicle used this mission by the power model over its navigated
    /// speeds, J (what the endurance watch weighs against `energy_wh`).
    energy_used_j: f32,
    /// The GPS-fix accounting over the navigated trace: the time under water since
    /// the last complete fix ([`Fix`]), what periodic surfacing bounds.
    fix: Fix,
    /// After a restore: the navigation time of the checkpoint, until the first
    /// navigation counts the time since.
    resumed_at_t_s: Option<f32>,
    /// What the vehicle counts and reports.
    counters: Counters,
    /// The search in progress, and the attempts of this start.
    search: SearchState,
    /// Each planning slice's budget, and what the slices did.
    pub slicer: Slicer,
    dirty: bool,
}

impl Firmware {
    pub fn new(settings: Settings, checkpoint: Option<Checkpoint>) -> Self {
        Firmware {
            settings,
            checkpoint,
            mode: Mode::Idle,
            last_error: StatusError::None,
            mission_id: 0,
            dfa_state: 0,
            dfa_before: 0,
            dfa_started: false,
            dfa_distance: UNREACHABLE,
            inside_since_s: [f32::NAN; 64],
            task: Task::OUTSIDE,
            nav: None,
            nav_wall_s: 0.0,
            owed: None,
            step_index: 0,
            plan_len: 0,
            cross_track_m: 0.0,
            hold: Helm::default(),
            sent: Helm::default(),
            nav_rate: 0.0,
            dead_reckoned: None,
            helm_seq: 0,
            status_seq: 0,
            status_wall_s: f64::NEG_INFINITY,
            mode_since_t_s: 0.0,
            accepted: false,
            ascent: None,
            abandoned: false,
            energy_used_j: 0.0,
            fix: Fix::FRESH,
            resumed_at_t_s: None,
            counters: Counters::default(),
            search: SearchState::default(),
            slicer: Slicer::new(settings.plan_share, settings.plan_budget),
            dirty: false,
        }
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }
    pub fn last_error(&self) -> StatusError {
        self.last_error
    }
    pub fn dfa_state(&self) -> AutState {
        self.dfa_state
    }
    pub fn replans(&self) -> u32 {
        self.counters.replans
    }
    pub fn mission_id(&self) -> u32 {
        self.mission_id
    }
    /// Plans refused by [`accept_plan`], and the last reason.
    pub fn plans_rejected(&self) -> (u32, Option<PlanRejected>) {
        (self.counters.plans_rejected, self.counters.last_rejection)
    }
    /// Navigation messages ignored as duplicated or out of order.
    pub fn navs_ignored(&self) -> u32 {
        self.counters.navs_ignored
    }
    /// The main loop reports each cycle's own CPU time (s); the status carries the most.
    pub fn record_cycle_cpu(&mut self, cpu_s: f32) {
        if cpu_s.is_finite() && cpu_s > self.counters.cycle_cpu_max_s {
            self.counters.cycle_cpu_max_s = cpu_s;
        }
    }
    /// Whether the set-point being flown takes the vehicle up to (or keeps it at) the
    /// surface: a final or safe ascent, a float, an abort, or stopped at the surface in
    /// `safe` or `done`. The altitude band does not bind there; the ascent rule does.
    pub fn ascending(&self) -> bool {
        self.ascent.is_some()
            || matches!(
                self.mode,
                Mode::Safe | Mode::Float | Mode::Aborted | Mode::Done
            )
    }
    /// Longest vehicle time from a re-plan's trigger to its plan being followed, s.
    /// Set-points sent from dead reckoning in navigation gaps.
    pub fn dead_reckoned(&self) -> u32 {
        self.counters.dead_reckoned
    }

    pub fn replan_latency_max_s(&self) -> f32 {
        self.counters.replan_latency_max_s
    }
    /// Whether the spec has held on the navigated trace.
    pub fn accepted(&self) -> bool {
        self.accepted
    }
    /// Steps of the plan being followed (0 when none is accepted).
    pub fn plan_len(&self) -> usize {
        self.plan_len
    }

    /// Restores the checkpoint into `storage`; returns whether a mission was resumed.
    /// Tables that no longer decode (or a progress record of other tables) are ignored.
    pub fn restore(&mut self, active: &mut TablesBuf) -> Result<bool, String> {
        let Some(c) = &self.checkpoint else {
            return Ok(false);
        };
        let progress = c.load_progress();
        let len = c
            .load_tables(active.raw_mut())
            .map_err(|e| format!("reading the checkpoint: {e}"))?;
        let Some(len) = len else { return Ok(false) };
        active.set_len(len);
        let id = mission_id(active.bytes());
        let Ok(mission) = Mission::decode(active.bytes(), self.settings.accept_spec_only) else {
            active.clear();
            return Ok(false);
        };
        self.mission_id = id;
        // A record of these tables whose states are not the automaton's is no record.
        let a = &mission.automaton;
        match progress
            .filter(|p| p.mission_id == id && a.is_state(p.dfa_state) && a.is_state(p.dfa_before))
        {
            Some(p) => {
                self.mode = match p.mode {
                    // Resume from wherever the vehicle is now.
                    Mode::Executing | Mode::Planning | Mode::Safe => Mode::Planning,
                    m => m,
                };
                if p.mode == Mode::Safe && p.last_error == StatusError::SpecViolated {
                    self.mode = Mode::Safe;
                }
                self.last_error = p.last_error;
                self.dfa_state = p.dfa_state;
                self.dfa_distance = mission.automaton.distance(p.dfa_state);
                self.dfa_before = p.dfa_before;
                self.dfa_started = p.dfa_started;
                self.accepted = p.dfa_started && mission.automaton.is_accepting(p.dfa_state);
                self.counters.replans = p.replans;
                self.counters.uploads_accepted = p.uploads_accepted;
                self.counters.uploads_rejected = p.uploads_rejected;
                self.counters.restarts = p.restarts.saturating_add(1);
                // The time the vehicle was off is counted at the first navigation.
                self.energy_used_j = p.energy_used_j;
                self.fix = p.fix;
                self.resumed_at_t_s = Some(p.last_nav_t_s);
            }
            None => {
                self.mode = Mode::Planning;
                self.counters.restarts = 1;
            }
        }
        self.dirty = true;
        Ok(true)
    }

    /// Starts the mission now in `storage.active` (after [`Cycle::NewMission`]).
    pub fn start_mission<M: MissionModel>(&mut self, mission: &M, mission_id: u32) {
        self.mission_id = mission_id;
        self.mode = Mode::Planning;
        self.mode_since_t_s = self.nav.map_or(0.0, |n| n.state.t_s.max(0.0));
        self.last_error = StatusError::None;
        self.dfa_state = mission.automaton().initial();
        self.dfa_before = self.dfa_state;
        self.dfa_started = false;
        self.inside_since_s = [f32::NAN; 64];
        self.task = Task::OUTSIDE;
        self.dfa_distance = mission.automaton().distance(self.dfa_state);
        self.counters.replans = 0;
        self.accepted = false;
        self.ascent = None;
        self.abandoned = false;
        self.energy_used_j = 0.0;
        self.fix = Fix::FRESH;
        self.reset_plan();
        self.dirty = true;
    }

    fn reset_plan(&mut self) {
        self.search.active = false;
        self.search.retry_when_valid = false;
        self.drop_commit();
        self.search.spliceable = false;
        self.search.pushes = 0;
        self.search.attempt = 0;
        self.search.failures = 0;
        self.step_index = 0;
        self.plan_len = 0;
        self.cross_track_m = 0.0;
    }

    fn progress(&self) -> Progress {
        Progress {
            mission_id: self.mission_id,
            mode: self.mode,
            last_error: self.last_error,
            dfa_state: self.dfa_state,
            dfa_before: self.dfa_before,
            dfa_started: self.dfa_started,
            replans: self.counters.replans,
            uploads_accepted: self.counters.uploads_accepted,
            uploads_rejected: self.counters.uploads_rejected,
            restarts: self.counters.restarts,
            last_nav_t_s: self.nav.map_or(0.0, |n| n.state.t_s),
            energy_used_j: self.energy_used_j,
            fix: self.fix,
        }
    }

    fn set_mode(&mut self, mode: Mode) {
        if mode != self.mode {
            if matches!(mode, Mode::Safe | Mode::Done | Mode::Aborted | Mode::Float) {
                // Done is at the surface; abort and float rise on buoyancy to it.
                self.latch_hold(mode != Mode::Safe);
            }
            // An ascent belongs to the mode it was chosen in.
            self.ascent = None;
            self.mode = mode;
            self.mode_since_t_s = self.nav.map_or(0.0, |n| n.state.t_s.max(0.0));
            self.dirty = true;
        }
    }

    fn latch_hold(&mut self, surface: bool) {
        let s = self.nav.map(|n| n.state).unwrap_or_default();
        self.hold = Helm {
            heading_rad: s.heading_rad,
            speed_mps: 0.0,
            depth_m: if surface { 0.0 } else { s.depth_m.max(0.0) },
        };
    }

    fn replan(&mut self, why: StatusError) {
        if why != StatusError::None {
            self.last_error = why;
        }
        self.counters.replans = self.counters.replans.saturating_add(1);
        if self.search.replan_from_t_s.is_none() {
            self.search.replan_from_t_s = self.nav.map(|n| n.state.t_s);
        }
        // Following a plan (not the final ascent, not abandoning): fly it on while
        // re-planning, if the vehicle model finds it safe (see `horizon`).
        let moving = self.mode == Mode::Executing
            && self.plan_len > 0
            && !self.abandoned
            && self.ascent.is_none();
        let (index, len) = (self.step_index, self.plan_len);
        self.reset_plan();
        if moving {
            (self.step_index, self.plan_len) = (index, len);
            self.search.spliceable = true;
        }
        self.latch_hold(false);
        self.set_mode(Mode::Planning);
        self.dirty = true;
    }

    /// Forgets the running search's commit point and a plan waiting for it.
    fn drop_commit(&mut self) {
        if self.search.commit_t_s.take().is_some() {
            self.search.active = false;
        }
        self.search.ready = false;
    }

    /// The old plan can no longer be flown while re-planning: plan from where the
    /// vehicle is, keeping heading, depth and speed meanwhile.
    fn stop_flying_old_plan(&mut self) {
        self.drop_commit();
        self.search.spliceable = false;
        self.plan_len = 0;
        self.latch_hold(false);
    }

    /// The accepted plan becomes the followed one.
    fn splice<P: MissionPlanner + ?Sized>(&mut self, planner: &mut P, nav: &Nav) {
        if let Some(t) = self.search.replan_from_t_s.take() {
            self.counters.replan_latency_max_s =
                self.counters.replan_latency_max_s.max(nav.state.t_s - t);
        }
        planner.adopt();
        self.search.commit_t_s = None;
        self.search.ready = false;
        self.search.spliceable = false;
        self.search.pushes = 0;
        self.plan_len = planner.followed().len();
        self.step_index = 0;
        self.set_mode(Mode::Executing);
    }

    /// Handles one upload request against the staging buffer.
    fn on_request(
        &mut self,
        req: &UploadRequest,
        payload: &[u8],
        staging: &mut TablesBuf,
    ) -> (UploadAck, bool) {
        let cmd = match req.validate() {
            Ok(c) => c,
            Err(_) => return (UploadAck::bad_request(), false),
        };
        if cmd == Command::Abort {
            if self.mode != Mode::Idle {
                self.set_mode(Mode::Aborted);
                self.latch_hold(true);
                self.search.active = false;
            }
            return (UploadAck::aborted(), false);
        }
        if cmd == Command::Upload && self.mode.is_active() {
            self.counters.uploads_rejected = self.counters.uploads_rejected.saturating_add(1);
            self.dirty = true;
            return (UploadAck::busy(self.mode), false);
        }
        // Copy first, then validate the copy: the client's shared memory could change
        // under a decode that read it in place.
        if !staging.fill(payload) {
            self.counters.uploads_rejected = self.counters.uploads_rejected.saturating_add(1);
            self.dirty = true;
            return (
                UploadAck::too_large(payload.len() as u64, staging.capacity() as u64),
                false,
            );
        }
        let n = payload.len();
        let bytes = staging.bytes();
        if req.payload_len != n as u64 || req.payload_crc != crc32(bytes) {
            self.counters.uploads_rejected = self.counters.uploads_rejected.saturating_add(1);
            self.dirty = true;
            return (UploadAck::bad_request(), false);
        }
        let fit =
            Mission::decode(bytes, self.settings.accept_spec_only).and_then(|m| match m.full {
                Some(full) => full.check_profile(n, self.settings.profile),
                None => Ok(()),
            });
        if let Err(e) = fit {
            self.counters.uploads_rejected = self.counters.uploads_rejected.saturating_add(1);
            self.dirty = true;
            return (UploadAck::decode_error(&e), false);
        }
        self.counters.uploads_accepted = self.counters.uploads_accepted.saturating_add(1);
        let id = mission_id(bytes);
        let saved = match &self.checkpoint {
            Some(c) => c.save_tables(bytes).is_ok(),
            None => true,
        };
        if saved {
            (UploadAck::accepted(id), true)
        } else {
            (UploadAck::accepted_not_saved(id), true)
        }
    }

    /// Reads one navigation message: staleness, DFA tracking, done / dead.
    fn on_nav<M: MissionModel>(&mut self, mission: Option<&M>, msg: &NavMsg, wall_s: f64) {
        let nav = match msg.validate() {
            Ok(n) => n,
            Err(_) => {
                self.last_error = StatusError::BadNav;
                return;
            }
        };
        // Duplicated, or delivered after a newer one: the newer one already counted.
        // After a silence, a lower `seq` is a restarted sender and is used.
        if let Some(p) = self.nav
            && nav.seq <= p.seq
            && wall_s - self.nav_wall_s <= self.settings.stale_wall_s
        {
            self.counters.navs_ignored = self.counters.navs_ignored.saturating_add(1);
            return;
        }
        let gap = self.nav.map(|p| nav.state.t_s - p.state.t_s);
        let gap_limit_s = self.nav_gap_s(mission);
        if let Some(g) = gap {
            let w = wall_s - self.nav_wall_s;
            if w > 0.0 && g > 0.0 && g <= gap_limit_s {
                let r = f64::from(g) / w;
                self.nav_rate = if self.nav_rate > 0.0 {
                    0.9 * self.nav_rate + 0.1 * r
                } else {
                    r
                };
            }
        }
        self.dead_reckoned = None;
        let was_stale = self.mode == Mode::Safe && self.last_error == StatusError::StaleNav;
        let prev_nav = self.nav;
        self.nav = Some(nav);
        self.nav_wall_s = wall_s;
        self.owed = Some(nav.seq);
        let Some(mission) = mission else { return };
        if matches!(self.mode, Mode::Idle | Mode::Done | Mode::Aborted) {
            return;
        }
        // The first navigation after a restore counts the time the vehicle was off.
        if let (None, Some(t0), Some(env)) = (prev_nav, self.resumed_at_t_s.take(), mission.env()) {
            (self.fix, self.energy_used_j) =
                fix_watch::after_restart(env.params, self.fix, self.energy_used_j, t0, &nav.state);
        }
        // The energy since the last navigation: the trapezoid of the power model at
        // both speeds (a time going back is a restarted simulator: nothing counted).
        if let (Some(p), Some(env)) = (prev_nav, mission.env()) {
            let g = nav.state.t_s - p.state.t_s;
            if g > 0.0 && g.is_finite() {
                let w = 0.5
                    * (env.params.power_w(p.state.speed_mps)
                        + env.params.power_w(nav.state.speed_mps));
                self.energy_used_j += w * g;
                self.fix = self.fix.after_dt(env.params, &nav.state, g);
            }
        }
        let dfa = mission.automaton();
        let label = self.nav_label(mission, &nav.state);
        let from = if self.dfa_started {
            self.dfa_state
        } else {
            dfa.initial()
        };
        match dfa.step(from, label) {
            Some(z) => {
                if z != self.dfa_state || !self.dfa_started {
                    self.dirty = true;
                }
                self.dfa_before = from;
                self.dfa_state = z;
                self.dfa_started = true;
                self.dfa_distance = dfa.distance(z);
            }
            None => self.last_error = StatusError::UnknownLabel,
        }
        // The spec held: the plan goes on to recovery, then the vehicle surfaces, and
        // only there is it done (see `final_ascent_helm`).
        if dfa.is_accepting(self.dfa_state) && !self.accepted {
            self.accepted = true;
            self.dirty = true;
        }
        if !self.accepted && dfa.is_dead(self.dfa_state) {
            self.search.active = false;
            self.last_error = StatusError::SpecViolated;
            self.set_mode(Mode::Safe);
            return;
        }
        let jumped = gap.is_some_and(|g| g > gap_limit_s || g < 0.0);
        // The commit point was predicted from a state the jump disowned.
        if jumped && self.mode == Mode::Planning && self.search.spliceable {
            self.stop_flying_old_plan();
        }
        if was_stale || (jumped && self.mode == Mode::Executing) {
            self.replan(StatusError::StaleNav);
        } else if jumped && self.mode == Mode::Planning && !self.search.active {
            self.last_error = StatusError::StaleNav;
        }
    }

    /// The label navigation `s` gives the mission's trace: the planner's rule
    /// (`World::step_label`), with "both ends of a step inside" read as "inside for
    /// at least one step", as navigation may come faster than the planner's steps.
    fn nav_label<M: MissionModel + ?Sized>(&mut self, mission: &M, s: &VehicleState) -> u64 {
        let raw = mission.label(s);
        let Some((u, mask, dt_s)) = mission.visit_margin() else {
            return self.task_label(mission, s, raw);
        };
        let inside = mission.label_inset(s, u, mask);
        let mut sure = 0u64;
        for (i, since) in self.inside_since_s.iter_mut().enumerate() {
            let bit = 1u64 << i;
            if inside & bit == 0 {
                *since = f32::NAN;
                continue;
            }
            if since.is_nan() || *since > s.t_s {
                *since = s.t_s;
            }
            // A relative tolerance: step times are sums of dt.
            if s.t_s - *since >= dt_s * (1.0 - 1.0e-4) {
                sure |= bit;
            }
        }
        self.task_label(mission, s, (raw & !mask) | (sure & mask))
    }

    /// The task accounting's step at navigation `s` with step label `label`, and the
    /// trace label: a task area's proposition holds at the navigation its task
    /// completes (a stay reaches its dwell, a survey its last waypoint).
    fn task_label<M: MissionModel + ?Sized>(
        &mut self,
        mission: &M,
        s: &VehicleState,
        label: u64,
    ) -> u64 {
        let Some(env) = mission.env() else {
            return label;
        };
        let (d, l) = self.task.after(env.world, [s.x_m, s.y_m], s.t_s, label);
        self.task = d;
        l
    }

    /// Whether the plan at `index` is in a task (a dwell's stay, a survey) that it
    /// completes later, in the DFA state the vehicle is in now: the vehicle's own
    /// count, by the vehicle's rule, completed it first.
    fn task_came_early<P: MissionPlanner + ?Sized>(&self, planner: &P, index: usize) -> bool {
        let plan = planner.followed();
        let Some(p) = plan.get(index) else {
            return false;
        };
        if !p.task.inside() || p.task.fired {
            return false;
        }
        plan.iter()
            .enumerate()
            .skip(index)
            .take_while(|(_, q)| q.task.area == p.task.area)
            .find(|(_, q)| q.task.fired)
            .is_some_and(|(k, _)| planner.followed_state(k) == Some(self.dfa_state))
    }

    /// Follows the plan from `nav`; `None` after starting a re-plan instead.
    fn follow_plan<P: MissionPlanner + ?Sized>(&mut self, planner: &P, nav: &Nav) -> Option<Helm> {
        let plan = planner.followed();
        let Some(f) = follow(plan, self.step_index, &nav.state, &self.settings.follow) else {
            self.replan(StatusError::None);
            return None;
        };
        self.step_index = f.index;
        self.cross_track_m = f.cross_track_m;
        // The plan is still valid while it expects the DFA state we are in about here.
        let expected = (f.index.saturating_sub(2)..=f.index.saturating_add(2))
            .any(|i| planner.followed_state(i) == Some(self.dfa_state));
        // A task the vehicle began before the plan did (a stay), or finished within its
        // looser reach (a survey's last waypoint), completes first: the vehicle is then
        // in the state the plan moves to at the completion, and the plan flies on.
        let expected = expected || self.task_came_early(planner, f.index);
        // The end of a plan after the spec held (or the tasks were abandoned): the
        // final ascent takes over.
        if f.at_end && (self.accepted || self.abandoned) {
            return None;
        }
        // An abandoned mission's plan is rooted where the spec holds, not where the
        // vehicle's DFA is: only the track matters.
        let expected = expected || self.abandoned;
        // Running off the end before the spec holds: the actual track missed an area.
        if f.cross_track_m > self.settings.replan_cross_track_m || !expected || f.at_end {
            self.replan(StatusError::None);
            return None;
        }
        Some(f.helm)
    }

    /// Plans, follows and answers the owed navigation message.
    fn drive<M: MissionModel, P: MissionPlanner + ?Sized>(
        &mut self,
        mission: Option<&M>,
        planner: Option<&mut P>,
        io: &mut dyn Io,
    ) {
        let wall = io.wall_s();
        // Stale navigation: silence we are not the cause of, longer than the gap dead
        // reckoning bridges (in vehicle time, at the rate the clocks have kept) and
        // than `stale_wall_s` of wall clock (a floor: a stalled simulator stops the
        // vehicle's clock too).
        let silence_w = wall - self.nav_wall_s;
        let gap_limit_s = self.nav_gap_s(mission);
        if self.owed.is_none()
            && matches!(self.mode, Mode::Planning | Mode::Executing)
            && self.nav.is_some()
            && silence_w > self.settings.stale_wall_s
            && (self.nav_rate <= 0.0 || silence_w * self.nav_rate > f64::from(gap_limit_s))
        {
            self.search.active = false;
            self.drop_commit();
            self.search.spliceable = false;
            self.last_error = StatusError::StaleNav;
            self.set_mode(Mode::Safe);
        }
        let Some(nav) = self.nav else { return };
        let mut answer: Option<Helm> = None;
        if let Some(planner) = planner {
            if self.owed.is_none() {
                self.dead_reckon(mission, &*planner, &nav, silence_w, gap_limit_s, io);
            }
            let valid_again = self.search.retry_when_valid
                && mission
                    .and_then(|m| m.env())
                    .is_some_and(|e| e.in_band(&nav.state) && e.valid(&nav.state, true));
            if matches!(self.mode, Mode::Safe | Mode::Float)
                && self.last_error == StatusError::NoPlan
                && self.owed.is_some()
                && (nav.state.t_s >= self.search.retry_at_s || valid_again)
            {
                self.search.retry_when_valid = false;
                self.replan(StatusError::None);
            }
            if self.mode == Mode::Executing
                && self.owed.is_some()
                && let Some(m) = mission
            {
                self.watch_endurance(m, planner.followed(), &nav);
                self.watch_energy(m, planner.followed());
                self.watch_fix(m, planner.followed());
            }
            if self.mode == Mode::Executing && self.owed.is_some() {
                if self.ascent.is_none() {
                    answer = self.follow_plan(&*planner, &nav);
                    if let (Some(h), Some(m)) = (answer.as_mut(), mission) {
                        self.hold_stay(m, planner.followed(), h);
                    }
                }
                if self.mode == Mode::Executing
                    && (self.accepted || self.abandoned)
                    && answer.is_none()
                {
                    answer = self.final_ascent_helm(mission, &nav);
                }
            }
            if self.mode == Mode::Planning {
                self.plan_slice(mission, planner, &nav, &mut answer);
            }
        }
        if self.owed.is_none() {
            return;
        }
        if self.mode == Mode::Float
            && self.accepted
            && nav.state.depth_m <= SURFACE_DEPTH_M
            && mission.is_some_and(|m| self.near_recovery(m, &nav))
        {
            self.set_mode(Mode::Done);
        }
        let behaviour = match self.mode {
            Mode::Safe => self.safe_helm(mission, &nav),
            // A re-plan mid-water keeps heading, depth and speed: never stop to think.
            Mode::Planning if nav.state.depth_m > SURFACE_DEPTH_M => {
                mission.and_then(|m| m.env()).map(|e| Helm {
                    speed_mps: e.params.cruise_speed_mps,
                    ..self.hold
                })
            }
            _ => None,
        };
        let Some(seq) = self.owed.take() else { return };
        if self.mode == Mode::Idle {
            self.latch_hold(false);
        }
        let (helm, mode) = match answer {
            Some(h) => (h, HelmMode::Mission),
            None => (behaviour.unwrap_or(self.hold), HelmMode::Safe),
        };
        let limits = mission.and_then(|m| m.helm_limits());
        let helm = limits.unwrap_or(HelmLimits::ANY).clamp(&helm, &self.hold);
        self.sent = helm;
        self.helm_seq += 1;
        io.send_helm(
            &HelmMsg::new(self.helm_seq, seq, nav.state.t_s, &helm, mode)
                .with_vehicle_mode(self.mode),
        );
        self.publish_status(io, true);
    }

    /// The planning mode's work this cycle: start a search (from a commit point ahead
    /// on the old plan when it can still be flown), run one slice of it or of the
    /// gate's verification, and splice or follow the result. While the old plan is
    /// flown, `answer` gets its set-point.
    fn plan_slice<M: MissionModel, P: MissionPlanner + ?Sized>(
        &mut self,
        mission: Option<&M>,
        planner: &mut P,
        nav: &Nav,
        answer: &mut Option<Helm>,
    ) {
        // A commit point passed before its plan was ready: push it forward along the
        // old plan, a bounded number of times.
        if !self.search.ready
            && self
                .search
                .commit_t_s
                .is_some_and(|t| nav.state.t_s > t + COMMIT_TOLERANCE_S)
        {
            self.drop_commit();
            self.search.pushes = self.search.pushes.saturating_add(1);
            if self.search.pushes > self.settings.commit_pushes {
                self.stop_flying_old_plan();
            }
        }
        let mut pre_units = 0u32;
        if !self.search.active && !self.search.ready && self.owed.is_some() {
            let env = mission.and_then(|m| m.env());
            let left = env.and_then(|e| endurance_left_s(e.params, nav.state.t_s));
            let energy_left = env.and_then(|e| self.energy_left_j(e.params));
            if (left.is_some_and(|l| l <= 0.0) || energy_left.is_some_and(|j| j <= 0.0))
                && !self.abandoned
            {
                self.abandon();
            }
            // Abandoned, the way home may use what is left of the reserve too.
            planner.set_energy_left_j(if self.abandoned { None } else { energy_left });
            // Abandoned: root the DFA where the spec already holds, so the search plans
            // the way to recovery only, whatever time it takes.
            let (root, left) = match (self.abandoned, env) {
                (true, Some(e)) => (
                    e.params
                        .recovery_m
                        .and(mission.and_then(|m| m.automaton().absorbing_accepting()))
                        .unwrap_or(self.dfa_before),
                    None,
                ),
                _ => (self.dfa_before, left),
            };
            if self.abandoned && root == self.dfa_before {
                // No recovery point (or no state to root at): surface here.
                self.set_mode(Mode::Executing);
                *answer = self.final_ascent_helm(mission, nav);
                return;
            }
            let horizon_s =
                self.settings.commit_horizon_s * (self.search.pushes.saturating_add(1)) as f32;
            let predicted = match (self.search.spliceable, mission) {
                (true, Some(m)) => horizon::predict(
                    m,
                    planner.followed(),
                    self.step_index,
                    &nav.state,
                    self.dfa_state,
                    self.fix,
                    self.task,
                    horizon_s,
                    &self.settings.follow,
                ),
                _ => None,
            };
            if predicted.is_none() && self.search.spliceable {
                // Not safe to fly on: think from here, keeping speed.
                self.stop_flying_old_plan();
            }
            let (start, root, left) = match (predicted, env) {
                (Some(p), Some(e)) => {
                    pre_units = (p.steps / GATE_STEPS_PER_UNIT) as u32 + 1;
                    (
                        p.state,
                        p.dfa_before,
                        endurance_left_s(e.params, p.state.t_s),
                    )
                }
                _ => (nav.state, root, left),
            };
            let start_fix = predicted.map_or(self.fix, |p| p.fix);
            planner.set_start_fix(start_fix);
            let start_task = predicted.map_or(self.task, |p| p.task);
            planner.set_start_task(start_task);
            self.search.start_task = start_task;
            planner.begin(&start, root, self.search.attempt, left);
            self.search.start_fix = start_fix;
            self.search.start = start;
            self.search.dfa_before = root;
            self.search.endurance_s = left;
            self.search.commit_t_s = predicted.map(|p| p.state.t_s);
            self.search.attempt = self.search.attempt.saturating_add(1);
            self.search.active = true;
            self.search.gate = None;
        }
        if self.search.active {
            let budget = self.slicer.budget();
            let cpu0 = thread_cpu_s();
            let mut left = budget.saturating_sub(pre_units);
            let mut units = pre_units;
            let progress = loop {
                match self.search.gate.take() {
                    Some(mut v) => {
                        // The gate's verification, in slices like the search.
                        let before = v.checked();
                        // Only periodic surfacing and drift read the fix accounting.
                        let counts = mission
                            .and_then(|m| m.env())
                            .is_some_and(|e| e.params.surfacing.active());
                        let (plan, found_aut) = planner.found();
                        let fix_ok = !counts
                            || v.checked() > 0
                            || plan.first().is_some_and(|p| p.fix == self.search.start_fix);
                        let dwell_ok = v.checked() > 0
                            || plan
                                .first()
                                .is_some_and(|p| p.task == self.search.start_task);
                        let verdict = mission.ok_or(PlanRejected::Empty).and_then(|m| {
                            if !fix_ok || !dwell_ok {
                                return Err(PlanRejected::WrongStart);
                            }
                            // The planner's own view (a composite's interned tuples),
                            // else the mission's DFA rooted where the search started.
                            let rooted;
                            let aut = match found_aut {
                                Some(a) => a,
                                None => {
                                    rooted = m.automaton().rooted(self.search.dfa_before);
                                    rooted
                                        .as_ref()
                                        .and_then(MissionAut::single)
                                        .ok_or(PlanRejected::BadDfaState)?
                                }
                            };
                            accept_plan_slice(
                                m,
                                plan,
                                &self.search.start,
                                aut,
                                self.search.endurance_s,
                                &mut v,
                                (left as usize).saturating_mul(GATE_STEPS_PER_UNIT),
                            )
                        });
                        let steps = v.checked() - before;
                        units = units.saturating_add(steps.div_ceil(GATE_STEPS_PER_UNIT) as u32);
                        break match verdict {
                            Ok(false) => {
                                self.search.gate = Some(v);
                                Slice::Working
                            }
                            Ok(true) => Slice::Verdict(Ok(())),
                            Err(e) => Slice::Verdict(Err(e)),
                        };
                    }
                    None => {
                        let p = planner.step(left);
                        units = units.saturating_add(planner.last_units());
                        left = left.saturating_sub(planner.last_units());
                        match p {
                            PlanProgress::Working => break Slice::Working,
                            PlanProgress::Failed => break Slice::Failed,
                            PlanProgress::Found => {
                                // Followed only once the gate has verified it: in this
                                // slice if its budget is not spent.
                                self.search.gate = Some(Verifier::new());
                                if left == 0 {
                                    break Slice::Working;
                                }
                            }
                        }
                    }
                }
            };
            let cpu_s = match (cpu0, thread_cpu_s()) {
                (Some(a), Some(b)) => b - a,
                _ => 0.0,
            };
            self.slicer
                .record(cpu_s, units, !matches!(progress, Slice::Working));
            match progress {
                // One slice a cycle; the owed message is still answered.
                Slice::Working => {}
                Slice::Verdict(Ok(())) => {
                    self.search.active = false;
                    self.search.failures = 0;
                    self.search.ready = true;
                }
                Slice::Verdict(Err(e)) => {
                    self.search.active = false;
                    self.search.commit_t_s = None;
                    self.counters.plans_rejected = self.counters.plans_rejected.saturating_add(1);
                    self.counters.last_rejection = Some(e);
                    self.search_failed(nav);
                }
                Slice::Failed => {
                    self.search.active = false;
                    self.search.commit_t_s = None;
                    if planner.failed_on_endurance() && !self.abandoned {
                        // No plan of the remaining tasks fits: go home instead.
                        self.abandon();
                    } else if planner.failed_on_start() {
                        // Every attempt from here fails alike: ascend, and try again
                        // once the vehicle is valid again.
                        self.search.failures = self.settings.plan_attempts;
                        self.search_failed(nav);
                        // Only when the world agrees the state is invalid, so a
                        // stricter planner cannot make this retry at once, every cycle.
                        self.search.retry_when_valid = mission
                            .and_then(|m| m.env())
                            .is_some_and(|e| !(e.in_band(&nav.state) && e.valid(&nav.state, true)));
                    } else {
                        self.search_failed(nav);
                    }
                }
            }
        }
        if self.mode != Mode::Planning {
            return;
        }
        // Spliced at the commit point (at once when the search started from here).
        if self.search.ready
            && self
                .search
                .commit_t_s
                .is_none_or(|t| nav.state.t_s + COMMIT_TOLERANCE_S >= t)
        {
            self.splice(planner, nav);
            // A plan that fails at once is followed next message.
            *answer = self.follow_plan(&*planner, nav);
            return;
        }
        // Until then, the old plan is flown on while it can be.
        if self.search.spliceable && self.owed.is_some() {
            match follow(
                planner.followed(),
                self.step_index,
                &nav.state,
                &self.settings.follow,
            ) {
                Some(f)
                    if !f.at_end && f.cross_track_m <= 2.0 * self.settings.replan_cross_track_m =>
                {
                    self.step_index = f.index;
                    self.cross_track_m = f.cross_track_m;
                    *answer = Some(f.helm);
                }
                _ => self.stop_flying_old_plan(),
            }
        }
    }

    /// The navigation gap bridged by dead reckoning, vehicle s.
    fn nav_gap_s<M: MissionModel + ?Sized>(&self, mission: Option<&M>) -> f32 {
        mission
            .and_then(|m| m.env())
            .map_or(self.settings.stale_nav_s, |e| e.params.nav_gap_s)
    }

    /// A navigation gap while following a plan: every `dt` of estimated vehicle time,
    /// up to `gap_limit_s`, the vehicle model moves the last navigated (or dead-reckoned)
    /// state on with the set-point last sent, and the follower's set-point from there
    /// is sent (answering the last message again).
    fn dead_reckon<M: MissionModel, P: MissionPlanner + ?Sized>(
        &mut self,
        mission: Option<&M>,
        planner: &P,
        nav: &Nav,
        silence_w: f64,
        gap_limit_s: f32,
        io: &mut dyn Io,
    ) {
        let following = (self.mode == Mode::Executing && self.ascent.is_none())
            || (self.mode == Mode::Planning && self.search.spliceable);
        let Some(m) = mission else { return };
        let Some(env) = m.env() else { return };
        if !following || self.nav_rate <= 0.0 {
            return;
        }
        let gap_s = (silence_w * self.nav_rate) as f32;
        let base = self.dead_reckoned.unwrap_or(nav.state);
        if gap_s > gap_limit_s || nav.state.t_s + gap_s < base.t_s + env.params.dt_s {
            return;
        }
        let s = env.propagate(&base, &self.sent);
        let Some(f) = follow(
            planner.followed(),
            self.step_index,
            &s,
            &self.settings.follow,
        ) else {
            return;
        };
        let limits = m.helm_limits().unwrap_or(HelmLimits::ANY);
        let helm = limits.clamp(&f.helm, &self.sent);
        self.step_index = f.index;
        self.cross_track_m = f.cross_track_m;
        self.dead_reckoned = Some(s);
        self.counters.dead_reckoned = self.counters.dead_reckoned.saturating_add(1);
        self.sent = helm;
        self.helm_seq += 1;
        io.send_helm(
            &HelmMsg::new(self.helm_seq, nav.seq, s.t_s, &helm, HelmMode::Mission)
                .with_vehicle_mode(self.mode),
        );
    }

    /// Gives up the remaining tasks for the way to recovery and the surface.
    fn abandon(&mut self) {
        self.abandoned = true;
        self.replan(StatusError::Endurance);
    }

    /// The endurance watch: when the time left would not cover the rest of the plan
    /// (which ends at recovery when there is one) and the final ascent, abandon.
    fn watch_endurance<M: MissionModel + ?Sized>(
        &mut self,
        mission: &M,
        plan: &[PlanPoint],
        nav: &Nav,
    ) {
        if self.accepted || self.abandoned || self.ascent.is_some() {
            return;
        }
        let Some(env) = mission.env() else { return };
        let Some(left_s) = endurance_left_s(env.params, nav.state.t_s) else {
            return;
        };
        let (Some(here), Some(end)) = (plan.get(self.step_index), plan.last()) else {
            return;
        };
        let rest_s = end.state.t_s - here.state.t_s;
        let ascent_s = end.state.depth_m / env.params.max_depth_rate_mps.max(1.0e-3);
        if rest_s + ascent_s > left_s {
            self.abandon();
        }
    }

    /// The energy budget (`energy_wh` less its reserve) less what the vehicle used, J;
    /// `None` without an energy limit.
    fn energy_left_j(&self, params: &auvplan_core::vehicle::VehicleParams) -> Option<f32> {
        params.energy_budget_j().map(|b| b - self.energy_used_j)
    }

    /// The endurance watch in energy: when the energy left would not cover the rest of
    /// the plan (priced by the power model over its speeds) and the final ascent at
    /// cruise, abandon. Time and energy are both watched: whichever binds first.
    fn watch_energy<M: MissionModel + ?Sized>(&mut self, mission: &M, plan: &[PlanPoint]) {
        if self.accepted || self.abandoned || self.ascent.is_some() {
            return;
        }
        let Some(env) = mission.env() else { return };
        let Some(left_j) = self.energy_left_j(env.params) else {
            return;
        };
        let (Some(rest), Some(end)) = (plan.get(self.step_index..), plan.last()) else {
            return;
        };
        let rest_j = auvplan_core::planner::plan::steps_energy_j(env.params, rest);
        let ascent_s = end.state.depth_m / env.params.max_depth_rate_mps.max(1.0e-3);
        let ascent_j = ascent_s * env.params.power_w(env.params.cruise_speed_mps);
        if rest_j + ascent_j > left_j {
            self.abandon();
        }
    }

    /// Periodic surfacing on the vehicle ([`fix_watch::late_past_limit`]): re-plan from
    /// here with the vehicle's own count when its lag would break `surface_every`.
    fn watch_fix<M: MissionModel + ?Sized>(&mut self, mission: &M, plan: &[PlanPoint]) {
        if self.ascent.is_some() {
            return;
        }
        let Some(env) = mission.env() else { return };
        if fix_watch::late_past_limit(env.params, plan, self.step_index, &self.fix) {
            self.replan(StatusError::None);
        }
    }

    /// A surfacing's stay is held at the surface until the vehicle's own fix is
    /// complete ([`fix_watch::holds_stay`]).
    fn hold_stay<M: MissionModel + ?Sized>(
        &self,
        mission: &M,
        plan: &[PlanPoint],
        helm: &mut Helm,
    ) {
        let Some(env) = mission.env() else { return };
        if fix_watch::holds_stay(env.params, plan, self.step_index, &self.fix) {
            helm.depth_m = 0.0;
        }
    }

    fn near_recovery<M: MissionModel + ?Sized>(&self, mission: &M, nav: &Nav) -> bool {
        let Some(r) = mission.env().and_then(|e| e.params.recovery_m) else {
            return true;
        };
        let (dx, dy) = (nav.state.x_m - r[0], nav.state.y_m - r[1]);
        libm::sqrtf(dx * dx + dy * dy) <= mission.recovery_radius_m()
    }

    /// After the plan's end with the spec held: circle the recovery point (or where the
    /// plan ended) up to the surface; `done` there. `None` once done (or floating).
    fn final_ascent_helm<M: MissionModel>(
        &mut self,
        mission: Option<&M>,
        nav: &Nav,
    ) -> Option<Helm> {
        let Some(m) = mission else {
            self.set_mode(Mode::Done);
            return None;
        };
        if nav.state.depth_m <= SURFACE_DEPTH_M && self.near_recovery(m, nav) {
            self.set_mode(Mode::Done);
            return None;
        }
        let Some(env) = m.env() else {
            self.set_mode(Mode::Done);
            return None;
        };
        if self.ascent.is_none() {
            let center = env
                .params
                .recovery_m
                .unwrap_or([nav.state.x_m, nav.state.y_m]);
            self.ascent = ascent::final_ascent(&env, env.params, &nav.state, center);
            if self.ascent.is_none() {
                self.set_mode(Mode::Float);
                return None;
            }
            self.dirty = true;
        }
        self.ascent.map(|a| a.helm(&nav.state))
    }

    /// The safe behaviour: up to the surface with forward speed on a course clear of
    /// obstacles, then stopped there; `float` when no such course exists. Without a
    /// world (spec-only tables) the latched hold.
    fn safe_helm<M: MissionModel>(&mut self, mission: Option<&M>, nav: &Nav) -> Option<Helm> {
        if nav.state.depth_m <= SURFACE_DEPTH_M {
            return Some(Helm {
                heading_rad: nav.state.heading_rad,
                speed_mps: 0.0,
                depth_m: 0.0,
            });
        }
        let env = mission.and_then(|m| m.env())?;
        if self.ascent.is_none() {
            self.ascent = ascent::safe_ascent(&env, env.params, &nav.state);
            if self.ascent.is_none() {
                self.set_mode(Mode::Float);
                return None;
            }
        }
        self.ascent.map(|a| a.helm(&nav.state))
    }

    /// A search ended without a plan to follow.
    fn search_failed(&mut self, nav: &Nav) {
        self.plan_len = 0;
        self.search.failures = self.search.failures.saturating_add(1);
        if self.search.failures >= self.settings.plan_attempts {
            self.last_error = StatusError::NoPlan;
            self.search.retry_at_s = nav.state.t_s + self.settings.retry_s;
            self.set_mode(Mode::Safe);
        }
    }

    fn publish_status(&mut self, io: &mut dyn Io, force: bool) {
        let wall = io.wall_s();
        if !force && wall - self.status_wall_s < self.settings.status_period_s {
            return;
        }
        self.status_wall_s = wall;
        self.status_seq += 1;
        let nav_t = self.nav.map_or(0.0, |n| n.state.t_s);
        io.send_status(&StatusMsg {
            seq: self.status_seq,
            t_s: nav_t,
            mode: self.mode.code(),
            // A composite's tuple wider than 32 bits saturates (30 visits take 30).
            dfa_state: u32::try_from(self.dfa_state).unwrap_or(u32::MAX),
            dfa_distance: u32::from(self.dfa_distance),
            replans: self.counters.replans,
            plan_steps: self.plan_len as u32,
            step_index: self.step_index as u32,
            last_error: self.last_error.code(),
            mission_id: self.mission_id,
            uploads_accepted: self.counters.uploads_accepted,
            uploads_rejected: self.counters.uploads_rejected,
            restarts: self.counters.restarts,
            cross_track_m: self.cross_track_m,
            nav_age_s: (wall - self.nav_wall_s).max(0.0) as f32,
            mode_since_t_s: self.mode_since_t_s,
            cycle_cpu_max_s: self.counters.cycle_cpu_max_s,
        });
    }

    fn save(&mut self) {
        if !self.dirty {
            return;
        }
        self.dirty = false;
        if let Some(c) = &self.checkpoint
            && c.save_progress(&self.progress()).is_err()
        {
            self.last_error = StatusError::Storage;
        }
    }
}

/// One pass of the main loop. `mission` and `planner` are absent when idle.
pub fn cycle<M: MissionModel, P: MissionPlanner + ?Sized>(
    fw: &mut Firmware,
    mission: Option<&M>,
    planner: Option<&mut P>,
    staging: &mut TablesBuf,
    io: &mut dyn Io,
) -> Cycle {
    let mut outcome = Cycle::Continue;
    io.serve_request(&mut |req, payload| {
        let (ack, accepted) = fw.on_request(req, payload, staging);
        if accepted {
            outcome = Cycle::NewMission;
        }
        ack
    });
    if outcome == Cycle::NewMission {
        fw.save();
        return outcome;
    }
    let wall = io.wall_s();
    // Bounded: a flooding peer cannot keep the loop from planning and answering.
    for _ in 0..fw.settings.max_nav_per_cycle {
        let Some(m) = io.recv_nav() else { break };
        fw.on_nav(mission, &m, wall);
    }
    // Persist DFA progress before any status reports it: a crash right after the
    // report must not lose it.
    fw.save();
    fw.drive(mission, planner, io);
    fw.publish_status(io, false);
    fw.save();
    outcome
}

#[cfg(test)]
mod tests {
    use std::collections::VecDeque;

    use auvplan_core::capacity::Capacity;
    use auvplan_core::dfa::DfaParts;
    use auvplan_core::link::{Ack, NavMsg};
    use auvplan_core::tables::emit;

    use super::*;

    /// Tables holding only the DFA of `F a` over one proposition: never satisfied here,
    /// since a mission without a world labels every position with the empty set.
    fn f_a_tables() -> Vec<u8> {
        let parts = DfaParts {
            initial: 0,
            names: &["a"],
            letters: &[0, 1],
            flags: &[0, auvplan_core::dfa::FLAG_ACCEPTING],
            distance: &[1, 0],
            next: &[0, 1, 1, 1],
        };
        let mut body = [0u8; 256];
        let mut s = auvplan_core::le::SliceSink::new(&mut body);
        parts.emit(&mut s).unwrap();
        let n = s.len;
        let mut out = [0u8; 512];
        let mut s = auvplan_core::le::SliceSink::new(&mut out);
        emit(
            &mut s,
            &[
                (Capacity::Props, 1),
                (Capacity::DfaStates, 2),
                (Capacity::Letters, 2),
                (Capacity::DfaTransitions, 4),
            ],
            &[(Section::Dfa, &body[..n])],
        )
        .unwrap();
        let len = s.len;
        out[..len].to_vec()
    }

    /// A planner that plans a hand-made straight line due east from the start.
    struct StraightEast {
        start: Option<VehicleState>,
        plan: Vec<PlanPoint>,
        searches: u32,
        /// Moves the plan north by this much (a bogus plan).
        shift_m: f32,
    }

    impl MissionPlanner for StraightEast {
        fn begin(&mut self, start: &VehicleState, _: AutState, _: u32, _: Option<f32>) {
            self.start = Some(*start);
        }
        fn step(&mut self, _: u32) -> PlanProgress {
            let Some(s) = self.start.take() else {
                return PlanProgress::Failed;
            };
            self.searches += 1;
            let east = core::f32::consts::FRAC_PI_2;
            let helm = Helm {
                heading_rad: east,
                speed_mps: 1.5,
                depth_m: 20.0,
            };
            self.plan = (0..400)
                .map(|i| PlanPoint {
                    state: VehicleState {
                        x_m: s.x_m + 1.5 * i as f32,
                        y_m: s.y_m + self.shift_m,
                        t_s: s.t_s + i as f32,
                        ..s
                    },
                    helm,
                    ..PlanPoint::default()
                })
                .collect();
            PlanProgress::Found
        }
        fn plan(&self) -> &[PlanPoint] {
            &self.plan
        }
    }

    #[derive(Default)]
    struct FakeIo {
        wall: f64,
        navs: VecDeque<NavMsg>,
        helms: Vec<HelmMsg>,
        statuses: Vec<StatusMsg>,
        request: Option<(UploadRequest, Vec<u8>)>,
        acks: Vec<UploadAck>,
    }

    impl Io for FakeIo {
        fn wall_s(&self) -> f64 {
            self.wall
        }
        fn recv_nav(&mut self) -> Option<NavMsg> {
            self.navs.pop_front()
        }
        fn serve_request(&mut self, f: &mut dyn FnMut(&UploadRequest, &[u8]) -> UploadAck) {
            if let Some((r, p)) = self.request.take() {
                self.acks.push(f(&r, &p));
            }
        }
        fn send_helm(&mut self, m: &HelmMsg) {
            self.helms.push(*m);
        }
        fn send_status(&mut self, m: &StatusMsg) {
            self.statuses.push(*m);
        }
    }

    struct Rig {
        fw: Firmware,
        bufs: Buffers,
        io: FakeIo,
        planner: StraightEast,
        vehicle: VehicleState,
        seq: u64,
    }

    impl Rig {
        fn new() -> Rig {
            let mut rig = Rig {
                fw: Firmware::new(
                    Settings {
                        accept_spec_only: true,
                        ..Settings::default()
                    },
                    None,
                ),
                bufs: Buffers::new(4096),
                io: FakeIo::default(),
                planner: StraightEast {
                    start: None,
                    plan: Vec::new(),
                    searches: 0,
                    shift_m: 0.0,
                },
                vehicle: VehicleState {
                    x_m: 0.0,
                    y_m: 0.0,
                    depth_m: 20.0,
                    heading_rad: 1.0,
                    speed_mps: 0.0,
                    t_s: 0.0,
                },
                seq: 0,
            };
            let t = f_a_tables();
            rig.io.request = Some((UploadRequest::new(Command::Upload, &t), t));
            assert_eq!(rig.cycle(), Cycle::NewMission);
            rig.bufs.promote();
            {
                let m = Mission::decode(rig.bufs.active.bytes(), true).unwrap();
                rig.fw
                    .start_mission(&m, mission_id(rig.bufs.active.bytes()));
            }
            rig
        }

        fn cycle(&mut self) -> Cycle {
            let Buffers { active, staging } = &mut self.bufs;
            let m = Mission::decode(active.bytes(), true).ok();
            cycle(
                &mut self.fw,
                m.as_ref(),
                m.as_ref().map(|_| &mut self.planner),
                staging,
                &mut self.io,
            )
        }

        /// One navigation message, one cycle, and a kinematic vehicle obeying the helm.
        fn step(&mut self) -> Option<HelmMsg> {
            self.seq += 1;
            self.io
                .navs
                .push_back(NavMsg::new(self.seq, &self.vehicle, None));
            self.io.wall += 0.01;
            let before = self.io.helms.len();
            self.cycle();
            let h = self.io.helms.get(before).copied();
            let v = &mut self.vehicle;
            if let Some(h) = h {
                v.heading_rad = h.heading_rad;
                v.speed_mps = h.speed_mps;
            }
            v.x_m += v.speed_mps * libm::sinf(v.heading_rad);
            v.y_m += v.speed_mps * libm::cosf(v.heading_rad);
            v.t_s += 1.0;
            h
        }

        fn request(&mut self, cmd: Command, payload: &[u8]) -> Ack {
            self.io.request = Some((UploadRequest::new(cmd, payload), payload.to_vec()));
            let c = self.cycle();
            assert_eq!(c, Cycle::Continue);
            self.io.acks.pop().unwrap().validate().unwrap()
        }
    }

    #[test]
    fn follows_a_straight_plan_and_replans_when_pushed_off() {
        let mut r = Rig::new();
        assert_eq!(r.fw.mode(), Mode::Planning);
        for _ in 0..30 {
            let h = r.step().expect("every message is answered");
            assert_eq!(h.nav_seq, r.seq);
        }
        assert_eq!(r.fw.mode(), Mode::Executing);
        let h = r.io.helms.last().unwrap().validate().unwrap();
        assert_eq!(h.mode, HelmMode::Mission);
        assert!((h.helm.heading_rad - core::f32::consts::FRAC_PI_2).abs() < 0.1);
        assert!(
            r.vehicle.x_m > 30.0 && r.vehicle.y_m.abs() < 5.0,
            "{:?}",
            r.vehicle
        );
        assert_eq!(r.planner.searches, 1);
        // Push the vehicle 100 m north: it re-plans from where it is.
        r.vehicle.y_m += 100.0;
        r.step();
        r.step();
        assert_eq!(r.fw.replans(), 1);
        assert_eq!(r.planner.searches, 2);
        assert_eq!(r.fw.mode(), Mode::Executing);
        assert!(r.planner.plan[0].state.y_m > 90.0);
    }

    #[test]
    fn stale_navigation_goes_safe_and_recovers() {
        let mut r = Rig::new();
        for _ in 0..10 {
            r.step();
        }
        assert_eq!(r.fw.mode(), Mode::Executing);
        r.io.wall += 3.0;
        r.cycle();
        assert_eq!(r.fw.mode(), Mode::Safe);
        assert_eq!(r.fw.last_error(), StatusError::StaleNav);
        let st = r.io.statuses.last().unwrap().validate().unwrap();
        assert_eq!(st.mode, Mode::Safe);
        let h = r.step().unwrap().validate().unwrap();
        assert_eq!(h.mode, HelmMode::Mission, "re-planned at once");
        assert_eq!(r.fw.mode(), Mode::Executing);
        assert_eq!(r.fw.replans(), 1);
    }

    #[test]
    fn a_jump_in_the_vehicle_clock_replans() {
        let mut r = Rig::new();
        for _ in 0..10 {
            r.step();
        }
        r.vehicle.t_s += 60.0;
        r.step();
        assert_eq!(r.fw.replans(), 1);
        assert_eq!(r.fw.last_error(), StatusError::StaleNav);
    }

    #[test]
    fn busy_bad_and_abort_requests() {
        let mut r = Rig::new();
        for _ in 0..10 {
            r.step();
        }
        let id = r.fw.mission_id();
        let t = f_a_tables();
        assert_eq!(
            r.request(Command::Upload, &t),
            Ack::Busy {
                mode: Mode::Executing
            }
        );
        let mut bad = t.clone();
        bad[12] ^= 1;
        assert!(matches!(r.request(Command::Replace, &bad), Ack::Decode(_)));
        // A header that disagrees with its payload is refused before decoding.
        r.io.request = Some((UploadRequest::new(Command::Replace, &t), bad.clone()));
        r.cycle();
        assert_eq!(
            r.io.acks.pop().unwrap().validate().unwrap(),
            Ack::BadRequest
        );
        let mut huge = vec![0u8; 5000];
        huge[..t.len()].copy_from_slice(&t);
        assert!(matches!(
            r.request(Command::Replace, &huge),
            Ack::TooLarge { len: 5000, .. }
        ));
        // The running mission was untouched.
        assert_eq!(r.fw.mission_id(), id);
        assert_eq!(r.fw.mode(), Mode::Executing);
        assert!(r.step().unwrap().validate().unwrap().mode == HelmMode::Mission);
        assert_eq!(r.request(Command::Abort, &[]), Ack::Aborted);
        assert_eq!(r.fw.mode(), Mode::Aborted);
        let h = r.step().unwrap().validate().unwrap();
        assert_eq!(
            (h.mode, h.helm.speed_mps, h.helm.depth_m),
            (HelmMode::Safe, 0.0, 0.0)
        );
        let mut bad_cmd = UploadRequest::new(Command::Upload, &t);
        bad_cmd.command = 77;
        r.io.request = Some((bad_cmd, t.clone()));
        r.cycle();
        assert_eq!(
            r.io.acks.pop().unwrap().validate().unwrap(),
            Ack::BadRequest
        );
    }

    #[test]
    fn a_vehicle_refuses_a_spec_only_file() {
        let mut fw = Firmware::new(Settings::default(), None);
        let mut bufs = Buffers::new(4096);
        let mut io = FakeIo::default();
        let t = f_a_tables();
        io.request = Some((UploadRequest::new(Command::Upload, &t), t));
        cycle::<Mission, StraightEast>(&mut fw, None, None, &mut bufs.staging, &mut io);
        let Ack::Decode(e) = io.acks[0].validate().unwrap() else {
            panic!("{:?}", io.acks[0])
        };
        assert_eq!(e.section, Section::World);
        assert_eq!(e.kind, auvplan_core::DecodeErrorKind::MissingSection);
        assert_eq!(fw.mode(), Mode::Idle);
    }

    #[test]
    fn set_points_are_clamped_to_the_limits() {
        let l = HelmLimits {
            speed_mps: [0.0, 2.5],
            depth_m: [0.0, 200.0],
        };
        let hold = Helm {
            heading_rad: 1.0,
            speed_mps: 0.0,
            depth_m: 30.0,
        };
        let wild = Helm {
            heading_rad: -0.5,
            speed_mps: 9.0,
            depth_m: 900.0,
        };
        let c = l.clamp(&wild, &hold);
        assert!(l.contains(&c), "{c:?}");
        assert_eq!((c.speed_mps, c.depth_m), (2.5, 200.0));
        assert!((c.heading_rad - (core::f32::consts::TAU - 0.5)).abs() < 1e-5);
        let nan = Helm {
            heading_rad: f32::NAN,
            speed_mps: f32::NAN,
            depth_m: f32::INFINITY,
        };
        let c = l.clamp(&nan, &hold);
        assert_eq!((c.heading_rad, c.speed_mps, c.depth_m), (1.0, 0.0, 30.0));
        let astern = Helm {
            speed_mps: -3.0,
            depth_m: -10.0,
            ..hold
        };
        let c = l.clamp(&astern, &hold);
        assert_eq!((c.speed_mps, c.depth_m), (0.0, 0.0));
    }

    #[test]
    fn duplicated_and_late_navigation_is_ignored() {
        let mut r = Rig::new();
        for _ in 0..10 {
            r.step();
        }
        let (dfa, replans, answered) = (r.fw.dfa_state(), r.fw.replans(), r.io.helms.len());
        let old = NavMsg::new(r.seq - 3, &r.vehicle, None);
        let dup = NavMsg::new(r.seq, &r.vehicle, None);
        r.io.navs.extend([old, dup]);
        r.cycle();
        assert_eq!(r.io.helms.len(), answered, "neither is answered");
        assert_eq!((r.fw.dfa_state(), r.fw.replans()), (dfa, replans));
        assert_eq!(r.fw.navs_ignored(), 2);
        // After a silence a lower sequence number is a restarted sender.
        r.io.wall += 3.0;
        r.cycle();
        assert_eq!(r.fw.mode(), Mode::Safe);
        r.io.navs.push_back(NavMsg::new(1, &r.vehicle, None));
        r.cycle();
        assert_eq!(r.io.helms.last().unwrap().nav_seq, 1);
    }

    #[test]
    fn a_refused_plan_is_never_followed() {
        let mut r = Rig::new();
        // Shifted plans no longer start where the search started.
        r.planner.shift_m = 30.0;
        for _ in 0..5 {
            let h = r.step().unwrap().validate().unwrap();
            assert_eq!(h.mode, HelmMode::Safe);
        }
        assert_eq!(r.fw.mode(), Mode::Safe);
        assert_eq!(r.fw.last_error(), StatusError::NoPlan);
        assert_eq!(r.fw.plans_rejected(), (3, Some(PlanRejected::WrongStart)));
    }

    #[test]
    fn idle_answers_every_message_with_the_hold() {
        let mut fw = Firmware::new(Settings::default(), None);
        let mut bufs = Buffers::new(64);
        let mut io = FakeIo::default();
        let s = VehicleState {
            heading_rad: 2.0,
            depth_m: 12.0,
            speed_mps: 1.0,
            ..Default::default()
        };
        io.navs.push_back(NavMsg::new(5, &s, None));
        cycle::<Mission, StraightEast>(&mut fw, None, None, &mut bufs.staging, &mut io);
        let h = io.helms[0].validate().unwrap();
        assert_eq!(h.nav_seq, 5);
        assert_eq!(h.mode, HelmMode::Safe);
        assert_eq!(
            (h.helm.heading_rad, h.helm.speed_mps, h.helm.depth_m),
            (2.0, 0.0, 12.0)
        );
        assert_eq!(fw.mode(), Mode::Idle);
    }
}
