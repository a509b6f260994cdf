//! Any bytes must be rejected at decode or give mission tables the planner can run
//! on: `Planner::new` and a bounded number of iterations must return a status without
//! a panic, and a plan, when there is one, must hold finite states only, and a solved one must
//! pass the core's verifier.
//!
//! Most mutations break the CRC; it is recomputed so the section checks and the
//! planner see the mutated structure.
#![no_main]

use auvplan::plan::{PlannerBuffers, decode_tables};
use auvplan_core::planner::verify::verify;
use auvplan_core::planner::world_env::WorldEnv;
use auvplan_core::planner::{Planner, PlannerStatus, Sizes};
use auvplan_core::tables::crc32;
use libfuzzer_sys::fuzz_target;

/// Storage caps for one input: large enough for the seeds, small enough to stay fast.
const MAX_ABSTRACT: usize = 1 << 16;
const VERTICES: usize = 2048;
const CLASSES: usize = 1024;
const STEPS: usize = 4096;
const SEGMENTS: usize = 512;

fn exercise(bytes: &[u8]) {
    let Ok(d) = decode_tables(bytes) else {
        return;
    };
    // The single DFA's planner (a composite's section has its own target).
    let Some(dfa) = d.dfa() else {
        return;
    };
    let na = dfa.num_states() * d.dec.num_regions();
    let nl = dfa.num_states() * dfa.num_letters();
    if na > MAX_ABSTRACT || nl > MAX_ABSTRACT {
        return;
    }
    // Both heuristic queues: over every abstract state (Dial's ring), and one DFA
    // component's layer at a time (a heap of half the abstract states: inputs whose
    // largest layer needs more get a capacity status, never a panic).
    for layer_states in [na, (na / 2).max(1)] {
        run(&d, na, nl, layer_states);
    }
}

fn run(d: &auvplan::plan::Decoded<'_>, na: usize, nl: usize, layer_states: usize) {
    let Some(dfa) = d.dfa() else {
        return;
    };
    let mut buf = PlannerBuffers::new(Sizes {
        abstract_states: na,
        layer_states,
        regions: d.dec.num_regions(),
        dfa_states: dfa.num_states(),
        dfa_transitions: nl,
        tree_vertices: VERTICES,
        classes: CLASSES,
        plan_steps: STEPS,
        plan_segments: SEGMENTS,
        lead_words: 0,
        tuples: 0,
    });
    let env = WorldEnv {
        world: &d.world,
        params: &d.params,
        max_current_mps: d.settings.max_current_mps,
    };
    let Ok(mut p) = Planner::new(&env, dfa, &d.dec, &d.params, &d.settings, buf.storage()) else {
        return;
    };
    let mut status = p.step(64);
    for _ in 0..7 {
        if status.is_final() {
            break;
        }
        status = p.step(64);
    }
    let _ = p.stats();
    if let Some(plan) = p.plan() {
        for s in plan.steps {
            assert!(
                s.state.x_m.is_finite() && s.state.y_m.is_finite() && s.state.depth_m.is_finite(),
                "{s:?}"
            );
        }
        // A solved plan must pass the core's own verifier.
        if status == PlannerStatus::Solved {
            let r = d.settings.reach_radius_m;
            if let Err(e) = verify(&env, dfa, &d.params, &d.params.start, plan.steps, r) {
                panic!("solved plan fails verification: {e:?}");
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    exercise(data);
    if data.len() >= 4 {
        let mut fixed = data.to_vec();
        let n = fixed.len() - 4;
        let crc = crc32(&fixed[..n]);
        fixed[n..].copy_from_slice(&crc.to_le_bytes());
        exercise(&fixed);
    }
});
