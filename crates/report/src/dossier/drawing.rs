//! The tractor drawn to scale: a side view and a rear view with the CoG marked.

use overturn_model::{RunningGear, Tracks, Tractor, Wheels};

use crate::svg::Svg;

/// Screen frame of one view: metres to pixels, y down.
struct Frame {
    /// Screen x of the view's horizontal coordinate 0.
    ox: f64,
    /// Screen y of the ground.
    oy: f64,
    /// Pixels per metre.
    s: f64,
    /// +1: horizontal coordinate to the right; −1: to the left.
    dir: f64,
}

impl Frame {
    fn p(&self, u: f64, z: f64) -> (f64, f64) {
        (self.ox + self.dir * u * self.s, self.oy - z * self.s)
    }
}

/// The CoG symbol: a circle with two filled quadrants.
fn cog_symbol(svg: &mut Svg, (x, y): (f64, f64), label: &str, right: bool) {
    let r = 7.0;
    svg.raw(&format!(
        "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{r}\" fill=\"white\" stroke=\"#b00020\" stroke-width=\"1.5\"/>"
    ));
    svg.raw(&format!(
        "<path d=\"M{x:.2},{y:.2} L{:.2},{y:.2} A{r},{r} 0 0 0 {x:.2},{:.2} Z M{x:.2},{y:.2} L{:.2},{y:.2} A{r},{r} 0 0 0 {x:.2},{:.2} Z\" fill=\"#b00020\"/>",
        x + r,
        y - r,
        x - r,
        y + r
    ));
    let (tx, anchor) = if right { (x + 12.0, "start") } else { (x - 12.0, "end") };
    svg.halo_text(tx, y - 8.0, label, anchor, 12.0, "bold");
}

fn dashed_rect(svg: &mut Svg, a: (f64, f64), b: (f64, f64)) {
    svg.raw(&format!(
        "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"none\" stroke=\"#888\" stroke-dasharray=\"5 4\"/>",
        a.0.min(b.0),
        a.1.min(b.1),
        (b.0 - a.0).abs(),
        (b.1 - a.1).abs()
    ));
}

/// A horizontal dimension line with its label below (or above with `above`).
fn dimension(svg: &mut Svg, x1: f64, x2: f64, y: f64, label: &str, above: bool) {
    svg.line(x1, y, x2, y, "#333", 1.0);
    for x in [x1, x2] {
        svg.line(x, y - 4.0, x, y + 4.0, "#333", 1.0);
    }
    let ty = if above { y - 6.0 } else { y + 14.0 };
    svg.text(0.5 * (x1 + x2), ty, label, "middle", 11.0, "normal");
}

/// A vertical dimension line with its label beside it.
fn vdimension(svg: &mut Svg, x: f64, y1: f64, y2: f64, label: &str) {
    svg.line(x, y1, x, y2, "#333", 1.0);
    for y in [y1, y2] {
        svg.line(x - 4.0, y, x + 4.0, y, "#333", 1.0);
    }
    let ym = 0.5 * (y1 + y2);
    svg.raw(&format!(
        "<text x=\"{:.2}\" y=\"{ym:.2}\" font-size=\"11\" text-anchor=\"middle\" transform=\"rotate(-90 {:.2} {ym:.2})\" font-family=\"sans-serif\">{}</text>",
        x - 6.0,
        x - 6.0,
        crate::svg::escape(label)
    ));
}

fn m(v: f64) -> String {
    format!("{v:.2} m")
}

/// The scale both views share, pixels per metre, and the canvas height.
fn scale(t: &Tractor) -> (f64, f64) {
    let e = &t.envelope;
    let s = (620.0 / (e.x_max() - e.x_min()).max(0.1)).min(300.0 / e.height.max(0.1));
    (s, TOP + e.height * s + 14.0 + 74.0)
}

const TOP: f64 = 46.0;
const PAD: f64 = 50.0;

fn scale_bar(svg: &mut Svg, s: f64, height_px: f64) {
    let y = height_px - 16.0;
    svg.line(PAD, y, PAD + s, y, "#000", 3.0);
    svg.line(PAD, y - 5.0, PAD, y + 5.0, "#000", 1.5);
    svg.line(PAD + s, y - 5.0, PAD + s, y + 5.0, "#000", 1.5);
    svg.text(PAD + s + 8.0, y + 4.0, "1 m", "start", 12.0, "normal");
}

/// The wheels in both views, with the wheelbase and the rear track.
fn draw_wheels(svg: &mut Svg, rsvg: &mut Svg, side: &Frame, rear: &Frame, ground: f64, w: &Wheels, rim: Option<f64>) {
    let s = side.s;
    for (x, tyre) in [(0.0, &w.rear_tyre), (w.wheelbase, &w.front_tyre)] {
        let c = side.p(x, tyre.radius);
        svg.raw(&format!(
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{:.2}\" fill=\"#333\" stroke=\"#111\"/>",
            c.0,
            c.1,
            tyre.radius * s
        ));
        let rr = rim.unwrap_or(0.55 * tyre.radius).min(0.9 * tyre.radius);
        svg.raw(&format!(
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{:.2}\" fill=\"#c8c8c8\" stroke=\"#111\"/>",
            c.0,
            c.1,
            rr * s
        ));
    }
    let (a, b) = (side.p(0.0, 0.0), side.p(w.wheelbase, 0.0));
    dimension(
        svg,
        a.0,
        b.0,
        ground + 16.0,
        &format!("wheelbase {}", m(w.wheelbase)),
        false,
    );
    // Rear view: the front tyres behind the rear ones, dashed.
    for (track, tyre, solid) in [
        (w.front_track, &w.front_tyre, false),
        (w.rear_track, &w.rear_tyre, true),
    ] {
        for sign in [-1.0, 1.0] {
            let y = sign * 0.5 * track;
            let a = rear.p(y - 0.5 * tyre.width, 0.0);
            let b = rear.p(y + 0.5 * tyre.width, 2.0 * tyre.radius);
            if solid {
                rsvg.raw(&format!(
                    "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" rx=\"4\" fill=\"#333\" stroke=\"#111\"/>",
                    a.0.min(b.0),
                    b.1,
                    (b.0 - a.0).abs(),
                    a.1 - b.1
                ));
            } else {
                dashed_rect(rsvg, a, b);
            }
        }
    }
    let (a, b) = (rear.p(0.5 * w.rear_track, 0.0), rear.p(-0.5 * w.rear_track, 0.0));
    dimension(
        rsvg,
        a.0,
        b.0,
        ground + 16.0,
        &format!("rear track {}", m(w.rear_track)),
        false,
    );
}

/// The tracks in both views, with their ground length and the gauge.
fn draw_tracks(svg: &mut Svg, rsvg: &mut Svg, side: &Frame, rear: &Frame, ground: f64, tr: &Tracks) {
    let (hs, hi, lc) = (tr.sprocket_height, tr.idler_height, tr.contact_length);
    let mut pts = Vec::new();
    for k in 0..=12 {
        let a = std::f64::consts::PI * (0.5 - k as f64 / 12.0);
        pts.push(side.p(lc + hi * a.cos(), hi + hi * a.sin()));
    }
    for k in 0..=12 {
        let a = std::f64::consts::PI * (1.5 - k as f64 / 12.0);
        pts.push(side.p(hs * a.cos(), hs + hs * a.sin()));
    }
    svg.polygon(&pts, "#333", "#111");
    let (a, b) = (side.p(0.0, 0.0), side.p(lc, 0.0));
    dimension(
        svg,
        a.0,
        b.0,
        ground + 16.0,
        &format!("track on the ground {}", m(lc)),
        false,
    );
    let hgt = 2.0 * hs.max(hi);
    for sign in [-1.0, 1.0] {
        let y = sign * 0.5 * tr.gauge;
        let a = rear.p(y - 0.5 * tr.shoe_width, 0.0);
        let b = rear.p(y + 0.5 * tr.shoe_width, hgt);
        rsvg.raw(&format!(
            "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"#333\" stroke=\"#111\"/>",
            a.0.min(b.0),
            b.1,
            (b.0 - a.0).abs(),
            a.1 - b.1
        ));
    }
    let (a, b) = (rear.p(0.5 * tr.gauge, 0.0), rear.p(-0.5 * tr.gauge, 0.0));
    dimension(rsvg, a.0, b.0, ground + 16.0, &format!("gauge {}", m(tr.gauge)), false);
}

/// Side view (from the right, so forward is to the right: x forward, y to
/// the left) and rear view (from behind, the tractor's left on the left), each its own SVG, at one scale, with the CoG, the main dimensions
/// and a 1 m scale bar.
pub(crate) fn views(t: &Tractor) -> (String, String) {
    let e = &t.envelope;
    let (x_min, x_max) = (e.x_min(), e.x_max());
    let half_w = 0.5 * e.width;
    let (s, height_px) = scale(t);
    let ground = TOP + e.height * s + 14.0;
    let side_w = 2.0 * PAD + (x_max - x_min) * s + 40.0;
    let rear_w = (2.0 * PAD + e.width * s + 120.0).max(300.0);
    let mut svg = Svg::new(side_w, height_px);
    let mut rsvg = Svg::new(rear_w, height_px);
    let side = Frame {
        ox: PAD + 20.0 - x_min * s,
        oy: ground,
        s,
        dir: 1.0,
    };
    let rear_cx = 0.5 * rear_w;
    // Viewed from behind, +y (left) is on the viewer's left.
    let rear = Frame {
        ox: rear_cx,
        oy: ground,
        s,
        dir: -1.0,
    };
    svg.text(PAD, 20.0, "side view (from the right), to scale", "start", 13.0, "bold");
    rsvg.text(
        rear_cx,
        20.0,
        "rear view (from behind), to scale",
        "middle",
        13.0,
        "bold",
    );
    for (v, w) in [(&mut svg, side_w), (&mut rsvg, rear_w)] {
        v.text(
            w - 8.0,
            height_px - 12.0,
            "dashed: the envelope box",
            "end",
            11.0,
            "normal",
        );
    }
    // Ground lines.
    let (g0, g1) = (side.p(x_min - 0.2, 0.0), side.p(x_max + 0.2, 0.0));
    svg.line(g0.0, g0.1, g1.0, g1.1, "#6b4f2a", 2.0);
    let (g0, g1) = (rear.p(half_w + 0.2, 0.0), rear.p(-half_w - 0.2, 0.0));
    rsvg.line(g0.0, g0.1, g1.0, g1.1, "#6b4f2a", 2.0);
    // Envelopes.
    dashed_rect(&mut svg, side.p(x_min, 0.0), side.p(x_max, e.height));
    dashed_rect(&mut rsvg, rear.p(-half_w, 0.0), rear.p(half_w, e.height));
    let rim = t.rollplane.as_ref().and_then(|r| r.rim_radius);
    match &t.gear {
        RunningGear::Wheeled(w) => draw_wheels(&mut svg, &mut rsvg, &side, &rear, ground, w, rim),
        RunningGear::Tracked(tr) => draw_tracks(&mut svg, &mut rsvg, &side, &rear, ground, tr),
    }
    if let Some(a) = &t.front_axle {
        let p = side.p(a.pivot.x, a.pivot.z);
        svg.polygon(
            &[(p.0, p.1 - 6.0), (p.0 - 6.0, p.1 + 5.0), (p.0 + 6.0, p.1 + 5.0)],
            "#f2b01e",
            "#333",
        );
        // On the wheel it stands in front of: a halo keeps it legible.
        svg.halo_text(p.0 + 9.0, p.1 + 14.0, "front axle pivot", "start", 11.0, "normal");
    }
    if let Some(rp) = &t.rollplane {
        if let (Some(h), Some(wd)) = (rp.rops_height, rp.rops_width) {
            for sign in [-1.0, 1.0] {
                let p = rear.p(sign * 0.5 * wd, h);
                rsvg.circle(p.0, p.1, 4.0, "#1f77b4");
            }
            let (a, b) = (rear.p(0.5 * wd, h), rear.p(-0.5 * wd, h));
            rsvg.line(a.0, a.1, b.0, b.1, "#1f77b4", 2.0);
            rsvg.text(
                0.5 * (a.0 + b.0),
                a.1 - 8.0,
                &format!("ROPS corners {}", m(wd)),
                "middle",
                11.0,
                "normal",
            );
        }
    }
    // Overall dimensions.
    let (a, b) = (side.p(x_min, e.height), side.p(x_max, e.height));
    dimension(&mut svg, a.0, b.0, TOP - 8.0, &format!("length {}", m(e.length)), true);
    let (a, b) = (side.p(x_min, 0.0), side.p(x_min, e.height));
    vdimension(&mut svg, a.0 - 12.0, a.1, b.1, &format!("height {}", m(e.height)));
    let (a, b) = (rear.p(half_w, e.height), rear.p(-half_w, e.height));
    dimension(&mut rsvg, a.0, b.0, TOP - 8.0, &format!("width {}", m(e.width)), true);
    // CoG.
    cog_symbol(
        &mut svg,
        side.p(t.cog.x, t.cog.z),
        &format!("CoG x {:.2}, z {:.2}", t.cog.x, t.cog.z),
        true,
    );
    cog_symbol(
        &mut rsvg,
        rear.p(t.cog.y, t.cog.z),
        &format!("CoG y {:.2}", t.cog.y),
        true,
    );
    scale_bar(&mut svg, s, height_px);
    scale_bar(&mut rsvg, s, height_px);
    (svg.finish(), rsvg.finish())
}
