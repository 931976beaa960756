//! End-to-end tests of the pictures and files of a result: `campbell.svg`, `campbell.csv`,
//! `modes/{k}.vtu`, and the dashboard's page and assets, against the real server.

mod support;

use quick_xml::events::Event;
use quick_xml::{Reader, XmlVersion};
use serde_json::Value;
use std::time::Duration;
use support::*;

const T: Duration = Duration::from_secs(120);

/// A small model with a tip body (so that the VTK file has the tip's faces): TE 1 on 4 B4
/// elements, 3 modes, 5 spin points to 10 rad/s.
const SMALL_TIP: &str = r#"{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.005}},"tip_load":{"mass_ratio":1.0},"model":{"expansion":{"order":1},"elements":{"count":4}},"spin":{"from_rad_s":0,"to_rad_s":10,"steps":5},"output":{"modes":3}}"#;

/// Names of the elements of an XML document and, for each, its attributes (panics if the
/// document is not well-formed).
fn xml_elements(text: &str) -> Vec<(String, Vec<(String, String)>)> {
    let mut reader = Reader::from_str(text);
    let mut out = Vec::new();
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) | Ok(Event::Empty(e)) => {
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
                out.push((e.name().0.to_string(), attrs));
            }
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => panic!("not XML at {}: {e}", reader.buffer_position()),
        }
    }
    out
}

fn attr<'a>(e: &'a (String, Vec<(String, String)>), name: &str) -> Option<&'a str> {
    e.1.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
}

fn get(c: &reqwest::blocking::Client, url: &str) -> reqwest::blocking::Response {
    c.get(url).send().expect("GET")
}

fn content_type(r: &reqwest::blocking::Response) -> String {
    r.headers()
        .get("content-type")
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_string()
}

#[test]
fn campbell_svg_csv_and_vtu_of_a_finished_job() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (code, job) = submit(&c, &s, SMALL_TIP);
    assert!(code == 202 || code == 200, "{job}");
    let id = job["id"].as_str().expect("id").to_string();
    wait_status(&c, &s, &id, "succeeded", T);
    let (_, result) = get_json(&c, &s.url(&format!("/v1/analyses/{id}/result")));
    let branches = result["branches"].as_array().expect("branches").len();
    let points = result["spin_points"].as_array().expect("points").len();
    let base = format!("/v1/analyses/{id}");

    // The SVG: its media type, well-formed, one curve per branch, three engine orders.
    let r = get(&c, &s.url(&format!("{base}/campbell.svg")));
    assert_eq!(r.status().as_u16(), 200);
    assert_eq!(content_type(&r), "image/svg+xml");
    let svg = r.text().expect("text");
    let els = xml_elements(&svg);
    assert_eq!(els[0].0, "svg");
    assert_eq!(attr(&els[0], "data-spin-unit"), Some("rad/s"));
    let curves = els
        .iter()
        .filter(|e| e.0 == "path" && attr(e, "class") == Some("branch"))
        .count();
    assert_eq!(curves, branches, "{svg}");
    let eo = els
        .iter()
        .filter(|e| attr(e, "class") == Some("engine-order"))
        .count();
    assert_eq!(eo, 3);

    // Options: rpm, a frequency range, one mode, the tile size.
    let r = get(
        &c,
        &s.url(&format!(
            "{base}/campbell.svg?spin_unit=rpm&frame=rotating&f_min_hz=0&f_max_hz=200&modes=1&width=480&height=320"
        )),
    );
    assert_eq!(r.status().as_u16(), 200);
    let els = xml_elements(&r.text().expect("text"));
    assert_eq!(attr(&els[0], "data-spin-unit"), Some("rpm"));
    assert_eq!(attr(&els[0], "width"), Some("480"));
    assert_eq!(attr(&els[0], "data-frequency-max-hz"), Some("200"));
    let max_rpm: f64 = attr(&els[0], "data-spin-max")
        .expect("max")
        .parse()
        .expect("n");
    assert!((max_rpm - 10.0 * 60.0 / (2.0 * std::f64::consts::PI)).abs() < 1e-9);

    // Bad options are problems naming the parameter.
    // Out of their own range: 400; valid alone but not with this result (3 modes) or with
    // the other option: 422.
    for (query, status, pointer) in [
        ("frame=galactic", 400, "/query/frame"),
        ("model=rigid", 400, "/query/model"),
        ("model=satellite", 422, "/query/model"),
        ("spin_unit=deg_s", 400, "/query/spin_unit"),
        ("modes=0", 400, "/query/modes"),
        ("f_max_hz=abc", 400, "/query/f_max_hz"),
        ("f_min_hz=-1", 400, "/query/f_min_hz"),
        ("width=10", 400, "/query/width"),
        ("colour=red", 400, "/query/colour"),
        ("modes=4", 422, "/query/modes"),
        ("f_min_hz=5&f_max_hz=1", 422, "/query/f_max_hz"),
    ] {
        let r = get(&c, &s.url(&format!("{base}/campbell.svg?{query}")));
        let p = expect_problem(r, status);
        assert_eq!(pointers(&p), [pointer], "{query}: {p}");
    }
    // The clamped boom in the inertial frame: each mode's forward part at f + Omega/2pi,
    // its backward part at |f - Omega/2pi|, its part along the spin axis at f.
    let r = get(&c, &s.url(&format!("{base}/campbell.svg?frame=inertial")));
    assert_eq!(r.status().as_u16(), 200);
    let svg = r.text().expect("text");
    assert!(svg.contains("frequency, inertial frame [Hz]"), "{svg}");
    assert!(svg.contains("(forward whirl)"), "the caption says how");
    let r = get(&c, &s.url(&format!("{base}/campbell.csv?frame=inertial")));
    assert_eq!(r.status().as_u16(), 200);
    let csv = r.text().expect("text");
    assert!(csv.lines().skip(1).any(|l| l.contains(",forward")), "{csv}");

    // The CSV: header, one row per spin point and branch, values as in the result.
    let r = get(&c, &s.url(&format!("{base}/campbell.csv")));
    assert_eq!(r.status().as_u16(), 200);
    assert!(
        content_type(&r).starts_with("text/csv"),
        "{}",
        content_type(&r)
    );
    assert!(r.headers()["content-disposition"]
        .to_str()
        .expect("ascii")
        .contains(".csv"));
    let csv = r.text().expect("text");
    let lines: Vec<&str> = csv.split("\r\n").filter(|l| !l.is_empty()).collect();
    assert!(lines[0]
        .starts_with("spin_rad_s,spin_rpm,branch,branch_label,class,mode_index,frequency_hz"));
    assert_eq!(lines.len(), 1 + points * branches);
    let first: Vec<&str> = lines[1].split(',').collect();
    let f: f64 = first[6].parse().expect("frequency");
    assert_eq!(
        f,
        result["branches"][0]["frequency_hz"][0]
            .as_f64()
            .expect("f")
    );
    let p = expect_problem(
        get(&c, &s.url(&format!("{base}/campbell.csv?width=3"))),
        400,
    );
    assert_eq!(pointers(&p), ["/query/width"]);

    // The VTK file: its media type and name, well-formed, boom and tip cells, both arrays.
    let r = get(
        &c,
        &s.url(&format!("{base}/modes/2.vtu?spin=10&stations=11&points=5")),
    );
    assert_eq!(r.status().as_u16(), 200);
    assert_eq!(content_type(&r), "application/xml");
    assert_eq!(
        r.headers()["content-disposition"],
        "attachment; filename=\"mode-02-spin-10rad_s.vtu\""
    );
    let vtu = r.text().expect("text");
    let els = xml_elements(&vtu);
    let piece = els.iter().find(|e| e.0 == "Piece").expect("Piece");
    // 11 x 5 boom points, 8 tip corners; 10 x 4 boom quads, 6 tip faces.
    assert_eq!(attr(piece, "NumberOfPoints"), Some("63"));
    assert_eq!(attr(piece, "NumberOfCells"), Some("46"));
    for name in [
        "displacement_re",
        "displacement_im",
        "frequency_hz",
        "spin_rad_s",
    ] {
        assert!(
            els.iter()
                .any(|e| e.0 == "DataArray" && attr(e, "Name") == Some(name)),
            "{name}"
        );
    }
    // The same mode as the JSON mesh.
    let (code, shape) = get_json(
        &c,
        &s.url(&format!("{base}/modes/2?spin=10&stations=11&points=5")),
    );
    assert_eq!(code, 200);
    let f = shape["modes"][0]["frequency_hz"].as_f64().expect("f");
    assert!(vtu.contains(&format!(
        "Name=\"frequency_hz\" NumberOfTuples=\"1\" format=\"ascii\">{f}<"
    )));
    let p = expect_problem(get(&c, &s.url(&format!("{base}/modes/9.vtu"))), 404);
    assert_eq!(pointers(&p), ["/path/k"]);
    let p = expect_problem(
        get(&c, &s.url(&format!("{base}/modes/1.vtu?stations=1"))),
        400,
    );
    assert_eq!(pointers(&p), ["/query/stations"]);

    // A job without a satellite has no coupled shapes.
    let p = expect_problem(get(&c, &s.url(&format!("{base}/satellite/modes/1"))), 404);
    assert_eq!(
        p["type"].as_str().map(|t| t.ends_with("no-satellite")),
        Some(true),
        "{p}"
    );

    // Unknown jobs.
    expect_problem(get(&c, &s.url("/v1/analyses/nope/campbell.svg")), 404);
    expect_problem(get(&c, &s.url("/v1/analyses/nope/campbell.csv")), 404);
    expect_problem(get(&c, &s.url("/v1/analyses/nope/modes/1.vtu")), 404);
}

#[test]
fn pictures_of_an_unfinished_job_are_conflicts() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, job) = submit(&c, &s, &long(12));
    let id = job["id"].as_str().expect("id").to_string();
    for path in ["campbell.svg", "campbell.csv", "modes/1.vtu"] {
        let r = get(&c, &s.url(&format!("/v1/analyses/{id}/{path}")));
        expect_problem(r, 409);
    }
    cancel(&c, &s, &id);
}

#[test]
fn the_dashboard_is_served_with_its_policy_and_the_index_stays_json() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let r = c
        .get(s.url("/"))
        .header("accept", "text/html,application/xhtml+xml,*/*;q=0.8")
        .send()
        .expect("GET /");
    assert_eq!(r.status().as_u16(), 200);
    assert_eq!(content_type(&r), "text/html; charset=utf-8");
    let csp = r.headers()["content-security-policy"]
        .to_str()
        .expect("ascii")
        .to_string();
    assert!(
        csp.contains("script-src 'self'") && csp.contains("connect-src 'self'"),
        "{csp}"
    );
    assert_eq!(r.headers()["x-content-type-options"], "nosniff");
    let html = r.text().expect("text");
    assert!(html.contains("/dashboard/app.js"));
    // Every asset the page names is there, with its media type.
    for (file, ty) in [
        ("app.js", "text/javascript; charset=utf-8"),
        ("api.js", "text/javascript; charset=utf-8"),
        ("campbell.js", "text/javascript; charset=utf-8"),
        ("modeview.js", "text/javascript; charset=utf-8"),
        ("style.css", "text/css; charset=utf-8"),
    ] {
        let r = get(&c, &s.url(&format!("/dashboard/{file}")));
        assert_eq!(r.status().as_u16(), 200, "{file}");
        assert_eq!(content_type(&r), ty, "{file}");
    }
    expect_problem(get(&c, &s.url("/dashboard/nope.js")), 404);
    // Without text/html: the JSON index, as before.
    let (code, index): (u16, Value) = get_json(&c, &s.url("/"));
    assert_eq!(code, 200);
    assert_eq!(index["links"]["analyses"], "/v1/analyses");
}

/// Defect: `campbell.svg?f_max_hz=5e-324` answered 500 "capacity overflow" (the axis asked
/// for more ticks than a vector holds). Now an axis no picture can show is 422 naming the
/// parameter and its range, and the server goes on answering.
#[test]
fn frequency_axes_out_of_their_range_are_422_naming_the_parameter() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (code, job) = submit(&c, &s, SMALL);
    assert!(code == 202 || code == 200, "{job}");
    let id = job["id"].as_str().expect("id").to_string();
    wait_status(&c, &s, &id, "succeeded", T);
    for (query, field, says) in [
        ("f_max_hz=5e-324", "f_max_hz", "allowed 0.001..=1000000 Hz"),
        ("f_max_hz=1e300", "f_max_hz", "allowed 0.001..=1000000 Hz"),
        (
            "f_min_hz=1e7&f_max_hz=2e7",
            "f_min_hz",
            "allowed 0..=1000000 Hz",
        ),
        (
            "f_min_hz=10&f_max_hz=10.000000001",
            "f_max_hz",
            "too narrow",
        ),
    ] {
        for file in ["campbell.svg", "campbell.csv"] {
            let url = s.url(&format!("/v1/analyses/{id}/{file}?{query}"));
            let r = get(&c, &url);
            if file == "campbell.csv" && r.status().as_u16() == 400 {
                // The table has no frequency axis: the parameters are unknown there.
                continue;
            }
            let p = expect_problem(r, 422);
            assert_eq!(pointers(&p), [format!("/query/{field}")], "{query}: {p}");
            assert!(p.to_string().contains(says), "{query}: {p}");
        }
    }
    let r = get(
        &c,
        &s.url(&format!("/v1/analyses/{id}/campbell.svg?f_max_hz=50")),
    );
    assert_eq!(r.status().as_u16(), 200);
}
