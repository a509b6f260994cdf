//! Proof that auvplan-core is no_std and no-alloc: this binary has no std, no global
//! allocator and its own panic handler. It links the C runtime only for process entry
//! and `memcpy`-style symbols. It decodes three embedded tables files, steps the DFA,
//! queries the world and drives the vehicle model through it for a few hundred steps,
//! then decodes a full mission (`MissionTables::decode`), plans it with the core
//! planner with each guide (budgeted `step` calls until a final status) in the `small`
//! capacity profile's storage, held in statics sized from the profile, and re-checks
//! each plan with the verifier. Last it takes `missions/coverage-5.toml`'s tables as an
//! upload into the profile's static tables buffer, checks them against the profile,
//! plans and verifies them there. It exits 0 only when every check holds.
//!
//! Every input (tables bytes, storage slices, step budgets) goes through
//! `core::hint::black_box` (and the argument count), so the optimiser cannot fold a
//! decode, a query or a search into a constant, nor use the storage lengths: with
//! `--features panic-proof` the link then proves that no panic path of that code
//! (decode, DFA step, world, vehicle, planner, verifier) survives.
#![no_std]
#![no_main]
// One `static mut` arena, borrowed once (see `small_profile_checks`).
#![allow(unsafe_code, static_mut_refs)]

use core::hint::black_box;

use auvplan_core::Section;
use auvplan_core::capacity::SMALL;
use auvplan_core::dfa::ComponentStorage;
use auvplan_core::planner::{
    AbstractionStorage, Class, GUIDE_CLASSES, GUIDE_LEAD, LEAD_WORDS_PER_STATE, PlanStep,
    PlanStorage, Planner, PlannerSettings, PlannerStatus, PlannerStorage, Segment, VerifyErrorKind,
    Vertex, WorldEnv, ascent, verify,
};
use auvplan_core::tables::{Container, MissionTables, Tables};
use auvplan_core::vehicle::{Helm, VehicleParams, VehicleState, propagate};
use auvplan_core::world::World;

/// `F a & F b`, compiled by the host (see tests/tests/nostd_table.rs, which keeps this
/// file in sync with the compiler).
static TABLE: &[u8] = include_bytes!("../coverage2.auvt");

/// A tiny world (areas `a`, `b`, two obstacles, peaks seafloor 50..70 m, uniform
/// current), its vehicle and `F a & F b` over the world's alphabet, built by the host
/// (tests/tests/support/smoke_world.rs; kept in sync by tests/tests/nostd_table.rs).
static WORLD_TABLE: &[u8] = include_bytes!("../world.auvt");

/// The smoke world as a full mission: DFA, world, a 40-sample roadmap, vehicle and
/// planner settings, built by the host (`smoke_mission_tables` in
/// tests/tests/support/smoke_world.rs; kept in sync by tests/tests/nostd_table.rs,
/// which also solves it in the storage below).
static MISSION_TABLE: &[u8] = include_bytes!("../mission.auvt");

/// Abstract states of the smoke mission at most: its lead guide's words are sized
/// from it (tests/tests/nostd_table.rs checks the mission against it and `SMALL`).
const SMOKE_ABSTRACT_STATES: usize = 256;
/// Iterations per `step` call, and calls allowed before giving up.
const STEP_BUDGET: u32 = 16;
const MAX_STEP_CALLS: usize = 4096;

/// Holding depth while driving, m: inside the band everywhere on the route.
const CRUISE_DEPTH_M: f32 = 30.0;
/// Steps allowed to reach `a` and then `b` (about 330 needed at cruise speed).
const MAX_STEPS: usize = 600;

fn dfa_checks(table: &[u8]) -> i32 {
    let tables = match Tables::decode(table) {
        Ok(t) => t,
        Err(_) => return 10,
    };
    let Some(&dfa) = tables.dfa() else {
        return 12;
    };
    let (Some(a), Some(b)) = (dfa.prop_index("a"), dfa.prop_index("b")) else {
        return 11;
    };
    let (la, lb) = (1u64 << a, 1u64 << b);
    let step_all = |trace: &[u64]| {
        let mut z = dfa.initial();
        for &l in trace {
            z = match dfa.step(z, l) {
                Ok(z) => z,
                Err(_) => return None,
            };
        }
        Some(z)
    };
    match step_all(&[0, la, 0, lb]) {
        Some(z) if dfa.is_accepting(z) => {}
        _ => return 12,
    }
    match step_all(&[0, la, la, 0]) {
        Some(z) if !dfa.is_accepting(z) && dfa.distance(z) == Some(1) => {}
        _ => return 13,
    }
    // A letter outside the compiled alphabet is an error, not a guess.
    if dfa.step(dfa.initial(), 1 << 40).is_ok() {
        return 14;
    }
    // Corruption is caught.
    let mut copy = [0u8; 512];
    let Some(dst) = copy.get_mut(..table.len()) else {
        return 15;
    };
    dst.copy_from_slice(table);
    if let Some(byte) = dst.get_mut(table.len() / 2) {
        *byte ^= 0x10;
    }
    if Tables::decode(dst).is_ok() {
        return 16;
    }
    0
}

/// World queries at points the optimiser cannot see.
fn world_checks(w: &World<'_>, p: &VehicleParams, bias: f32) -> i32 {
    if w.num_areas() != 2 || w.num_obstacles() != 2 {
        return 20;
    }
    // Area centres carry their own label bit only.
    let (Some(a), Some(b)) = (w.area(0), w.area(1)) else {
        return 21;
    };
    for (i, area) in [a, b].iter().enumerate() {
        let c = |k: usize| 0.5 * (area.min_m[k] + area.max_m[k]) + bias;
        if w.label(c(0), c(1), c(2)) != 1 << i {
            return 22;
        }
    }
    if w.label(bias, bias, bias) != 0 {
        return 23;
    }
    // The seafloor stays inside the generated relief, even far outside the grid and
    // at NaN (clamped to the grid).
    for (x, y) in [(200.0, 200.0), (-1.0e6, 5.0e6), (f32::NAN, 10.0)] {
        let floor = w.seafloor_depth_m(x + bias, y + bias);
        if !(49.9..=70.1).contains(&floor) {
            return 24;
        }
    }
    // Uniform current.
    let [u, v] = w.current_mps(100.0 + bias, 100.0, 20.0, 50.0);
    if libm::fabsf(u - 0.1) > 1e-6 || libm::fabsf(v + 0.05) > 1e-6 {
        return 25;
    }
    // Inside an obstacle, clearance is negative; the start is clear and valid.
    let Some(o) = w.obstacles().next() else {
        return 26;
    };
    let centre = match o {
        auvplan_core::world::Obstacle::Sphere { center_m, .. } => center_m,
        auvplan_core::world::Obstacle::Box { min_m, .. }
        | auvplan_core::world::Obstacle::Prism { min_m, .. } => min_m,
    };
    if w.obstacle_clearance_m(centre[0] + bias, centre[1], centre[2]) >= 0.0 {
        return 27;
    }
    let inside = VehicleState {
        x_m: centre[0] + bias,
        y_m: centre[1],
        depth_m: centre[2],
        ..p.start
    };
    if w.check_state(p, &inside, true).is_ok() {
        return 28;
    }
    if w.check_state(p, &p.start, false).is_err() {
        return 29;
    }
    0
}

/// Drives start -> centre of `a` -> centre of `b` by pure pursuit at cruise speed,
/// checking every state and segment and stepping the DFA on the labels; the spec must
/// be accepted before `MAX_STEPS`.
fn drive(tables: &Tables<'_>, w: &World<'_>, p: &VehicleParams, depth_m: f32) -> i32 {
    let Some(dfa) = tables.dfa() else {
        return 31;
    };
    let (Some(a), Some(b)) = (w.area(0), w.area(1)) else {
        return 30;
    };
    let centre = |area: auvplan_core::world::AreaBox| {
        [
            0.5 * (area.min_m[0] + area.max_m[0]),
            0.5 * (area.min_m[1] + area.max_m[1]),
        ]
    };
    let targets = [centre(a), centre(b)];
    let mut s = p.start;
    let mut reached = w.band_reached_after(p, &s, false);
    let mut z = match dfa.step(dfa.initial(), w.label(s.x_m, s.y_m, s.depth_m)) {
        Ok(z) => z,
        Err(_) => return 31,
    };
    let mut leg = 0usize;
    for _ in 0..MAX_STEPS {
        if dfa.is_accepting(z) {
            return if leg == 2 { 0 } else { 32 };
        }
        let Some(&[tx, ty]) = targets.get(leg) else {
            return 33;
        };
        let helm = Helm {
            heading_rad: libm::atan2f(tx - s.x_m, ty - s.y_m),
            speed_mps: p.cruise_speed_mps,
            depth_m,
        };
        let mut next = VehicleState::default();
        propagate(p, w, &s, &helm, &mut next);
        if w.check_segment(p, &s, &next, reached).is_err() {
            return 34;
        }
        reached = w.band_reached_after(p, &next, reached);
        if w.check_state(p, &next, reached).is_err() {
            return 35;
        }
        let label = w.label(next.x_m, next.y_m, next.depth_m);
        z = match dfa.step(z, label) {
            Ok(z) => z,
            Err(_) => return 36,
        };
        if label & (1 << leg) != 0 {
            leg += 1;
        }
        s = next;
    }
    37
}

fn world_table_checks(table: &[u8], bias: f32) -> i32 {
    let tables = match Tables::decode(table) {
        Ok(t) => t,
        Err(_) => return 40,
    };
    let Ok(container) = Container::decode(table) else {
        return 41;
    };
    let (Ok(wb), Ok(vb)) = (
        container.require(Section::World),
        container.require(Section::Vehicle),
    ) else {
        return 42;
    };
    let Ok(w) = World::decode(wb) else {
        return 43;
    };
    let Ok(p) = VehicleParams::decode(vb) else {
        return 44;
    };
    // Cut sections are errors.
    if World::decode(wb.get(..wb.len() / 2).unwrap_or(&[])).is_ok()
        || VehicleParams::decode(vb.get(..vb.len().saturating_sub(1)).unwrap_or(&[])).is_ok()
    {
        return 45;
    }
    match world_checks(&w, &p, bias) {
        0 => {}
        e => return e,
    }
    drive(&tables, &w, &p, CRUISE_DEPTH_M + bias)
}

/// Plans `m` with `settings` in `storage`, in budgeted slices, and checks the plan:
/// the verifier accepts it, it visits every area of `areas` and ends accepting, a cut
/// copy is refused, and the firmware's ascents from its end pass the ascent rule; 0 or
/// the failed check's code.
fn plan_checks(
    m: &MissionTables<'_>,
    settings: &PlannerSettings,
    storage: PlannerStorage<'_>,
    areas: u64,
) -> i32 {
    let settings = *settings;
    let env = WorldEnv {
        world: &m.world,
        params: &m.vehicle,
        max_current_mps: settings.max_current_mps,
    };
    let Some(dfa) = m.dfa() else {
        return 19;
    };
    let mut p = match Planner::new(&env, dfa, &m.decomposition, &m.vehicle, &settings, storage) {
        Ok(p) => p,
        Err(_) => return 2,
    };
    let budget = black_box(STEP_BUDGET);
    let mut status = PlannerStatus::BudgetExhausted;
    for _ in 0..MAX_STEP_CALLS {
        status = p.step(budget);
        if status.is_final() {
            break;
        }
    }
    if status != PlannerStatus::Solved {
        return 3;
    }
    let Some(plan) = p.plan() else {
        return 4;
    };
    let r = settings.reach_radius_m;
    if verify(&env, dfa, &m.vehicle, &m.vehicle.start, plan.steps, r).is_err() {
        return 5;
    }
    // The plan visits both areas and ends accepting.
    let seen = plan.steps.iter().fold(0u64, |acc, s| acc | s.label);
    match plan.steps.last() {
        Some(last) if dfa.is_accepting(last.dfa_state) && seen & areas == areas => {}
        _ => return 6,
    }
    let d = plan.cost.duration_s;
    if plan.segments.is_empty() || !d.is_finite() || d <= 0.0 {
        return 7;
    }
    // The verifier catches a cut plan.
    let cut = plan
        .steps
        .get(..plan.steps.len().saturating_sub(1))
        .unwrap_or(&[]);
    match verify(&env, dfa, &m.vehicle, &m.vehicle.start, cut, r) {
        Err(e) if e.kind == VerifyErrorKind::NotAccepting => {}
        _ => return 8,
    }
    // The firmware's final and safe ascents from the plan's end, checked by the ascent
    // rule: in the panic proof too.
    let end = plan.steps.last().map_or(m.vehicle.start, |s| s.state);
    let up = ascent::final_ascent(&env, &m.vehicle, &end, [end.x_m, end.y_m]);
    let safe = ascent::safe_ascent(&env, &m.vehicle, &end);
    match (up, safe) {
        (Some(a), Some(b))
            if ascent::check_ascent(&env, &m.vehicle, &end, &a).is_ok()
                && ascent::check_ascent(&env, &m.vehicle, &end, &b).is_ok() =>
        {
            0
        }
        _ => 9,
    }
}

/// `missions/coverage-5.toml` compiled by the host (kept in sync with the compiler by
/// tests/tests/nostd_table.rs).
static COVERAGE5_TABLE: &[u8] = include_bytes!("../coverage-5.auvt");

/// The `small` profile's storage, in statics sized at compile time from the profile:
/// the vehicle's two tables buffers and every planner buffer. All zeros, so it is
/// `.bss`; CI checks `.bss + .data` against the profile's 1 MiB.
struct SmallArena {
    tables: [[u8; SMALL.tables_bytes]; 2],
    planner: PlannerArrays,
}

/// Every planner buffer at the `small` profile's capacities (the class guide's; the
/// lead guide's extra words are handed in beside it).
struct PlannerArrays {
    h: [f32; SMALL.abstract_states],
    slot: [u32; SMALL.abstract_states],
    heap: [u32; SMALL.layer_states],
    region_letter: [u16; SMALL.regions],
    component: [u16; SMALL.dfa_states],
    order: [u16; SMALL.dfa_states],
    start: [u16; SMALL.dfa_states + 1],
    component_scratch: [u32; 5 * SMALL.dfa_states],
    pred_start: [u32; SMALL.dfa_transitions + 1],
    pred: [u16; SMALL.dfa_transitions],
    vertices: [Vertex; SMALL.tree_vertices],
    classes: [Class; SMALL.classes],
    steps: [PlanStep; SMALL.plan_steps],
    segments: [Segment; SMALL.plan_segments],
    scratch: [Segment; SMALL.plan_segments],
}

static mut SMALL_ARENA: SmallArena = SmallArena {
    tables: [[0; SMALL.tables_bytes]; 2],
    planner: PlannerArrays {
        h: [0.0; SMALL.abstract_states],
        slot: [0; SMALL.abstract_states],
        heap: [0; SMALL.layer_states],
        region_letter: [0; SMALL.regions],
        component: [0; SMALL.dfa_states],
        order: [0; SMALL.dfa_states],
        start: [0; SMALL.dfa_states + 1],
        component_scratch: [0; 5 * SMALL.dfa_states],
        pred_start: [0; SMALL.dfa_transitions + 1],
        pred: [0; SMALL.dfa_transitions],
        vertices: [Vertex::ZERO; SMALL.tree_vertices],
        classes: [Class::ZERO; SMALL.classes],
        steps: [PlanStep::ZERO; SMALL.plan_steps],
        segments: [Segment::ZERO; SMALL.plan_segments],
        scratch: [Segment::ZERO; SMALL.plan_segments],
    },
};

/// The arena, borrowed once per check on this single thread.
fn small_arena() -> &'static mut SmallArena {
    // SAFETY: one thread, and each check's borrow ends before the next is taken.
    unsafe { &mut *core::ptr::addr_of_mut!(SMALL_ARENA) }
}

/// The planner's storage over `a`, with `lead` for the lead guide. Opaque lengths: the
/// panic proof must hold for any storage the caller hands in.
fn storage<'s>(a: &'s mut PlannerArrays, lead: &'s mut [u32]) -> PlannerStorage<'s> {
    PlannerStorage {
        abstraction: AbstractionStorage {
            h: black_box(&mut a.h[..]),
            slot: black_box(&mut a.slot[..]),
            heap: black_box(&mut a.heap[..]),
            components: ComponentStorage {
                component: black_box(&mut a.component[..]),
                order: black_box(&mut a.order[..]),
                start: black_box(&mut a.start[..]),
                scratch: black_box(&mut a.component_scratch[..]),
            },
            region_letter: black_box(&mut a.region_letter[..]),
            pred_start: black_box(&mut a.pred_start[..]),
            pred: black_box(&mut a.pred[..]),
        },
        vertices: black_box(&mut a.vertices[..]),
        classes: black_box(&mut a.classes[..]),
        plan: PlanStorage {
            steps: black_box(&mut a.steps[..]),
            segments: black_box(&mut a.segments[..]),
            scratch: black_box(&mut a.scratch[..]),
        },
        lead: black_box(lead),
    }
}

/// coverage-5 on the `small` profile: the tables are copied into the static upload
/// buffer as an upload would put them, checked against the profile, promoted, then
/// planned in the static storage and verified; 0 or the failed check's code.
fn small_profile_checks(upload: &[u8], extra: u64) -> i32 {
    let SmallArena { tables, planner } = small_arena();
    let [active, staging] = tables;
    let Some(dst) = staging.get_mut(..upload.len()) else {
        return 1;
    };
    dst.copy_from_slice(upload);
    let n = upload.len();
    // Validated where it landed, against the profile, before it replaces anything.
    match MissionTables::decode(staging.get(..n).unwrap_or(&[])) {
        Ok(m) if m.check_profile(n, &SMALL).is_ok() => {}
        _ => return 2,
    }
    core::mem::swap(active, staging);
    let Ok(m) = MissionTables::decode(active.get(..n).unwrap_or(&[])) else {
        return 3;
    };
    let mut settings = m.planner;
    settings.seed = settings.seed.wrapping_add(extra);
    // Every one of the five areas.
    match plan_checks(&m, &settings, storage(planner, &mut []), 0x1f) {
        0 => 0,
        e => 10 + e,
    }
}

fn run(argc: i32) -> i32 {
    // With no arguments (as CI runs it), `extra` is 0; the optimiser cannot know.
    let extra = black_box(argc).saturating_sub(1);
    let bias = extra as f32;
    match dfa_checks(black_box(TABLE)) {
        0 => {}
        e => return e,
    }
    match world_table_checks(black_box(WORLD_TABLE), bias) {
        0 => {}
        e => return e,
    }
    // The paper's equivalence classes (codes 51..), then the prior work's lead (61..).
    let Ok(m) = MissionTables::decode(black_box(MISSION_TABLE)) else {
        return 50;
    };
    for (guide, base) in [(GUIDE_CLASSES, 50), (GUIDE_LEAD, 60)] {
        let mut settings = m.planner;
        // `extra` is 0: the same seed, but not a constant to the optimiser.
        settings.seed = settings.seed.wrapping_add(extra as u64);
        settings.guide = black_box(guide);
        // The lead guide's words beside the small profile's arrays.
        let mut lead = [0u32; LEAD_WORDS_PER_STATE * SMOKE_ABSTRACT_STATES];
        let st = storage(&mut small_arena().planner, &mut lead);
        match plan_checks(&m, &settings, st, 0b11) {
            0 => {}
            e => return base + e,
        }
    }
    // The `small` profile's static storage plans coverage-5 (codes 101..).
    match small_profile_checks(black_box(COVERAGE5_TABLE), extra as u64) {
        0 => {}
        e => return 100 + e,
    }
    0
}

#[unsafe(no_mangle)]
pub extern "C" fn main(argc: i32, _argv: *const *const u8) -> i32 {
    run(argc)
}

#[cfg(not(feature = "panic-proof"))]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    loop {}
}

#[cfg(feature = "panic-proof")]
unsafe extern "C" {
    /// Deliberately undefined: referenced only if a panic path survives optimisation.
    fn auvplan_core_panic_path_survived_optimisation() -> !;
}

#[cfg(feature = "panic-proof")]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    unsafe { auvplan_core_panic_path_survived_optimisation() }
}
