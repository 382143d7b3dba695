//! Hand-written SVG: line plots, polar plots and a small drawing builder.
//! No dependency is needed for the few plot kinds a safety engineer shows,
//! and the output is plain text that diffs well.

use std::fmt::Write;

const PALETTE: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

/// Colours of the lines of a plot; further series repeat them in [`DASHES`].
const LINE_COLOURS: usize = 6;

/// Line styles of the series beyond the first six (then beyond twelve, ...).
const DASHES: [&str; 3] = ["7 4", "2 3", "9 3 2 3"];

/// Escape text for XML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A named sequence of points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend name.
    pub name: String,
    /// Points `(x, y)`; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// Draw markers instead of a line.
    pub markers: bool,
    /// Dashed line.
    pub dashed: bool,
}

impl Series {
    /// A line series.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            markers: false,
            dashed: false,
        }
    }

    /// Draw as markers.
    pub fn markers(mut self) -> Self {
        self.markers = true;
        self
    }

    /// Draw dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// "Nice" tick positions covering `[lo, hi]`.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let start = (lo / step).floor() * step;
    let mut t = Vec::new();
    let mut v = start;
    while v <= hi + 1e-9 * step {
        if v >= lo - 1e-9 * step {
            t.push(if v.abs() < 1e-12 * step { 0.0 } else { v });
        }
        v += step;
    }
    t
}

/// The labels of an axis's ticks, in one notation for the whole axis:
/// scientific where a tick is 10⁵ or more, or below 10⁻³ but not zero, in
/// magnitude (a "80000" beside a "1.00e5" reads as a change of scale);
/// otherwise decimal, trailing zeros dropped.
fn tick_labels(ticks: &[f64]) -> Vec<String> {
    let scientific = ticks.iter().any(|t| {
        let a = t.abs();
        a != 0.0 && !(1e-3..1e5).contains(&a)
    });
    ticks
        .iter()
        .map(|&v| {
            if scientific {
                format!("{v:.2e}")
            } else {
                let s = format!("{v:.4}");
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            }
        })
        .collect()
}

/// `(lo, hi)`, or an interval around a flat one (a single value) with the
/// value in its middle: a few per cent of its size, half a unit where it is zero.
fn centred_if_flat(lo: f64, hi: f64) -> (f64, f64) {
    if hi - lo >= 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
        return (lo, hi);
    }
    let mid = 0.5 * (lo + hi);
    let d = if mid == 0.0 { 0.5 } else { 0.05 * mid.abs() };
    (mid - d, mid + d)
}

/// Font size of a bold title that fits in `width` px (16 px, smaller for a long one).
pub fn title_size(title: &str, width: f64) -> f64 {
    let n = title.chars().count().max(1) as f64;
    // Bold sans-serif averages about 0.6 em per character.
    (width / (0.6 * n)).clamp(9.0, 16.0).floor()
}

/// Right margin that holds a legend of these names beside a plot: `pad` px
/// before the text, about 6.8 px per character of 12 px sans-serif.
fn legend_margin<'a>(names: impl Iterator<Item = &'a str>, pad: f64) -> f64 {
    let n = names.map(|t| t.chars().count()).max().unwrap_or(0) as f64;
    pad + 12.0 + 6.8 * n + 12.0
}

/// A vertical marker line with a label (an event such as a lift-off).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// x position.
    pub x: f64,
    /// Label.
    pub label: String,
}

/// An x–y line plot.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Series.
    pub series: Vec<Series>,
    /// Vertical markers.
    pub markers: Vec<Marker>,
    /// Force the y range to include zero.
    pub include_zero: bool,
    /// Width and height, px.
    pub size: (f64, f64),
    /// A line across the plot area that says why it holds no curve.
    pub note: Option<String>,
}

impl LinePlot {
    /// An empty plot.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        LinePlot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            markers: Vec::new(),
            include_zero: true,
            size: (800.0, 480.0),
            note: None,
        }
    }

    /// Say across the plot area why it holds no curve.
    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.note = Some(note.into());
        self
    }

    /// Add a series.
    pub fn with_series(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Add a vertical marker.
    pub fn with_marker(mut self, x: f64, label: impl Into<String>) -> Self {
        if x.is_finite() {
            self.markers.push(Marker { x, label: label.into() });
        }
        self
    }

    /// Render as an SVG document.
    pub fn to_svg(&self) -> String {
        let (w, h) = self.size;
        // The legend sits in the right margin; a long name widens the plot rather than being cut.
        let mr = legend_margin(self.series.iter().map(|s| s.name.as_str()), 34.0).max(230.0);
        let w = w + mr - 230.0;
        let (ml, mt, mb) = (72.0, 40.0, 56.0);
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for p in pts {
            x0 = x0.min(p.0);
            x1 = x1.max(p.0);
            y0 = y0.min(p.1);
            y1 = y1.max(p.1);
        }
        for m in &self.markers {
            x0 = x0.min(m.x);
            x1 = x1.max(m.x);
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if self.include_zero {
            y0 = y0.min(0.0);
            y1 = y1.max(0.0);
        }
        // A single value (one case, or a constant) in the middle of its axis.
        (x0, x1) = centred_if_flat(x0, x1);
        (y0, y1) = centred_if_flat(y0, y1);
        let pad = 0.04 * (y1 - y0);
        let xt = nice_ticks(x0, x1, 8);
        let yt = nice_ticks(y0 - pad, y1 + pad, 6);
        let (xa, xb) = (
            xt.first().copied().unwrap_or(x0).min(x0),
            xt.last().copied().unwrap_or(x1).max(x1),
        );
        let (ya, yb) = (
            yt.first().copied().unwrap_or(y0).min(y0 - pad),
            yt.last().copied().unwrap_or(y1).max(y1 + pad),
        );
        let pw = w - ml - mr;
        let ph = h - mt - mb;
        let sx = |x: f64| ml + (x - xa) / (xb - xa) * pw;
        let sy = |y: f64| mt + ph - (y - ya) / (yb - ya) * ph;
        let mut s = Svg::new(w, h);
        // A title too long for the plot's width is centred on the whole
        // canvas and set smaller, so that it is never cut off.
        let chars = self.title.chars().count() as f64;
        let (tx, size) = if 0.58 * 16.0 * chars <= pw + ml {
            (w / 2.0 - mr / 2.0 + ml / 2.0, 16.0)
        } else {
            (w / 2.0, (16.0f64).min((w - 16.0) / (0.58 * chars)).max(9.0).floor())
        };
        s.text(tx, 24.0, &self.title, "middle", size, "bold");
        s.raw(&format!(
            "<rect x=\"{ml}\" y=\"{mt}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"#444\"/>"
        ));
        for (&t, label) in xt.iter().zip(tick_labels(&xt)) {
            let x = sx(t);
            s.line(x, mt, x, mt + ph, "#e0e0e0", 1.0);
            s.text(x, mt + ph + 18.0, &label, "middle", 12.0, "normal");
        }
        for (&t, label) in yt.iter().zip(tick_labels(&yt)) {
            let y = sy(t);
            s.line(ml, y, ml + pw, y, if t == 0.0 { "#999" } else { "#e0e0e0" }, 1.0);
            s.text(ml - 6.0, y + 4.0, &label, "end", 12.0, "normal");
        }
        s.text(ml + pw / 2.0, h - 12.0, &self.x_label, "middle", 13.0, "normal");
        s.raw(&format!(
            "<text x=\"16\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(-90 16 {})\" font-family=\"sans-serif\">{}</text>",
            mt + ph / 2.0,
            mt + ph / 2.0,
            escape(&self.y_label)
        ));
        // Events at (nearly) the same abscissa share one line and one label.
        let mut merged: Vec<(f64, String)> = Vec::new();
        for m in &self.markers {
            match merged.iter_mut().find(|(x, _)| (x - m.x).abs() <= 0.005 * (xb - xa)) {
                Some((_, label)) => {
                    label.push_str(", ");
                    label.push_str(&m.label);
                }
                None => merged.push((m.x, m.label.clone())),
            }
        }
        for (mx, label) in &merged {
            let x = sx(*mx);
            s.raw(&format!(
                "<line x1=\"{x:.2}\" y1=\"{mt}\" x2=\"{x:.2}\" y2=\"{}\" stroke=\"#555\" stroke-dasharray=\"4 3\"/>",
                mt + ph
            ));
            s.raw(&format!(
                "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"11\" transform=\"rotate(-90 {:.2} {:.2})\" font-family=\"sans-serif\">{}</text>",
                x - 3.0,
                mt + ph - 4.0,
                x - 3.0,
                mt + ph - 4.0,
                escape(label)
            ));
        }
        for (i, ser) in self.series.iter().enumerate() {
            // Six colours, then the same six in other line styles.
            let color = PALETTE[i % LINE_COLOURS];
            let dash = match (ser.dashed, i / LINE_COLOURS) {
                (true, _) => Some("6 4"),
                (false, 0) => None,
                (false, k) => Some(DASHES[(k - 1) % DASHES.len()]),
            };
            if ser.markers {
                for p in ser.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
                    s.circle(sx(p.0), sy(p.1), 3.0, color);
                }
            } else {
                let mut d = String::new();
                let mut pen_up = true;
                for p in &ser.points {
                    if !(p.0.is_finite() && p.1.is_finite()) {
                        pen_up = true;
                        continue;
                    }
                    let _ = write!(d, "{}{:.2},{:.2} ", if pen_up { "M" } else { "L" }, sx(p.0), sy(p.1));
                    pen_up = false;
                }
                s.raw(&format!(
                    "<path d=\"{}\" fill=\"none\" stroke=\"{color}\" stroke-width=\"1.8\"{}/>",
                    d.trim_end(),
                    dash.map_or(String::new(), |d| format!(" stroke-dasharray=\"{d}\""))
                ));
            }
            let ly = mt + 12.0 + 18.0 * i as f64;
            if ser.markers {
                s.circle(ml + pw + 23.0, ly - 4.0, 3.0, color);
            } else {
                match dash {
                Some(d) => s.raw(&format!(
                    "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"{color}\" stroke-width=\"2.5\" stroke-dasharray=\"{d}\"/>",
                    ml + pw + 12.0,
                    ly - 4.0,
                    ml + pw + 34.0,
                    ly - 4.0
                )),
                None => s.line(ml + pw + 12.0, ly - 4.0, ml + pw + 34.0, ly - 4.0, color, 2.5),
                }
            }
            s.text(ml + pw + 40.0, ly, &ser.name, "start", 12.0, "normal");
        }
        if let Some(note) = &self.note {
            s.halo_text(ml + pw / 2.0, mt + ph / 2.0 - 10.0, note, "middle", 14.0, "bold");
        }
        s.finish()
    }
}

/// A polar plot: radius against angle, for the critical slope against heading.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarPlot {
    /// Title.
    pub title: String,
    /// Label of the radius (with unit).
    pub radius_label: String,
    /// Series of `(angle_deg, radius)`; angle 0 at the right, counter-clockwise.
    pub series: Vec<Series>,
    /// Labels at given angles (degrees), e.g. "uphill" at 90.
    pub angle_labels: Vec<(f64, String)>,
    /// Outer radius of the grid (None: from the data).
    pub max_radius: Option<f64>,
}

impl PolarPlot {
    /// An empty polar plot.
    pub fn new(title: impl Into<String>, radius_label: impl Into<String>) -> Self {
        PolarPlot {
            title: title.into(),
            radius_label: radius_label.into(),
            series: Vec::new(),
            angle_labels: Vec::new(),
            max_radius: None,
        }
    }

    /// Add a series.
    pub fn with_series(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Render as SVG.
    pub fn to_svg(&self) -> String {
        let (w, h) = (760.0, 700.0);
        let (cx, cy, r) = (380.0, 360.0, 230.0);
        let data_max = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max);
        let ticks = nice_ticks(0.0, self.max_radius.unwrap_or(data_max).max(1e-9), 5);
        let rmax = ticks.last().copied().unwrap_or(1.0).max(data_max).max(1e-9);
        let mut s = Svg::new(w, h);
        s.text(w / 2.0, 26.0, &self.title, "middle", 16.0, "bold");
        for (&t, label) in ticks.iter().zip(tick_labels(&ticks)).filter(|(t, _)| **t > 0.0) {
            s.raw(&format!(
                "<circle cx=\"{cx}\" cy=\"{cy}\" r=\"{:.2}\" fill=\"none\" stroke=\"#ddd\"/>",
                t / rmax * r
            ));
            s.text(cx + 4.0, cy - t / rmax * r - 3.0, &label, "start", 11.0, "normal");
        }
        for k in 0..12 {
            let a = (k as f64 * 30.0).to_radians();
            s.line(cx, cy, cx + r * a.cos(), cy - r * a.sin(), "#eee", 1.0);
            let (tx, ty) = (cx + (r + 16.0) * a.cos(), cy - (r + 16.0) * a.sin() + 4.0);
            let named = self
                .angle_labels
                .iter()
                .any(|(deg, _)| (deg - k as f64 * 30.0).abs() < 1e-9);
            if !named || a.sin().abs() > 0.5 {
                s.text(tx, ty, &format!("{}°", k * 30), "middle", 11.0, "normal");
            }
        }
        for (a, label) in &self.angle_labels {
            let a = a.to_radians();
            s.text(
                cx + (r + 40.0) * a.cos(),
                cy - (r + 40.0) * a.sin() + 4.0,
                label,
                "middle",
                12.0,
                "bold",
            );
        }
        for (i, ser) in self.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let mut d = String::new();
            let mut first = true;
            for &(a, v) in &ser.points {
                if !v.is_finite() {
                    first = true;
                    continue;
                }
                let a = a.to_radians();
                let rr = v / rmax * r;
                let _ = write!(
                    d,
                    "{}{:.2},{:.2} ",
                    if first { "M" } else { "L" },
                    cx + rr * a.cos(),
                    cy - rr * a.sin()
                );
                first = false;
            }
            // A full turn of headings closes on itself.
            let closed = ser.points.len() > 2 && ser.points.iter().all(|p| p.1.is_finite());
            s.raw(&format!(
                "<path d=\"{}{}\" fill=\"{color}\" fill-opacity=\"0.08\" stroke=\"{color}\" stroke-width=\"1.8\"/>",
                d.trim_end(),
                if closed { " Z" } else { "" }
            ));
            s.text(20.0, h - 20.0 - 18.0 * i as f64, &ser.name, "start", 12.0, "normal");
            s.line(
                6.0,
                h - 24.0 - 18.0 * i as f64,
                16.0,
                h - 24.0 - 18.0 * i as f64,
                color,
                2.5,
            );
        }
        s.text(
            w - 10.0,
            h - 20.0,
            &format!("radius: {}", self.radius_label),
            "end",
            12.0,
            "normal",
        );
        s.finish()
    }
}

/// A plotting area with linear axes: the scales, grid, ticks and axis labels
/// shared by the histogram, the heat map and the bar chart.
struct Frame {
    ml: f64,
    mt: f64,
    pw: f64,
    ph: f64,
    x: (f64, f64),
    y: (f64, f64),
}

impl Frame {
    /// Axis ranges widened to nice ticks; returns the frame and the ticks.
    fn new(
        size: (f64, f64),
        margins: (f64, f64, f64, f64),
        x: (f64, f64),
        y: (f64, f64),
    ) -> (Frame, Vec<f64>, Vec<f64>) {
        let widen = |(a, b): (f64, f64)| {
            if !(a.is_finite() && b.is_finite()) {
                (0.0, 1.0)
            } else if b - a < 1e-12 * (1.0 + a.abs()) {
                let d = 0.5 * a.abs().max(1.0) * 0.01;
                (a - d, b + d)
            } else {
                (a, b)
            }
        };
        let (x, y) = (widen(x), widen(y));
        let xt = nice_ticks(x.0, x.1, 8);
        let yt = nice_ticks(y.0, y.1, 6);
        let (ml, mr, mt, mb) = margins;
        let f = Frame {
            ml,
            mt,
            pw: size.0 - ml - mr,
            ph: size.1 - mt - mb,
            x: (xt[0].min(x.0), xt.last().copied().unwrap_or(x.1).max(x.1)),
            y: (yt[0].min(y.0), yt.last().copied().unwrap_or(y.1).max(y.1)),
        };
        (f, xt, yt)
    }

    fn sx(&self, x: f64) -> f64 {
        self.ml + (x - self.x.0) / (self.x.1 - self.x.0) * self.pw
    }

    fn sy(&self, y: f64) -> f64 {
        self.mt + self.ph - (y - self.y.0) / (self.y.1 - self.y.0) * self.ph
    }

    /// Box, grid lines, tick labels and the axis labels (y label rotated at the left edge).
    fn axes(&self, s: &mut Svg, xt: &[f64], yt: &[f64], x_label: &str, y_label: &str, grid: bool) {
        let labelled = |t: &[f64]| t.iter().copied().zip(tick_labels(t)).collect::<Vec<_>>();
        self.axes_labelled(s, &labelled(xt), &labelled(yt), (x_label, y_label), grid);
    }

    /// [`Frame::axes`] with the ticks' labels given.
    fn axes_labelled(
        &self,
        s: &mut Svg,
        xt: &[(f64, String)],
        yt: &[(f64, String)],
        (x_label, y_label): (&str, &str),
        grid: bool,
    ) {
        let (ml, mt, pw, ph) = (self.ml, self.mt, self.pw, self.ph);
        for (t, label) in xt {
            let x = self.sx(*t);
            if grid {
                s.line(x, mt, x, mt + ph, "#e0e0e0", 1.0);
            }
            s.text(x, mt + ph + 18.0, label, "middle", 12.0, "normal");
        }
        for (t, label) in yt {
            let y = self.sy(*t);
            if grid {
                s.line(ml, y, ml + pw, y, if *t == 0.0 { "#999" } else { "#e0e0e0" }, 1.0);
            }
            s.text(ml - 6.0, y + 4.0, label, "end", 12.0, "normal");
        }
        s.raw(&format!(
            "<rect x=\"{ml}\" y=\"{mt}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"#444\"/>"
        ));
        s.text(ml + pw / 2.0, mt + ph + 44.0, x_label, "middle", 13.0, "normal");
        let cy = mt + ph / 2.0;
        s.raw(&format!(
            "<text x=\"16\" y=\"{cy}\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(-90 16 {cy})\" font-family=\"sans-serif\">{}</text>",
            escape(y_label)
        ));
    }
}

/// A legend entry in the right margin: a swatch (a line, a dashed line or a
/// box) and its text, the `i`-th from the top.
fn legend(s: &mut Svg, x: f64, top: f64, i: usize, color: &str, kind: &str, text: &str) {
    let y = top + 12.0 + 18.0 * i as f64;
    match kind {
        "box" => s.raw(&format!(
            "<rect x=\"{x:.2}\" y=\"{:.2}\" width=\"22\" height=\"10\" fill=\"{color}\" fill-opacity=\"0.6\" stroke=\"{color}\"/>",
            y - 9.0
        )),
        "dashed" => s.raw(&format!(
            "<line x1=\"{x:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"{color}\" stroke-width=\"2\" stroke-dasharray=\"5 3\"/>",
            y - 4.0,
            x + 22.0,
            y - 4.0
        )),
        _ => s.line(x, y - 4.0, x + 22.0, y - 4.0, color, 2.5),
    }
    s.text(x + 28.0, y, text, "start", 12.0, "normal");
}

/// A histogram of values with their empirical cumulative distribution (right
/// axis, 0 to 1) and labelled threshold lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// The number of (finite) values.
    pub n: u64,
    /// Their smallest and largest.
    pub range: (f64, f64),
    /// Counts in equal bins over `range` (one bin if every value is equal).
    pub counts: Vec<u64>,
    /// The cumulative fraction `(x, F(x))` at increasing `x`, ending at 1.
    pub cdf: Vec<(f64, f64)>,
    /// Vertical lines `(x, label)`, e.g. a threshold.
    pub thresholds: Vec<(f64, String)>,
}

impl Histogram {
    /// Render as SVG.
    pub fn to_svg(&self) -> String {
        let n = self.n;
        let (lo, hi) = if n > 0 { self.range } else { (0.0, 1.0) };
        // A threshold widens the axis to show its line only as far as the
        // values' own span: one further away would squeeze the values into a
        // sliver, and is named in the legend instead.
        let reach = (hi - lo).max(0.05 * lo.abs().max(hi.abs())).max(1e-12);
        let shown = |t: f64| (lo - reach..=hi + reach).contains(&t);
        let threshold_labels: Vec<String> = (self.thresholds.iter().take(4))
            .map(|(t, label)| match (shown(*t), *t < lo) {
                (true, _) => label.clone(),
                (false, true) => format!("{label} (left of the axis)"),
                (false, false) => format!("{label} (right of the axis)"),
            })
            .collect();
        let labels: Vec<&str> = ["histogram", "cumulative fraction"]
            .into_iter()
            .chain(threshold_labels.iter().map(String::as_str))
            .collect();
        // Right margin: the CDF axis (64 px), then the legend.
        let mr = 64.0 + legend_margin(labels.iter().copied(), 28.0);
        let (w, h) = (620.0 + mr, 480.0);
        let mut s = Svg::new(w, h);
        s.text(
            w / 2.0,
            24.0,
            &self.title,
            "middle",
            title_size(&self.title, w - 20.0),
            "bold",
        );
        let mut x0 = lo;
        let mut x1 = hi;
        for (t, _) in self.thresholds.iter().filter(|(t, _)| shown(*t)) {
            x0 = x0.min(*t);
            x1 = x1.max(*t);
        }
        let counts = if self.counts.is_empty() {
            &[0][..]
        } else {
            &self.counts[..]
        };
        let bins = counts.len();
        let bw = if hi > lo { (hi - lo) / bins as f64 } else { 1.0 };
        let (bin_lo, bin_hi) = if hi > lo { (lo, hi) } else { (lo - 0.5, lo + 0.5) };
        let cmax = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
        let (f, xt, yt) = Frame::new(
            (w, h),
            (72.0, mr, 40.0, 62.0),
            (x0.min(bin_lo), x1.max(bin_hi)),
            (0.0, cmax * 1.05),
        );
        f.axes(&mut s, &xt, &yt, &self.x_label, "cases per bin", true);
        let bwp = if hi > lo { bw } else { bin_hi - bin_lo };
        for (k, &c) in counts.iter().enumerate() {
            let a = bin_lo + k as f64 * bwp;
            let (xa, xb) = (f.sx(a), f.sx(a + bwp));
            let (ya, yb) = (f.sy(c as f64), f.sy(0.0));
            s.raw(&format!(
                "<rect x=\"{xa:.2}\" y=\"{ya:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{}\" fill-opacity=\"0.55\" stroke=\"{}\" stroke-width=\"0.8\"/>",
                (xb - xa).max(0.5),
                yb - ya,
                PALETTE[0],
                PALETTE[0]
            ));
        }
        // The empirical CDF on the right axis, exact at each point of `cdf`.
        let right = f.ml + f.pw;
        let fractions = [0.0, 0.25, 0.5, 0.75, 1.0];
        for (&p, label) in fractions.iter().zip(tick_labels(&fractions)) {
            let y = f.mt + f.ph - p * f.ph;
            s.line(right, y, right + 5.0, y, "#444", 1.0);
            s.text(right + 8.0, y + 4.0, &label, "start", 12.0, "normal");
        }
        let cy = f.mt + f.ph / 2.0;
        let rx = right + 44.0;
        s.raw(&format!(
            "<text x=\"{rx}\" y=\"{cy}\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(90 {rx} {cy})\" font-family=\"sans-serif\">cumulative fraction</text>"
        ));
        if let Some(&(first, _)) = self.cdf.first() {
            let mut d = format!("M{:.2},{:.2} ", f.sx(first.min(lo)), f.mt + f.ph);
            for &(x, p) in &self.cdf {
                let _ = write!(d, "L{:.2},{:.2} ", f.sx(x), f.mt + f.ph - p * f.ph);
            }
            s.raw(&format!(
                "<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.8\"/>",
                d.trim_end(),
                PALETTE[1]
            ));
        }
        let lx = right + 64.0;
        legend(&mut s, lx, f.mt, 0, PALETTE[0], "box", "histogram");
        legend(&mut s, lx, f.mt, 1, PALETTE[1], "line", "cumulative fraction");
        for (i, ((t, _), label)) in self.thresholds.iter().zip(&threshold_labels).enumerate() {
            let color = PALETTE[2 + i];
            if shown(*t) {
                let x = f.sx(*t);
                s.raw(&format!(
                    "<line x1=\"{x:.2}\" y1=\"{}\" x2=\"{x:.2}\" y2=\"{}\" stroke=\"{color}\" stroke-width=\"2\" stroke-dasharray=\"5 3\"/>",
                    f.mt,
                    f.mt + f.ph
                ));
            }
            legend(&mut s, lx, f.mt, 2 + i, color, "dashed", label);
        }
        if n == 0 {
            let (cx, cy) = (f.ml + f.pw / 2.0, f.mt + f.ph / 2.0);
            s.text(cx, cy, "no case has a value", "middle", 14.0, "normal");
        }
        s.finish()
    }
}

/// Sequential colour scale (viridis, five stops, linear between them) for `t` in [0, 1].
fn viridis(t: f64) -> String {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * 4.0;
    let k = (x.floor() as usize).min(3);
    let u = x - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let c = |p: f64, q: f64| (p + (q - p) * u).round() as u8;
    format!("#{:02x}{:02x}{:02x}", c(a.0, b.0), c(a.1, b.1), c(a.2, b.2))
}

/// A heat map of a value over a two-parameter grid, with a colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Label of the colour bar with unit.
    pub value_label: String,
    /// Grid values along x, ascending.
    pub xs: Vec<f64>,
    /// Grid values along y, ascending.
    pub ys: Vec<f64>,
    /// `z[iy][ix]`; non-finite: no value (drawn grey, with a "no value" key).
    pub z: Vec<Vec<f64>>,
}

impl HeatMap {
    /// Render as SVG: one cell of the same size per grid point, labelled
    /// with its value. Grids are often uneven (a geometric series of radii):
    /// cells sized by the spacing of their values hid the small ones and
    /// crowded their labels.
    pub fn to_svg(&self) -> String {
        let (w, h) = (820.0, 560.0);
        let mut s = Svg::new(w, h);
        s.text(
            w / 2.0 - 70.0,
            24.0,
            &self.title,
            "middle",
            title_size(&self.title, w - 20.0),
            "bold",
        );
        let (nx, ny) = (self.xs.len().max(1), self.ys.len().max(1));
        let (f, _, _) = Frame::new((w, h), (80.0, 200.0, 40.0, 62.0), (0.0, 1.0), (0.0, 1.0));
        // Index coordinates: cell i spans i ± 0.5.
        let f = Frame {
            x: (-0.5, nx as f64 - 0.5),
            y: (-0.5, ny as f64 - 0.5),
            ..f
        };
        let finite = self.z.iter().flatten().copied().filter(|v| v.is_finite());
        let (zmin, zmax) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let span = if zmax > zmin { zmax - zmin } else { 1.0 };
        let mut missing = false;
        for (iy, row) in self.z.iter().enumerate().take(self.ys.len()) {
            for (ix, &v) in row.iter().enumerate().take(self.xs.len()) {
                let (xa, xb) = (f.sx(ix as f64 - 0.5), f.sx(ix as f64 + 0.5));
                let (ya, yb) = (f.sy(iy as f64 + 0.5), f.sy(iy as f64 - 0.5));
                let fill = if v.is_finite() {
                    viridis((v - zmin) / span)
                } else {
                    missing = true;
                    "#cccccc".into()
                };
                s.raw(&format!(
                    "<rect x=\"{xa:.2}\" y=\"{ya:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{fill}\"/>",
                    xb - xa,
                    yb - ya
                ));
            }
        }
        // Every k-th grid value labelled, k as small as lets the labels stand
        // apart (12 px font: about 7 px a character, 14 px a line).
        let ticks = |g: &[f64], room: f64, size_of: &dyn Fn(&str) -> f64| -> Vec<(f64, String)> {
            let labels = tick_labels(g);
            let widest = labels.iter().map(|l| size_of(l)).fold(0.0, f64::max);
            let step = ((g.len() as f64 * widest / room).ceil() as usize).max(1);
            labels
                .into_iter()
                .enumerate()
                .step_by(step)
                .map(|(i, l)| (i as f64, l))
                .collect()
        };
        let xt = ticks(&self.xs, f.pw, &|l| 7.0 * l.chars().count() as f64 + 12.0);
        let yt = ticks(&self.ys, f.ph, &|_| 18.0);
        f.axes_labelled(&mut s, &xt, &yt, (&self.x_label, &self.y_label), false);
        if missing {
            let (x, y) = (f.ml + f.pw + 24.0, f.mt + f.ph + 14.0);
            s.raw(&format!(
                "<rect x=\"{x:.2}\" y=\"{y:.2}\" width=\"18\" height=\"12\" fill=\"#cccccc\" stroke=\"#444\"/>"
            ));
            s.text(x + 24.0, y + 10.0, "no value", "start", 12.0, "normal");
        }
        // Colour bar.
        let (bx, bw) = (f.ml + f.pw + 24.0, 18.0);
        for k in 0..50 {
            let t0 = k as f64 / 50.0;
            let y = f.mt + f.ph * (1.0 - t0 - 0.02);
            s.raw(&format!(
                "<rect x=\"{bx:.2}\" y=\"{y:.2}\" width=\"{bw}\" height=\"{:.2}\" fill=\"{}\"/>",
                f.ph / 50.0 + 0.5,
                viridis(t0 + 0.01)
            ));
        }
        s.raw(&format!(
            "<rect x=\"{bx:.2}\" y=\"{:.2}\" width=\"{bw}\" height=\"{:.2}\" fill=\"none\" stroke=\"#444\"/>",
            f.mt, f.ph
        ));
        if zmax >= zmin {
            let ticks = nice_ticks(zmin, zmax.max(zmin + 1e-12), 5);
            for (&t, label) in ticks.iter().zip(tick_labels(&ticks)) {
                let y = f.mt + f.ph * (1.0 - (t - zmin) / span);
                s.line(bx + bw, y, bx + bw + 4.0, y, "#444", 1.0);
                s.text(bx + bw + 7.0, y + 4.0, &label, "start", 12.0, "normal");
            }
        }
        let cx = bx + bw + 76.0;
        let cy = f.mt + f.ph / 2.0;
        s.raw(&format!(
            "<text x=\"{cx}\" y=\"{cy}\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(90 {cx} {cy})\" font-family=\"sans-serif\">{}</text>",
            escape(&self.value_label)
        ));
        s.finish()
    }
}

/// Horizontal bars, one group per category (a tornado chart when sorted by size).
#[derive(Debug, Clone, PartialEq)]
pub struct BarChart {
    /// Title.
    pub title: String,
    /// Label of the value axis with unit.
    pub x_label: String,
    /// Category names, top to bottom.
    pub categories: Vec<String>,
    /// The series (at most six are drawn).
    pub series: Vec<Bars>,
}

/// One series of a [`BarChart`].
#[derive(Debug, Clone, PartialEq)]
pub struct Bars {
    /// Legend name.
    pub name: String,
    /// One value per category (non-finite: no bar).
    pub values: Vec<f64>,
    /// An interval per category, drawn as a whisker.
    pub intervals: Option<Vec<(f64, f64)>>,
}

impl BarChart {
    /// Render as SVG (at most six series are drawn).
    pub fn to_svg(&self) -> String {
        let label_w = self.categories.iter().map(|c| c.chars().count()).max().unwrap_or(4) as f64 * 7.0 + 16.0;
        let ml = label_w.clamp(80.0, 320.0);
        let series: Vec<_> = self.series.iter().take(6).collect();
        let ns = series.len().max(1) as f64;
        let group_h = (14.0 * ns + 12.0).max(26.0);
        let mr = legend_margin(series.iter().map(|s| s.name.as_str()), 14.0);
        let w = (ml + 360.0 + mr).max(860.0);
        let h = (40.0 + 62.0 + group_h * self.categories.len().max(1) as f64).max(240.0);
        let mut s = Svg::new(w, h);
        s.text(
            w / 2.0,
            24.0,
            &self.title,
            "middle",
            title_size(&self.title, w - 20.0),
            "bold",
        );
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for b in &series {
            for x in b
                .values
                .iter()
                .chain(b.intervals.iter().flatten().flat_map(|(a, b)| [a, b]))
            {
                if x.is_finite() {
                    lo = lo.min(*x);
                    hi = hi.max(*x);
                }
            }
        }
        // Coefficients and indices within [−1, 1] share that scale (plots comparable
        // at a glance); beyond it, the data's range.
        if lo >= -1.0 && hi <= 1.0 {
            (lo, hi) = (
                if lo < 0.0 { -1.0 } else { 0.0 },
                if hi > 0.0 || lo >= 0.0 { 1.0 } else { 0.0 },
            );
        } else {
            let pad = 0.05 * (hi - lo);
            (lo, hi) = (lo - pad * f64::from(u8::from(lo < 0.0)), hi + pad);
        }
        let (f, xt, _) = Frame::new((w, h), (ml, mr, 40.0, 62.0), (lo, hi), (0.0, 1.0));
        let f = Frame { y: (0.0, 1.0), ..f };
        f.axes(&mut s, &xt, &[], &self.x_label, "", true);
        let x0 = f.sx(0.0);
        s.line(x0, f.mt, x0, f.mt + f.ph, "#444", 1.0);
        let cat_h = f.ph / self.categories.len().max(1) as f64;
        let bar_h = ((cat_h - 10.0) / ns).clamp(3.0, 16.0);
        for (c, name) in self.categories.iter().enumerate() {
            let top = f.mt + c as f64 * cat_h + 0.5 * (cat_h - bar_h * ns);
            s.text(
                f.ml - 8.0,
                f.mt + (c as f64 + 0.5) * cat_h + 4.0,
                name,
                "end",
                12.0,
                "normal",
            );
            // A category no series has a value for (an input the fit could not
            // separate) says so rather than leaving an empty row.
            if series.iter().all(|b| !b.values.get(c).is_some_and(|x| x.is_finite())) {
                let y = f.mt + (c as f64 + 0.5) * cat_h + 4.0;
                s.text(x0 + 6.0, y, "no value", "start", 12.0, "normal");
                continue;
            }
            for (k, b) in series.iter().enumerate() {
                let (v, ci) = (&b.values, &b.intervals);
                let color = PALETTE[k];
                let y = top + k as f64 * bar_h;
                let Some(&x) = v.get(c).filter(|x| x.is_finite()) else {
                    continue;
                };
                let (xa, xb) = (f.sx(x.min(0.0)), f.sx(x.max(0.0)));
                s.raw(&format!(
                    "<rect x=\"{xa:.2}\" y=\"{y:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{color}\" fill-opacity=\"0.75\"/>",
                    (xb - xa).max(0.5),
                    bar_h - 1.0
                ));
                if let Some(&(a, b)) = ci.as_ref().and_then(|ci| ci.get(c)) {
                    if a.is_finite() && b.is_finite() {
                        let ym = y + 0.5 * (bar_h - 1.0);
                        s.line(f.sx(a), ym, f.sx(b), ym, "#222", 1.2);
                        s.line(f.sx(a), ym - 3.0, f.sx(a), ym + 3.0, "#222", 1.2);
                        s.line(f.sx(b), ym - 3.0, f.sx(b), ym + 3.0, "#222", 1.2);
                    }
                }
            }
        }
        for (k, b) in series.iter().enumerate() {
            legend(&mut s, f.ml + f.pw + 14.0, f.mt, k, PALETTE[k], "box", &b.name);
        }
        s.finish()
    }
}

/// A minimal SVG document builder for plots and drawings.
#[derive(Debug, Clone)]
pub struct Svg {
    body: String,
    w: f64,
    h: f64,
}

impl Svg {
    /// A blank white canvas of `w × h` px.
    pub fn new(w: f64, h: f64) -> Self {
        Svg {
            body: String::new(),
            w,
            h,
        }
    }

    /// Append raw SVG markup.
    pub fn raw(&mut self, s: &str) {
        self.body.push_str(s);
        self.body.push('\n');
    }

    /// A line segment.
    pub fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, color: &str, width: f64) {
        self.raw(&format!(
            "<line x1=\"{x1:.2}\" y1=\"{y1:.2}\" x2=\"{x2:.2}\" y2=\"{y2:.2}\" stroke=\"{color}\" stroke-width=\"{width}\"/>"
        ));
    }

    /// A filled circle.
    pub fn circle(&mut self, cx: f64, cy: f64, r: f64, color: &str) {
        self.raw(&format!(
            "<circle cx=\"{cx:.2}\" cy=\"{cy:.2}\" r=\"{r:.2}\" fill=\"{color}\"/>"
        ));
    }

    /// A closed polygon.
    pub fn polygon(&mut self, pts: &[(f64, f64)], fill: &str, stroke: &str) {
        let p: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
        self.raw(&format!(
            "<polygon points=\"{}\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"1.5\"/>",
            p.join(" ")
        ));
    }

    /// An open polyline.
    pub fn polyline(&mut self, pts: &[(f64, f64)], stroke: &str, width: f64) {
        let p: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
        self.raw(&format!(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{stroke}\" stroke-width=\"{width}\"/>",
            p.join(" ")
        ));
    }

    /// Text; `anchor` is `start`, `middle` or `end`.
    pub fn text(&mut self, x: f64, y: f64, text: &str, anchor: &str, size: f64, weight: &str) {
        self.raw(&format!(
            "<text x=\"{x:.2}\" y=\"{y:.2}\" font-size=\"{size}\" font-weight=\"{weight}\" text-anchor=\"{anchor}\" font-family=\"sans-serif\">{}</text>",
            escape(text)
        ));
    }

    /// Text with a white halo, legible where it crosses a drawn shape (a
    /// label beside a marker on a picture).
    pub fn halo_text(&mut self, x: f64, y: f64, text: &str, anchor: &str, size: f64, weight: &str) {
        self.raw(&format!(
            "<text x=\"{x:.2}\" y=\"{y:.2}\" font-size=\"{size}\" font-weight=\"{weight}\" text-anchor=\"{anchor}\" font-family=\"sans-serif\" paint-order=\"stroke\" stroke=\"white\" stroke-width=\"4\" stroke-linejoin=\"round\">{}</text>",
            escape(text)
        ));
    }

    /// The finished document.
    pub fn finish(self) -> String {
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{}</svg>\n",
            self.body,
            w = self.w,
            h = self.h
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice() {
        assert_eq!(nice_ticks(0.0, 10.0, 5), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = nice_ticks(-3.3, 47.0, 6);
        assert!(t.first().unwrap() <= &0.0 && t.last().unwrap() >= &40.0);
    }

    /// One notation per axis: "80000" beside "1.00e5" reads as a change of scale.
    #[test]
    fn an_axis_labels_its_ticks_in_one_notation() {
        assert_eq!(
            tick_labels(&[80000.0, 100000.0, 120000.0]),
            ["8.00e4", "1.00e5", "1.20e5"]
        );
        assert_eq!(tick_labels(&[0.0, 0.25, 0.5, 1.0]), ["0", "0.25", "0.5", "1"]);
        assert_eq!(tick_labels(&[0.0, 0.0005, 0.001]), ["0.00e0", "5.00e-4", "1.00e-3"]);
    }

    /// A single value (one case) sits in the middle of its axes, not in a corner.
    #[test]
    fn a_single_point_is_centred() {
        assert_eq!(centred_if_flat(1.0, 2.0), (1.0, 2.0));
        let (lo, hi) = centred_if_flat(42.25, 42.25);
        assert!((0.5 * (lo + hi) - 42.25).abs() < 1e-12 && hi - lo > 1.0);
        assert_eq!(centred_if_flat(0.0, 0.0), (-0.5, 0.5));
        let mut plot = LinePlot::new("one case", "x (m)", "y (deg)")
            .with_series(Series::new("cases", vec![(0.9, 42.25)]).markers());
        plot.include_zero = false;
        let svg = plot.to_svg();
        let attr = |circle: &str, name: &str| -> f64 {
            let v = circle.split(&format!("{name}=\"")).nth(1).unwrap();
            v[..v.find('"').unwrap()].parse().unwrap()
        };
        // The plot area is 72–(w − 230) px wide and 40–(h − 56) px high; the
        // legend's marker lies right of it.
        let (w, h) = plot.size;
        let (mx, my) = (0.5 * (72.0 + w - 230.0), 0.5 * (40.0 + h - 56.0));
        let point = svg
            .split("<circle")
            .skip(1)
            .find(|c| attr(c, "cx") < w - 230.0)
            .unwrap();
        assert!(
            (attr(point, "cx") - mx).abs() < 0.1 * w && (attr(point, "cy") - my).abs() < 0.1 * h,
            "{point}"
        );
    }

    fn histogram(n: u64, thresholds: Vec<(f64, String)>) -> String {
        Histogram {
            title: "t".into(),
            x_label: "E (J)".into(),
            n,
            range: if n > 0 { (13_000.0, 140_000.0) } else { (0.0, 0.0) },
            counts: if n > 0 { vec![3, 5, 2] } else { Vec::new() },
            cdf: if n > 0 {
                vec![(13_000.0, 0.3), (140_000.0, 1.0)]
            } else {
                Vec::new()
            },
            thresholds,
        }
        .to_svg()
    }

    /// A threshold far from the values is named in the legend instead of
    /// squeezing them into a sliver; one near them gets its line.
    #[test]
    fn a_far_threshold_does_not_stretch_the_axis() {
        // The legend's swatch is dashed too: a drawn threshold makes two.
        let dashes = |svg: &str| svg.matches("stroke-dasharray").count();
        let far = histogram(10, vec![(-1e6, "P(> -1e6) = 1".into())]);
        assert!(
            far.contains("P(&gt; -1e6) = 1 (left of the axis)") && dashes(&far) == 1,
            "{far}"
        );
        let near = histogram(10, vec![(8260.0, "P(> 8260) = 1".into())]);
        assert!(!near.contains("of the axis") && dashes(&near) == 2, "{near}");
    }

    #[test]
    fn an_empty_histogram_says_so() {
        assert!(histogram(0, Vec::new()).contains("no case has a value"));
        assert!(!histogram(10, Vec::new()).contains("no case has a value"));
    }

    /// Uneven grid values get cells of one size, and a cell without a value a key.
    #[test]
    fn heat_map_cells_are_even_and_missing_ones_are_keyed() {
        let map = HeatMap {
            title: "v".into(),
            x_label: "slope (deg)".into(),
            y_label: "radius (m)".into(),
            value_label: "v (km/h)".into(),
            xs: vec![0.0, 10.0, 25.0, 45.0],
            ys: vec![2.0, 4.4721, 10.0, 22.3607, 50.0],
            z: (0..5)
                .map(|i| (0..4).map(|j| if j == 3 { f64::NAN } else { (i + j) as f64 }).collect())
                .collect(),
        }
        .to_svg();
        let widths: Vec<f64> = map
            .split("<rect ")
            .filter(|r| r.contains("fill=\"#") && !r.contains("fill=\"none\"") && r.contains("height"))
            .filter_map(|r| r.split("width=\"").nth(1).and_then(|v| v[..v.find('"')?].parse().ok()))
            .filter(|w: &f64| *w > 50.0)
            .collect();
        assert_eq!(widths.len(), 20, "one cell per grid point");
        assert!(widths.iter().all(|w| (w - widths[0]).abs() < 1e-6), "{widths:?}");
        assert!(map.contains(">no value<"));
        for label in ["2", "4.4721", "10", "22.3607", "50"] {
            assert!(map.contains(&format!(">{label}<")), "{label}");
        }
    }

    /// An input without a coefficient (no fit) says so in its row.
    #[test]
    fn a_bar_chart_row_without_values_says_so() {
        let chart = BarChart {
            title: "s".into(),
            x_label: "β".into(),
            categories: vec!["a".into(), "b".into()],
            series: vec![Bars {
                name: "SRC".into(),
                values: vec![0.5, f64::NAN],
                intervals: None,
            }],
        }
        .to_svg();
        assert_eq!(chart.matches(">no value<").count(), 1);
    }

    #[test]
    fn polar_plot_renders() {
        let pts: Vec<(f64, f64)> = (0..360)
            .map(|a| (a as f64, 40.0 + 5.0 * (a as f64).to_radians().cos()))
            .collect();
        let svg = PolarPlot::new("critical slope", "slope (deg)")
            .with_series(Series::new("s", pts))
            .to_svg();
        assert!(svg.contains("<path") && svg.ends_with("</svg>\n"));
    }
}
