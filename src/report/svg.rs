//! A small hand-written SVG plot builder: a [`Figure`] of [`Panel`]s in a grid, each with axes,
//! "nice" ticks, a grid, polylines ([`Series`]), circles and a legend. No plotting crate.

use std::fmt::Write as _;

/// Line colours (a colour-blind-safe palette, Wong 2011).
pub const PALETTE: [&str; 8] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000",
];

/// One polyline.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values.
    pub y: Vec<f64>,
    /// Dashed line.
    pub dashed: bool,
}

impl Series {
    /// A solid line through `(x[i], y[i])`.
    pub fn line(label: &str, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.to_string(),
            x,
            y,
            dashed: false,
        }
    }

    /// The same line, dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// A circle in data coordinates (`color` indexes [`PALETTE`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre x.
    pub cx: f64,
    /// Centre y.
    pub cy: f64,
    /// Radius (data units, x scale).
    pub r: f64,
    /// Palette index.
    pub color: usize,
}

/// One plot panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub xlabel: String,
    /// y-axis label.
    pub ylabel: String,
    /// Lines.
    pub series: Vec<Series>,
    /// Circles.
    pub circles: Vec<Circle>,
    /// Same scale on both axes.
    pub equal: bool,
    /// y grows downwards (depth).
    pub invert_y: bool,
}

impl Panel {
    /// An empty panel.
    pub fn new(title: &str, xlabel: &str, ylabel: &str) -> Self {
        Self {
            title: title.into(),
            xlabel: xlabel.into(),
            ylabel: ylabel.into(),
            series: Vec::new(),
            circles: Vec::new(),
            equal: false,
            invert_y: false,
        }
    }

    /// Use the same scale on both axes.
    pub fn equal_aspect(mut self) -> Self {
        self.equal = true;
        self
    }

    /// Let y grow downwards.
    pub fn inverted_y(mut self) -> Self {
        self.invert_y = true;
        self
    }

    /// Add a line.
    pub fn add(&mut self, s: Series) {
        self.series.push(s);
    }

    /// Add a circle.
    pub fn circle(&mut self, cx: f64, cy: f64, r: f64, color: usize) {
        self.circles.push(Circle { cx, cy, r, color });
    }

    fn bounds(&self) -> (f64, f64, f64, f64) {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for s in &self.series {
            for (x, y) in s.x.iter().zip(&s.y) {
                if x.is_finite() && y.is_finite() {
                    x0 = x0.min(*x);
                    x1 = x1.max(*x);
                    y0 = y0.min(*y);
                    y1 = y1.max(*y);
                }
            }
        }
        for c in &self.circles {
            if c.cx.is_finite() && c.cy.is_finite() && c.r.is_finite() {
                x0 = x0.min(c.cx - c.r);
                x1 = x1.max(c.cx + c.r);
                y0 = y0.min(c.cy - c.r);
                y1 = y1.max(c.cy + c.r);
            }
        }
        if !x0.is_finite() {
            return (0.0, 1.0, 0.0, 1.0);
        }
        // A range never narrower than MIN_SPAN of the values' magnitude (at least MIN_SPAN
        // absolute): millimetre jitter of a held depth is not drawn as a full-height swing.
        let pad = |a: f64, b: f64| {
            let floor = MIN_SPAN * a.abs().max(b.abs()).max(1.0);
            if (b - a) < floor {
                let c = 0.5 * (a + b);
                (c - 0.5 * floor, c + 0.5 * floor)
            } else {
                let p = 0.03 * (b - a);
                (a - p, b + p)
            }
        };
        let (x0, x1) = pad(x0, x1);
        let (y0, y1) = pad(y0, y1);
        (x0, x1, y0, y1)
    }
}

/// "Nice" tick positions covering `[lo, hi]` with about `n` ticks (1, 2, 5 x 10^k steps).
pub fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || n == 0 {
        return Vec::new();
    }
    let raw = (hi - lo) / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Smallest axis span, relative to the magnitude of the values (see `Panel::bounds`).
pub const MIN_SPAN: f64 = 0.02;

/// A tick label with as many decimals as the tick spacing `step` needs.
fn fmt_tick(v: f64, step: f64) -> String {
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 9.0) as usize
    } else {
        3
    };
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A figure: a title and panels in a grid of `columns` columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title.
    pub title: String,
    /// Panels, row by row.
    pub panels: Vec<Panel>,
    /// Grid columns.
    pub columns: usize,
    /// Size of one panel cell (px).
    pub cell: (f64, f64),
}

impl Figure {
    /// An empty figure.
    pub fn new(title: &str, columns: usize) -> Self {
        Self {
            title: title.into(),
            panels: Vec::new(),
            columns: columns.max(1),
            cell: (560.0, 420.0),
        }
    }

    /// Add a panel.
    pub fn add(&mut self, p: Panel) {
        self.panels.push(p);
    }

    /// The SVG document.
    pub fn render(&self) -> String {
        let (cw, ch) = self.cell;
        let rows = self.panels.len().div_ceil(self.columns).max(1);
        let (w, h) = (cw * self.columns as f64, ch * rows as f64 + 40.0);
        let mut o = String::new();
        let _ = writeln!(
            o,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(o, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
        let _ = writeln!(
            o,
            r#"<text x="{}" y="26" text-anchor="middle" font-size="18">{}</text>"#,
            w / 2.0,
            esc(&self.title)
        );
        for (i, p) in self.panels.iter().enumerate() {
            let ox = (i % self.columns) as f64 * cw;
            let oy = 40.0 + (i / self.columns) as f64 * ch;
            render_panel(&mut o, p, ox, oy, cw, ch);
        }
        o.push_str("</svg>\n");
        o
    }
}

/// Where a panel is drawn: its cell's origin, the plot area in pixels and the data range.
struct Frame {
    /// Top-left corner of the panel's cell (px).
    ox: f64,
    oy: f64,
    /// Plot area (px).
    px: f64,
    py: f64,
    pw: f64,
    ph: f64,
    /// Data range.
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    invert_y: bool,
}

impl Frame {
    /// The frame of panel `p` in the cell at `(ox, oy)` of size `cw x ch`: margins for the
    /// labels, the data bounds, widened on one axis for an equal aspect.
    fn of(p: &Panel, ox: f64, oy: f64, cw: f64, ch: f64) -> Self {
        let (ml, mr, mt, mb) = (64.0, 16.0, 28.0, 44.0);
        let (px, py, pw, ph) = (ox + ml, oy + mt, cw - ml - mr, ch - mt - mb);
        let (mut x0, mut x1, mut y0, mut y1) = p.bounds();
        if p.equal {
            // Same metres per pixel on both axes: widen the tighter range around its centre.
            let sx = (x1 - x0) / pw;
            let sy = (y1 - y0) / ph;
            if sx > sy {
                let c = 0.5 * (y0 + y1);
                let half = 0.5 * sx * ph;
                (y0, y1) = (c - half, c + half);
            } else {
                let c = 0.5 * (x0 + x1);
                let half = 0.5 * sy * pw;
                (x0, x1) = (c - half, c + half);
            }
        }
        Self {
            ox,
            oy,
            px,
            py,
            pw,
            ph,
            x0,
            x1,
            y0,
            y1,
            invert_y: p.invert_y,
        }
    }

    /// Pixel x of data x.
    fn mx(&self, x: f64) -> f64 {
        self.px + (x - self.x0) / (self.x1 - self.x0) * self.pw
    }

    /// Pixel y of data y.
    fn my(&self, y: f64) -> f64 {
        let f = (y - self.y0) / (self.y1 - self.y0);
        if self.invert_y {
            self.py + f * self.ph
        } else {
            self.py + self.ph - f * self.ph
        }
    }
}

fn render_panel(o: &mut String, p: &Panel, ox: f64, oy: f64, cw: f64, ch: f64) {
    let f = Frame::of(p, ox, oy, cw, ch);
    let _ = writeln!(o, r#"<g>"#);
    render_frame(o, p, &f);
    render_ticks(o, &f);
    render_axis_labels(o, p, &f);
    render_data(o, p, &f);
    render_legend(o, p, &f);
    o.push_str("</g>\n");
}

/// The title and the frame of the plot area.
fn render_frame(o: &mut String, p: &Panel, f: &Frame) {
    let Frame { px, py, pw, ph, .. } = *f;
    let _ = writeln!(
        o,
        r#"<text x="{}" y="{}" text-anchor="middle" font-size="14">{}</text>"#,
        px + pw / 2.0,
        f.oy + 18.0,
        esc(&p.title)
    );
    let _ = writeln!(
        o,
        "<rect x=\"{px:.1}\" y=\"{py:.1}\" width=\"{pw:.1}\" height=\"{ph:.1}\" fill=\"none\" stroke=\"#444\"/>"
    );
}

/// Grid lines and tick labels on both axes.
fn render_ticks(o: &mut String, f: &Frame) {
    let Frame { px, py, pw, ph, .. } = *f;
    let xt = nice_ticks(f.x0, f.x1, 6);
    let x_step = if xt.len() > 1 { xt[1] - xt[0] } else { 1.0 };
    for t in xt {
        let x = f.mx(t);
        let _ = writeln!(
            o,
            "<line x1=\"{x:.1}\" y1=\"{py:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#ddd\"/><text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            py + ph,
            py + ph + 15.0,
            fmt_tick(t, x_step)
        );
    }
    let yt = nice_ticks(f.y0, f.y1, 5);
    let y_step = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
    for t in yt {
        let y = f.my(t);
        let _ = writeln!(
            o,
            "<line x1=\"{px:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            px + pw,
            px - 5.0,
            y + 4.0,
            fmt_tick(t, y_step)
        );
    }
}

/// The x label below the plot, the y label rotated on its left.
fn render_axis_labels(o: &mut String, p: &Panel, f: &Frame) {
    let _ = writeln!(
        o,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
        f.px + f.pw / 2.0,
        f.py + f.ph + 34.0,
        esc(&p.xlabel)
    );
    let _ = writeln!(
        o,
        r#"<text transform="translate({:.1},{:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
        f.ox + 16.0,
        f.py + f.ph / 2.0,
        esc(&p.ylabel)
    );
}

/// Circles and polylines, clipped to the plot area.
fn render_data(o: &mut String, p: &Panel, f: &Frame) {
    let Frame {
        ox,
        oy,
        px,
        py,
        pw,
        ph,
        ..
    } = *f;
    let _ = writeln!(
        o,
        "<clipPath id=\"c{ox:.0}_{oy:.0}\"><rect x=\"{px:.1}\" y=\"{py:.1}\" width=\"{pw:.1}\" height=\"{ph:.1}\"/></clipPath><g clip-path=\"url(#c{ox:.0}_{oy:.0})\">"
    );
    for c in &p.circles {
        let r = c.r / (f.x1 - f.x0) * pw;
        let _ = writeln!(
            o,
            r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="none" stroke="{}" stroke-width="1"/>"#,
            f.mx(c.cx),
            f.my(c.cy),
            r,
            PALETTE[c.color % PALETTE.len()]
        );
    }
    for (i, s) in p.series.iter().enumerate() {
        let mut pts = String::with_capacity(s.x.len() * 14);
        for (x, y) in s.x.iter().zip(&s.y) {
            if x.is_finite() && y.is_finite() {
                let _ = write!(pts, "{:.2},{:.2} ", f.mx(*x), f.my(*y));
            }
        }
        let dash = if s.dashed {
            r#" stroke-dasharray="5,4""#
        } else {
            ""
        };
        let _ = writeln!(
            o,
            r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1.5"{dash}/>"#,
            pts.trim_end(),
            PALETTE[i % PALETTE.len()]
        );
    }
    o.push_str("</g>\n");
}

/// The legend, top right inside the frame.
fn render_legend(o: &mut String, p: &Panel, f: &Frame) {
    for (i, s) in p.series.iter().enumerate() {
        let y = f.py + 14.0 + 15.0 * i as f64;
        let x = f.px + f.pw - 110.0;
        let _ = writeln!(
            o,
            "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"106\" height=\"15\" fill=\"white\" fill-opacity=\"0.8\"/><line x1=\"{x:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"{}\" stroke-width=\"2\"/><text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
            x - 4.0,
            y - 10.0,
            x + 18.0,
            PALETTE[i % PALETTE.len()],
            x + 22.0,
            y + 4.0,
            esc(&s.label)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_carry_the_decimals_of_their_step() {
        assert_eq!(fmt_tick(5.0002, 0.0002), "5.0002");
        assert_eq!(fmt_tick(40.0, 20.0), "40");
        assert_eq!(fmt_tick(-0.0, 0.5), "0");
        assert_eq!(fmt_tick(0.25, 0.05), "0.25");
    }

    #[test]
    fn nice_ticks_use_1_2_5_steps() {
        assert_eq!(
            nice_ticks(0.0, 10.0, 5),
            vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
        );
        let t = nice_ticks(-0.3, 0.3, 6);
        assert_eq!(t.len(), 7);
        assert!((t[0] + 0.3).abs() < 1e-12 && (t[6] - 0.3).abs() < 1e-12);
        assert!(nice_ticks(1.0, 1.0, 5).is_empty());
    }

    #[test]
    fn figure_renders_panels_lines_and_circles() {
        let mut p = Panel::new("a<b", "x", "y").equal_aspect();
        p.add(Series::line("s", vec![0.0, 1.0], vec![0.0, 2.0]));
        p.circle(1.0, 1.0, 0.5, 2);
        let mut f = Figure::new("t", 2);
        f.add(p);
        let svg = f.render();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("<polyline") && svg.contains("<circle") && svg.contains("a&lt;b"));
    }
}
