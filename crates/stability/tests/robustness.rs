//! Regressions found by running every analysis on many generated tractors.

use overturn_model::Side;
use overturn_stability::classical;
use overturn_stability::general::{GeneralModel, GeneralOptions};
use overturn_testkit as tk;

/// A pivot above the line from the rear contacts to the rear body's CoG: the
/// closed form's rear-lift denominator changes sign and its arctangent gave a
/// negative angle; the closed forms are withheld and the general method
/// still gives an overturn between 0 and 90°.
#[test]
fn classical_is_withheld_when_the_pivot_is_above_the_rear_body_cog_axis() {
    let text = tk::REFERENCE_4WD
        .replace("cog_m = [0.98, 0.0, 0.95]", "cog_m = [1.8, 0.0, 0.95]")
        .replace("pivot_height_m = 0.75", "pivot_height_m = 1.5");
    let t = tk::tractor(&text);
    let why = classical::not_applicable(&t).expect("the closed forms must be withheld");
    assert!(why.contains("pivot"), "{why}");
    assert!(classical::lateral(&t, Side::Right).unwrap().is_none());
    let m = GeneralModel::new(&t, GeneralOptions::default()).unwrap();
    for side in Side::BOTH {
        let o = m.lateral(side).overturn.expect("the general method finds the overturn");
        assert!(o > 0.0 && o < std::f64::consts::FRAC_PI_2, "overturn {o} rad");
    }
}

/// A small tracked tractor with a high CoG on soft tracks: the compliant
/// overturn (about 36° and 30°) comes before the lift angles' own fixed points
/// (about 41° and 35°), which used to be reported as lifts after the overturn.
/// Nothing lifts later than the overturn, on either side or at any heading.
#[test]
fn compliant_lifts_are_not_later_than_the_overturn() {
    let t = tk::tractor(
        r#"
schema = "overturn.tractor.v1"
name = "soft-tracked miniature"
kind = "tracked"
[mass]
total_kg = 5.7714
cog_m = [0.0613, 0.00648, 0.0783]
[envelope]
length_m = 0.1632
width_m = 0.208
height_m = 0.0851
[tracks]
gauge_m = 0.11753
contact_length_m = 0.11854
shoe_width_m = 0.04376
sprocket_height_m = 0.0216
idler_height_m = 0.011
stiffness_n_per_m2 = 67478.0
"#,
    );
    let options = GeneralOptions {
        compliance: true,
        ..GeneralOptions::default()
    };
    let m = GeneralModel::new(&t, options).unwrap();
    for side in Side::BOTH {
        let r = m.compliant_lateral(side);
        let o = r.overturn.expect("overturns below the maximum slope");
        // 1e-12 rad: the clamp is exact; the margin only absorbs round-off.
        let later = |a: Option<f64>| a.is_some_and(|a| a > o + 1e-12);
        assert!(
            !later(r.first_lift.as_ref().map(|e| e.angle)),
            "{side:?}: first lift after the overturn"
        );
        assert!(!later(r.rear_lift) && !later(r.front_lift), "{side:?}: {r:?}");
        assert!(r.group_lifts.iter().all(|g| !later(g.1)), "{side:?}: {r:?}");
    }
    let mut ordered = 0;
    for k in 0..36 {
        let (over, first) = m.compliant_heading(f64::from(k) * 10f64.to_radians());
        match (over, first) {
            (Some(o), Some(f)) => {
                assert!(f <= o + 1e-12, "heading {}°: first lift {f} after overturn {o}", 10 * k);
                ordered += 1;
            }
            (Some(o), None) => panic!("heading {}°: overturn {o} without a first lift", 10 * k),
            // Stable up to the maximum slope: no overturn to order the lift against.
            (None, _) => {}
        }
    }
    assert_eq!(ordered, 36, "headings where the lift and the overturn were compared");
}

/// A tractor that its own tyres tip over on level ground: the rigid box with
/// its CoG 1 cm inside its left wheels and 1.8 m high (1000 kg, 200 kN/m). Its
/// left tyres carry 99 % of the weight and sink 24 mm more than the right,
/// which moves the CoG about 27 mm to the left, past the 10 mm margin. With
/// compliance it overturns at 0 and everything the rigid tractor lifts lifts
/// there; it gave the rigid 0.318°, the fixed point's iterates cycling
/// between the deflected tractor (past its edge, without loads) and the
/// undeflected one. 5 mm further in it stands: a compliant angle below the
/// rigid one, as at every margin (0.9° lower here).
#[test]
fn a_tractor_its_tyres_tip_over_on_level_ground_overturns_at_zero() {
    let box_at = |y: f64| {
        let t = tk::tractor(&tk::rigid_box_with_cog([1.0, y, 1.8]));
        let options = GeneralOptions {
            compliance: true,
            ..GeneralOptions::default()
        };
        GeneralModel::new(&t, options).unwrap()
    };
    let m = box_at(tk::TIPPING_BOX_COG[1]);
    let (rigid, c) = (m.lateral(Side::Left), m.compliant_lateral(Side::Left));
    assert!(
        (rigid.overturn.unwrap() - (0.01f64 / 1.8).atan()).abs() < 1e-12,
        "{rigid:?}"
    );
    assert_eq!(c.overturn, Some(0.0), "{c:?}");
    assert_eq!(c.first_lift.as_ref().map(|e| e.angle), Some(0.0));
    for (own, rigid) in [
        (c.rear_lift, rigid.rear_lift),
        (c.front_lift, rigid.front_lift),
        (c.all_down_rear_lift, rigid.all_down_rear_lift),
        (c.all_down_front_lift, rigid.all_down_front_lift),
    ] {
        assert_eq!(own, rigid.map(|_| 0.0), "{c:?}");
    }
    assert_eq!(m.compliant_overturn(Side::Left), Some(0.0));
    // The other side is unaffected: a compliant angle below the rigid one.
    let right = m.compliant_lateral(Side::Right).overturn.unwrap();
    assert!(
        right > 0.0 && right < m.lateral(Side::Right).overturn.unwrap(),
        "{right}"
    );
    let m = box_at(0.75);
    let (rigid, c) = (
        m.lateral(Side::Left).overturn.unwrap(),
        m.compliant_lateral(Side::Left).overturn.unwrap(),
    );
    assert!(c > 0.0 && c < rigid, "{c} {rigid}");
}
