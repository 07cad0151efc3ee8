//! A small hand-written SVG plot builder: a [`Figure`] of [`Panel`]s in a grid, each with axes,
//! "nice" ticks, a grid, and layers of polylines ([`Series`]), circles and markers. No plotting
//! crate.
//!
//! Every drawn object belongs to a labelled layer; layers with the same label are one layer
//! (e.g. the `+3 sigma` and `-3 sigma` bounds, or every acceptance circle). Each layer gets its
//! own colour and exactly one legend entry, and the legend sits to the right of the plot area,
//! outside it, so that it never hides data. The axes are widened to whole ticks, so that both
//! ends of every axis carry a tick label.
//!
//! The SVG is structured for tools and tests: the plot area is `<rect class="plot-area">`,
//! each layer a `<g class="layer" data-label=... stroke=...>`, the legend a
//! `<g class="legend">` of `<g class="legend-entry" data-label=...>`.
//!
//! ```
//! use rov_oc::report::svg::{Figure, Mark, Panel, Series};
//! let mut p = Panel::new("Top view", "y east (m)", "x north (m)").equal_aspect();
//! p.add(Series::line("path", vec![0.0, 5.0, 10.0], vec![0.0, 8.0, 20.0]));
//! p.circle(10.0, 20.0, 3.0, "acceptance circle");
//! p.marker(0.0, 0.0, "start", Mark::Dot);
//! let mut fig = Figure::new("A run", 1);
//! fig.add(p);
//! let svg = fig.render();
//! assert_eq!(svg.matches("class=\"legend-entry\"").count(), 3);
//! ```

use std::fmt::Write as _;

/// Layer colours: distinct, readable on white (Wong 2011's colour-blind-safe palette without
/// its yellow, then Tol's muted wine, olive, purple and teal, and grey).
pub const PALETTE: [&str; 12] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#882255",
    "#999933", "#AA4499", "#44AA99", "#888888",
];

/// A marker shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// A filled dot.
    Dot,
    /// An open square.
    Square,
    /// A filled triangle.
    Triangle,
    /// A cross (`x`).
    Cross,
}

/// One polyline.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label (its layer).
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

/// A circle in data coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre x.
    pub cx: f64,
    /// Centre y.
    pub cy: f64,
    /// Radius (data units, x scale).
    pub r: f64,
}

/// The objects of one label: one colour, one legend entry.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Layer {
    /// Legend label.
    pub label: String,
    /// Polylines `(x, y)`.
    pub lines: Vec<(Vec<f64>, Vec<f64>)>,
    /// Lines dashed.
    pub dashed: bool,
    /// Circles.
    pub circles: Vec<Circle>,
    /// Markers `(x, y)` and their shape.
    pub points: Vec<(f64, f64)>,
    /// The marker shape of `points`.
    pub mark: Option<Mark>,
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
    /// Layers, in drawing and legend order.
    pub layers: Vec<Layer>,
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
            layers: Vec::new(),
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

    /// The layer `label`, created at the end if new.
    fn layer(&mut self, label: &str) -> &mut Layer {
        let i = match self.layers.iter().position(|l| l.label == label) {
            Some(i) => i,
            None => {
                self.layers.push(Layer {
                    label: label.to_string(),
                    ..Layer::default()
                });
                self.layers.len() - 1
            }
        };
        &mut self.layers[i]
    }

    /// Add a line to the layer of its label.
    pub fn add(&mut self, s: Series) {
        let l = self.layer(&s.label);
        l.dashed |= s.dashed;
        l.lines.push((s.x, s.y));
    }

    /// Add a circle to layer `label`.
    pub fn circle(&mut self, cx: f64, cy: f64, r: f64, label: &str) {
        self.layer(label).circles.push(Circle { cx, cy, r });
    }

    /// Add a marker of shape `mark` to layer `label`.
    pub fn marker(&mut self, x: f64, y: f64, label: &str, mark: Mark) {
        let l = self.layer(label);
        l.mark = Some(mark);
        l.points.push((x, y));
    }

    /// The data range `(x0, x1, y0, y1)` of every finite point, circle and marker.
    fn extent(&self) -> Option<(f64, f64, f64, f64)> {
        let mut b = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        let mut add = |x: f64, y: f64, r: f64| {
            if x.is_finite() && y.is_finite() && r.is_finite() {
                b = (
                    b.0.min(x - r),
                    b.1.max(x + r),
                    b.2.min(y - r),
                    b.3.max(y + r),
                );
            }
        };
        for l in &self.layers {
            for (xs, ys) in &l.lines {
                xs.iter().zip(ys).for_each(|(x, y)| add(*x, *y, 0.0));
            }
            l.circles.iter().for_each(|c| add(c.cx, c.cy, c.r));
            l.points.iter().for_each(|p| add(p.0, p.1, 0.0));
        }
        b.0.is_finite().then_some(b)
    }

    fn bounds(&self) -> (f64, f64, f64, f64) {
        let Some((x0, x1, y0, y1)) = self.extent() else {
            return (0.0, 1.0, 0.0, 1.0);
        };
        // A range never narrower than MIN_SPAN of the values' magnitude (at least MIN_SPAN
        // absolute): millimetre jitter of a held depth is not drawn as a full-height swing.
        // Wider ranges are snapped to whole ticks by the frame, which leaves the margin.
        // Such a range is centred on a tick and ends on ticks (whole steps each side, the
        // floor met to 1 %), so that the data sit in its middle.
        let floor = |a: f64, b: f64, n: usize| {
            let min = MIN_SPAN * a.abs().max(b.abs()).max(1.0);
            if (b - a) >= min {
                return (a, b);
            }
            let c = 0.5 * (a + b);
            match tick_step(c - 0.5 * min, c + 0.5 * min, n) {
                Some(step) => {
                    let c = (c / step).round() * step;
                    let data = (b - c).max(c - a) / step;
                    let half = (0.5 * min / step - 0.01).ceil().max((data - 1e-9).ceil());
                    (c - half.max(1.0) * step, c + half.max(1.0) * step)
                }
                None => (c - 0.5 * min, c + 0.5 * min),
            }
        };
        let (x0, x1) = floor(x0, x1, X_TICKS);
        let (y0, y1) = floor(y0, y1, Y_TICKS);
        (x0, x1, y0, y1)
    }

    /// Width (px) the legend needs: the longest label at about 7 px a character, the sample
    /// and the padding.
    fn legend_width(&self) -> f64 {
        let longest = self
            .layers
            .iter()
            .map(|l| l.label.chars().count())
            .max()
            .unwrap_or(0);
        if longest == 0 {
            0.0
        } else {
            (7.0 * longest as f64 + 40.0).min(260.0)
        }
    }
}

/// The tick step covering `[lo, hi]` with about `n` ticks (1, 2, 5 x 10^k).
fn tick_step(lo: f64, hi: f64, n: usize) -> Option<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || n == 0 {
        return None;
    }
    let raw = (hi - lo) / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    Some(
        [1.0, 2.0, 5.0, 10.0]
            .iter()
            .map(|m| m * mag)
            .find(|s| *s >= raw)
            .unwrap_or(10.0 * mag),
    )
}

/// "Nice" tick positions covering `[lo, hi]` with about `n` ticks (1, 2, 5 x 10^k steps).
pub fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    tick_step(lo, hi, n).map_or_else(Vec::new, |step| ticks_every(lo, hi, step))
}

/// The multiples of `step` in `[lo, hi]`.
fn ticks_every(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    if !(step > 0.0 && lo.is_finite() && hi.is_finite()) {
        return Vec::new();
    }
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// `[lo, hi]` widened to whole ticks, and the tick step: both ends carry a tick label. The
/// ticks keep the step of the data's range (the wider range could ask for a coarser step
/// whose multiples miss the ends).
fn snap_to_ticks(lo: f64, hi: f64, n: usize) -> (f64, f64, Option<f64>) {
    match tick_step(lo, hi, n) {
        Some(step) => (
            (lo / step + 1e-9).floor() * step,
            (hi / step - 1e-9).ceil() * step,
            Some(step),
        ),
        None => (lo, hi, None),
    }
}

/// Smallest axis span, relative to the magnitude of the values (see `Panel::bounds`).
pub const MIN_SPAN: f64 = 0.02;

/// Ticks on the x and y axes.
const X_TICKS: usize = 6;
const Y_TICKS: usize = 5;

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
        .replace('"', "&quot;")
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
    /// Size of the plot part of one panel cell (px); the legend's width is added.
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
        let legend = self
            .panels
            .iter()
            .map(Panel::legend_width)
            .fold(0.0, f64::max);
        let (cw, ch) = (self.cell.0 + legend, self.cell.1);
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
            render_panel(&mut o, p, ox, oy, (cw, ch), legend);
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
    /// Tick steps (`None`: an empty range, no ticks).
    x_step: Option<f64>,
    y_step: Option<f64>,
    invert_y: bool,
}

impl Frame {
    /// The frame of panel `p` in the cell at `(ox, oy)` of size `cell`, with `legend` px on
    /// the right for the legend: margins for the labels, the data bounds snapped to ticks,
    /// widened on one axis for an equal aspect.
    fn of(p: &Panel, ox: f64, oy: f64, cell: (f64, f64), legend: f64) -> Self {
        let (ml, mr, mt, mb) = (64.0, 16.0 + legend, 28.0, 44.0);
        let (px, py, pw, ph) = (ox + ml, oy + mt, cell.0 - ml - mr, cell.1 - mt - mb);
        let (x0, x1, y0, y1) = p.bounds();
        let (mut x0, mut x1, mut x_step) = snap_to_ticks(x0, x1, X_TICKS);
        let (mut y0, mut y1, mut y_step) = snap_to_ticks(y0, y1, Y_TICKS);
        if p.equal {
            // Same metres per pixel on both axes: widen the tighter range around its centre,
            // with a tick step for its new width (its ends are not ticks).
            let sx = (x1 - x0) / pw;
            let sy = (y1 - y0) / ph;
            if sx > sy {
                let c = 0.5 * (y0 + y1);
                let half = 0.5 * sx * ph;
                (y0, y1) = (c - half, c + half);
                y_step = tick_step(y0, y1, Y_TICKS);
            } else {
                let c = 0.5 * (x0 + x1);
                let half = 0.5 * sy * pw;
                (x0, x1) = (c - half, c + half);
                x_step = tick_step(x0, x1, X_TICKS);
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
            x_step,
            y_step,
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

fn render_panel(o: &mut String, p: &Panel, ox: f64, oy: f64, cell: (f64, f64), legend: f64) {
    let f = Frame::of(p, ox, oy, cell, legend);
    let aspect = if p.equal {
        " data-aspect=\"equal\""
    } else {
        ""
    };
    let _ = writeln!(
        o,
        r#"<g class="panel" data-title="{}"{aspect}>"#,
        esc(&p.title)
    );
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
        "<rect class=\"plot-area\" x=\"{px:.1}\" y=\"{py:.1}\" width=\"{pw:.1}\" height=\"{ph:.1}\" fill=\"none\" stroke=\"#444\"/>"
    );
}

/// Grid lines and tick labels on both axes.
fn render_ticks(o: &mut String, f: &Frame) {
    let Frame { px, py, pw, ph, .. } = *f;
    let x_step = f.x_step.unwrap_or(1.0);
    for t in f
        .x_step
        .map_or_else(Vec::new, |s| ticks_every(f.x0, f.x1, s))
    {
        let x = f.mx(t);
        let _ = writeln!(
            o,
            "<line x1=\"{x:.1}\" y1=\"{py:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#ddd\"/><text class=\"tick\" x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            py + ph,
            py + ph + 15.0,
            fmt_tick(t, x_step)
        );
    }
    let y_step = f.y_step.unwrap_or(1.0);
    for t in f
        .y_step
        .map_or_else(Vec::new, |s| ticks_every(f.y0, f.y1, s))
    {
        let y = f.my(t);
        let _ = writeln!(
            o,
            "<line x1=\"{px:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text class=\"tick\" x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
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

/// The colour and dash pattern of layer `i`: a palette colour each, dashed on a second round.
fn style(i: usize, dashed: bool) -> (&'static str, &'static str) {
    let second_round = i >= PALETTE.len();
    let dash = if dashed || second_round {
        r#" stroke-dasharray="6,4""#
    } else {
        ""
    };
    (PALETTE[i % PALETTE.len()], dash)
}

/// Every layer, clipped to the plot area.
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
        "<clipPath id=\"c{ox:.0}_{oy:.0}\"><rect x=\"{px:.1}\" y=\"{py:.1}\" width=\"{pw:.1}\" height=\"{ph:.1}\"/></clipPath><g class=\"data\" clip-path=\"url(#c{ox:.0}_{oy:.0})\">"
    );
    for (i, l) in p.layers.iter().enumerate() {
        let (color, dash) = style(i, l.dashed);
        let _ = writeln!(
            o,
            r#"<g class="layer" data-label="{}" stroke="{color}" fill="none" stroke-width="1.5"{dash}>"#,
            esc(&l.label)
        );
        render_layer(o, l, f, color);
        o.push_str("</g>\n");
    }
    o.push_str("</g>\n");
}

/// The lines, circles and markers of one layer.
fn render_layer(o: &mut String, l: &Layer, f: &Frame, color: &str) {
    for (xs, ys) in &l.lines {
        let mut pts = String::with_capacity(xs.len() * 14);
        for (x, y) in xs.iter().zip(ys) {
            if x.is_finite() && y.is_finite() {
                let _ = write!(pts, "{:.2},{:.2} ", f.mx(*x), f.my(*y));
            }
        }
        let _ = writeln!(o, r#"<polyline points="{}"/>"#, pts.trim_end());
    }
    for c in &l.circles {
        let r = c.r / (f.x1 - f.x0) * f.pw;
        let _ = writeln!(
            o,
            r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" stroke-width="1"/>"#,
            f.mx(c.cx),
            f.my(c.cy),
            r
        );
    }
    if let Some(mark) = l.mark {
        for (x, y) in &l.points {
            draw_mark(o, mark, f.mx(*x), f.my(*y), color);
        }
    }
}

/// Marker `mark` centred at pixel `(x, y)`.
fn draw_mark(o: &mut String, mark: Mark, x: f64, y: f64, color: &str) {
    let _ = match mark {
        Mark::Dot => writeln!(
            o,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="3.5" fill="{color}"/>"#
        ),
        Mark::Square => writeln!(
            o,
            r#"<rect x="{:.2}" y="{:.2}" width="8" height="8" stroke-width="1.5"/>"#,
            x - 4.0,
            y - 4.0
        ),
        Mark::Triangle => writeln!(
            o,
            r#"<polygon points="{:.2},{:.2} {:.2},{:.2} {:.2},{:.2}" fill="{color}" stroke-width="1"/>"#,
            x,
            y - 5.0,
            x - 4.5,
            y + 3.5,
            x + 4.5,
            y + 3.5
        ),
        Mark::Cross => writeln!(
            o,
            r#"<path d="M{:.2},{:.2}L{:.2},{:.2}M{:.2},{:.2}L{:.2},{:.2}" stroke-width="2"/>"#,
            x - 5.0,
            y - 5.0,
            x + 5.0,
            y + 5.0,
            x - 5.0,
            y + 5.0,
            x + 5.0,
            y - 5.0
        ),
    };
}

/// The legend: one entry per layer, to the right of the plot area (outside it), each with a
/// sample of what the layer draws.
fn render_legend(o: &mut String, p: &Panel, f: &Frame) {
    let x = f.px + f.pw + 12.0;
    o.push_str("<g class=\"legend\">\n");
    for (i, l) in p.layers.iter().enumerate() {
        let (color, dash) = style(i, l.dashed);
        let y = f.py + 10.0 + 18.0 * i as f64;
        let _ = writeln!(
            o,
            r#"<g class="legend-entry" data-label="{}" stroke="{color}" fill="none" stroke-width="1.5"{dash}>"#,
            esc(&l.label)
        );
        if let Some(mark) = l.mark {
            draw_mark(o, mark, x + 10.0, y, color);
        } else if l.lines.is_empty() {
            let _ = writeln!(o, r#"<circle cx="{:.1}" cy="{y:.1}" r="6"/>"#, x + 10.0);
        } else {
            let _ = writeln!(
                o,
                r#"<line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke-width="2"/>"#,
                x + 20.0
            );
        }
        let _ = writeln!(
            o,
            r#"<text x="{:.1}" y="{:.1}" stroke="none" fill="black">{}</text></g>"#,
            x + 26.0,
            y + 4.0,
            esc(&l.label)
        );
    }
    o.push_str("</g>\n");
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
    fn axes_are_snapped_to_whole_ticks() {
        assert_eq!(snap_to_ticks(0.3, 9.7, 5), (0.0, 10.0, Some(2.0)));
        let (lo, hi, _) = snap_to_ticks(4.95, 5.05, 5);
        assert!(
            (lo - 4.94).abs() < 1e-9 && (hi - 5.06).abs() < 1e-9,
            "{lo} {hi}"
        );
        // Data on 0.05..1.05 (step 0.2) snap to 0..1.2, which alone would ask for a step of
        // 0.5 (ticks 0, 0.5, 1: the top end unlabelled); the data's step labels both ends.
        let (lo, hi, step) = snap_to_ticks(0.05, 1.05, 5);
        assert_eq!(nice_ticks(lo, hi, 5), vec![0.0, 0.5, 1.0]);
        let t = ticks_every(lo, hi, step.unwrap());
        assert!(
            (t[0] - lo).abs() < 1e-12 && (t[t.len() - 1] - hi).abs() < 1e-12,
            "{lo} {hi} {t:?}"
        );
        assert_eq!(t.len(), 7);
    }

    #[test]
    fn a_held_value_sits_in_the_middle_of_its_axis() {
        // A depth held at 5 m with sub-millimetre jitter: the 2 % floor centred on a tick.
        let mut p = Panel::new("Depth", "t (s)", "z (m)");
        p.add(Series::line(
            "z",
            vec![0.0, 1.0, 2.0],
            vec![4.9998, 5.0001, 5.0],
        ));
        let (_, _, y0, y1) = p.bounds();
        let (lo, hi, _) = snap_to_ticks(y0, y1, Y_TICKS);
        assert!(
            (0.5 * (lo + hi) - 5.0).abs() < 1e-9 && hi - lo < 0.15,
            "{lo} {hi}"
        );
        // Jitter off a tick, as wide as the floor: still inside the axis.
        let mut p = Panel::new("Depth", "t (s)", "z (m)");
        p.add(Series::line("z", vec![0.0, 1.0], vec![5.01, 5.1]));
        let (_, _, y0, y1) = p.bounds();
        let (lo, hi, _) = snap_to_ticks(y0, y1, Y_TICKS);
        assert!(lo <= 5.01 && hi >= 5.1, "{lo} {hi}");
    }

    #[test]
    fn objects_of_one_label_share_a_layer_and_a_colour() {
        let mut p = Panel::new("a<b", "x", "y").equal_aspect();
        p.add(Series::line("s", vec![0.0, 1.0], vec![0.0, 2.0]));
        p.circle(1.0, 1.0, 0.5, "circle");
        p.circle(2.0, 1.0, 0.5, "circle");
        p.marker(0.0, 0.0, "start", Mark::Dot);
        assert_eq!(p.layers.len(), 3);
        let mut f = Figure::new("t", 2);
        f.add(p);
        let svg = f.render();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("class=\"legend-entry\"").count(), 3);
        assert_eq!(svg.matches("class=\"layer\"").count(), 3);
        assert!(svg.contains("a&lt;b"));
    }
}
