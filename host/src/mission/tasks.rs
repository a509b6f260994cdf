//! Task areas in the mission file: the `<name>_inside` proposition of a dwell area,
//! and the warning when a dwell area's own name is used where its event meaning
//! (it holds at one step) is surely not what the operator meant.

use crate::ltl::{Ast, AstId, Formula};
use crate::schema::Mission;

/// The suffix of a task area's while-inside proposition.
pub const INSIDE_SUFFIX: &str = "_inside";

/// Adds `<name>_inside` (the area's shape and band, no task, no deadline) right after
/// each dwell area whose `_inside` proposition the spec names, and warns where a dwell
/// area's own name guards a formula. A spec that does not parse is left to the
/// validator.
pub fn resolve(mission: &mut Mission) {
    let Ok(formula) = crate::ltl::parse(&mission.spec) else {
        return;
    };
    let named: Vec<&str> = formula.props().iter().map(|p| p.name.as_str()).collect();
    let tasks: Vec<String> = mission
        .areas
        .iter()
        .filter(|(_, a)| a.dwell.is_some() || a.survey.is_some())
        .map(|(n, _)| n.clone())
        .collect();
    for name in &tasks {
        let inside = format!("{name}{INSIDE_SUFFIX}");
        if !named.contains(&inside.as_str()) {
            continue;
        }
        if mission.areas.contains_key(&inside) {
            mission.warnings.push(format!(
                "areas.{inside} is defined in the file: it is used as written, not as \
                 the while-inside proposition of dwell area `{name}`"
            ));
            continue;
        }
        let Some((at, _, a)) = mission.areas.get_full(name) else {
            continue;
        };
        let copy = crate::schema::AreaSpec {
            dwell: None,
            survey: None,
            by: None,
            ..a.clone()
        };
        mission.areas.shift_insert(at + 1, inside, copy);
    }
    let mut guarded = Vec::new();
    walk(&formula, formula.root(), false, &mut guarded);
    for (prop, why) in guarded {
        let Some(name) = formula.props().get(prop as usize).map(|p| p.name.clone()) else {
            continue;
        };
        if tasks.contains(&name)
            && !mission
                .warnings
                .iter()
                .any(|w| w.contains(&format!("`{name}`")))
        {
            mission.warnings.push(format!(
                "spec: task area `{name}` holds only at the step its task (dwell or \
                 survey) completes, so {why} it constrains almost nothing; for \"while \
                 inside\" write `{name}{INSIDE_SUFFIX}`"
            ));
        }
    }
}

/// Collects propositions that appear negated under `G`, or in the guard of an until
/// (`a` in `a U b` and `a W b`, `b` in `a R b` and `a M b`).
fn walk(f: &Formula, id: AstId, under_g: bool, out: &mut Vec<(u32, &'static str)>) {
    match f.node(id) {
        Ast::True | Ast::False | Ast::Prop(_) => {}
        Ast::Not(a) => {
            if under_g && let Ast::Prop(p) = f.node(*a) {
                out.push((*p, "under `G !`"));
            }
            walk(f, *a, under_g, out);
        }
        Ast::X(a) | Ast::WX(a) | Ast::F(a) => walk(f, *a, under_g, out),
        Ast::G(a) => walk(f, *a, true, out),
        Ast::And(v) | Ast::Or(v) => {
            for a in v {
                walk(f, *a, under_g, out);
            }
        }
        Ast::Implies(a, b) | Ast::Equiv(a, b) => {
            walk(f, *a, under_g, out);
            walk(f, *b, under_g, out);
        }
        Ast::U(a, b) | Ast::W(a, b) => {
            props_in(f, *a, "as an until's guard", out);
            walk(f, *a, under_g, out);
            walk(f, *b, under_g, out);
        }
        Ast::R(a, b) | Ast::M(a, b) => {
            props_in(f, *b, "as a release's guard", out);
            walk(f, *a, under_g, out);
            walk(f, *b, under_g, out);
        }
    }
}

fn props_in(f: &Formula, id: AstId, why: &'static str, out: &mut Vec<(u32, &'static str)>) {
    match f.node(id) {
        Ast::True | Ast::False => {}
        Ast::Prop(p) => out.push((*p, why)),
        Ast::Not(a) | Ast::X(a) | Ast::WX(a) | Ast::F(a) | Ast::G(a) => props_in(f, *a, why, out),
        Ast::And(v) | Ast::Or(v) => {
            for a in v {
                props_in(f, *a, why, out);
            }
        }
        Ast::Implies(a, b)
        | Ast::Equiv(a, b)
        | Ast::U(a, b)
        | Ast::R(a, b)
        | Ast::W(a, b)
        | Ast::M(a, b) => {
            props_in(f, *a, why, out);
            props_in(f, *b, why, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema::AreaSpec;

    fn mission(spec: &str) -> Mission {
        let mut areas = indexmap::IndexMap::new();
        areas.insert(
            "wreck".to_string(),
            AreaSpec {
                dwell: Some(60.0),
                ..AreaSpec::local([0.0, 0.0, 0.0], [50.0, 50.0, 30.0])
            },
        );
        areas.insert(
            "bank".to_string(),
            AreaSpec::local([100.0, 0.0, 0.0], [150.0, 50.0, 30.0]),
        );
        Mission {
            name: "t".into(),
            spec: spec.into(),
            world: None,
            areas,
            area_files: Vec::new(),
            vehicle: None,
            planner: Default::default(),
            base_dir: None,
            warnings: Vec::new(),
        }
    }

    #[test]
    fn inside_is_added_after_its_dwell_area_only_when_the_spec_names_it() {
        let mut m = mission("F wreck & G !wreck_inside -> F bank");
        resolve(&mut m);
        let names: Vec<&str> = m.areas.keys().map(String::as_str).collect();
        assert_eq!(names, ["wreck", "wreck_inside", "bank"]);
        let inside = &m.areas["wreck_inside"];
        assert_eq!(
            (inside.dwell, inside.min, inside.max),
            (None, m.areas["wreck"].min, m.areas["wreck"].max)
        );
        let mut m = mission("F wreck & F bank");
        resolve(&mut m);
        assert_eq!(m.areas.len(), 2);
    }

    #[test]
    fn a_dwell_name_under_g_not_or_as_a_guard_is_warned_with_the_fix() {
        for spec in ["G !wreck & F bank", "(!bank U wreck) & (wreck U bank)"] {
            let mut m = mission(spec);
            resolve(&mut m);
            assert!(
                m.warnings
                    .iter()
                    .any(|w| w.contains("`wreck`") && w.contains("wreck_inside")),
                "{spec}: {:?}",
                m.warnings
            );
        }
        for spec in [
            "F wreck & F bank",
            "G !bank_x | F wreck",
            "G !wreck_inside & F bank",
        ] {
            let mut m = mission(spec);
            resolve(&mut m);
            assert!(m.warnings.is_empty(), "{spec}: {:?}", m.warnings);
        }
    }
}
