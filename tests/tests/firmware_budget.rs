//! The firmware's reported static budget is the truth: a counting global allocator
//! measures the bytes the vehicle computer allocates at start for each profile, and
//! they must equal the heap rows of the budget it prints (and `auvplan run` copies into
//! summary.json as `firmware_static_bytes`). Each profile's total stays inside its
//! stated bound.
// A `GlobalAlloc` impl is unsafe by definition; it only forwards to `System`.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicIsize, Ordering};

use auvplan_core::capacity::{LARGE, MEDIUM, PROFILES, SMALL};
use auvplan_firmware_sim::firmware::{Buffers, Firmware};
use auvplan_firmware_sim::planning::{PlannerMemory, static_budget};

struct Counting;

static LIVE_BYTES: AtomicIsize = AtomicIsize::new(0);
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note(delta: isize) {
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        LIVE_BYTES.fetch_add(delta, Ordering::Relaxed);
    }
}

// SAFETY: forwards every call unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note(l.size() as isize);
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        note(l.size() as isize);
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        note(n as isize - l.size() as isize);
        unsafe { System.realloc(p, l, n) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        note(-(l.size() as isize));
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn reported_budget_is_what_start_allocates_and_fits_the_profile() {
    for p in PROFILES {
        LIVE_BYTES.store(0, Ordering::Relaxed);
        COUNTING.with(|c| c.set(true));
        let bufs = Buffers::new(p.tables_bytes);
        let mem = PlannerMemory::new(&p);
        COUNTING.with(|c| c.set(false));
        let allocated = LIVE_BYTES.load(Ordering::Relaxed) as usize;

        let rows = static_budget(&bufs, &mem);
        let total: usize = rows.iter().map(|r| r.2).sum();
        let state = std::mem::size_of::<Firmware>();
        assert_eq!(
            rows.iter()
                .filter(|r| r.0 == "firmware state")
                .map(|r| r.2)
                .sum::<usize>(),
            state
        );
        assert_eq!(
            total - state,
            allocated,
            "profile {}: the budget's heap rows must be the bytes allocated at start",
            p.name
        );
        let bound = match p.name {
            "small" => 1 << 20,
            "medium" => 8 << 20,
            _ => usize::MAX,
        };
        assert!(
            total <= bound,
            "profile {}: {total} B exceeds its bound of {bound} B",
            p.name
        );
    }
    // The shipped set is the one the bounds above cover.
    assert_eq!(
        PROFILES.map(|p| p.name),
        [SMALL.name, MEDIUM.name, LARGE.name]
    );
}
