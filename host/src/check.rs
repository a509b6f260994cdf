//! `auvplan check`: validate a mission and summarise its world, areas, vehicle and DFA.

use std::fmt::Write as _;
use std::path::Path;

use crate::ltl::{self, SpecReport};
use crate::mission::{CheckedMission, MissionError, Problem, WorldModel};
use crate::pipeline::{Pipeline, located_spec_error};
use crate::schema::{CurrentsSpec, Mission, ObstacleSpec, SeafloorSpec};

/// What `check` found.
#[derive(Debug)]
pub struct CheckOutcome {
    pub mission: CheckedMission,
    pub spec: SpecReport,
    /// The human-readable summary.
    pub summary: String,
}

impl CheckOutcome {
    pub fn satisfiable(&self) -> bool {
        self.spec.satisfiable
    }
}

/// Area boxes as (min, max) corners, in proposition order.
pub fn area_boxes(m: &Mission) -> Vec<([f64; 3], [f64; 3])> {
    m.areas.values().map(|a| (a.min, a.max)).collect()
}

/// Load, validate, compile the spec and write the summary. Bad input is an `Err`
/// (exit 2); an unsatisfiable spec is an `Ok` whose `satisfiable()` is false (exit 1).
pub fn check_mission(path: &Path) -> Result<CheckOutcome, MissionError> {
    let pipeline = Pipeline::load(path)?;
    let m = pipeline.mission();
    let names: Vec<&str> = m.areas.keys().map(String::as_str).collect();
    let report = match pipeline.file() {
        // The world's DFA is the one the tables carry: compiled once, here.
        Some(file) if m.world.is_some() => match pipeline.spec_in_file(file) {
            Ok(spec) => match &spec.automaton {
                crate::pipeline::SpecAutomaton::Single { dfa, .. } => {
                    ltl::spec_report(&spec.formula, &names, Some(dfa.clone()))
                }
                crate::pipeline::SpecAutomaton::Composite { why, .. } => {
                    match pipeline.composite_spec(names.as_slice()) {
                        Some(r) => r,
                        None => Err(why.clone()),
                    }
                }
            },
            // Past the single DFA's limits: the compiler takes the parts, if it splits.
            Err(e) => match pipeline.composite_spec(names.as_slice()) {
                Some(r) => r,
                None => return Err(e),
            },
        },
        _ => ltl::check_spec(&m.spec, &names, None),
    };
    let spec = match (report, pipeline.file()) {
        (Ok(r), _) => r,
        (Err(e), Some(file)) => return Err(located_spec_error(file, &e)),
        (Err(e), None) => {
            return Err(MissionError::Invalid {
                path: path.to_path_buf(),
                problems: vec![Problem {
                    field: "spec".into(),
                    at: None,
                    message: e.to_string(),
                }],
            });
        }
    };
    let roadmap = roadmap_line(&pipeline);
    let Some(mission) = pipeline.into_checked() else {
        // A loaded pipeline always has its file.
        return Err(MissionError::Invalid {
            path: path.to_path_buf(),
            problems: Vec::new(),
        });
    };
    let mut summary = summarise(&mission, &spec);
    summary.push_str(&roadmap);
    Ok(CheckOutcome {
        mission,
        spec,
        summary,
    })
}

/// The roadmap's lines: its size, and the areas it does not reach from the start
/// (none with a vehicle and world; the tables' error when they do not build).
fn roadmap_line(p: &Pipeline) -> String {
    let m = p.mission();
    if m.world.is_none() || m.vehicle.is_none() {
        return String::new();
    }
    let built = match p.tables() {
        Ok(b) => b,
        Err(e) => return format!("roadmap    not built: {}\n", e.message),
    };
    let d = &built.decomposition;
    let names: Vec<&str> = m.areas.keys().map(String::as_str).collect();
    let unreached = crate::pipeline::quoted_areas(&names, built.unreached.any());
    let mut s = format!(
        "roadmap    {} regions, {} edges, from the start: {}\n",
        d.num_regions(),
        d.edges().count(),
        if unreached.is_empty() {
            "every area in reach (the keep-outs aside)".to_string()
        } else {
            format!("no point of {unreached} in reach")
        }
    );
    if let Some(w) = p.roadmap_warning() {
        s.push_str(&format!("warning    {w}\n"));
    }
    s
}

fn num(v: f64) -> String {
    // Whole numbers without a trailing ".0"; others to 0.1.
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round())
    } else {
        format!("{v:.1}")
    }
}

fn range(a: f64, b: f64) -> String {
    format!("{}..{}", num(a), num(b))
}

fn world_lines(s: &mut String, m: &Mission, model: Option<&WorldModel>) {
    let Some(w) = &m.world else {
        let _ = writeln!(s, "world      none: the file is checked as a spec alone");
        return;
    };
    let _ = writeln!(
        s,
        "workspace  x {} m, y {} m, depth {} m ({} x {} km)",
        range(w.x[0], w.x[1]),
        range(w.y[0], w.y[1]),
        range(w.depth[0], w.depth[1]),
        num((w.x[1] - w.x[0]) / 1000.0),
        num((w.y[1] - w.y[0]) / 1000.0)
    );
    if let Some(o) = &w.origin {
        let _ = writeln!(s, "origin     lat {}, lon {}", o.lat, o.lon);
    }
    let kind = match &w.seafloor {
        SeafloorSpec::Flat { .. } => "flat".to_string(),
        SeafloorSpec::Peaks {
            seed,
            features,
            relief,
            ..
        } => {
            format!(
                "peaks (seed {seed}, {features} features, relief {} m)",
                num(*relief)
            )
        }
        SeafloorSpec::Gebco { file, .. } => format!("gebco ({file})"),
        SeafloorSpec::EsriAscii { file, .. } => format!("esri-ascii ({file})"),
        SeafloorSpec::Geotiff { file, .. } => format!("geotiff ({file})"),
    };
    let _ = write!(s, "seafloor   {kind}");
    if let Some(model) = model {
        let g = &model.data.seafloor;
        let (lo, hi) = g
            .values
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let _ = write!(
            s,
            ", depth {} m, grid {} x {} at {} m",
            range(f64::from(lo), f64::from(hi)),
            g.nx,
            g.ny,
            num(f64::from(g.dx_m))
        );
        if model.data.seafloor_uncertainty_m > 0.0 {
            let _ = write!(
                s,
                ", uncertainty {} m",
                num(f64::from(model.data.seafloor_uncertainty_m))
            );
        }
    }
    let _ = writeln!(s);
    let kind = match &w.currents {
        CurrentsSpec::None => "none".to_string(),
        CurrentsSpec::Uniform { velocity } => {
            format!("uniform ({} east, {} north m/s)", velocity[0], velocity[1])
        }
        CurrentsSpec::Gyres { seed, period_h, .. } => {
            format!("gyres (seed {seed}, period {} h)", num(*period_h))
        }
        CurrentsSpec::Hycom { file } => format!("hycom ({file})"),
    };
    let _ = write!(s, "currents   {kind}");
    if let Some(model) = model {
        let c = &model.data.currents;
        let _ = write!(
            s,
            ", max {:.3} m/s, {} depth level(s), {} time slice(s)",
            f64::from(model.max_current_mps()),
            c.depths_m.len(),
            c.times_s.len()
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "obstacles  {}", w.obstacles.len());
    for (i, o) in w.obstacles.iter().enumerate() {
        let _ = match o {
            ObstacleSpec::Sphere { center, radius } => writeln!(
                s,
                "  [{i}] sphere centre ({}, {}, {}) radius {} m",
                num(center[0]),
                num(center[1]),
                num(center[2]),
                num(*radius)
            ),
            ObstacleSpec::Box { min, max } => writeln!(
                s,
                "  [{i}] box x {} y {} depth {}",
                range(min[0], max[0]),
                range(min[1], max[1]),
                range(min[2], max[2])
            ),
            ObstacleSpec::Prism { polygon, depth } => writeln!(
                s,
                "  [{i}] polygon of {} vertices, depth {}",
                polygon.len(),
                range(depth[0], depth[1])
            ),
        };
    }
}

/// A survey area's pattern, as `check` lists it.
fn survey_line(a: &crate::schema::AreaSpec) -> String {
    let Some(s) = a.survey else {
        return String::new();
    };
    let Ok(Some(h)) = crate::world::survey_heading_rad(a) else {
        return String::new();
    };
    let Ok(f) = crate::world::area_footprint(a) else {
        return String::new();
    };
    let Ok(l) = auvplan_core::world::lanes::Lanes::along(&f, s.spacing as f32, h) else {
        return String::new();
    };
    format!(
        "  survey {} lanes {} m apart along {:.0} deg ({}), {:.0} m of lanes (holds once, at the step the last lane is flown)",
        l.len(),
        s.spacing,
        h.to_degrees().rem_euclid(360.0),
        if s.heading.is_some() {
            "given"
        } else {
            "fewest lanes"
        },
        l.lanes_length_m()
    )
}

fn summarise(c: &CheckedMission, spec: &SpecReport) -> String {
    let m = &c.file.mission;
    let mut s = String::new();
    let _ = writeln!(s, "mission    {} ({})", m.name, c.file.path.display());
    world_lines(&mut s, m, c.world.as_ref());
    let _ = writeln!(s, "areas      {} (proposition order)", m.areas.len());
    let width = m.areas.keys().map(String::len).max().unwrap_or(0);
    for (i, (name, a)) in m.areas.iter().enumerate() {
        let _ = writeln!(
            s,
            "  p{i:<2} {name:<width$}  x {}  y {}  depth {}{}{}",
            range(a.min[0], a.max[0]),
            range(a.min[1], a.max[1]),
            range(a.min[2], a.max[2]),
            a.polygon.as_ref().map_or(String::new(), |p| format!(
                "  (polygon of {} vertices; x, y are its bounds)",
                p.len()
            )),
            a.dwell.map_or(String::new(), |d| format!(
                "  dwell {d} s (holds once, at the step the stay reaches it)"
            )) + &survey_line(a)
        );
    }
    for w in &m.warnings {
        let _ = writeln!(s, "warning    {w}");
    }
    if let Some(v) = &m.vehicle {
        let st = &v.start;
        let _ = writeln!(
            s,
            "vehicle    start ({}, {}, depth {}) heading {} deg speed {} m/s",
            num(st.x),
            num(st.y),
            num(st.depth),
            num(st.heading),
            num(st.speed)
        );
        let _ = writeln!(
            s,
            "           cruise {} m/s, max {} m/s, accel {} / decel {} m/s^2, turn {} deg/s, depth rate {} m/s",
            num(v.cruise_speed),
            num(v.max_speed),
            v.max_accel,
            v.max_decel,
            v.max_turn_rate,
            v.max_depth_rate
        );
        let _ = writeln!(
            s,
            "           altitude band {} m, clearance {} m, dt {} s{}",
            range(v.altitude[0], v.altitude[1]),
            num(v.clearance),
            v.dt,
            v.endurance
                .map(|e| format!(", endurance {} s", num(e)))
                .unwrap_or_default()
        );
    } else {
        let _ = writeln!(s, "vehicle    none");
    }
    let _ = writeln!(s, "spec       {}", m.spec);
    let _ = writeln!(
        s,
        "DFA        propositions: {}",
        spec.propositions.join(" ")
    );
    let n = m.areas.len();
    let _ = match &spec.full {
        Ok(d) => writeln!(
            s,
            "           {} states over the full alphabet (2^{n} letters)",
            d.num_states()
        ),
        // The split is said below, once.
        Err(ltl::LtlError::Product { inner, .. }) => writeln!(
            s,
            "           full alphabet (2^{n} letters): not built ({inner})"
        ),
        Err(e) => writeln!(
            s,
            "           full alphabet (2^{n} letters): not built ({e})"
        ),
    };
    if let Some(w) = &spec.world {
        let _ = writeln!(
            s,
            "           {} states over the world alphabet ({} letters)",
            w.num_states(),
            w.letters().len()
        );
    }
    match (&spec.composition, &spec.composite) {
        (Some(Ok(c)), Some(k)) => {
            let _ = writeln!(
                s,
                "           automaton: composite, since the single DFA is past the limits \
                 ({}): {} parts over disjoint propositions (largest {} states), stepped \
                 together as a tuple of {} bits; the core's section is {} bytes",
                match &k.why {
                    ltl::LtlError::Product { inner, .. } => inner.to_string(),
                    e => e.to_string(),
                },
                k.parts,
                c.largest(),
                k.tuple_bits,
                k.section.len()
            );
            let _ = writeln!(
                s,
                "           the planner's guide is the tour over the areas (distances from \
                 every region to every area); the vehicle tracks the tuple and re-plans from it"
            );
        }
        (Some(Ok(c)), None) => {
            let _ = writeln!(
                s,
                "           splits into {} parts over disjoint propositions (largest {} states): a \
                 tuple of {} bits for a product of up to 2^{:.1} states; automaton: the \
                 single DFA over the world alphabet, which fits",
                c.parts.len(),
                c.largest(),
                c.tuple_bits(),
                c.product_log2()
            );
        }
        (Some(Err(e)), _) => {
            let _ = writeln!(
                s,
                "           parts over disjoint propositions: not built ({e})"
            );
        }
        (None, _) => {}
    }
    let _ = writeln!(
        s,
        "           {}",
        if spec.satisfiable && spec.composite.is_some() {
            "satisfiable part by part (each part over the world's labels of its own areas)"
        } else if spec.satisfiable {
            "satisfiable"
        } else {
            "UNSATISFIABLE: no trace of the world's labels is accepted"
        }
    );
    s
}
