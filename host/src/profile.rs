//! Capacity profiles on the host: the `--profile NAME` argument, and the fit of a tables
//! file to a profile, checked before anything is uploaded.

use auvplan_core::capacity::{Capacity, Exceeded, LARGE, MEDIUM, Profile, SMALL};
use auvplan_core::dfa::{ComponentStorage, Components, Dfa};
use auvplan_core::tables::MissionTables;

use crate::error::PlanError;

/// Parses a profile name (clap's `value_parser`).
pub fn parse(name: &str) -> Result<&'static Profile, String> {
    Profile::parse(name).map_err(|e| e.to_string())
}

/// The largest strongly connected part of the DFA, in states.
pub fn largest_component(dfa: &Dfa<'_>) -> usize {
    let n = dfa.num_states();
    let (mut c, mut o, mut s) = (vec![0u16; n], vec![0u16; n], vec![0u16; n + 1]);
    let mut scratch = vec![0u32; 5 * n];
    Components::compute(
        dfa,
        ComponentStorage {
            component: &mut c,
            order: &mut o,
            start: &mut s,
            scratch: &mut scratch,
        },
    )
    .map_or(n, |k| k.largest())
}

/// What the tables need of every capacity known before planning, in
/// [`Capacity::ALL`] order.
pub fn needs(m: &MissionTables<'_>, tables_len: usize) -> Vec<(Capacity, usize)> {
    let mut v: Vec<(Capacity, usize)> = m.needs(tables_len).to_vec();
    // A composite's heuristic queues regions twice over (Dijkstra's heap and positions).
    let layer = m.dfa().map_or(2, largest_component) * m.decomposition.num_regions();
    v.push((Capacity::LayerStates, layer));
    v.sort_by_key(|(c, _)| Capacity::ALL.iter().position(|d| d == c));
    v
}

/// `Ok` when the tables fit `profile`; else exit 2, naming each capacity exceeded with
/// the mission's need and the profile's limit. `what` names the tables (a file).
pub fn check_fit(what: &str, bytes: &[u8], profile: &Profile) -> Result<(), PlanError> {
    if profile == &LARGE {
        return Ok(());
    }
    let m = MissionTables::decode(bytes).map_err(|e| PlanError::input(format!("{what}: {e}")))?;
    let need = needs(&m, bytes.len());
    let over: Vec<Exceeded> = profile.exceeded(need.clone()).collect();
    if over.is_empty() {
        return Ok(());
    }
    // The smallest larger profile that holds it (`large` is the host's, and holds all).
    let larger = [&SMALL, &MEDIUM, &LARGE]
        .into_iter()
        .skip_while(|p| **p != *profile)
        .skip(1)
        .find(|p| **p == LARGE || p.exceeded(need.clone()).next().is_none())
        .unwrap_or(&LARGE);
    let mut msg = format!(
        "{what}: the tables do not fit the {} profile ({} of its capacities exceeded):",
        profile.name,
        over.len()
    );
    for e in &over {
        msg.push_str(&format!(
            "\n  {:<18} the mission needs {:>9}, the profile holds {:>9}",
            e.capacity.name(),
            e.need,
            e.limit
        ));
    }
    msg.push_str(&format!(
        "\n(the smallest larger profile that holds it: --profile {}; `auvplan inspect FILE --profile NAME` shows the use)",
        larger.name
    ));
    Err(PlanError::input(msg))
}
