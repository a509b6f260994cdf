//! Every capacity a decoder enforces (core/src/capacity.rs): a table exceeding it is
//! rejected at decode, and the error's Display names the limit, so an operator can see
//! that the table was compiled for a bigger core rather than corrupted.
//!
//! Not decode-time (and so not here): MAX_ABSTRACT_STATES, MAX_TREE_VERTICES,
//! MAX_CLASSES, MAX_PLAN_STEPS, MAX_PLAN_SEGMENTS bound the planner's caller-provided
//! storage at run time.

use auvplan::world::VecSink;
use auvplan_core::capacity::Capacity;
use auvplan_core::capacity::*;
use auvplan_core::decomposition::{
    Decomposition, DecompositionKind, DecompositionParts, RegionGrid,
};
use auvplan_core::dfa::{Dfa, DfaParts};
use auvplan_core::error::{DecodeError, Section};
use auvplan_core::tables::{self, Container, MAGIC, Tables, crc32};
use auvplan_core::world::{AreaBox, Bounds, CurrentParts, GridParts, Obstacle, World, WorldParts};

/// Asserts `e` is about `field` and that its Display names `limit`.
#[track_caller]
fn names_limit(e: DecodeError, field: &str, limit: usize) {
    let msg = e.to_string();
    assert_eq!(e.field, field, "{msg}");
    assert!(
        msg.contains(&format!("capacity of {limit}"))
            || msg.contains(&format!("..={limit}"))
            || msg.contains(&format!("limit of {limit}")),
        "the limit {limit} is not named: {msg}"
    );
}

fn dfa_body(names: &[&str], states: usize, letters: usize) -> Vec<u8> {
    let letters: Vec<u64> = (0..letters as u64).collect();
    // Every state loops on every letter and is accepting: consistent distances.
    let flags = vec![1u8; states];
    let distance = vec![0u16; states];
    let next: Vec<u16> = (0..states * letters.len())
        .map(|i| (i / letters.len()) as u16)
        .collect();
    let mut out = VecSink::default();
    DfaParts {
        initial: 0,
        names,
        letters: &letters,
        flags: &flags,
        distance: &distance,
        next: &next,
    }
    .emit(&mut out)
    .unwrap();
    out.0
}

/// A tables file with one DFA section and the given needs.
fn tables_file(needs: &[(Capacity, u32)], dfa: &[u8]) -> Vec<u8> {
    let mut out = VecSink::default();
    tables::emit(&mut out, needs, &[(Section::Dfa, dfa)]).unwrap();
    out.0
}

const NAMES: [&str; 2] = ["a", "b"];

fn honest_needs(props: u32, states: u32, letters: u32) -> Vec<(Capacity, u32)> {
    vec![
        (Capacity::Props, props),
        (Capacity::DfaStates, states),
        (Capacity::Letters, letters),
        (Capacity::DfaTransitions, states * letters),
    ]
}

#[test]
fn a_small_table_decodes() {
    let f = tables_file(&honest_needs(2, 3, 4), &dfa_body(&NAMES, 3, 4));
    Tables::decode(&f).unwrap();
}

#[test]
fn tables_file_size() {
    let mut big = vec![0u8; MAX_TABLES_BYTES + 1];
    big[..4].copy_from_slice(&MAGIC);
    names_limit(
        Container::decode(&big).unwrap_err(),
        "file",
        MAX_TABLES_BYTES,
    );
}

#[test]
fn header_needs_name_every_capacity() {
    for cap in Capacity::HEADER {
        let mut needs = honest_needs(2, 3, 4);
        for n in &mut needs {
            if n.0 == cap {
                n.1 = auvplan_core::capacity::LARGE.limit(cap) as u32 + 1;
            }
        }
        let f = tables_file(&needs, &dfa_body(&NAMES, 3, 4));
        names_limit(
            Tables::decode(&f).unwrap_err(),
            cap.name(),
            auvplan_core::capacity::LARGE.limit(cap),
        );
    }
}

/// The raw container: preamble, a hand-written postcard header, body, CRC. `emit`
/// refuses more than MAX_SECTIONS sections, so a bigger core's file is built here.
fn raw_container(sections: &[(u8, &[u8])]) -> Vec<u8> {
    fn varint(mut v: u32, out: &mut Vec<u8>) {
        while v >= 0x80 {
            out.push((v as u8) | 0x80);
            v >>= 7;
        }
        out.push(v as u8);
    }
    let mut header = vec![0u8]; // no needs
    varint(sections.len() as u32, &mut header);
    let mut offset = 0u32;
    for (id, b) in sections {
        header.push(*id);
        varint(offset, &mut header);
        varint(b.len() as u32, &mut header);
        offset += b.len() as u32;
    }
    let mut f = MAGIC.to_vec();
    f.extend_from_slice(&tables::FORMAT_VERSION.to_le_bytes());
    f.extend_from_slice(&(header.len() as u32).to_le_bytes());
    f.extend_from_slice(&header);
    for (_, b) in sections {
        f.extend_from_slice(b);
    }
    let crc = crc32(&f);
    f.extend_from_slice(&crc.to_le_bytes());
    f
}

#[test]
fn sections_count() {
    // The hand-built container is what emit writes, at the capacity.
    let body: &[u8] = b"x";
    let ok: Vec<(u8, &[u8])> = vec![(2, body), (4, body)];
    Container::decode(&raw_container(&ok)).unwrap();
    // One more section than the core holds (ids repeat: the count is checked first).
    let many: Vec<(u8, &[u8])> = (0..=MAX_SECTIONS)
        .map(|i| (1 + (i % 5) as u8, body))
        .collect();
    let e = Container::decode(&raw_container(&many)).unwrap_err();
    names_limit(e, "sections", MAX_SECTIONS);
}

#[test]
fn dfa_propositions() {
    let names: Vec<String> = (0..=MAX_PROPS).map(|i| format!("p{i}")).collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let e = Dfa::decode(&dfa_body(&refs, 1, 1)).unwrap_err();
    names_limit(e, "num_props", MAX_PROPS);
}

#[test]
fn dfa_name_length() {
    let long = "n".repeat(MAX_NAME_LEN + 1);
    let e = Dfa::decode(&dfa_body(&[long.as_str()], 1, 1)).unwrap_err();
    names_limit(e, "names", MAX_NAME_LEN);
    // At the limit it decodes.
    let edge = "n".repeat(MAX_NAME_LEN);
    Dfa::decode(&dfa_body(&[edge.as_str()], 1, 1)).unwrap();
}

#[test]
fn dfa_states() {
    let e = Dfa::decode(&dfa_body(&NAMES, MAX_DFA_STATES + 1, 1)).unwrap_err();
    names_limit(e, "num_states", MAX_DFA_STATES);
    Dfa::decode(&dfa_body(&NAMES, MAX_DFA_STATES, 1)).unwrap();
}

#[test]
fn dfa_letters() {
    let names: Vec<String> = (0..13).map(|i| format!("p{i}")).collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let e = Dfa::decode(&dfa_body(&refs, 1, MAX_LETTERS + 1)).unwrap_err();
    names_limit(e, "num_letters", MAX_LETTERS);
    Dfa::decode(&dfa_body(&refs, 1, MAX_LETTERS)).unwrap();
}

#[test]
fn dfa_transitions() {
    let names: Vec<String> = (0..11).map(|i| format!("p{i}")).collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let states = MAX_DFA_TRANSITIONS / 1024 + 1;
    let e = Dfa::decode(&dfa_body(&refs, states, 1024)).unwrap_err();
    names_limit(e, "next", MAX_DFA_TRANSITIONS);
}

/// A valid small world, to push one dimension past its capacity at a time.
struct WorldSpec {
    floor: (u16, u16),
    currents: (u16, u16, usize, usize),
    obstacles: usize,
    areas: usize,
}

const SMALL: WorldSpec = WorldSpec {
    floor: (2, 2),
    currents: (1, 1, 1, 1),
    obstacles: 1,
    areas: 1,
};

fn world_body(s: &WorldSpec) -> Vec<u8> {
    let floor = vec![50.0f32; s.floor.0 as usize * s.floor.1 as usize];
    let (cx, cy, cz, ct) = s.currents;
    let samples = cx as usize * cy as usize * cz * ct;
    let zero = vec![0i16; samples];
    let depths: Vec<f32> = (0..cz).map(|k| k as f32).collect();
    let times: Vec<f32> = (0..ct).map(|k| k as f32).collect();
    let obstacles = vec![
        Obstacle::Sphere {
            center_m: [10.0, 10.0, 10.0],
            radius_m: 1.0,
        };
        s.obstacles
    ];
    let areas = vec![AreaBox::new([0.0, 0.0, 0.0], [5.0, 5.0, 5.0]); s.areas];
    let parts = WorldParts {
        bounds: Bounds {
            x_m: [0.0, 100.0],
            y_m: [0.0, 100.0],
            depth_m: [0.0, 100.0],
        },
        seafloor: GridParts {
            nx: s.floor.0,
            ny: s.floor.1,
            x0_m: 0.0,
            y0_m: 0.0,
            dx_m: 1.0,
            dy_m: 1.0,
            values: &floor,
        },
        seafloor_uncertainty_m: 0.0,
        currents: CurrentParts {
            nx: cx,
            ny: cy,
            x0_m: 0.0,
            y0_m: 0.0,
            dx_m: 1.0,
            dy_m: 1.0,
            scale_mps: 0.001,
            depths_m: &depths,
            times_s: &times,
            u_raw: &zero,
            v_raw: &zero,
        },
        obstacles: &obstacles,
        areas: &areas,
    };
    let mut out = VecSink::default();
    parts.emit(&mut out).unwrap();
    out.0
}

#[test]
fn world_small_decodes() {
    World::decode(&world_body(&SMALL)).unwrap();
}

#[test]
fn world_seafloor_cells() {
    let s = WorldSpec {
        floor: (257, 256),
        ..SMALL
    };
    names_limit(
        World::decode(&world_body(&s)).unwrap_err(),
        "seafloor.values",
        MAX_GRID_CELLS,
    );
    let s = WorldSpec {
        floor: (256, 256),
        ..SMALL
    };
    World::decode(&world_body(&s)).unwrap();
}

#[test]
fn world_current_depths() {
    let s = WorldSpec {
        currents: (1, 1, MAX_CURRENT_DEPTHS + 1, 1),
        ..SMALL
    };
    names_limit(
        World::decode(&world_body(&s)).unwrap_err(),
        "currents.depths_m",
        MAX_CURRENT_DEPTHS,
    );
}

#[test]
fn world_current_times() {
    let s = WorldSpec {
        currents: (1, 1, 1, MAX_CURRENT_TIMES + 1),
        ..SMALL
    };
    names_limit(
        World::decode(&world_body(&s)).unwrap_err(),
        "currents.times_s",
        MAX_CURRENT_TIMES,
    );
}

#[test]
fn world_current_samples() {
    // 64 x 64 x 8 x 8 = 262144 is the capacity; one more row is over.
    let s = WorldSpec {
        currents: (64, 65, 8, 8),
        ..SMALL
    };
    names_limit(
        World::decode(&world_body(&s)).unwrap_err(),
        "currents.u_mps",
        MAX_CURRENT_SAMPLES,
    );
    let s = WorldSpec {
        currents: (64, 64, 8, 8),
        ..SMALL
    };
    World::decode(&world_body(&s)).unwrap();
}

#[test]
fn world_obstacles() {
    let s = WorldSpec {
        obstacles: MAX_OBSTACLES + 1,
        ..SMALL
    };
    names_limit(
        World::decode(&world_body(&s)).unwrap_err(),
        "obstacles.kinds",
        MAX_OBSTACLES,
    );
    let s = WorldSpec {
        obstacles: MAX_OBSTACLES,
        ..SMALL
    };
    World::decode(&world_body(&s)).unwrap();
}

#[test]
fn world_areas() {
    let s = WorldSpec {
        areas: MAX_AREAS,
        ..SMALL
    };
    World::decode(&world_body(&s)).unwrap();
    let s = WorldSpec {
        areas: MAX_AREAS + 1,
        ..SMALL
    };
    let e = World::decode(&world_body(&s)).unwrap_err();
    // The limit is in areas (64), not in the floats that hold them (6 per area).
    names_limit(e, "areas.count", MAX_AREAS);
}

fn decomposition_body(regions: usize, edges: usize, grid: (u16, u16)) -> Vec<u8> {
    let centers = vec![[1.0f32, 1.0]; regions];
    let labels = vec![0u64; regions];
    // Edges run between regions 0 and 1 only (half each way), so a small body is a
    // valid graph: every edge has its reverse with the same length.
    let half = (edges / 2) as u32;
    let mut adj_start = vec![edges as u32; regions + 1];
    adj_start[0] = 0;
    adj_start[1] = half;
    let adj: Vec<u16> = (0..edges).map(|k| u16::from(k < half as usize)).collect();
    let adj_len = vec![1.0f32; edges];
    let cells = vec![0u16; grid.0 as usize * grid.1 as usize];
    let mut out = VecSink::default();
    DecompositionParts {
        kind: DecompositionKind::Prm,
        grid: RegionGrid {
            nx: grid.0,
            ny: grid.1,
            x0_m: 0.0,
            y0_m: 0.0,
            dx_m: 1.0,
            dy_m: 1.0,
        },
        centers: &centers,
        labels: &labels,
        reach: &labels,
        adj_start: &adj_start,
        adj: &adj,
        adj_len_m: &adj_len,
        cells: &cells,
    }
    .emit(&mut out)
    .unwrap();
    out.0
}

#[test]
fn decomposition_small_decodes() {
    Decomposition::decode(&decomposition_body(2, 2, (2, 2))).unwrap();
}

#[test]
fn decomposition_regions() {
    let e = Decomposition::decode(&decomposition_body(MAX_REGIONS + 1, 1, (2, 2))).unwrap_err();
    names_limit(e, "num_regions", MAX_REGIONS);
}

#[test]
fn decomposition_edges() {
    let e =
        Decomposition::decode(&decomposition_body(2, MAX_REGION_EDGES + 1, (2, 2))).unwrap_err();
    names_limit(e, "adj", MAX_REGION_EDGES);
}

#[test]
fn decomposition_grid_cells() {
    let e = Decomposition::decode(&decomposition_body(2, 1, (1025, 1024))).unwrap_err();
    names_limit(e, "cells", MAX_REGION_GRID_CELLS);
}

#[test]
fn every_section_error_names_its_section() {
    let e = World::decode(&world_body(&WorldSpec {
        obstacles: MAX_OBSTACLES + 1,
        ..SMALL
    }))
    .unwrap_err();
    assert!(e.to_string().starts_with("world section"), "{e}");
    let e = Decomposition::decode(&decomposition_body(2, 1, (1025, 1024))).unwrap_err();
    assert!(e.to_string().starts_with("decomposition section"), "{e}");
}

/// The densest decomposition the edge capacity allows (a complete graph of 362
/// regions, 130682 directed edges) decodes. Its validation finds every edge's reverse by
/// bisecting the sorted neighbour list of the other end, so this is also the decode-time
/// worst case; the time is printed (`--nocapture`) for the record.
#[test]
fn decomposition_at_edge_capacity_decodes() {
    let n = 362usize;
    let centers = vec![[1.0f32, 1.0]; n];
    let labels = vec![0u64; n];
    let mut adj_start = vec![0u32];
    let mut adj = Vec::new();
    for a in 0..n {
        adj.extend((0..n).filter(|&b| b != a).map(|b| b as u16));
        adj_start.push(adj.len() as u32);
    }
    assert!(adj.len() <= MAX_REGION_EDGES);
    let adj_len = vec![1.0f32; adj.len()];
    let cells = vec![0u16; 4];
    let mut out = VecSink::default();
    DecompositionParts {
        kind: DecompositionKind::Prm,
        grid: RegionGrid {
            nx: 2,
            ny: 2,
            x0_m: 0.0,
            y0_m: 0.0,
            dx_m: 1.0,
            dy_m: 1.0,
        },
        centers: &centers,
        labels: &labels,
        reach: &labels,
        adj_start: &adj_start,
        adj: &adj,
        adj_len_m: &adj_len,
        cells: &cells,
    }
    .emit(&mut out)
    .unwrap();
    let t = std::time::Instant::now();
    let d = Decomposition::decode(&out.0).unwrap();
    eprintln!(
        "decomposition decode, {} regions, {} edges: {:.3} s",
        n,
        adj.len(),
        t.elapsed().as_secs_f64()
    );
    assert_eq!(d.num_edges(), adj.len());
}
