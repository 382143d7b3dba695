//! The sections of the report page: the tractor, each analysis's key numbers,
//! measured against computed, methods and energy audits.

use std::fmt::Write;

use overturn_model::{RunningGear, STANDARD_GRAVITY};

use super::html::{anchor, figure, table};
use super::{AnalysisDoc, Dossier, Entry, ReportDoc};
use crate::svg::escape;
use crate::text::sig;

fn n(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "—".into()
    }
}

fn o(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |v| n(v, digits))
}

fn row(cells: &[&str]) -> Vec<String> {
    cells.iter().map(|c| escape(c)).collect()
}

fn kv(rows: &mut Vec<Vec<String>>, k: &str, v: String, unit: &str) {
    rows.push(vec![escape(k), escape(&v), escape(unit)]);
}

/// The tractor: dimensions, mass, CoG, axle loads and the drawing.
pub(crate) fn tractor(out: &mut String, d: &Dossier<'_>) {
    let t = d.tractor;
    let c = &d.check;
    let mut rows = Vec::new();
    kv(&mut rows, "name", t.name.clone(), "");
    kv(&mut rows, "running gear", c.kind.into(), "");
    kv(&mut rows, "mass", sig(c.mass_kg, 3), "kg");
    kv(
        &mut rows,
        "centre of gravity x, y, z",
        format!("{}, {}, {}", n(c.cog_m[0], 3), n(c.cog_m[1], 3), n(c.cog_m[2], 3)),
        "m",
    );
    // A tracked tractor has no axles: its weight is split between the ends
    // of the track contact.
    let (front, rear) = match &t.gear {
        RunningGear::Wheeled(_) => ("front axle load", "rear axle load"),
        RunningGear::Tracked(_) => (
            "load at the front end of the track contact",
            "load at the rear end of the track contact",
        ),
    };
    kv(
        &mut rows,
        front,
        format!(
            "{} ({} % of the weight)",
            sig(c.front_axle_load_n, 3),
            n(100.0 * c.front_axle_load_fraction, 1)
        ),
        "N",
    );
    kv(
        &mut rows,
        rear,
        format!(
            "{} ({} %)",
            sig(c.rear_axle_load_n, 3),
            n(100.0 * (1.0 - c.front_axle_load_fraction), 1)
        ),
        "N",
    );
    kv(
        &mut rows,
        "share on the left side",
        n(100.0 * c.left_load_fraction, 1),
        "%",
    );
    let e = &t.envelope;
    kv(
        &mut rows,
        "length × width × height",
        format!("{} × {} × {}", n(e.length, 3), n(e.width, 3), n(e.height, 3)),
        "m",
    );
    match &t.gear {
        RunningGear::Wheeled(w) => {
            kv(&mut rows, "wheelbase", n(w.wheelbase, 3), "m");
            kv(
                &mut rows,
                "front / rear track",
                format!("{} / {}", n(w.front_track, 3), n(w.rear_track, 3)),
                "m",
            );
            kv(
                &mut rows,
                "front / rear tyre radius",
                format!("{} / {}", n(w.front_tyre.radius, 3), n(w.rear_tyre.radius, 3)),
                "m",
            );
            kv(&mut rows, "steering lock", n(w.max_steer.to_degrees(), 1), "°");
        }
        RunningGear::Tracked(tr) => {
            kv(&mut rows, "track gauge", n(tr.gauge, 3), "m");
            kv(&mut rows, "track length on the ground", n(tr.contact_length, 3), "m");
            kv(&mut rows, "shoe width", n(tr.shoe_width, 3), "m");
        }
    }
    if let Some(a) = &t.front_axle {
        kv(
            &mut rows,
            "pivoting front axle: pivot height, stop",
            format!("{}, ±{}°", n(a.pivot.z, 3), n(a.limit.to_degrees(), 1)),
            "m",
        );
    }
    kv(
        &mut rows,
        "roll, pitch, yaw inertia about the CoG",
        format!(
            "{}, {}, {}",
            sig(c.inertia_kg_m2[0][0], 3),
            sig(c.inertia_kg_m2[1][1], 3),
            sig(c.inertia_kg_m2[2][2], 3)
        ),
        "kg·m²",
    );
    kv(&mut rows, "inertia from", c.inertia_source.clone(), "");
    kv(
        &mut rows,
        "CoG inside the support polygon by",
        n(c.cog_margin_in_support_polygon_m, 3),
        "m",
    );
    if let Some(b) = &c.ballast {
        kv(&mut rows, "solved ballast", n(b.mass_kg, 1), "kg");
    }
    table(out, &["", "value", "unit"], &rows);
    let (side, rear) = super::drawing::views(t);
    out.push_str("<div class=\"plots drawings\">\n");
    figure(out, &side, "side view to scale, CoG marked", false);
    figure(out, &rear, "rear view to scale, CoG marked", false);
    out.push_str("</div>\n");
}

/// The key numbers of one analysis.
pub(crate) fn analysis(out: &mut String, e: &Entry, doc: &AnalysisDoc) {
    let _ = e;
    match doc {
        AnalysisDoc::Static(s) => static_section(out, s),
        AnalysisDoc::Turn(t) => turn_section(out, t),
        AnalysisDoc::Backward(b) => backward_section(out, b),
        AnalysisDoc::Tilt(t) => tilt_section(out, t),
        AnalysisDoc::Drive(dr) => drive_section(out, dr),
        AnalysisDoc::Handling(h) => handling_section(out, h),
        AnalysisDoc::Impact(i) => impact_section(out, i),
    }
}

/// The table of the static stability.
fn static_section(out: &mut String, s: &crate::statics::StaticDoc) {
    let side = |sd: &crate::statics::SideDoc| {
        let g = &sd.general;
        vec![
            format!(
                "{} ({})",
                o(g.first_lift_deg, 2),
                g.first_lift_contact.as_deref().unwrap_or("—")
            ),
            o(g.rear_lift_deg, 2),
            o(g.front_lift_deg, 2),
            o(g.stop_contact_deg, 2),
            format!("<strong>{}</strong>", o(g.overturn_deg, 2)),
            o(sd.classical.as_ref().map(|c| c.falling_angle_deg), 2),
        ]
    };
    let mut rows = Vec::new();
    for (name, sd) in [("right", &s.sides.right), ("left", &s.sides.left)] {
        let mut r = vec![name.to_string()];
        r.extend(side(sd));
        rows.push(r);
    }
    table(
        out,
        &[
            "slope falls to the",
            "first lift, ° (contact)",
            "rear lift, °",
            "front lift, °",
            "axle stop, °",
            "overturn, °",
            "classical falling angle, °",
        ],
        &rows,
    );
    let _ = writeln!(
        out,
        "<p>Longitudinal tipping: facing uphill at {}°, facing downhill at {}°. Tyre compliance: {}.</p>",
        o(s.longitudinal.facing_uphill_deg, 1),
        o(s.longitudinal.facing_downhill_deg, 1),
        if s.method.compliance {
            "included"
        } else {
            "not included (rigid)"
        }
    );
    if let Some(na) = &s.classical_not_applicable {
        let _ = writeln!(out, "<p class=\"muted\">Classical closed forms: {}</p>", escape(na));
    }
}

/// The table of the steady turn.
fn turn_section(out: &mut String, t: &crate::turn::TurnDoc) {
    let rows: Vec<Vec<String>> = [
        ("left (overturns to the right)", &t.directions.left),
        ("right (overturns to the left)", &t.directions.right),
    ]
    .into_iter()
    .map(|(name, d)| {
        vec![
            escape(name),
            o(d.critical_lateral_accel_m_s2, 2),
            o(d.critical_lateral_accel_g, 3),
            o(d.inner_lift_lateral_accel_m_s2, 2),
            o(d.critical_speed_km_h, 1),
        ]
    })
    .collect();
    table(
        out,
        &[
            "turn",
            "critical lateral acceleration, m/s²",
            "in g",
            "inner wheel lifts, m/s²",
            &format!(
                "critical speed at R = {} m, km/h",
                t.radius_m.map_or("—".into(), |r| sig(r, 3))
            ),
        ],
        &rows,
    );
}

/// The table of backward rollover.
fn backward_section(out: &mut String, b: &crate::backward::BackwardDoc) {
    let mut rows = Vec::new();
    kv(
        &mut rows,
        "critical pitch rate",
        n(b.critical_pitch_rate_deg_s, 2),
        "°/s",
    );
    kv(
        &mut rows,
        "balance slope (facing uphill)",
        n(b.balance_slope_deg, 2),
        "°",
    );
    kv(&mut rows, "static rear overturn", o(b.static_rear_overturn_deg, 2), "°");
    kv(
        &mut rows,
        "forward acceleration that unloads the front axle",
        n(b.front_unloading_accel_m_s2, 2),
        "m/s²",
    );
    kv(
        &mut rows,
        &format!(
            "drawbar pull that unloads the front axle (hitch {} m)",
            n(b.drawbar_height_m, 2)
        ),
        sig(b.front_unloading_pull_n, 3),
        "N",
    );
    table(out, &["", "value", "unit"], &rows);
}

/// The table of the tilt-table test.
fn tilt_section(out: &mut String, t: &crate::tilt::TiltDoc) {
    let mut rows = Vec::new();
    for (name, s) in [("right", &t.sides.right), ("left", &t.sides.left)] {
        if let Some(s) = s {
            rows.push(vec![
                name.into(),
                format!(
                    "{} ({})",
                    o(s.lift_off_deg, 2),
                    escape(s.lift_off_contact.as_deref().unwrap_or("—"))
                ),
                o(s.rear_lift_deg, 2),
                o(s.front_lift_deg, 2),
                o(s.stop_contact_deg, 2),
                format!("<strong>{}</strong>", o(s.overturn_deg, 2)),
                o(s.sliding_deg, 2),
                format!("{:.2e}", s.energy_error_fraction),
            ]);
        }
    }
    table(
        out,
        &[
            "table falls to the",
            "first lift-off, ° (group)",
            "rear lift, °",
            "front lift, °",
            "axle stop, °",
            "overturn, °",
            "sliding, °",
            "energy error",
        ],
        &rows,
    );
    let table_motion = match t.ramp_deg_per_s {
        Some(rate) if t.mode == "ramp" => {
            format!("ramp at {}°/s, sampled every {}°", n(rate, 3), n(t.increment_deg, 3))
        }
        _ => format!("increments of {}°", n(t.increment_deg, 3)),
    };
    let _ = writeln!(
        out,
        "<p class=\"muted\">{}; step {} s; contacts: {} preset{}.</p>",
        escape(&table_motion),
        format_args!("{:.3e}", t.step_s),
        escape(&t.contact_model.preset),
        if t.contact_model.file_values {
            ", the file's stiffness where given"
        } else {
            ""
        }
    );
}

/// The table of the drive test.
fn drive_section(out: &mut String, dr: &crate::drive::DriveDoc) {
    let mut rows = Vec::new();
    kv(
        &mut rows,
        &format!("turning radius (path of the {} centre)", dr.fitted),
        o(dr.turning_radius_m, 3),
        "m",
    );
    kv(
        &mut rows,
        "CoG circle radius",
        o(dr.cog_fit.as_ref().map(|f| f.radius_m), 3),
        "m",
    );
    kv(&mut rows, "kinematic radius", o(dr.kinematic_radius_m, 3), "m");
    kv(&mut rows, "yaw rate", n(dr.yaw_rate_deg_s, 2), "°/s");
    kv(
        &mut rows,
        "overturned",
        if dr.overturned { "yes" } else { "no" }.into(),
        "",
    );
    kv(
        &mut rows,
        "energy balance error",
        format!("{:.2e}", dr.energy_error_fraction),
        "of the energy scale",
    );
    table(out, &["", "value", "unit"], &rows);
}

/// The table of one handling run.
fn handling_section(out: &mut String, h: &crate::handling::HandlingDoc) {
    let mut rows = Vec::new();
    kv(&mut rows, "scenario", h.scenario.clone(), "");
    kv(&mut rows, "end", format!("{} at {:.2} s", h.end, h.end_time_s), "");
    kv(
        &mut rows,
        "largest lateral acceleration",
        format!(
            "{} ({} g) at {:.2} s",
            n(h.max_lateral_accel_m_s2, 2),
            n(h.max_lateral_accel_m_s2 / STANDARD_GRAVITY, 3),
            h.max_lateral_accel_time_s
        ),
        "m/s²",
    );
    kv(
        &mut rows,
        "least overturn margin",
        format!(
            "{} at {:.2} s",
            n(h.min_overturn_margin, 3),
            h.min_overturn_margin_time_s
        ),
        "",
    );
    kv(
        &mut rows,
        "inner wheel lifts",
        h.inner_wheel_lift_time_s.map_or("no".into(), |t| {
            format!("{} at {t:.2} s", h.inner_wheel_lift_wheel.as_deref().unwrap_or(""))
        }),
        "",
    );
    kv(
        &mut rows,
        "tips over",
        h.tip_over_time_s.map_or("no".into(), |t| {
            format!("at {t:.2} s ({})", h.tip_over_cause.as_deref().unwrap_or(""))
        }),
        "",
    );
    if let Some(dist) = h.braking_distance_m {
        kv(
            &mut rows,
            "braking distance, time",
            format!("{} m, {} s", n(dist, 2), o(h.braking_time_s, 2)),
            "",
        );
    }
    kv(&mut rows, "largest speed", n(h.max_speed_m_s, 2), "m/s");
    table(out, &["", "value", "unit"], &rows);
}

/// The table of one impact run.
fn impact_section(out: &mut String, i: &crate::impact::ImpactDoc) {
    let mut rows = Vec::new();
    kv(&mut rows, "scenario", i.scenario.clone(), "");
    kv(&mut rows, "rolls to the", i.roll_to.clone(), "");
    kv(
        &mut rows,
        "ROPS energy",
        match &i.scale_model {
            None => format!(
                "{} ({} × the 1.75·M = {} J of OECD Code 4)",
                sig(i.rops_energy_j, 3),
                n(i.rops_energy_over_oecd_side_load_energy, 2),
                sig(i.oecd_side_load_energy_j, 3)
            ),
            Some(m) => format!(
                "{} ({} × the {} J of OECD Code 4 for the full-size tractor ÷ n⁴ at 1:{}; {} kJ at full size)",
                sig(i.rops_energy_j, 3),
                n(i.rops_energy_over_oecd_side_load_energy, 2),
                sig(i.oecd_side_load_energy_j, 3),
                overturn_model::tractor::fmt_num(m.ratio),
                sig(m.rops_energy_full_size_j / 1000.0, 3)
            ),
        },
        "J",
    );
    kv(&mut rows, "ROPS peak deflection", n(i.rops_peak_deflection_m, 3), "m");
    kv(&mut rows, "half-rolls", i.half_rolls.to_string(), "");
    kv(
        &mut rows,
        "stops after the first ROPS impact",
        match i.stops_after_first_rops_impact {
            Some(true) => "yes".into(),
            Some(false) => "no".into(),
            None => "no ROPS impact".into(),
        },
        "",
    );
    kv(&mut rows, "largest roll", n(i.max_roll_deg, 1), "°");
    kv(
        &mut rows,
        "energy balance error",
        i.energy_balance_error_fraction
            .map_or("—".into(), |e| format!("{:.2e}", e)),
        "of the initial energy",
    );
    table(out, &["", "value", "unit"], &rows);
    let pts: Vec<Vec<String>> = i
        .points
        .iter()
        .filter(|p| p.energy_total_j > 0.0 || p.peak_force_n > 0.0)
        .map(|p| {
            vec![
                escape(&p.name),
                escape(&p.kind),
                sig(p.peak_force_n, 3),
                n(p.peak_deflection_m, 3),
                sig(p.energy_total_j, 3),
            ]
        })
        .collect();
    if !pts.is_empty() {
        let _ = writeln!(out, "<h3>Contact points that touched</h3>");
        table(
            out,
            &["point", "kind", "peak force, N", "peak deflection, m", "energy, J"],
            &pts,
        );
    }
}

/// Measured against computed, with the differences in %.
pub(crate) fn measured(out: &mut String, doc: &ReportDoc) {
    if doc.measured_comparison.is_empty() {
        out.push_str(
            "<p>The tractor file has no published measurements (<code>[measured]</code>) to compare with.</p>\n",
        );
    } else {
        let rows: Vec<Vec<String>> = doc
            .measured_comparison
            .iter()
            .map(|m| {
                vec![
                    escape(&m.quantity),
                    format!("<a href=\"#{}\">{}</a>", anchor(&m.analysis), escape(&m.analysis)),
                    n(m.measured, 3),
                    o(m.computed, 3),
                    m.difference_percent.map_or("—".into(), |p| format!("{p:+.1}")),
                ]
            })
            .collect();
        table(
            out,
            &["quantity", "computed by", "measured", "computed", "difference, %"],
            &rows,
        );
        out.push_str("<p class=\"muted\">difference = (computed − measured) / measured. Angles in degrees, radii in metres, loads as fractions of the weight.</p>\n");
    }
    if let Some(note) = &doc.measured_note {
        let _ = writeln!(
            out,
            "<p class=\"context\">Note of the tractor file on its measurements: {}</p>",
            escape(note)
        );
    }
}

/// The docs/methods.md sections behind an analysis.
fn methods_of(analysis: &str) -> &'static str {
    match analysis {
        "check" => "§1 tractor description and mass properties",
        "static" => "§3 classical closed forms, §4 the general quasi-static method",
        "turn" => "§5 steady turn",
        "backward" => "§6 backward rollover and front-axle unloading",
        "tilt" | "drive" => "§8 3D tilt-table and driving model",
        "handling" => "§9 planar handling",
        "impact" => "§10 roll-plane impact",
        _ => "",
    }
}

/// Methods and energy audits.
pub(crate) fn methods(out: &mut String, d: &Dossier<'_>, doc: &ReportDoc) {
    let mut rows = vec![row(&["check", methods_of("check")])];
    for e in &d.entries {
        rows.push(vec![escape(&e.id), escape(methods_of(e.analysis))]);
    }
    out.push_str("<p>The equations of every model are in the repository's <code>docs/methods.md</code>, cited by section; <code>docs/validation.md</code> lists the checks of each against analytic results, published measurements and independent methods.</p>\n");
    table(out, &["analysis", "docs/methods.md"], &rows);
    out.push_str("<h3>Energy audits of the simulations</h3>\n");
    if doc.energy_audits.is_empty() {
        out.push_str("<p>No simulation ran.</p>\n");
    } else {
        let rows: Vec<Vec<String>> = doc
            .energy_audits
            .iter()
            .map(|a| {
                let err = a.energy_error_fraction.map_or("—".into(), |e| format!("{e:.2e}"));
                let flag = match a.energy_error_fraction {
                    Some(e) if e > 0.01 => format!("<span class=\"bad\">{err}</span>"),
                    _ => err,
                };
                vec![
                    format!("<a href=\"#{}\">{}</a>", anchor(&a.id), escape(&a.id)),
                    escape(&a.run),
                    format!("{:.3e}", a.step_s),
                    a.steps.to_string(),
                    flag,
                    escape(&a.note),
                ]
            })
            .collect();
        table(
            out,
            &["analysis", "run", "step, s", "steps", "energy error", "balance"],
            &rows,
        );
        out.push_str("<p class=\"muted\">The energy error is the residual of the balance as a fraction of the run's energy scale; above 1 % (red) the run's numbers deserve a smaller step.</p>\n");
    }
    if let Some(r) = &d.turn_radius {
        let _ = writeln!(
            out,
            "<p>The critical speed in a turn is given at R = {} m: {}.</p>",
            sig(r.radius_m, 3),
            escape(&r.source)
        );
    }
}
