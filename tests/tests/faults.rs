//! Fault injection on the vehicle link, in process and deterministic (seeded): the
//! firmware's `cycle` with the real `VehiclePlanner` flies the starter mission with a
//! simulated vehicle (the core vehicle model through the mission's world) behind an
//! `Io` that drops, duplicates, reorders, delays, teleports, floods and corrupts.
//!
//! Every run checks, every cycle:
//! - the firmware's DFA state is the DFA run over the navigation it should have used
//!   (valid messages in sequence order, per the rules in the firmware's module docs),
//!   and its distance to acceptance never grows;
//! - every helm set-point validates, is within the vehicle's limits (speed in
//!   `[0, max_speed]`, depth within the world's depth range, heading in `[0, 2pi)`),
//!   answers a newer navigation message than the one before, and is a mission
//!   set-point only while executing;
//! - every true vehicle state is valid in the world (bounds, altitude band after the
//!   launch dive, obstacles), and while the firmware flies an ascent (final, safe,
//!   float, abort) every true step keeps the ascent rule instead (never deeper, bounds,
//!   seafloor and obstacle clearance; the band's ceiling exempt);
//! - once under way, the vehicle is never below `min_control_speed` deeper than 1 m
//!   outside an abort or a float;
//! - when the firmware reports done, the spec holds on the true flown trace (unless
//!   the endurance watch abandoned the tasks, which it reports).

use std::collections::VecDeque;
use std::sync::OnceLock;

use auvplan::mission::Mission as MissionFile;
use auvplan_core::dfa::{Dfa, StateId};
use auvplan_core::link::{
    Ack, Command, HelmMode, HelmMsg, Mode, NavMsg, StatusError, StatusMsg, UploadAck,
    UploadRequest, mission_id,
};
use auvplan_core::planner::{Env, WorldEnv};
use auvplan_core::tables::crc32;
use auvplan_core::vehicle::{Helm, VehicleState, propagate};
use auvplan_firmware_sim::firmware::{
    Buffers, Cycle, Firmware, Io, Mission, MissionPlanner, PlanProgress, PlanRejected, Settings,
    cycle,
};
use auvplan_firmware_sim::follow::PlanPoint;
use auvplan_firmware_sim::planning::{PlannerMemory, VehiclePlanner};

const STARTER: &str = include_str!("../../missions/starter.toml");
/// The transport's subscriber buffer (`transport::SUBSCRIBER_BUFFER`): oldest dropped.
const QUEUE: usize = 64;
/// Wall clock per cycle, s (lock-step: far faster than real time).
const WALL_PER_CYCLE_S: f64 = 0.01;
const MAX_STEPS: u64 = 6000;

fn build(spec: Option<&str>) -> Vec<u8> {
    build_text(STARTER, spec)
}

fn build_text(text: &str, spec: Option<&str>) -> Vec<u8> {
    let mut m: MissionFile = toml::from_str(text).unwrap();
    if let Some(s) = spec {
        m.spec = s.to_string();
    }
    auvplan::plan::build_tables(&m, None).unwrap().bytes
}

/// The starter with a recovery point and an endurance that its plan (922 s) fits in
/// with 38 s to spare, and no more.
fn tight_endurance() -> &'static [u8] {
    static T: OnceLock<Vec<u8>> = OnceLock::new();
    T.get_or_init(|| {
        let text = STARTER.replacen(
            "[vehicle]\n",
            "[vehicle]\nrecovery = { x = 100.0, y = 100.0 }\nendurance = 960.0\n",
            1,
        );
        build_text(&text, None)
    })
}

/// The starter with a recovery point and a battery just big enough for its plan (the
/// time objective, so the plan is the endurance case's), its final ascent at cruise
/// and `spare_wh` more: with 0.4 Wh, the energy twin of [`tight_endurance`].
fn tight_energy(spare_wh: f64) -> Vec<u8> {
    {
        let with = |energy_wh: f64| {
            let text = STARTER.replacen(
                "[vehicle]\n",
                &format!(
                    "[vehicle]\nrecovery = {{ x = 100.0, y = 100.0 }}\nenergy_wh = {energy_wh}\nreserve = 0.0\n"
                ),
                1,
            );
            let text = text.replacen("[planner]\n", "[planner]\nobjective = \"time\"\n", 1);
            build_text(&text, None)
        };
        let roomy = with(1000.0);
        let run = auvplan::plan::plan_tables(&roomy, None, 60.0).unwrap();
        assert_eq!(run.status, auvplan_core::planner::PlannerStatus::Solved);
        let d = auvplan::plan::decode_tables(&roomy).unwrap();
        let end = run.steps.last().unwrap().state;
        let ascent_wh = f64::from(end.depth_m / d.params.max_depth_rate_mps)
            * f64::from(d.params.power_w(d.params.cruise_speed_mps))
            / 3600.0;
        with(f64::from(run.cost.energy_wh) + ascent_wh + spare_wh)
    }
}

fn starter() -> &'static [u8] {
    static T: OnceLock<Vec<u8>> = OnceLock::new();
    T.get_or_init(|| build(None))
}

/// The starter's world with a shorter spec: a different mission to re-task to.
fn reef_only() -> &'static [u8] {
    static T: OnceLock<Vec<u8>> = OnceLock::new();
    T.get_or_init(|| build(Some("F reef")))
}

/// xorshift64*: deterministic faults.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
}

/// The link as the firmware sees it, with the faults the test injects.
struct FaultIo {
    wall: f64,
    queue: VecDeque<NavMsg>,
    cap: usize,
    /// What `recv_nav` returned this cycle, in order.
    read: Vec<NavMsg>,
    helms: Vec<HelmMsg>,
    statuses: Vec<StatusMsg>,
    request: Option<(UploadRequest, Vec<u8>)>,
    acks: Vec<UploadAck>,
}

impl FaultIo {
    fn deliver(&mut self, m: NavMsg) {
        if self.queue.len() >= self.cap {
            self.queue.pop_front();
        }
        self.queue.push_back(m);
    }
}

impl Io for FaultIo {
    fn wall_s(&self) -> f64 {
        self.wall
    }
    fn recv_nav(&mut self) -> Option<NavMsg> {
        let m = self.queue.pop_front()?;
        self.read.push(m);
        Some(m)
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

/// What the fault hook gets every step: the true vehicle, and the link to put
/// navigation (or anything else) on.
struct Link<'a> {
    step: u64,
    state: &'a mut VehicleState,
    altitude_m: f32,
    io: &'a mut FaultIo,
    rng: &'a mut Rng,
    fw: &'a Firmware,
    /// Messages held back by the hook (delays, reordering).
    held: &'a mut Vec<NavMsg>,
}

impl Link<'_> {
    /// The message the vehicle sends now (sequence number = step + 1).
    fn nav(&self) -> NavMsg {
        NavMsg::new(self.step + 1, self.state, Some(self.altitude_m))
    }
    fn send(&mut self, m: NavMsg) {
        self.io.deliver(m);
    }
    fn send_now(&mut self) {
        let m = self.nav();
        self.send(m);
    }
}

/// Planner faults, around the real planner.
#[derive(Debug, Clone, Copy, PartialEq)]
enum PlannerFault {
    None,
    /// Every plan's set-points ask for twice the vehicle's top speed.
    TooFast,
    /// Every plan is moved, from step 20, onto a point (inside an obstacle).
    Through([f32; 3]),
    /// Searches after the first fail while the vehicle clock is before `until_s`.
    FailReplans {
        until_s: f32,
    },
}

struct Planner<'m, 't> {
    inner: VehiclePlanner<'m, 't>,
    fault: PlannerFault,
    max_speed_mps: f32,
    searches: u32,
    start_t_s: f32,
    tampered: Vec<PlanPoint>,
}

impl MissionPlanner for Planner<'_, '_> {
    fn begin(
        &mut self,
        start: &VehicleState,
        dfa_before: u64,
        attempt: u32,
        endurance_left_s: Option<f32>,
    ) {
        self.start_t_s = start.t_s;
        self.searches += 1;
        self.inner
            .begin(start, dfa_before, attempt, endurance_left_s);
    }
    fn set_energy_left_j(&mut self, energy_left_j: Option<f32>) {
        self.inner.set_energy_left_j(energy_left_j);
    }
    fn set_start_fix(&mut self, fix: auvplan_core::vehicle::Fix) {
        self.inner.set_start_fix(fix);
    }
    fn set_start_task(&mut self, task: auvplan_core::world::Task) {
        self.inner.set_start_task(task);
    }
    fn failed_on_endurance(&self) -> bool {
        self.inner.failed_on_endurance()
    }
    fn failed_on_start(&self) -> bool {
        self.inner.failed_on_start()
    }
    fn step(&mut self, budget: u32) -> PlanProgress {
        if let PlannerFault::FailReplans { until_s } = self.fault
            && self.searches > 1
            && self.start_t_s < until_s
        {
            return PlanProgress::Failed;
        }
        let r = self.inner.step(budget);
        if r == PlanProgress::Found {
            self.tampered = self.inner.plan().to_vec();
            match self.fault {
                PlannerFault::TooFast => {
                    for p in &mut self.tampered {
                        p.helm.speed_mps = 2.0 * self.max_speed_mps;
                    }
                }
                PlannerFault::Through([x, y, d]) => {
                    for p in self.tampered.iter_mut().skip(20) {
                        (p.state.x_m, p.state.y_m, p.state.depth_m) = (x, y, d);
                    }
                }
                _ => {}
            }
        }
        r
    }
    fn last_units(&self) -> u32 {
        self.inner.last_units()
    }
    fn followed(&self) -> &[PlanPoint] {
        self.inner.followed()
    }
    fn adopt(&mut self) {
        self.inner.adopt()
    }
    fn plan(&self) -> &[PlanPoint] {
        match self.fault {
            PlannerFault::TooFast | PlannerFault::Through(_) => &self.tampered,
            _ => self.inner.plan(),
        }
    }
}

/// The documented navigation rule, as the test's oracle of the DFA state.
struct Oracle {
    last: Option<(u64, f64)>,
    z: Option<StateId>,
    stale_wall_s: f64,
}

impl Oracle {
    fn read(
        &mut self,
        dfa: &Dfa<'_>,
        world: &auvplan_core::world::World<'_>,
        m: &NavMsg,
        wall: f64,
    ) {
        let Ok(n) = m.validate() else { return };
        if let Some((seq, w)) = self.last
            && n.seq <= seq
            && wall - w <= self.stale_wall_s
        {
            return;
        }
        self.last = Some((n.seq, wall));
        let from = self.z.unwrap_or(dfa.initial());
        if self.z.is_some_and(|z| dfa.is_accepting(z)) {
            return;
        }
        let s = n.state;
        self.z = Some(
            dfa.step(from, world.label(s.x_m, s.y_m, s.depth_m))
                .unwrap(),
        );
    }
}

#[derive(Debug, Default)]
struct Outcome {
    done_at: Option<u64>,
    mode: Option<Mode>,
    last_error: Option<StatusError>,
    replans: u32,
    plans_rejected: (u32, Option<PlanRejected>),
    navs_ignored: u32,
    max_reads: usize,
    helms: usize,
    mission_helms: usize,
    /// Mission set-points given while re-planning: the old plan flown on.
    replan_mission_helms: usize,
    /// Slowest set-point given deeper than 1 m while re-planning, m/s.
    replan_min_speed_mps: Option<f32>,
    replan_latency_max_s: f32,
    /// Set-points sent in navigation gaps, by dead reckoning.
    dead_reckoned: usize,
    /// The spec holds on the true trace (of the mission running at the end).
    true_accepting: bool,
    acks: Vec<(u64, Ack)>,
    missions: Vec<u32>,
    /// (step, mode) whenever the mode changed.
    modes: Vec<(u64, Mode)>,
    /// The true state at every step, with the firmware's mode after that step's cycle.
    track: Vec<(Mode, VehicleState)>,
    steps: u64,
}

struct Case {
    settings: Settings,
    fault: PlannerFault,
    steps: u64,
    cap: usize,
    seed: u64,
    /// Stop once the mission is done (and has been done for this many steps).
    stop_after_done: Option<u64>,
    /// The mission flown (the starter when `None`).
    tables: Option<&'static [u8]>,
    /// The hook pushes the vehicle into an invalid state at this step: true states
    /// are exempt from validity from there until the firmware's ascent begins.
    pushed_at: Option<u64>,
}

impl Default for Case {
    fn default() -> Self {
        Case {
            settings: Settings::default(),
            fault: PlannerFault::None,
            steps: MAX_STEPS,
            cap: QUEUE,
            seed: 7,
            stop_after_done: Some(5),
            tables: None,
            pushed_at: None,
        }
    }
}

fn fly(case: Case, mut hook: impl FnMut(&mut Link)) -> Outcome {
    let tables = case.tables.unwrap_or_else(starter);
    let mut bufs = Buffers::new(tables.len().max(reef_only().len()) + 1024);
    let mut mem = PlannerMemory::new(&auvplan_core::capacity::LARGE);
    let mut fw = Firmware::new(case.settings, None);
    let mut io = FaultIo {
        wall: 0.0,
        queue: VecDeque::new(),
        cap: case.cap,
        read: Vec::new(),
        helms: Vec::new(),
        statuses: Vec::new(),
        request: Some((UploadRequest::new(Command::Upload, tables), tables.to_vec())),
        acks: Vec::new(),
    };
    let c = cycle::<Mission, VehiclePlanner>(&mut fw, None, None, &mut bufs.staging, &mut io);
    assert_eq!(c, Cycle::NewMission);
    assert!(matches!(
        io.acks.pop().unwrap().validate(),
        Ok(Ack::Accepted { .. })
    ));
    bufs.promote();

    let mut rng = Rng(case.seed);
    let mut out = Outcome::default();
    let mut held = Vec::new();
    let mut state: Option<VehicleState> = None;
    let mut helm: Option<Helm> = None;
    let mut last_answer = 0u64;
    let mut last_answer_t_s = f32::NEG_INFINITY;
    let mut band = false;
    let mut ascending = false;
    let mut climbing_out = false;
    let mut under_way = false;
    let mut step = 0u64;
    'missions: loop {
        {
            let Buffers { active, staging } = &mut bufs;
            let mission = Mission::decode(active.bytes(), false).unwrap();
            fw.start_mission(&mission, mission_id(active.bytes()));
            out.missions.push(fw.mission_id());
            let full = mission.full.unwrap();
            let (world, params) = (full.world, full.vehicle);
            let dfa = *mission.automaton.dfa().unwrap();
            let env = WorldEnv {
                world: &world,
                params: &params,
                max_current_mps: full.planner.max_current_mps,
            };
            let depth_range = world.bounds().depth_m;
            let mut planner = Planner {
                inner: VehiclePlanner::new(&mut mem, &mission).unwrap(),
                fault: case.fault,
                max_speed_mps: params.max_speed_mps,
                searches: 0,
                start_t_s: 0.0,
                tampered: Vec::new(),
            };
            let mut oracle = Oracle {
                last: None,
                z: None,
                stale_wall_s: case.settings.stale_wall_s,
            };
            // The firmware keeps its last navigation across a re-task.
            if fw.mode() != Mode::Idle && step > 0 {
                oracle.last = Some((last_answer, io.wall));
            }
            let mut true_z: Option<StateId> = None;
            let mut prev_s: Option<VehicleState> = None;
            let mut best_distance = u16::MAX;
            let mut s = *state.get_or_insert(params.start);
            let mut h = *helm.get_or_insert(Helm {
                heading_rad: s.heading_rad,
                speed_mps: 0.0,
                depth_m: s.depth_m,
            });
            loop {
                if step >= case.steps {
                    break 'missions;
                }
                if let (Some(d), Some(k)) = (out.done_at, case.stop_after_done)
                    && step >= d + k
                {
                    break 'missions;
                }
                // True trace: validity and the DFA.
                match prev_s {
                    Some(p) if ascending => {
                        assert!(
                            env.ascent_valid(&p, &s),
                            "step {step}: invalid ascent step {p:?} -> {s:?}"
                        );
                        // A plan from up there starts with the launch-dive rule.
                        band = false;
                    }
                    _ if case.pushed_at.is_some_and(|p| step >= p) && !climbing_out => {}
                    _ => {
                        band = band || env.in_band(&s);
                        assert!(env.valid(&s, band), "step {step}: invalid true state {s:?}");
                    }
                }
                under_way |= s.speed_mps >= params.min_control_speed_mps;
                assert!(
                    !under_way
                        || s.speed_mps >= params.min_control_speed_mps
                        || s.depth_m <= 1.0
                        || matches!(fw.mode(), Mode::Aborted | Mode::Float),
                    "step {step}: below control speed under water in {:?}: {s:?}",
                    fw.mode()
                );
                let tz = true_z.unwrap_or(dfa.initial());
                true_z = Some(dfa.step(tz, world.label(s.x_m, s.y_m, s.depth_m)).unwrap());

                io.wall += WALL_PER_CYCLE_S;
                let altitude_m = world.seafloor_depth_m(s.x_m, s.y_m) - s.depth_m;
                let mut link = Link {
                    step,
                    state: &mut s,
                    altitude_m,
                    io: &mut io,
                    rng: &mut rng,
                    fw: &fw,
                    held: &mut held,
                };
                hook(&mut link);
                // The step to the next state starts here (after any teleport).
                prev_s = Some(s);
                io.read.clear();
                io.helms.clear();
                let c = cycle(
                    &mut fw,
                    Some(&mission),
                    Some(&mut planner),
                    staging,
                    &mut io,
                );
                out.max_reads = out.max_reads.max(io.read.len());
                for a in io.acks.drain(..) {
                    out.acks.push((step, a.validate().unwrap()));
                }
                if c == Cycle::NewMission {
                    state = Some(s);
                    helm = Some(h);
                    step += 1;
                    break;
                }
                for m in &io.read {
                    oracle.read(&dfa, &world, m, io.wall);
                }
                if let Some(z) = oracle.z {
                    assert_eq!(fw.dfa_state(), u64::from(z), "step {step}: DFA state");
                    let d = dfa.distance(z).unwrap_or(u16::MAX);
                    assert!(d <= best_distance, "step {step}: DFA regressed");
                    best_distance = d;
                }
                for m in &io.helms {
                    let v = m.validate().expect("helm validates");
                    let g = v.helm;
                    assert!(
                        (0.0..=params.max_speed_mps).contains(&g.speed_mps)
                            && (depth_range[0]..=depth_range[1]).contains(&g.depth_m)
                            && (0.0..core::f32::consts::TAU).contains(&g.heading_rad),
                        "step {step}: helm outside the limits {v:?}"
                    );
                    if v.nav_seq == last_answer && out.helms > 0 {
                        // A navigation gap (nothing usable read): dead reckoning
                        // answers the last message again, for a later time.
                        assert!(
                            v.t_s > last_answer_t_s,
                            "step {step}: answered {} again",
                            v.nav_seq
                        );
                        assert_eq!(v.mode, HelmMode::Mission, "step {step}");
                        out.dead_reckoned += 1;
                    } else {
                        assert!(
                            v.nav_seq > last_answer,
                            "step {step}: answered {} after {last_answer}",
                            v.nav_seq
                        );
                        assert!(
                            io.read.iter().any(|r| r.seq == v.nav_seq),
                            "answers a message read this cycle"
                        );
                    }
                    last_answer_t_s = v.t_s;
                    last_answer = v.nav_seq;
                    if v.mode == HelmMode::Mission {
                        // A re-plan flies the old plan on until the splice.
                        assert!(
                            matches!(fw.mode(), Mode::Executing | Mode::Planning),
                            "step {step}: a mission set-point in {:?}",
                            fw.mode()
                        );
                        out.mission_helms += 1;
                        if fw.mode() == Mode::Planning {
                            out.replan_mission_helms += 1;
                        }
                    }
                    if fw.mode() == Mode::Planning && s.depth_m > 1.0 {
                        let m = out.replan_min_speed_mps.get_or_insert(g.speed_mps);
                        *m = m.min(g.speed_mps);
                    }
                    out.helms += 1;
                    h = g;
                }
                ascending = fw.ascending();
                climbing_out |= ascending && case.pushed_at.is_some_and(|p| step >= p);
                out.track.push((fw.mode(), s));
                if out.modes.last().map(|m| m.1) != Some(fw.mode()) {
                    out.modes.push((step, fw.mode()));
                }
                if fw.mode() == Mode::Done && out.done_at.is_none() {
                    out.done_at = Some(step);
                    assert!(
                        true_z.is_some_and(|z| dfa.is_accepting(z))
                            || fw.last_error() == StatusError::Endurance,
                        "done, but the true trace does not satisfy the spec"
                    );
                }
                let mut next = s;
                propagate(&params, &world, &s, &h, &mut next);
                s = next;
                step += 1;
                out.true_accepting = true_z.is_some_and(|z| dfa.is_accepting(z));
            }
        }
        bufs.promote();
    }
    out.mode = Some(fw.mode());
    out.last_error = Some(fw.last_error());
    out.replans = fw.replans();
    out.replan_latency_max_s = fw.replan_latency_max_s();
    out.plans_rejected = fw.plans_rejected();
    out.navs_ignored = fw.navs_ignored();
    out.steps = step;
    out
}

/// At `at`, moves the vehicle back to where it was 150 steps before (a valid state,
/// far behind on the plan), keeping the clock: a navigation fix.
fn teleport(l: &mut Link, track: &mut Vec<VehicleState>, at: u64) {
    track.push(*l.state);
    if l.step == at {
        let back = track[track.len() - 151];
        let t_s = l.state.t_s;
        *l.state = VehicleState { t_s, ..back };
    }
}

fn send_now(l: &mut Link) {
    l.send_now();
}

/// The fault-free run every other case is compared with.
#[test]
fn baseline_completes() {
    let o = fly(Case::default(), send_now);
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.true_accepting);
    // Done only at the surface, after circling up from the last area.
    let (d, s) = o.track[o.done_at.unwrap() as usize];
    assert_eq!(d, Mode::Done);
    assert!(s.depth_m <= 0.5, "done at {s:?}");
    let deepest = o.track.iter().map(|t| t.1.depth_m).fold(0.0, f32::max);
    assert!(deepest > 80.0, "the mission ran deep: {deepest}");
    assert_eq!(o.navs_ignored, 0);
    assert_eq!(o.plans_rejected.0, 0);
    assert_eq!(o.max_reads, 1);
}

#[test]
fn dropped_navigation_random_and_burst() {
    // 30% of messages lost at random.
    let o = fly(Case::default(), |l| {
        if !l.rng.chance(0.3) {
            l.send_now();
        }
    });
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.true_accepting);
    // A burst: 40 s of vehicle time (and 3 s of wall clock) lost mid-mission.
    let o = fly(Case::default(), |l| {
        if (300..340).contains(&l.step) {
            l.io.wall += 0.075;
        } else {
            l.send_now();
        }
    });
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.true_accepting);
    assert!(
        o.modes.iter().any(|&(s, m)| m == Mode::Safe && s >= 300),
        "the silence made navigation stale: {:?}",
        o.modes
    );
    assert!(o.replans >= 1, "re-planned after the gap");
}

#[test]
fn duplicated_navigation_is_used_once() {
    let o = fly(Case::default(), |l| {
        let m = l.nav();
        l.send(m);
        // Twice in the same cycle, and again a cycle later.
        if l.rng.chance(0.3) {
            l.send(m);
        }
        if let Some(old) = l.held.pop() {
            l.send(old);
        }
        if l.rng.chance(0.3) {
            l.held.push(m);
        }
    });
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.navs_ignored > 100, "{}", o.navs_ignored);
    assert_eq!(o.replans, 0, "a duplicate is no clock jump");
}

#[test]
fn reordered_navigation_older_after_newer_is_ignored() {
    // Pairs swapped: message n+1 arrives before n, in separate cycles.
    let o = fly(Case::default(), |l| {
        let m = l.nav();
        if let Some(old) = l.held.pop() {
            l.send(m);
            l.send(old);
        } else if l.step % 7 == 3 {
            l.held.push(m);
        } else {
            l.send(m);
        }
    });
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.true_accepting);
    assert!(o.navs_ignored > 50, "{}", o.navs_ignored);
    assert_eq!(o.replans, 0, "an old message is not the clock going back");
    assert_ne!(o.last_error, Some(StatusError::StaleNav));
}

#[test]
fn delayed_navigation() {
    // Every message 3 cycles late, in order; and a 25 s backlog delivered at once.
    let o = fly(Case::default(), |l| {
        let m = l.nav();
        l.held.insert(0, m);
        let backlog = (500..525).contains(&l.step);
        while l.held.len() > if backlog { 30 } else { 3 } {
            let old = l.held.pop().unwrap();
            l.send(old);
        }
    });
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.true_accepting);
    assert!(
        o.max_reads >= 20,
        "the backlog came in one cycle: {}",
        o.max_reads
    );
}

#[test]
fn a_position_teleport_and_a_clock_jump_replan() {
    let mut track = Vec::new();
    let o = fly(Case::default(), |l| {
        teleport(l, &mut track, 400);
        l.send_now();
    });
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.replans >= 1, "re-planned after the teleport");
    let o = fly(Case::default(), |l| {
        if l.step == 400 {
            l.state.t_s += 60.0;
        }
        l.send_now();
    });
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.replans >= 1, "re-planned after the clock jump");
}

/// Navigation lost for 4 s at a time (below `nav_gap_s` = 5 s), six times: each gap
/// is dead-reckoned along the plan, with a set-point every step; no re-plan, never
/// `safe`. A 9 s gap is not bridged: it re-plans from where navigation resumes.
#[test]
fn short_navigation_gaps_are_dead_reckoned_and_longer_ones_replan() {
    let gaps = |len: u64| {
        move |l: &mut Link| {
            let k = l.step.saturating_sub(150);
            if !(l.step >= 150 && k % 60 < len && k < 360) {
                l.send_now();
            }
        }
    };
    let o = fly(Case::default(), gaps(4));
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.true_accepting);
    assert_eq!(o.replans, 0, "bridged, not re-planned");
    assert!(!o.modes.iter().any(|m| m.1 == Mode::Safe), "{:?}", o.modes);
    assert!(
        o.dead_reckoned >= 6 * 4,
        "a set-point each step of each gap: {}",
        o.dead_reckoned
    );
    let o = fly(Case::default(), gaps(9));
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.replans >= 1, "a gap beyond nav_gap_s re-plans");
}

/// Pushed 50 m across the track and down to 3 m above the seafloor (below the band's
/// floor) mid-mission: no search can start there, so the vehicle ascends in `safe` at speed (climbing out is
/// an ascent the rule allows) and re-plans as soon as it is valid again, well before
/// `retry_s`.
#[test]
fn pushed_below_the_band_ascends_and_replans_once_valid() {
    let case = Case {
        pushed_at: Some(300),
        ..Case::default()
    };
    let o = fly(case, |l| {
        if l.step == 300 {
            // Across the track too, so the firmware re-plans from there.
            let h = l.state.heading_rad;
            l.state.x_m -= 50.0 * h.cos();
            l.state.y_m += 50.0 * h.sin();
            l.state.depth_m += l.altitude_m - 3.0;
        }
        l.send_now();
    });
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.true_accepting);
    let safe = o.modes.iter().find(|m| m.0 >= 300 && m.1 == Mode::Safe);
    let Some(&(entered, _)) = safe else {
        panic!("no safe ascent after the push: {:?}", o.modes)
    };
    let left = o
        .modes
        .iter()
        .find(|m| m.0 > entered && m.1 != Mode::Safe)
        .map(|m| m.0);
    let retry = Settings::default().retry_s as u64;
    assert!(
        left.is_some_and(|t| t - entered < retry),
        "re-planned {left:?} after safe at {entered}, retry_s {retry}: {:?}",
        o.modes
    );
    assert!(!o.modes.iter().any(|m| m.1 == Mode::Float), "{:?}", o.modes);
}

/// Pushed 50 m off the plan mid-mission (a current the forecast missed): the vehicle
/// re-plans while it flies the old plan on, from a commit point ahead on it, and
/// splices the new plan in there; it never slows down under water to think.
#[test]
fn a_replan_while_moving_flies_the_old_plan_and_splices() {
    let o = fly(Case::default(), |l| {
        if l.step == 300 {
            let h = l.state.heading_rad;
            // Across the track, to port.
            l.state.x_m -= 50.0 * h.cos();
            l.state.y_m += 50.0 * h.sin();
        }
        l.send_now();
    });
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.true_accepting);
    assert!(o.replans >= 1, "the push started a re-plan");
    let horizon = Settings::default().commit_horizon_s;
    assert!(
        o.replan_mission_helms as f32 >= horizon - 1.0,
        "flew the old plan while re-planning: {} set-points",
        o.replan_mission_helms
    );
    assert!(
        o.replan_latency_max_s >= horizon - 1.0 && o.replan_latency_max_s <= 20.0,
        "spliced at the commit point: {} s",
        o.replan_latency_max_s
    );
    let cruise = o.replan_min_speed_mps.unwrap_or(0.0);
    assert!(cruise >= 0.5, "kept speed while re-planning: {cruise} m/s");
    assert_eq!(o.plans_rejected.0, 0);
}

/// Each cycle: 60 invalid messages, 30 stale copies and the genuine one, into the
/// transport's bounded buffer; then an unbounded queue, which the firmware drains at
/// its per-cycle limit.
#[test]
fn a_flooding_peer_cannot_stall_the_loop() {
    let o = fly(Case::default(), |l| {
        let m = l.nav();
        for k in 0..90u64 {
            let mut g = m;
            if k < 60 {
                // Garbage: random bits, made invalid for sure by one field.
                g.seq = l.rng.next();
                g.x_m = f32::from_bits(l.rng.next() as u32);
                g.y_m = f32::from_bits(l.rng.next() as u32);
                g.heading_rad = f32::from_bits(l.rng.next() as u32);
                match k % 3 {
                    0 => g.depth_m = f32::NAN,
                    1 => g.altitude_valid = 2 + (l.rng.next() as u32 >> 1),
                    _ => g.speed_mps = 1.0e9,
                }
            } else {
                g.seq = m.seq.saturating_sub(1 + k % 7);
                g.x_m += 50.0;
            }
            l.send(g);
        }
        l.send(m);
    });
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.max_reads <= QUEUE);

    let limit = Settings::default().max_nav_per_cycle;
    let o = fly(
        Case {
            cap: usize::MAX,
            steps: 300,
            stop_after_done: None,
            ..Case::default()
        },
        |l| {
            let m = l.nav();
            if (100..120).contains(&l.step) {
                for _ in 0..100 {
                    let mut g = m;
                    g.t_s = f32::NAN;
                    l.send(g);
                }
            }
            l.send(m);
        },
    );
    assert_eq!(o.max_reads, limit, "bounded work per cycle");
    assert!(o.helms > 200, "kept cycling: {} helms", o.helms);
}

/// A valid upload mid-mission is refused as busy; a re-task replaces the mission; a
/// corrupted re-task is refused naming the section, and the running mission goes on.
#[test]
fn uploads_mid_mission() {
    let tables = starter();
    let mut corrupt = tables.to_vec();
    // A byte in the middle changed and the CRC fixed: the structure must catch it.
    let mut expect = None;
    for i in (tables.len() / 2..tables.len() - 4).step_by(97) {
        let mut b = tables.to_vec();
        b[i] ^= 0x5a;
        let n = b.len() - 4;
        let crc = crc32(&b[..n]);
        b[n..].copy_from_slice(&crc.to_le_bytes());
        if let Err(e) = Mission::decode(&b, false).map(|_| ()) {
            corrupt = b;
            expect = Some(e);
            break;
        }
    }
    let expect = expect.expect("some corruption is caught");
    let flipped = {
        let mut b = tables.to_vec();
        b[tables.len() / 3] ^= 1;
        b
    };
    let other = reef_only();
    let o = fly(
        Case {
            stop_after_done: Some(1),
            ..Case::default()
        },
        |l| {
            let req = |c, b: &[u8]| Some((UploadRequest::new(c, b), b.to_vec()));
            match l.step {
                200 => l.io.request = req(Command::Upload, tables),
                210 => l.io.request = req(Command::Replace, &corrupt),
                220 => l.io.request = req(Command::Replace, &flipped),
                230 => assert_eq!(l.fw.mode(), Mode::Executing, "untouched"),
                400 => l.io.request = req(Command::Replace, other),
                _ => {}
            }
            l.send_now();
        },
    );
    let acks: Vec<_> = o.acks.iter().map(|a| a.1.clone()).collect();
    assert_eq!(
        acks[0],
        Ack::Busy {
            mode: Mode::Executing
        }
    );
    let Ack::Decode(e) = &acks[1] else {
        panic!("{acks:?}")
    };
    assert_eq!(e.section, expect.section, "the ack names the section");
    assert_eq!(e.field.as_str(), expect.field);
    assert_eq!(e.kind, expect.kind);
    let Ack::Decode(e) = &acks[2] else {
        panic!("{acks:?}")
    };
    assert_eq!(e.section, auvplan_core::Section::Header, "CRC mismatch");
    assert_eq!(
        acks[3],
        Ack::Accepted {
            mission_id: mission_id(other)
        }
    );
    assert_eq!(o.missions, vec![mission_id(tables), mission_id(other)]);
    assert!(o.done_at.is_some_and(|d| d > 400), "{o:?}");
    assert!(o.true_accepting, "the re-tasked spec holds");
}

/// A planner whose plans ask for twice the top speed: refused before the verifier.
#[test]
fn a_plan_outside_the_limits_is_never_executed() {
    let o = fly(
        Case {
            fault: PlannerFault::TooFast,
            steps: 200,
            ..Case::default()
        },
        send_now,
    );
    assert_eq!(o.mission_helms, 0, "never a mission set-point");
    assert!(o.plans_rejected.0 >= 3, "{:?}", o.plans_rejected);
    assert!(matches!(
        o.plans_rejected.1,
        Some(PlanRejected::OutOfLimits { .. })
    ));
    assert!(matches!(o.mode, Some(Mode::Safe | Mode::Planning)));
    assert_eq!(o.last_error, Some(StatusError::NoPlan));
    assert!(!o.modes.iter().any(|m| m.1 == Mode::Executing));
}

/// A planner whose plans go through the pinnacle: the core verifier refuses them.
#[test]
fn a_plan_through_an_obstacle_is_never_executed() {
    let o = fly(
        Case {
            fault: PlannerFault::Through([500.0, 520.0, 105.0]),
            steps: 200,
            ..Case::default()
        },
        send_now,
    );
    assert_eq!(o.mission_helms, 0);
    assert!(matches!(o.plans_rejected.1, Some(PlanRejected::Verify(_))));
    assert!(!o.modes.iter().any(|m| m.1 == Mode::Executing));
}

/// Re-plans fail for a while mid-mission (after a teleport): the vehicle holds in its
/// safe behaviour, within the limits, then re-plans and completes.
#[test]
fn a_failed_replan_holds_safe_then_recovers() {
    let mut track = Vec::new();
    let o = fly(
        Case {
            fault: PlannerFault::FailReplans { until_s: 420.0 },
            ..Case::default()
        },
        |l| {
            teleport(l, &mut track, 300);
            l.send_now();
        },
    );
    let safe_at = o
        .modes
        .iter()
        .find(|m| m.1 == Mode::Safe)
        .map(|m| m.0)
        .expect("went safe");
    assert!((300..400).contains(&safe_at), "{:?}", o.modes);
    // Safe ascends with forward speed, and stops only at the surface.
    let safe: Vec<VehicleState> = o
        .track
        .iter()
        .filter(|t| t.0 == Mode::Safe)
        .map(|t| t.1)
        .collect();
    let (first, last) = (safe[0], safe[safe.len() - 1]);
    assert!(first.depth_m > 50.0, "{first:?}");
    assert!(last.depth_m <= 1.0, "safe ended at {last:?}");
    assert!(
        safe.iter().all(|s| s.depth_m <= 1.0 || s.speed_mps >= 0.5),
        "{safe:?}"
    );
    assert!(
        o.modes
            .iter()
            .any(|&(s, m)| m == Mode::Executing && s > 420),
        "executing again after the planner recovered: {:?}",
        o.modes
    );
    assert!(o.done_at.is_some(), "{o:?}");
    assert!(o.true_accepting);
}

/// Pushed back 150 s at t = 400 s with an endurance the plan barely fits in: the watch
/// sees the rest of the plan no longer fits, abandons the remaining tasks, flies to the
/// recovery point, circles up and is done there, reporting the endurance.
/// The endurance watch in energy: pushed back 150 s (about 2.5 Wh at speed) with
/// 0.4 Wh to spare, the vehicle cannot finish within its battery and goes home.
#[test]
fn the_energy_watch_abandons_and_goes_to_recovery() {
    let pushed_back = |spare_wh: f64| {
        let tables: &'static [u8] = Box::leak(tight_energy(spare_wh).into_boxed_slice());
        let mut track = Vec::new();
        fly(
            Case {
                tables: Some(tables),
                ..Case::default()
            },
            |l| {
                teleport(l, &mut track, 400);
                l.send_now();
            },
        )
    };
    let o = pushed_back(0.4);
    assert_eq!(o.mode, Some(Mode::Done), "{:?}", o.modes);
    assert_eq!(o.last_error, Some(StatusError::Endurance));
    assert!(!o.true_accepting, "the remaining tasks were abandoned");
    let (_, end) = o.track[o.done_at.unwrap() as usize];
    assert!(end.depth_m <= 0.5, "{end:?}");
    let from_recovery = (end.x_m - 100.0).hypot(end.y_m - 100.0);
    assert!(from_recovery <= 20.0, "{end:?}");
    // With room for the detour the same push finishes the tasks: the energy bound is
    // what gave them up.
    let o = pushed_back(20.0);
    assert_eq!(o.mode, Some(Mode::Done), "{:?}", o.modes);
    assert!(o.true_accepting, "{:?}", o.last_error);
}

#[test]
fn the_endurance_watch_abandons_and_goes_to_recovery() {
    let mut track = Vec::new();
    let o = fly(
        Case {
            tables: Some(tight_endurance()),
            ..Case::default()
        },
        |l| {
            teleport(l, &mut track, 400);
            l.send_now();
        },
    );
    assert_eq!(o.mode, Some(Mode::Done), "{:?}", o.modes);
    assert_eq!(o.last_error, Some(StatusError::Endurance));
    assert!(!o.true_accepting, "the remaining tasks were abandoned");
    let (_, end) = o.track[o.done_at.unwrap() as usize];
    assert!(end.depth_m <= 0.5, "{end:?}");
    let from_recovery = (end.x_m - 100.0).hypot(end.y_m - 100.0);
    assert!(from_recovery <= 20.0, "{end:?}");
    // The way home was not bound by the endurance, but the watch acted in time.
    assert!(end.t_s < 960.0 + 300.0, "{end:?}");
}
