//! Proof that auvplan-core is no_std and no-alloc: this binary has no std, no global
//! allocator and its own panic handler. It links the C runtime only for process entry
//! and `memcpy`-style symbols. It decodes an embedded tables file, steps the DFA over a
//! trace and exits 0 only when every check holds.
#![no_std]
#![no_main]

use auvplan_core::tables::Tables;

/// `F a & F b`, compiled by the host (see tests/tests/nostd_table.rs, which keeps this
/// file in sync with the compiler).
static TABLE: &[u8] = include_bytes!("../coverage2.auvt");

fn run() -> i32 {
    let tables = match Tables::decode(TABLE) {
        Ok(t) => t,
        Err(_) => return 10,
    };
    let dfa = tables.dfa;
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
    let Some(dst) = copy.get_mut(..TABLE.len()) else {
        return 15;
    };
    dst.copy_from_slice(TABLE);
    if let Some(byte) = dst.get_mut(TABLE.len() / 2) {
        *byte ^= 0x10;
    }
    if Tables::decode(dst).is_ok() {
        return 16;
    }
    0
}

#[unsafe(no_mangle)]
pub extern "C" fn main(_argc: i32, _argv: *const *const u8) -> i32 {
    run()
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
