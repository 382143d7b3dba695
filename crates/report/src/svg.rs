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

fn fmt_tick(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.2e}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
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
        }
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
        let (ml, mr, mt, mb) = (72.0, 230.0, 40.0, 56.0);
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
        if x1 - x0 < 1e-12 {
            x1 = x0 + 1.0;
        }
        if y1 - y0 < 1e-12 {
            y1 = y0 + 1.0;
        }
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
        for &t in &xt {
            let x = sx(t);
            s.line(x, mt, x, mt + ph, "#e0e0e0", 1.0);
            s.text(x, mt + ph + 18.0, &fmt_tick(t), "middle", 12.0, "normal");
        }
        for &t in &yt {
            let y = sy(t);
            s.line(ml, y, ml + pw, y, if t == 0.0 { "#999" } else { "#e0e0e0" }, 1.0);
            s.text(ml - 6.0, y + 4.0, &fmt_tick(t), "end", 12.0, "normal");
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
            match dash.filter(|_| !ser.markers) {
                Some(d) => s.raw(&format!(
                    "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"{color}\" stroke-width=\"2.5\" stroke-dasharray=\"{d}\"/>",
                    ml + pw + 12.0,
                    ly - 4.0,
                    ml + pw + 34.0,
                    ly - 4.0
                )),
                None => s.line(ml + pw + 12.0, ly - 4.0, ml + pw + 34.0, ly - 4.0, color, 2.5),
            }
            s.text(ml + pw + 40.0, ly, &ser.name, "start", 12.0, "normal");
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
        for &t in ticks.iter().filter(|t| **t > 0.0) {
            s.raw(&format!(
                "<circle cx=\"{cx}\" cy=\"{cy}\" r=\"{:.2}\" fill=\"none\" stroke=\"#ddd\"/>",
                t / rmax * r
            ));
            s.text(cx + 4.0, cy - t / rmax * r - 3.0, &fmt_tick(t), "start", 11.0, "normal");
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
