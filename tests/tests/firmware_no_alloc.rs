//! The firmware's main loop body performs no heap allocation after initialisation:
//! a counting global allocator watches this thread while the loop plans, follows,
//! re-plans, tracks the DFA to acceptance, writes checkpoints and serves a bad upload
//! and an abort, driving a simulated vehicle through the mission's world.
// A `GlobalAlloc` impl is unsafe by definition; it only forwards to `System`.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use auvplan::mission::Mission as MissionFile;
use auvplan_core::link::{
    Ack, Command, HelmMsg, Mode, NavMsg, StatusMsg, UploadAck, UploadRequest, mission_id,
};
use auvplan_core::vehicle::{Helm, propagate};
use auvplan_firmware_sim::checkpoint::Checkpoint;
use auvplan_firmware_sim::firmware::{Buffers, Cycle, Firmware, Io, Mission, Settings, cycle};
use auvplan_firmware_sim::planning::{PlannerMemory, VehiclePlanner};

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: forwards every call unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(p, l, n) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// An `Io` in fixed storage: one navigation message in, the last helm and ack out.
struct FixedIo<'a> {
    wall: f64,
    nav: Option<NavMsg>,
    helm: Option<HelmMsg>,
    statuses: u64,
    last_status: StatusMsg,
    request: Option<(UploadRequest, &'a [u8])>,
    ack: Option<UploadAck>,
}

impl Io for FixedIo<'_> {
    fn wall_s(&self) -> f64 {
        self.wall
    }
    fn recv_nav(&mut self) -> Option<NavMsg> {
        self.nav.take()
    }
    fn serve_request(&mut self, f: &mut dyn FnMut(&UploadRequest, &[u8]) -> UploadAck) {
        if let Some((r, p)) = self.request.take() {
            self.ack = Some(f(&r, p));
        }
    }
    fn send_helm(&mut self, m: &HelmMsg) {
        self.helm = Some(*m);
    }
    fn send_status(&mut self, m: &StatusMsg) {
        self.statuses += 1;
        self.last_status = *m;
    }
}

#[path = "support/two_areas.rs"]
mod two_areas;
use two_areas::TWO_AREAS as MISSION;

#[test]
fn main_loop_body_allocates_nothing_after_init() {
    // Initialisation: everything allocated here, once.
    let m: MissionFile = toml::from_str(MISSION).unwrap();
    let tables = auvplan::plan::build_tables(&m, None).unwrap().bytes;
    let mut bad = tables.clone();
    let n = bad.len();
    bad[n / 3] ^= 0x10;
    let dir = std::env::temp_dir().join(format!("auvplan-noalloc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let ckpt = Checkpoint::open(&dir).unwrap();
    let mut bufs = Buffers::new(tables.len() + 1024);
    let mut mem = PlannerMemory::new(&auvplan_core::capacity::LARGE);
    let mut fw = Firmware::new(Settings::default(), Some(ckpt));
    let mut io = FixedIo {
        wall: 0.0,
        nav: None,
        helm: None,
        statuses: 0,
        last_status: StatusMsg::default(),
        request: Some((UploadRequest::new(Command::Upload, &tables), &tables)),
        ack: None,
    };
    let c = cycle::<Mission, VehiclePlanner>(&mut fw, None, None, &mut bufs.staging, &mut io);
    assert_eq!(c, Cycle::NewMission);
    assert!(matches!(
        io.ack.take().unwrap().validate(),
        Ok(Ack::Accepted { .. })
    ));
    bufs.promote();
    let Buffers { active, staging } = &mut bufs;
    let mission = Mission::decode(active.bytes(), false).unwrap();
    fw.start_mission(&mission, mission_id(active.bytes()));
    let mut planner = VehiclePlanner::new(&mut mem, &mission).expect("all sections present");
    let full = mission.full.unwrap();
    let (world, params) = (full.world, full.vehicle);
    let mut state = params.start;
    let mut helm = Helm {
        heading_rad: state.heading_rad,
        speed_mps: 0.0,
        depth_m: state.depth_m,
    };
    let mut done_at = None;
    let mut bad_ack = None;
    let mut abort_ack = None;

    // The counter sees allocations on this thread.
    COUNTING.with(|c| c.set(true));
    drop(std::hint::black_box(Box::new(1u8)));
    COUNTING.with(|c| c.set(false));
    assert_eq!(ALLOCS.swap(0, Ordering::Relaxed), 1);

    COUNTING.with(|c| c.set(true));
    for i in 0u64..2000 {
        io.wall += 0.001;
        io.nav = Some(NavMsg::new(
            i + 1,
            &state,
            Some(world.seafloor_depth_m(state.x_m, state.y_m) - state.depth_m),
        ));
        if i == 100 {
            io.request = Some((UploadRequest::new(Command::Replace, &bad), &bad));
        }
        if i == 1900 {
            io.request = Some((UploadRequest::new(Command::Abort, &[]), &[]));
        }
        let c = cycle(
            &mut fw,
            Some(&mission),
            Some(&mut planner),
            staging,
            &mut io,
        );
        assert_eq!(c, Cycle::Continue);
        if let Some(a) = io.ack.take() {
            if i == 100 {
                bad_ack = Some(a);
            } else {
                abort_ack = Some(a);
            }
        }
        if let Some(h) = io.helm.take() {
            assert_eq!(h.nav_seq, i + 1, "every message answered in its cycle");
            helm = h.validate().unwrap().helm;
        }
        if done_at.is_none() && fw.mode() == Mode::Done {
            done_at = Some(i);
        }
        let mut next = state;
        propagate(&params, &world, &state, &helm, &mut next);
        state = next;
    }
    COUNTING.with(|c| c.set(false));

    let allocs = ALLOCS.load(Ordering::Relaxed);
    assert_eq!(allocs, 0, "{allocs} heap allocations in the loop body");
    assert!(done_at.is_some(), "mission not done: {:?}", fw.mode());
    assert!(matches!(bad_ack.unwrap().validate(), Ok(Ack::Decode(_))));
    assert_eq!(abort_ack.unwrap().validate(), Ok(Ack::Aborted));
    assert_eq!(fw.mode(), Mode::Aborted);
    assert!(io.statuses > 0);
    assert!(dir.join("progress.bin").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
