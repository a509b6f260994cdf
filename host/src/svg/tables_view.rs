//! A plan drawn from a tables file alone: the core's world (obstacles, areas), the
//! roadmap, the motion tree and the path, on a plain background.

use std::fmt::Write as _;

use auvplan_core::world::{AreaBox, Obstacle, World};

/// What [`tables_plan_svg`] draws, in local metres.
#[derive(Debug, Clone, Copy)]
pub struct TablesView<'a> {
    pub world: &'a World<'a>,
    /// Area names (proposition order) and boxes.
    pub areas: &'a [(String, AreaBox)],
    /// Roadmap edges between region centres.
    pub roadmap: &'a [([f32; 2], [f32; 2])],
    /// Tree edges `(x, y, parent x, parent y)`.
    pub tree: &'a [[f32; 4]],
    pub path: &'a [[f32; 2]],
}

/// The view as SVG text, 800 px on its longer side.
pub fn tables_plan_svg(v: &TablesView<'_>) -> String {
    let b = v.world.bounds();
    let (w, h) = (b.x_m[1] - b.x_m[0], b.y_m[1] - b.y_m[0]);
    let scale = 800.0 / w.max(h);
    let px = |x: f32| (x - b.x_m[0]) * scale;
    let py = |y: f32| (b.y_m[1] - y) * scale;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{:.0}" height="{:.0}"><rect width="100%" height="100%" fill="#eef4fa"/>"##,
        w * scale,
        h * scale
    );
    for &(p, q) in v.roadmap {
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#c8d4e0" stroke-width="0.5"/>"##,
            px(p[0]),
            py(p[1]),
            px(q[0]),
            py(q[1])
        );
    }
    for o in v.world.obstacles() {
        match o {
            Obstacle::Sphere { center_m, radius_m } => {
                let _ = writeln!(
                    s,
                    r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="#555"/>"##,
                    px(center_m[0]),
                    py(center_m[1]),
                    radius_m * scale
                );
            }
            Obstacle::Box { min_m, max_m } => {
                let _ = writeln!(
                    s,
                    r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#555"/>"##,
                    px(min_m[0]),
                    py(max_m[1]),
                    (max_m[0] - min_m[0]) * scale,
                    (max_m[1] - min_m[1]) * scale
                );
            }
            Obstacle::Prism { footprint, .. } => {
                let _ = writeln!(
                    s,
                    r##"<polygon points="{}" fill="#555"/>"##,
                    points(&footprint, &px, &py)
                );
            }
        }
    }
    for (n, a) in v.areas {
        if let Some(fp) = &a.footprint {
            let _ = writeln!(
                s,
                r##"<polygon points="{}" fill="none" stroke="#d22" stroke-width="1.5"/>"##,
                points(fp, &px, &py)
            );
        }
        let _ = writeln!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="#d22" stroke-width="1.5"/><text x="{:.1}" y="{:.1}" font-size="12" fill="#d22">{n}</text>"##,
            px(a.min_m[0]),
            py(a.max_m[1]),
            (a.max_m[0] - a.min_m[0]) * scale,
            (a.max_m[1] - a.min_m[1]) * scale,
            px(a.min_m[0]),
            py(a.max_m[1]) - 2.0
        );
    }
    for t in v.tree {
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#999" stroke-width="0.4"/>"##,
            px(t[0]),
            py(t[1]),
            px(t[2]),
            py(t[3])
        );
    }
    if !v.path.is_empty() {
        let pts: Vec<String> = v
            .path
            .iter()
            .map(|p| format!("{:.1},{:.1}", px(p[0]), py(p[1])))
            .collect();
        let _ = writeln!(
            s,
            r##"<polyline points="{}" fill="none" stroke="#1565c0" stroke-width="2"/>"##,
            pts.join(" ")
        );
    }
    s.push_str("</svg>\n");
    s
}

/// SVG `points` for a footprint.
fn points(
    p: &auvplan_core::world::Polygon,
    px: &dyn Fn(f32) -> f32,
    py: &dyn Fn(f32) -> f32,
) -> String {
    p.vertices()
        .iter()
        .map(|v| format!("{:.1},{:.1}", px(v[0]), py(v[1])))
        .collect::<Vec<_>>()
        .join(" ")
}
