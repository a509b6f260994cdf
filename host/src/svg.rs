//! A small, dependency-free SVG writer for plan views, with the layers `render`, `plan`
//! and `run` share: bathymetry shading and contours, current arrows, obstacles, areas,
//! start marker, scale bar, north arrow and axes; plus `polyline`, `segments` and
//! `markers` for trajectories and motion trees.
//!
//! World frame: x east, y north (metres); the picture has north up.

use std::fmt::Write as _;

use crate::mission::{Mission, ObstacleSpec, WorldQuery, WorldSpec};

/// Stroke and fill of a drawn element. Colours are any SVG colour (`#rrggbb`, names).
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    pub stroke: String,
    pub stroke_width_px: f64,
    pub fill: Option<String>,
    pub opacity: f64,
    /// SVG dash array, e.g. `"6 3"`.
    pub dash: Option<String>,
}

impl Style {
    pub fn stroke(colour: &str, width_px: f64) -> Self {
        Style {
            stroke: colour.to_string(),
            stroke_width_px: width_px,
            fill: None,
            opacity: 1.0,
            dash: None,
        }
    }
    pub fn filled(mut self, colour: &str) -> Self {
        self.fill = Some(colour.to_string());
        self
    }
    pub fn opacity(mut self, o: f64) -> Self {
        self.opacity = o;
        self
    }
    pub fn dashed(mut self, dash: &str) -> Self {
        self.dash = Some(dash.to_string());
        self
    }

    fn attrs(&self) -> String {
        let mut a = format!(
            "stroke=\"{}\" stroke-width=\"{}\" fill=\"{}\"",
            esc(&self.stroke),
            f(self.stroke_width_px),
            esc(self.fill.as_deref().unwrap_or("none"))
        );
        if self.opacity < 1.0 {
            let _ = write!(a, " opacity=\"{}\"", f(self.opacity));
        }
        if let Some(d) = &self.dash {
            let _ = write!(a, " stroke-dasharray=\"{}\"", esc(d));
        }
        a
    }
}

/// Marker shapes for `markers`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Cross,
    Diamond,
}

/// Escape text for SVG content and attributes.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A number for SVG: one decimal (a tenth of a pixel), trailing zeros dropped.
fn f(v: f64) -> String {
    let s = format!("{v:.1}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Maps world metres to pixels: north up, equal scale on both axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub x_m: [f64; 2],
    pub y_m: [f64; 2],
    /// Plot area's top-left corner and size in pixels.
    pub left_px: f64,
    pub top_px: f64,
    pub width_px: f64,
    pub height_px: f64,
}

impl Frame {
    /// A plot area of at most `max_px` on its longer side, placed at (left, top).
    pub fn fit(x_m: [f64; 2], y_m: [f64; 2], max_px: f64, left_px: f64, top_px: f64) -> Self {
        let (w, h) = ((x_m[1] - x_m[0]).max(1e-9), (y_m[1] - y_m[0]).max(1e-9));
        let s = max_px / w.max(h);
        Frame {
            x_m,
            y_m,
            left_px,
            top_px,
            width_px: w * s,
            height_px: h * s,
        }
    }
    /// Pixels per metre.
    pub fn scale(&self) -> f64 {
        self.width_px / (self.x_m[1] - self.x_m[0]).max(1e-9)
    }
    pub fn px(&self, p: [f64; 2]) -> [f64; 2] {
        [
            self.left_px + (p[0] - self.x_m[0]) * self.scale(),
            self.top_px + (self.y_m[1] - p[1]) * self.scale(),
        ]
    }
}

/// An SVG document under construction over a [`Frame`].
#[derive(Debug, Clone)]
pub struct Svg {
    pub frame: Frame,
    pub width_px: f64,
    pub height_px: f64,
    defs: String,
    body: String,
}

impl Svg {
    pub fn new(frame: Frame, width_px: f64, height_px: f64) -> Self {
        Svg {
            frame,
            width_px,
            height_px,
            defs: String::new(),
            body: String::new(),
        }
    }

    /// Raw SVG markup appended to the body (pixel coordinates).
    pub fn raw(&mut self, markup: &str) {
        self.body.push_str(markup);
        self.body.push('\n');
    }

    /// Open a group (`<g>`) with an id, for layers an editor can toggle.
    pub fn begin_layer(&mut self, id: &str) {
        let _ = writeln!(self.body, "<g id=\"{}\">", esc(id));
    }
    pub fn end_layer(&mut self) {
        self.body.push_str("</g>\n");
    }

    /// Confine what follows to the plot area, until `end_clip`.
    pub fn begin_clip(&mut self) {
        self.body.push_str("<g clip-path=\"url(#plot)\">\n");
    }
    pub fn end_clip(&mut self) {
        self.body.push_str("</g>\n");
    }

    /// A path through world points.
    pub fn polyline(&mut self, points: &[[f64; 2]], style: &Style) {
        if points.len() < 2 {
            return;
        }
        let mut d = String::new();
        for (i, p) in points.iter().enumerate() {
            let q = self.frame.px(*p);
            let _ = write!(
                d,
                "{}{} {}",
                if i == 0 { "M" } else { " L" },
                f(q[0]),
                f(q[1])
            );
        }
        let _ = writeln!(
            self.body,
            "<path d=\"{d}\" {} stroke-linejoin=\"round\" stroke-linecap=\"round\"/>",
            style.attrs()
        );
    }

    /// Independent segments (a motion tree's edges), as one path.
    pub fn segments(&mut self, pairs: &[([f64; 2], [f64; 2])], style: &Style) {
        if pairs.is_empty() {
            return;
        }
        let mut d = String::new();
        for (a, b) in pairs {
            let (p, q) = (self.frame.px(*a), self.frame.px(*b));
            let _ = write!(d, "M{} {}L{} {}", f(p[0]), f(p[1]), f(q[0]), f(q[1]));
        }
        let _ = writeln!(self.body, "<path d=\"{d}\" {}/>", style.attrs());
    }

    /// A marker of `size_px` at each world point.
    pub fn markers(&mut self, points: &[[f64; 2]], shape: Marker, size_px: f64, style: &Style) {
        let r = size_px / 2.0;
        let mut d = String::new();
        for p in points {
            let [x, y] = self.frame.px(*p);
            let _ = match shape {
                Marker::Circle => write!(
                    d,
                    "M{} {}a{r} {r} 0 1 0 {} 0a{r} {r} 0 1 0 {} 0",
                    f(x - r),
                    f(y),
                    f(2.0 * r),
                    f(-2.0 * r),
                    r = f(r)
                ),
                Marker::Square => write!(
                    d,
                    "M{} {}h{s}v{s}h-{s}z",
                    f(x - r),
                    f(y - r),
                    s = f(size_px)
                ),
                Marker::Cross => write!(
                    d,
                    "M{} {}L{} {}M{} {}L{} {}",
                    f(x - r),
                    f(y - r),
                    f(x + r),
                    f(y + r),
                    f(x - r),
                    f(y + r),
                    f(x + r),
                    f(y - r)
                ),
                Marker::Diamond => write!(
                    d,
                    "M{} {}L{} {}L{} {}L{} {}z",
                    f(x),
                    f(y - r),
                    f(x + r),
                    f(y),
                    f(x),
                    f(y + r),
                    f(x - r),
                    f(y)
                ),
            };
        }
        if !d.is_empty() {
            let _ = writeln!(self.body, "<path d=\"{d}\" {}/>", style.attrs());
        }
    }

    /// Text at pixel (x, y); `anchor` is start, middle or end.
    pub fn text_px(&mut self, x: f64, y: f64, size_px: f64, anchor: &str, colour: &str, s: &str) {
        let _ = writeln!(
            self.body,
            "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{anchor}\" fill=\"{}\">{}</text>",
            f(x),
            f(y),
            f(size_px),
            esc(colour),
            esc(s)
        );
    }

    /// Text with a light halo, readable over any shading.
    pub fn label_px(&mut self, x: f64, y: f64, size_px: f64, anchor: &str, colour: &str, s: &str) {
        let _ = writeln!(
            self.body,
            "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{anchor}\" fill=\"{}\" \
             stroke=\"white\" stroke-width=\"3\" stroke-opacity=\"0.85\" paint-order=\"stroke\" \
             font-weight=\"600\">{}</text>",
            f(x),
            f(y),
            f(size_px),
            esc(colour),
            esc(s)
        );
    }

    /// The finished document.
    pub fn finish(&self) -> String {
        let fr = &self.frame;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\" font-family=\"Helvetica, Arial, sans-serif\">",
            w = f(self.width_px),
            h = f(self.height_px)
        );
        let _ = writeln!(
            s,
            "<defs><clipPath id=\"plot\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>{}</defs>",
            f(fr.left_px),
            f(fr.top_px),
            f(fr.width_px),
            f(fr.height_px),
            self.defs
        );
        let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
        s.push_str(&self.body);
        s.push_str("</svg>\n");
        s
    }
}

/// A colour ramp: evenly spaced stops, linear in RGB.
#[derive(Debug, Clone, Copy)]
pub struct Ramp(pub &'static [[u8; 3]]);

/// Bathymetry: pale shallows to deep navy.
pub const DEPTH_RAMP: Ramp = Ramp(&[
    [222, 243, 247],
    [158, 212, 228],
    [94, 170, 207],
    [48, 118, 176],
    [26, 72, 134],
    [12, 38, 86],
]);

/// Current speed: yellow to dark red (YlOrRd, without the palest end, which would
/// vanish over shallow water).
pub const SPEED_RAMP: Ramp = Ramp(&[[255, 237, 160], [254, 178, 76], [240, 59, 32], [160, 0, 38]]);

impl Ramp {
    /// The colour at `t` in [0, 1] (clamped).
    pub fn at(&self, t: f64) -> String {
        let stops = self.0;
        let n = stops.len();
        let Some(last) = stops.last() else {
            return "#000000".to_string();
        };
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let pos = t * (n - 1) as f64;
        let i = (pos.floor() as usize).min(n.saturating_sub(2));
        let (a, b) = match (stops.get(i), stops.get(i + 1)) {
            (Some(a), Some(b)) => (a, b),
            _ => (last, last),
        };
        let w = pos - i as f64;
        let c = |k: usize| (f64::from(a[k]) * (1.0 - w) + f64::from(b[k]) * w).round() as u8;
        format!("#{:02x}{:02x}{:02x}", c(0), c(1), c(2))
    }
}

/// A "nice" step (1, 2 or 5 times a power of ten) giving about `n` intervals over `span`.
pub fn nice_step(span: f64, n: f64) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / n.max(1.0);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let k = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    k * p
}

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

fn cell_centre(w: &WorldSpec, cols: usize, rows: usize, c: usize, r: usize) -> (f64, f64) {
    (
        w.x[0] + (c as f64 + 0.5) * (w.x[1] - w.x[0]) / cols as f64,
        w.y[0] + (r as f64 + 0.5) * (w.y[1] - w.y[0]) / rows as f64,
    )
}

/// Colour scale bounds for depth: the grid's range, widened when flat.
fn depth_scale(g: &DepthGrid) -> (f64, f64) {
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
const SPEED_BINS: usize = 12;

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
        }
    }
    svg.end_layer();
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
        svg.raw(&format!(
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#e0302f\" fill-opacity=\"0.18\" \
             stroke=\"#c81e1e\" stroke-width=\"2\"/>",
            f(p[0]),
            f(p[1]),
            f(q[0] - p[0]),
            f(q[1] - p[1])
        ));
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

fn tick(v: f64) -> String {
    if (v - v.round()).abs() < 1e-6 {
        format!("{}", v.round())
    } else {
        format!("{v}")
    }
}

/// The longest 1-2-5 length of at most `max_m`.
fn nice_floor(max_m: f64) -> f64 {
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

/// What to draw in a plan view.
#[derive(Debug, Clone)]
pub struct PlanViewOptions {
    /// Time of the current field, seconds from mission start.
    pub t_s: f64,
    /// Longer side of the plot area, pixels.
    pub plot_px: f64,
    pub title: String,
}

/// Cut `s` to at most `n` characters, marking the cut.
fn ellipsis(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let cut: String = s.chars().take(n.saturating_sub(1)).collect();
        format!("{cut}\u{2026}")
    }
}

/// The world plan view of a mission: bathymetry, contours, currents at mid-band depth,
/// obstacles, areas, start, and beside the plot the legends, north arrow and scale
/// bar (kept off the map so they never hide an area). Callers add trajectories
/// (`polyline`, `segments`, `markers`) and then `finish`.
pub fn plan_view(m: &Mission, q: &dyn WorldQuery, opts: &PlanViewOptions) -> Option<Svg> {
    let w = m.world.as_ref()?;
    let (left, top) = (78.0, 46.0);
    let frame = Frame::fit(w.x, w.y, opts.plot_px, left, top);
    let bar_h = (frame.height_px * 0.3).clamp(90.0, 200.0);
    // Legends (2 bars + captions) then north arrow and scale bar, in the right margin.
    let margin_h = 22.0 + 2.0 * bar_h + 58.0 + 40.0 + 110.0;
    let width = left + frame.width_px + 150.0;
    let height = top + frame.height_px.max(margin_h) + 56.0;
    let mut svg = Svg::new(frame, width, height);
    svg.text_px(
        left,
        26.0,
        16.0,
        "start",
        "#111111",
        &ellipsis(&opts.title, 96),
    );

    let cells = 160usize;
    let (cols, rows) = if frame.width_px >= frame.height_px {
        (
            cells,
            ((cells as f64 * frame.height_px / frame.width_px).round() as usize).max(2),
        )
    } else {
        (
            ((cells as f64 * frame.width_px / frame.height_px).round() as usize).max(2),
            cells,
        )
    };
    let g = DepthGrid::sample(q, w, cols, rows);
    let flat = g.max_m - g.min_m < 0.5;
    let (dlo, dhi) = depth_scale(&g);
    svg.begin_clip();
    bathymetry(&mut svg, &g, 24);
    contours(&mut svg, w, &g, nice_step(g.max_m - g.min_m, 12.0));
    let band_mid = m
        .vehicle
        .as_ref()
        .map_or(0.0, |v| (v.altitude[0] + v.altitude[1]) / 2.0);
    let depth_at =
        |x: f64, y: f64| (q.seafloor_depth_m(x, y) - band_mid).clamp(w.depth[0], w.depth[1]);
    let vmax = q.max_current_mps();
    // Colours span the speeds drawn (this time and depth), for contrast.
    let drawn = current_arrows(&mut svg, w, q, &depth_at, opts.t_s, 22, 0.0);
    obstacles(&mut svg, &w.obstacles);
    areas(&mut svg, m);
    if let Some(v) = &m.vehicle {
        if let Some(r) = &v.recovery {
            svg.markers(
                &[[r.x, r.y]],
                Marker::Diamond,
                14.0,
                &Style::stroke("#111111", 1.2).filled("#7ad151"),
            );
        }
        start_marker(&mut svg, v.start.x, v.start.y, v.start.heading, "start");
    }
    svg.end_clip();
    axes(&mut svg);

    let lx = left + frame.width_px + 22.0;
    let mut y = top + 22.0;
    if flat {
        svg.text_px(lx, y - 8.0, 12.0, "start", "#222222", "seafloor");
        svg.text_px(
            lx,
            y + 8.0,
            11.0,
            "start",
            "#444444",
            &format!("flat, {:.0} m deep", g.min_m),
        );
        y += 40.0;
    } else {
        let label = |v: f64| format!("{v:.0} m");
        let legend = Legend {
            ramp: DEPTH_RAMP,
            title: "seafloor depth",
            lo: dlo,
            hi: dhi,
            label: &label,
        };
        colour_bar(&mut svg, lx, y, bar_h, &legend);
        y += bar_h + 58.0;
    }
    if vmax > 0.0 && drawn > 0.0 {
        let label = |v: f64| format!("{v:.2} m/s");
        let legend = Legend {
            ramp: SPEED_RAMP,
            title: "current speed",
            lo: 0.0,
            hi: drawn,
            label: &label,
        };
        colour_bar(&mut svg, lx, y, bar_h, &legend);
        let t_h = opts.t_s / 3600.0;
        svg.text_px(
            lx,
            y + bar_h + 20.0,
            10.0,
            "start",
            "#444444",
            &format!("at t = {t_h:.1} h,"),
        );
        svg.text_px(
            lx,
            y + bar_h + 33.0,
            10.0,
            "start",
            "#444444",
            "mid-band depth",
        );
        y += bar_h + 40.0;
    } else {
        svg.text_px(lx, y, 12.0, "start", "#222222", "currents");
        svg.text_px(lx, y + 16.0, 11.0, "start", "#444444", "none");
        y += 30.0;
    }
    let bottom = (top + frame.height_px).max(y + 110.0);
    north_arrow(&mut svg, lx + 20.0, bottom - 100.0);
    scale_bar(&mut svg, lx, bottom - 5.0, 110.0);
    Some(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(2000.0, 5.0), 500.0);
        assert_eq!(nice_step(100.0, 5.0), 20.0);
        assert_eq!(nice_step(60.0, 12.0), 5.0);
    }

    #[test]
    fn frame_is_north_up() {
        let fr = Frame::fit([0.0, 100.0], [0.0, 50.0], 200.0, 10.0, 20.0);
        assert_eq!(fr.px([0.0, 50.0]), [10.0, 20.0]);
        assert_eq!(fr.px([100.0, 0.0]), [210.0, 120.0]);
    }

    #[test]
    fn ramp_ends_and_escape() {
        assert_eq!(DEPTH_RAMP.at(0.0), "#def3f7");
        assert_eq!(DEPTH_RAMP.at(1.0), "#0c2656");
        assert_eq!(DEPTH_RAMP.at(f64::NAN), "#def3f7");
        assert_eq!(esc("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }

    #[test]
    fn polyline_segments_markers_write_paths() {
        let fr = Frame::fit([0.0, 10.0], [0.0, 10.0], 100.0, 0.0, 0.0);
        let mut s = Svg::new(fr, 100.0, 100.0);
        s.polyline(&[[0.0, 0.0], [10.0, 10.0]], &Style::stroke("red", 2.0));
        s.segments(
            &[([0.0, 0.0], [5.0, 5.0])],
            &Style::stroke("blue", 1.0).dashed("2 2"),
        );
        s.markers(&[[5.0, 5.0]], Marker::Cross, 4.0, &Style::stroke("k", 1.0));
        let out = s.finish();
        assert!(out.contains("d=\"M0 100 L100 0\""), "{out}");
        assert!(out.contains("M0 100L50 50"), "{out}");
        assert!(out.contains("stroke-dasharray=\"2 2\""));
        assert!(out.contains("M48 48L52 52"), "{out}");
        assert!(out.ends_with("</svg>\n"));
    }
}
