//! The world's layers: bathymetry shading and contours, current arrows, obstacles,
//! areas, the start marker, axes, scale bar, north arrow and colour bar.

use super::*;

/// Seafloor depths sampled on a `cols` x `rows` grid of cell centres over the workspace.
#[derive(Debug, Clone)]
pub struct DepthGrid {
    pub cols: usize,
    pub rows: usize,
    /// `depth[r * cols + c]`, row 0 at the south edge.
    pub depth_m: Vec<f64>,
    pub min_m: f64,
    pub max_m: f64,
}

impl DepthGrid {
    pub fn sample(q: &dyn WorldQuery, w: &WorldSpec, cols: usize, rows: usize) -> Self {
        let (cols, rows) = (cols.max(2), rows.max(2));
        let mut depth_m = Vec::with_capacity(cols * rows);
        for r in 0..rows {
            for c in 0..cols {
                let (x, y) = cell_centre(w, cols, rows, c, r);
                depth_m.push(q.seafloor_depth_m(x, y));
            }
        }
        let (min_m, max_m) = depth_m
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        DepthGrid {
            cols,
            rows,
            depth_m,
            min_m,
            max_m,
        }
    }
    fn at(&self, c: usize, r: usize) -> f64 {
        self.depth_m
            .get(r * self.cols + c)
            .copied()
            .unwrap_or(f64::NAN)
    }
}

pub(super) fn cell_centre(
    w: &WorldSpec,
    cols: usize,
    rows: usize,
    c: usize,
    r: usize,
) -> (f64, f64) {
    (
        w.x[0] + (c as f64 + 0.5) * (w.x[1] - w.x[0]) / cols as f64,
        w.y[0] + (r as f64 + 0.5) * (w.y[1] - w.y[0]) / rows as f64,
    )
}

/// Colour scale bounds for depth: the grid's range, widened when flat.
pub(super) fn depth_scale(g: &DepthGrid) -> (f64, f64) {
    if g.max_m - g.min_m < 1.0 {
        (g.min_m - 10.0, g.max_m + 10.0)
    } else {
        (g.min_m, g.max_m)
    }
}

/// Bathymetry shading: `levels` colour bands, one rect per run of equal colour in a row.
pub fn bathymetry(svg: &mut Svg, g: &DepthGrid, levels: usize) {
    let (lo, hi) = depth_scale(g);
    let levels = levels.max(2);
    let (cw, ch) = (
        svg.frame.width_px / g.cols as f64,
        svg.frame.height_px / g.rows as f64,
    );
    svg.begin_layer("bathymetry");
    let band = |d: f64| (((d - lo) / (hi - lo) * levels as f64).floor() as usize).min(levels - 1);
    // Runs (first col, end col, band) of one row; a run equal to one in the row above
    // grows that rect downwards instead of starting a new one.
    let mut open: Vec<(usize, usize, usize, usize, usize)> = Vec::new(); // c, e, b, top row, rows
    let emit = |svg: &mut Svg, (c, e, b, top, n): (usize, usize, usize, usize, usize)| {
        let colour = DEPTH_RAMP.at((b as f64 + 0.5) / levels as f64);
        // A hair of overlap hides anti-aliasing seams between rects.
        svg.raw(&format!(
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{colour}\"/>",
            f(svg.frame.left_px + c as f64 * cw),
            f(svg.frame.top_px + top as f64 * ch),
            f((e - c) as f64 * cw + 0.6),
            f(n as f64 * ch + 0.6)
        ));
    };
    // Pixel rows from the top (north): grid row g.rows - 1 first.
    for top in 0..g.rows {
        let r = g.rows - 1 - top;
        let mut next = Vec::new();
        let mut c = 0;
        while c < g.cols {
            let b = band(g.at(c, r));
            let mut e = c + 1;
            while e < g.cols && band(g.at(e, r)) == b {
                e += 1;
            }
            match open.iter().position(|o| o.0 == c && o.1 == e && o.2 == b) {
                Some(i) => {
                    let o = open.swap_remove(i);
                    next.push((c, e, b, o.3, o.4 + 1));
                }
                None => next.push((c, e, b, top, 1)),
            }
            c = e;
        }
        for o in open.drain(..) {
            emit(svg, o);
        }
        open = next;
    }
    for o in open {
        emit(svg, o);
    }
    svg.end_layer();
}

/// Contour lines every `step_m` (marching squares), a heavier line every fifth.
pub fn contours(svg: &mut Svg, w: &WorldSpec, g: &DepthGrid, step_m: f64) {
    if step_m.is_nan() || step_m <= 0.0 || g.max_m - g.min_m < step_m * 0.5 {
        return;
    }
    svg.begin_layer("contours");
    let first = (g.min_m / step_m).ceil() as i64;
    let last = (g.max_m / step_m).floor() as i64;
    let pos = |c: f64, r: f64| -> [f64; 2] {
        [
            w.x[0] + (c + 0.5) * (w.x[1] - w.x[0]) / g.cols as f64,
            w.y[0] + (r + 0.5) * (w.y[1] - w.y[0]) / g.rows as f64,
        ]
    };
    for k in first..=last {
        let level = k as f64 * step_m;
        let mut segs: Vec<([f64; 2], [f64; 2])> = Vec::new();
        for r in 0..g.rows - 1 {
            for c in 0..g.cols - 1 {
                // Corners counter-clockwise from south-west.
                let v = [
                    g.at(c, r),
                    g.at(c + 1, r),
                    g.at(c + 1, r + 1),
                    g.at(c, r + 1),
                ];
                let p = [
                    (c as f64, r as f64),
                    (c as f64 + 1.0, r as f64),
                    (c as f64 + 1.0, r as f64 + 1.0),
                    (c as f64, r as f64 + 1.0),
                ];
                let mut cross: Vec<[f64; 2]> = Vec::with_capacity(4);
                for e in 0..4 {
                    let (a, b) = (v[e], v[(e + 1) % 4]);
                    if (a < level) != (b < level) {
                        let t = (level - a) / (b - a);
                        let (pa, pb) = (p[e], p[(e + 1) % 4]);
                        cross.push(pos(pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1)));
                    }
                }
                match cross.as_slice() {
                    [a, b] => segs.push((*a, *b)),
                    [a, b, c2, d] => {
                        segs.push((*a, *b));
                        segs.push((*c2, *d));
                    }
                    _ => {}
                }
            }
        }
        let major = k % 5 == 0;
        let style = Style::stroke("#0b2545", if major { 0.9 } else { 0.5 }).opacity(if major {
            0.55
        } else {
            0.3
        });
        svg.segments(&segs, &style);
    }
    svg.end_layer();
}

/// Colour steps of current arrows.
pub(super) const SPEED_BINS: usize = 12;

/// Current arrows on a grid of about `per_side` arrows, coloured by speed, at the
/// depths `depth_at(x, y)` and time `t_s`. Returns the largest speed drawn.
pub fn current_arrows(
    svg: &mut Svg,
    w: &WorldSpec,
    q: &dyn WorldQuery,
    depth_at: &dyn Fn(f64, f64) -> f64,
    t_s: f64,
    per_side: usize,
    scale_max_mps: f64,
) -> f64 {
    let per_side = per_side.max(2);
    let span = (w.x[1] - w.x[0]).max(w.y[1] - w.y[0]);
    let spacing = span / per_side as f64;
    let (nx, ny) = (
        (((w.x[1] - w.x[0]) / spacing).round() as usize).max(1),
        (((w.y[1] - w.y[0]) / spacing).round() as usize).max(1),
    );
    let mut arrows = Vec::new();
    let mut max_seen: f64 = 0.0;
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = cell_centre(w, nx, ny, i, j);
            let c = q.current_mps(x, y, depth_at(x, y), t_s);
            let s = c[0].hypot(c[1]);
            if s.is_finite() {
                max_seen = max_seen.max(s);
                arrows.push((x, y, c, s));
            }
        }
    }
    let vmax = if scale_max_mps > 0.0 {
        scale_max_mps
    } else {
        max_seen
    };
    if vmax <= 0.0 {
        return max_seen;
    }
    svg.begin_layer("currents");
    let len_px = spacing * svg.frame.scale() * 0.9;
    let mut halo = String::new();
    let mut bins = vec![String::new(); SPEED_BINS];
    for (x, y, c, s) in arrows {
        if s < vmax * 0.02 {
            continue;
        }
        let [px, py] = svg.frame.px([x, y]);
        // Length grows with speed but short arrows stay visible.
        let l = len_px * (0.3 + 0.7 * (s / vmax).min(1.0));
        let (ux, uy) = (c[0] / s, -c[1] / s);
        let (x0, y0) = (px - ux * l / 2.0, py - uy * l / 2.0);
        let (x1, y1) = (px + ux * l / 2.0, py + uy * l / 2.0);
        let h = (l * 0.35).clamp(3.0, 7.0);
        let (hx, hy) = (x1 - ux * h, y1 - uy * h);
        let (nxp, nyp) = (-uy * h * 0.5, ux * h * 0.5);
        let bin = (((s / vmax) * SPEED_BINS as f64) as usize).min(SPEED_BINS - 1);
        let d = format!(
            "M{} {}L{} {}M{} {}L{} {}L{} {}z",
            f(x0),
            f(y0),
            f(hx),
            f(hy),
            f(x1),
            f(y1),
            f(hx + nxp),
            f(hy + nyp),
            f(hx - nxp),
            f(hy - nyp)
        );
        halo.push_str(&d);
        if let Some(b) = bins.get_mut(bin) {
            b.push_str(&d);
        }
    }
    // A dark halo under every arrow keeps pale ones readable over pale shallows; one
    // path per colour bin keeps the file small.
    svg.raw(&format!(
        "<path d=\"{halo}\" stroke=\"#10202e\" stroke-opacity=\"0.45\" stroke-width=\"3.2\" \
         fill=\"none\" stroke-linejoin=\"round\"/>"
    ));
    for (i, d) in bins.iter().enumerate() {
        if !d.is_empty() {
            let colour = SPEED_RAMP.at((i as f64 + 0.5) / SPEED_BINS as f64);
            svg.raw(&format!(
                "<path d=\"{d}\" stroke=\"{colour}\" stroke-width=\"1.6\" fill=\"{colour}\" \
                 stroke-linejoin=\"round\"/>"
            ));
        }
    }
    svg.end_layer();
    max_seen
}

/// Obstacles: spheres as circles of their radius, boxes as rectangles (plan view).
pub fn obstacles(svg: &mut Svg, obstacles: &[ObstacleSpec]) {
    if obstacles.is_empty() {
        return;
    }
    svg.begin_layer("obstacles");
    let style = "fill=\"#5b5b5b\" fill-opacity=\"0.75\" stroke=\"#222222\" stroke-width=\"1.2\"";
    for o in obstacles {
        match o {
            ObstacleSpec::Sphere { center, radius } => {
                let [x, y] = svg.frame.px([center[0], center[1]]);
                let r = radius * svg.frame.scale();
                svg.raw(&format!(
                    "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {style}/>",
                    f(x),
                    f(y),
                    f(r)
                ));
            }
            ObstacleSpec::Box { min, max } => {
                let a = svg.frame.px([min[0], max[1]]);
                let b = svg.frame.px([max[0], min[1]]);
                svg.raw(&format!(
                    "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" {style}/>",
                    f(a[0]),
                    f(a[1]),
                    f(b[0] - a[0]),
                    f(b[1] - a[1])
                ));
            }
            ObstacleSpec::Prism { polygon, .. } => {
                svg.raw(&format!(
                    "<path d=\"{}\" {style}/>",
                    outline_path(svg, polygon)
                ));
            }
        }
    }
    svg.end_layer();
}

/// An SVG path `d` for a closed outline in local metres.
fn outline_path(svg: &Svg, outline: &[[f64; 2]]) -> String {
    let mut d = String::new();
    for (k, v) in outline.iter().enumerate() {
        let [x, y] = svg.frame.px(*v);
        d.push_str(&format!(
            "{}{} {}",
            if k == 0 { "M" } else { "L" },
            f(x),
            f(y)
        ));
    }
    d.push('z');
    d
}

/// Areas of interest: red boxes labelled by proposition name.
pub fn areas(svg: &mut Svg, m: &Mission) {
    if m.areas.is_empty() {
        return;
    }
    svg.begin_layer("areas");
    for (name, a) in &m.areas {
        let p = svg.frame.px([a.min[0], a.max[1]]);
        let q = svg.frame.px([a.max[0], a.min[1]]);
        let style = "fill=\"#e0302f\" fill-opacity=\"0.18\" stroke=\"#c81e1e\" stroke-width=\"2\"";
        match &a.polygon {
            Some(outline) => svg.raw(&format!(
                "<path d=\"{}\" {style}/>",
                outline_path(svg, outline)
            )),
            None => svg.raw(&format!(
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" {style}/>",
                f(p[0]),
                f(p[1]),
                f(q[0] - p[0]),
                f(q[1] - p[1])
            )),
        }
        svg.label_px(
            (p[0] + q[0]) / 2.0,
            p[1] - 5.0,
            13.0,
            "middle",
            "#a31515",
            name,
        );
    }
    svg.end_layer();
}

/// The areas' tasks: a survey's lanes (the pattern the planner flies, at its heading,
/// dashed, with the lanes' count and spacing), and a dwell's loiter circle at the site
/// the planner circles (the vehicle's turn circle at cruise, or the room the area
/// leaves when that is less), with the dwell time.
pub fn tasks(svg: &mut Svg, m: &Mission) {
    use auvplan_core::world::AreaBox;
    use auvplan_core::world::lanes::Lanes;
    let with_task = |a: &&crate::schema::AreaSpec| a.survey.is_some() || a.dwell.is_some();
    if !m.areas.values().any(|a| with_task(&a)) {
        return;
    }
    let turn_m = m.vehicle.as_ref().and_then(|v| {
        let w = v.max_turn_rate.to_radians();
        (w.is_finite() && w > 0.0).then(|| v.cruise_speed / w)
    });
    svg.begin_layer("tasks");
    for (name, a) in &m.areas {
        // A footprint the world refuses is reported by `check`; there is nothing to draw.
        let Ok(footprint) = crate::world::area_footprint(a) else {
            continue;
        };
        if let Some(spec) = a.survey {
            let Ok(Some(heading)) = crate::world::survey_heading_rad(a) else {
                continue;
            };
            let Ok(lanes) = Lanes::along(&footprint, spec.spacing as f32, heading) else {
                continue;
            };
            let pairs: Vec<([f64; 2], [f64; 2])> = lanes
                .lanes()
                .iter()
                .map(|[p, q]| {
                    (
                        [f64::from(p[0]), f64::from(p[1])],
                        [f64::from(q[0]), f64::from(q[1])],
                    )
                })
                .collect();
            svg.segments(&pairs, &Style::stroke("#7a1010", 1.4).dashed("6 3"));
            let [px, py] = svg.frame.px([a.max[0], a.min[1]]);
            svg.label_px(
                px,
                py + 14.0,
                11.0,
                "end",
                "#7a1010",
                &format!(
                    "{name}: {} lanes, {} m apart",
                    lanes.lanes().len(),
                    spec.spacing
                ),
            );
        }
        if let Some(dwell_s) = a.dwell {
            let shape = AreaBox::polygon(footprint, [a.min[2] as f32, a.max[2] as f32]);
            let (site, room_m) = shape.dwell_site();
            let r_m = turn_m.map_or(f64::from(room_m), |t| t.min(f64::from(room_m)));
            let c = [f64::from(site[0]), f64::from(site[1])];
            let [cx, cy] = svg.frame.px(c);
            let r_px = (r_m * svg.frame.scale()).max(3.0);
            svg.raw(&format!(
                "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"#7a1010\" stroke-width=\"1.6\" stroke-dasharray=\"4 2\"/>",
                f(cx),
                f(cy),
                f(r_px)
            ));
            svg.markers(&[c], Marker::Cross, 7.0, &Style::stroke("#7a1010", 1.6));
            svg.label_px(
                cx,
                cy + r_px + 13.0,
                11.0,
                "middle",
                "#7a1010",
                &format!("{name}: dwell {dwell_s} s"),
            );
        }
    }
    svg.end_layer();
}

/// The start: a circled vehicle symbol pointing along the start heading (degrees,
/// compass), labelled.
pub fn start_marker(svg: &mut Svg, x: f64, y: f64, heading_deg: f64, label: &str) {
    let [px, py] = svg.frame.px([x, y]);
    let h = heading_deg.to_radians();
    let (ux, uy) = (h.sin(), -h.cos());
    let tip = (px + ux * 11.0, py + uy * 11.0);
    let l = (px - ux * 6.0 - uy * 6.0, py - uy * 6.0 + ux * 6.0);
    let r = (px - ux * 6.0 + uy * 6.0, py - uy * 6.0 - ux * 6.0);
    svg.begin_layer("start");
    svg.raw(&format!(
        "<circle cx=\"{}\" cy=\"{}\" r=\"9\" fill=\"white\" stroke=\"#111111\" stroke-width=\"1.5\"/>\
         <path d=\"M{} {}L{} {}L{} {}z\" fill=\"#f2b705\" stroke=\"#111111\" stroke-width=\"1.2\" \
         stroke-linejoin=\"round\"/>",
        f(px),
        f(py),
        f(tip.0),
        f(tip.1),
        f(l.0),
        f(l.1),
        f(r.0),
        f(r.1)
    ));
    svg.label_px(px + 13.0, py + 4.0, 12.0, "start", "#111111", label);
    svg.end_layer();
}

/// Axes in metres around the plot area, with a frame and tick labels.
pub fn axes(svg: &mut Svg) {
    let fr = svg.frame;
    svg.begin_layer("axes");
    svg.raw(&format!(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>",
        f(fr.left_px),
        f(fr.top_px),
        f(fr.width_px),
        f(fr.height_px)
    ));
    let bottom = fr.top_px + fr.height_px;
    let sx = nice_step(fr.x_m[1] - fr.x_m[0], 5.0);
    let mut v = (fr.x_m[0] / sx).ceil() * sx;
    while v <= fr.x_m[1] + 1e-9 {
        let [x, _] = fr.px([v, fr.y_m[0]]);
        svg.raw(&format!(
            "<path d=\"M{x} {b}v5\" stroke=\"#333333\"/>",
            x = f(x),
            b = f(bottom)
        ));
        svg.text_px(x, bottom + 18.0, 11.0, "middle", "#333333", &tick(v));
        v += sx;
    }
    let sy = nice_step(fr.y_m[1] - fr.y_m[0], 5.0);
    let mut v = (fr.y_m[0] / sy).ceil() * sy;
    while v <= fr.y_m[1] + 1e-9 {
        let [_, y] = fr.px([fr.x_m[0], v]);
        svg.raw(&format!(
            "<path d=\"M{l} {y}h-5\" stroke=\"#333333\"/>",
            l = f(fr.left_px),
            y = f(y)
        ));
        svg.text_px(fr.left_px - 8.0, y + 4.0, 11.0, "end", "#333333", &tick(v));
        v += sy;
    }
    svg.text_px(
        fr.left_px + fr.width_px / 2.0,
        bottom + 38.0,
        12.0,
        "middle",
        "#333333",
        "x east (m)",
    );
    let (lx, ly) = (fr.left_px - 48.0, fr.top_px + fr.height_px / 2.0);
    svg.raw(&format!(
        "<text x=\"{x}\" y=\"{y}\" font-size=\"12\" text-anchor=\"middle\" fill=\"#333333\" \
         transform=\"rotate(-90 {x} {y})\">y north (m)</text>",
        x = f(lx),
        y = f(ly)
    ));
    svg.end_layer();
}

pub(super) fn tick(v: f64) -> String {
    if (v - v.round()).abs() < 1e-6 {
        format!("{}", v.round())
    } else {
        format!("{v}")
    }
}

/// The longest 1-2-5 length of at most `max_m`.
pub(super) fn nice_floor(max_m: f64) -> f64 {
    if !(max_m.is_finite() && max_m > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(max_m.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|k| k * p)
        .find(|&v| v <= max_m)
        .unwrap_or(p)
}

/// A scale bar at most `max_px` long with its left end at pixel (x, y).
pub fn scale_bar(svg: &mut Svg, x: f64, y: f64, max_px: f64) {
    let fr = svg.frame;
    let len_m = nice_floor(max_px / fr.scale());
    let len_px = len_m * fr.scale();
    let label = if len_m >= 1000.0 {
        format!("{} km", tick(len_m / 1000.0))
    } else {
        format!("{} m", tick(len_m))
    };
    svg.begin_layer("scale-bar");
    svg.raw(&format!(
        "<rect x=\"{x}\" y=\"{y}\" width=\"{h}\" height=\"5\" fill=\"#111111\"/>\
         <rect x=\"{xm}\" y=\"{y}\" width=\"{h}\" height=\"5\" fill=\"white\" stroke=\"#111111\" stroke-width=\"0.8\"/>",
        x = f(x),
        y = f(y),
        h = f(len_px / 2.0),
        xm = f(x + len_px / 2.0)
    ));
    svg.text_px(x, y - 5.0, 10.0, "start", "#111111", "0");
    svg.text_px(x + len_px, y - 5.0, 10.0, "end", "#111111", &label);
    svg.end_layer();
}

/// A north arrow centred at pixel x, from y (the "N") down 45 px.
pub fn north_arrow(svg: &mut Svg, x: f64, y: f64) {
    svg.begin_layer("north-arrow");
    svg.raw(&format!(
        "<path d=\"M{x} {t}L{r} {b}L{x} {m}z\" fill=\"#111111\"/>\
         <path d=\"M{x} {t}L{l} {b}L{x} {m}z\" fill=\"white\" stroke=\"#111111\" stroke-width=\"0.8\"/>",
        x = f(x),
        t = f(y + 20.0),
        b = f(y + 45.0),
        m = f(y + 39.0),
        l = f(x - 8.0),
        r = f(x + 8.0)
    ));
    svg.text_px(x, y + 14.0, 13.0, "middle", "#111111", "N");
    svg.end_layer();
}

/// A colour-bar legend: what it shows and its value range.
#[allow(missing_debug_implementations)] // holds a closure
#[derive(Clone, Copy)]
pub struct Legend<'a> {
    pub ramp: Ramp,
    pub title: &'a str,
    pub lo: f64,
    pub hi: f64,
    pub label: &'a dyn Fn(f64) -> String,
}

/// A vertical colour bar legend at pixel (x, y), `h` high, low values at the bottom.
pub fn colour_bar(svg: &mut Svg, x: f64, y: f64, h: f64, legend: &Legend<'_>) {
    let Legend {
        ramp,
        title,
        lo,
        hi,
        label: unit_fmt,
    } = *legend;
    let id = format!("grad-{}", svg.defs.len());
    let mut stops = String::new();
    for k in 0..=10 {
        let t = f64::from(k) / 10.0;
        let _ = write!(
            stops,
            "<stop offset=\"{}\" stop-color=\"{}\"/>",
            f(t),
            ramp.at(t)
        );
    }
    // Top of the bar is the high value.
    let _ = write!(
        svg.defs,
        "<linearGradient id=\"{id}\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">{stops}</linearGradient>"
    );
    svg.begin_layer(&format!(
        "legend-{}",
        title.split_whitespace().next().unwrap_or("bar")
    ));
    svg.text_px(x, y - 8.0, 12.0, "start", "#222222", title);
    svg.raw(&format!(
        "<rect x=\"{}\" y=\"{}\" width=\"14\" height=\"{}\" fill=\"url(#{id})\" stroke=\"#555555\" stroke-width=\"0.6\"/>",
        f(x),
        f(y),
        f(h)
    ));
    for k in 0..=4 {
        let t = f64::from(k) / 4.0;
        let v = lo + (hi - lo) * t;
        let yy = y + h * (1.0 - t);
        svg.raw(&format!(
            "<path d=\"M{} {}h4\" stroke=\"#555555\"/>",
            f(x + 14.0),
            f(yy)
        ));
        svg.text_px(x + 21.0, yy + 4.0, 10.0, "start", "#333333", &unit_fmt(v));
    }
    svg.end_layer();
}
