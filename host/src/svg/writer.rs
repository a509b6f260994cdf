//! The SVG writer: styles, markers, the world-to-picture frame, the document and
//! colour ramps.

use super::*;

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
pub(super) fn f(v: f64) -> String {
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
    pub(super) defs: String,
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
