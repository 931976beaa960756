//! The Campbell picture read back as XML: every mark where the data says.

use super::super::{fixture, RPM_PER_RAD_S};
use super::frame::{nice_ceiling, tick_label, ticks};
use super::*;
use crate::export::campbell::SpinUnit;
use quick_xml::events::Event;
use quick_xml::{Reader, XmlVersion};

type Element = (String, Vec<(String, String)>, String);

/// Every element with its attributes and the text inside it (a well-formed document or a
/// panic naming the position).
fn elements(svg: &str) -> Vec<Element> {
    let mut reader = Reader::from_str(svg);
    let mut out: Vec<Element> = Vec::new();
    let mut open: Vec<usize> = Vec::new();
    let mut depth_ok = true;
    loop {
        let event = reader.read_event();
        let (e, empty) = match event {
            Ok(Event::Start(e)) => (e, false),
            Ok(Event::Empty(e)) => (e, true),
            Ok(Event::End(_)) => {
                depth_ok &= open.pop().is_some();
                continue;
            }
            Ok(Event::Text(t)) => {
                if let Some(&i) = open.last() {
                    out[i].2.push_str(&t.xml10_content());
                }
                continue;
            }
            Ok(Event::Eof) => break,
            Ok(_) => continue,
            Err(e) => panic!("not XML at {}: {e}", reader.buffer_position()),
        };
        let name = e.name().0.to_string();
        let attrs = e
            .attributes()
            .map(|a| {
                let a = a.expect("attribute");
                (
                    a.key.0.to_string(),
                    a.normalized_value(XmlVersion::Implicit1_0)
                        .expect("value")
                        .into_owned(),
                )
            })
            .collect();
        out.push((name, attrs, String::new()));
        if !empty {
            open.push(out.len() - 1);
        }
    }
    assert!(depth_ok && open.is_empty(), "unbalanced elements");
    out
}

fn attr<'a>(e: &'a Element, name: &str) -> Option<&'a str> {
    e.1.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
}

fn with_class<'a>(els: &'a [Element], class: &str) -> Vec<&'a Element> {
    els.iter()
        .filter(|e| attr(e, "class") == Some(class))
        .collect()
}

#[test]
fn the_diagram_has_every_curve_mark_and_label() {
    let r = fixture::result();
    let opts = CampbellOptions::default();
    let svg = campbell_svg(&super::super::view(&r, &opts).expect("a view"), &opts);
    let els = elements(&svg);
    assert_eq!(els[0].0, "svg");
    // One path per branch, coloured by its class, with its label at its end.
    let paths = with_class(&els, "branch");
    assert_eq!(paths.len(), r.branches.len(), "{svg}");
    for (p, b) in paths.iter().zip(&r.branches) {
        assert_eq!(attr(p, "stroke"), Some(colour_of(class_of(&b.label))));
        assert_eq!(attr(p, "data-branch"), Some(b.id.to_string().as_str()));
    }
    let labels: Vec<&str> = with_class(&els, "branch-label")
        .iter()
        .map(|e| e.2.as_str())
        .collect();
    for b in &r.branches {
        assert!(
            labels.contains(&b.label.as_str()),
            "{labels:?} lacks {}",
            b.label
        );
    }
    // The gap at point 2 of branch 2 breaks its path in two; branch 1 stops at point 3.
    let d2 = attr(paths[2], "d").expect("d");
    assert_eq!(d2.matches('M').count(), 2, "{d2}");
    assert_eq!(attr(paths[1], "d").expect("d").matches('L').count(), 3);
    // Sub-pixel coordinates: some have decimals, none more than two.
    let coords: Vec<&str> = d2
        .split([' ', 'M', 'L'])
        .filter(|s| !s.is_empty())
        .collect();
    assert!(coords.iter().any(|c| c.contains('.')), "{d2}");
    assert!(coords
        .iter()
        .all(|c| c.split('.').nth(1).map_or(0, str::len) <= 2));
    // Engine-order lines and their labels.
    let eo: Vec<&str> = with_class(&els, "engine-order-label")
        .iter()
        .map(|e| e.2.as_str())
        .collect();
    let mut eo = eo;
    eo.sort_unstable();
    assert_eq!(eo, ["EO 1", "EO 2", "EO 3"]);
    assert_eq!(with_class(&els, "engine-order").len(), 3);
    // The critical-speed marks.
    let cs = &r.critical_speeds;
    assert_eq!(with_class(&els, "divergence").len(), cs.divergence.len());
    assert_eq!(with_class(&els, "resonance").len(), cs.resonances.len());
    assert_eq!(
        with_class(&els, "unstable").len(),
        cs.instability_ranges.len()
    );
    assert!(!cs.divergence.is_empty() && !cs.resonances.is_empty());
    // Axis titles with units.
    assert!(els.iter().any(|e| e.2 == "spin rate \u{3a9} [rad/s]"));
    assert!(els.iter().any(|e| e.2 == "frequency, rotating frame [Hz]"));
}

#[test]
fn marks_sit_where_the_data_says() {
    let r = fixture::result();
    let opts = CampbellOptions::default();
    let frame = Frame::new(&r, &opts);
    let svg = campbell_svg(&super::super::view(&r, &opts).expect("a view"), &opts);
    let els = elements(&svg);
    let res = &r.critical_speeds.resonances[0];
    let c = with_class(&els, "resonance")[0];
    let cx: f64 = attr(c, "cx").expect("cx").parse().expect("number");
    let cy: f64 = attr(c, "cy").expect("cy").parse().expect("number");
    // Within the 0.005 px of the two-decimal rounding.
    assert!((cx - frame.x(res.spin_rad_s)).abs() <= 0.005);
    assert!((cy - frame.y(res.frequency_hz)).abs() <= 0.005);
    // The mapping the root element publishes is the one drawn with.
    let root = &els[0];
    let left: f64 = attr(root, "data-plot-left")
        .expect("left")
        .parse()
        .expect("n");
    let width: f64 = attr(root, "data-plot-width")
        .expect("w")
        .parse()
        .expect("n");
    let s0: f64 = attr(root, "data-spin-min").expect("s0").parse().expect("n");
    let s1: f64 = attr(root, "data-spin-max").expect("s1").parse().expect("n");
    let back = s0 + (cx - left) / width * (s1 - s0);
    assert!((back - res.spin_rad_s).abs() < 1e-3 * (s1 - s0), "{back}");
    // The flutter band spans its bisected onset and end, not its sweep points, and names
    // its partner; the divergent range (no onset or end) spans its sweep points.
    let bands = with_class(&els, "unstable");
    for (band, range) in bands.iter().zip(&r.critical_speeds.instability_ranges) {
        let x: f64 = attr(band, "x").expect("x").parse().expect("n");
        let w: f64 = attr(band, "width").expect("w").parse().expect("n");
        let (from, to) = match range.kind {
            Stability::Flutter => (
                range.onset_rad_s.expect("the fixture's onset"),
                range.end_rad_s.expect("the fixture's end"),
            ),
            _ => (range.from_rad_s, range.to_rad_s),
        };
        assert!((x - frame.x(from)).abs() <= 0.005, "{x} vs {from}");
        assert!((x + w - frame.x(to)).abs() <= 0.01, "{w} vs {to}");
    }
    assert!(svg.contains("flutter: branch 1 "), "{svg}");
    assert!(svg.contains(" with branch 2 "), "{svg}");
}

/// Long labels widen the right margin up to 35 % of the width, never below the fixed
/// margin: at the smallest width (240 px, where 35 % is less than it) the picture is drawn.
#[test]
fn long_labels_at_the_smallest_width() {
    let mut r = fixture::result();
    r.branches[0].label = "bending-z 1 · family 1 · hub 12 % and more".into();
    for width in [MIN_SIZE_PX_TEST, 720.0] {
        let opts = CampbellOptions {
            width_px: width,
            height_px: 240.0,
            ..CampbellOptions::default()
        };
        opts.check(&r).expect("valid options");
        let svg = campbell_svg(&super::super::view(&r, &opts).expect("a view"), &opts);
        assert!(svg.contains("bending-z 1 · family 1"), "{width}");
    }
}

const MIN_SIZE_PX_TEST: f64 = super::super::MIN_SIZE_PX;

#[test]
fn rpm_modes_and_range_options() {
    let r = fixture::result();
    let opts = CampbellOptions {
        spin_unit: SpinUnit::Rpm,
        modes: Some(1),
        frequency_min_hz: Some(0.5),
        frequency_max_hz: Some(50.0),
        width_px: 480.0,
        height_px: 320.0,
        ..CampbellOptions::default()
    };
    opts.check(&r).expect("valid options");
    let svg = campbell_svg(&super::super::view(&r, &opts).expect("a view"), &opts);
    let els = elements(&svg);
    assert_eq!(attr(&els[0], "width"), Some("480"));
    assert_eq!(attr(&els[0], "data-spin-unit"), Some("rpm"));
    let top: f64 = attr(&els[0], "data-spin-max")
        .expect("max")
        .parse()
        .expect("n");
    assert!((top - 10.0 * RPM_PER_RAD_S).abs() < 1e-9, "{top}");
    assert!(els.iter().any(|e| e.2 == "spin rate \u{3a9} [rpm]"));
    // Only the branch holding mode 1.
    assert_eq!(with_class(&els, "branch").len(), 1);
    assert_eq!(attr(&els[0], "data-frequency-min-hz"), Some("0.5"));
}

#[test]
fn bad_options_name_their_field() {
    let r = fixture::result();
    let bad = |o: CampbellOptions| o.check(&r).expect_err("invalid").field;
    let d = CampbellOptions::default;
    assert_eq!(
        bad(CampbellOptions {
            modes: Some(0),
            ..d()
        }),
        "modes"
    );
    assert_eq!(
        bad(CampbellOptions {
            modes: Some(4),
            ..d()
        }),
        "modes"
    );
    assert_eq!(
        bad(CampbellOptions {
            width_px: 10.0,
            ..d()
        }),
        "width"
    );
    assert_eq!(
        bad(CampbellOptions {
            frequency_min_hz: Some(5.0),
            frequency_max_hz: Some(1.0),
            ..d()
        }),
        "f_max_hz"
    );
    assert_eq!(
        bad(CampbellOptions {
            frequency_min_hz: Some(f64::NAN),
            ..d()
        }),
        "f_min_hz"
    );
}

/// Without `f_max_hz` the axis ends above the five lowest modes' branches (and the
/// crossings), not above every reported mode; the legend counts the branches above it.
/// In the right margin, branch labels and the labels of the engine-order lines that leave
/// through the right edge never overlap.
#[test]
fn the_default_range_shows_the_lowest_branches_and_labels_do_not_collide() {
    let request =
        crate::analysis::parse_request(&fixture::SMALL.replace(r#""modes":3"#, r#""modes":9"#))
            .expect("request");
    let r = crate::analysis::run(&request).expect("solves");
    let opts = CampbellOptions::default();
    let svg = campbell_svg(&super::super::view(&r, &opts).expect("a view"), &opts);
    let els = elements(&svg);
    let f1: f64 = attr(&els[0], "data-frequency-max-hz")
        .expect("f1")
        .parse()
        .expect("n");
    let top = |keep: &dyn Fn(&Branch) -> bool| {
        r.branches
            .iter()
            .filter(|b| keep(b))
            .flat_map(|b| b.frequency_hz.iter().copied())
            .filter(|f| f.is_finite())
            .fold(0.0, f64::max)
    };
    let lowest = top(&|b| {
        b.mode_index
            .iter()
            .any(|&k| (1..=DEFAULT_VIEW_MODES).contains(&k))
    });
    let all = top(&|_| true);
    assert!(
        f1 >= lowest && f1 < all,
        "axis top {f1}: lowest five {lowest}, all {all}"
    );
    assert!(
        els.iter()
            .any(|e| e.2.contains("above") && e.2.contains("f_max_hz")),
        "the legend says that branches rise above the axis"
    );
    // Labels in the margin: sorted by height, at least a text height apart.
    let right: f64 = attr(&els[0], "data-plot-left")
        .expect("l")
        .parse::<f64>()
        .expect("n")
        + attr(&els[0], "data-plot-width")
            .expect("w")
            .parse::<f64>()
            .expect("n");
    let mut ys: Vec<f64> = els
        .iter()
        .filter(|e| {
            let class = attr(e, "class").unwrap_or_default();
            class == "branch-label" || class == "engine-order-label"
        })
        .filter(|e| {
            attr(e, "x")
                .and_then(|x| x.parse::<f64>().ok())
                .is_some_and(|x| x > right)
        })
        .map(|e| attr(e, "y").expect("y").parse::<f64>().expect("n"))
        .collect();
    assert!(ys.len() >= 3, "{ys:?}");
    ys.sort_by(f64::total_cmp);
    for w in ys.windows(2) {
        assert!(
            w[1] - w[0] >= LABEL_SPACING_PX - 0.02,
            "labels overlap: {ys:?}"
        );
    }
    // With the whole range asked for, nothing is above and the legend says nothing.
    let opts = CampbellOptions {
        frequency_max_hz: Some(nice_ceiling(all * HEADROOM)),
        ..CampbellOptions::default()
    };
    let svg = campbell_svg(&super::super::view(&r, &opts).expect("a view"), &opts);
    assert!(
        !svg.contains("f_max_hz)"),
        "nothing above a range that holds every branch"
    );
}

#[test]
fn labels_are_escaped_and_ticks_are_round() {
    assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    assert_eq!(ticks(0.0, 20.0, 6.0), [0.0, 5.0, 10.0, 15.0, 20.0]);
    assert_eq!(tick_label(0.30000000000000004), "0.3");
    assert_eq!(nice_ceiling(13.2), 14.0);
    assert_eq!(px(12.0), "12");
    assert_eq!(px(12.3456), "12.35");
}
