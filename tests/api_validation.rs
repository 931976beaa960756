//! Bad input over HTTP: each kind answered with the right status, as an RFC 9457 problem
//! naming the field (JSON pointer) and, for ranges, what is allowed. Never a 500.

mod support;

use serde_json::Value;
use support::*;

fn arc(angle: &str) -> String {
    format!(
        r#"{{"boom":{{"section":{{"kind":"open_arc","radius_m":0.0133,"angle_rad":{angle},"thickness_m":0.0001}}}}}}"#
    )
}

#[test]
fn bad_inputs_name_their_field() {
    let dir = TestDir::new();
    // Limits: 5000 DOFs (the paper's model has 5040), 50 spin points, 20 modes.
    let s = dir.start(&[
        "--workers",
        "1",
        "--max-dofs",
        "5000",
        "--max-spin-points",
        "50",
        "--max-modes",
        "20",
    ]);
    let c = client();
    let two_pi = std::f64::consts::TAU.to_string();
    // (what, body, status, pointer, words the message must contain)
    let cases: Vec<(&str, String, u16, &str, &str)> = vec![
        ("negative length", r#"{"boom":{"length_m":-1}}"#.into(), 422, "/boom/length_m", "allowed [0.001, 1000.0] m"),
        ("zero length", r#"{"boom":{"length_m":0}}"#.into(), 422, "/boom/length_m", "allowed"),
        ("zero modulus", r#"{"material":{"youngs_modulus_pa":0}}"#.into(), 422, "/material/youngs_modulus_pa", "allowed"),
        ("NaN (not JSON)", r#"{"boom":{"length_m":NaN}}"#.into(), 400, "/boom/length_m", ""),
        ("number beyond f64", r#"{"boom":{"length_m":1e999}}"#.into(), 400, "/boom/length_m", "out of range"),
        ("huge value", r#"{"material":{"density_kg_m3":1e300}}"#.into(), 422, "/material/density_kg_m3", "allowed"),
        ("huge spin", r#"{"spin":{"values_rad_s":[0, 1e7]}}"#.into(), 422, "/spin/values_rad_s/1", "allowed"),
        ("string for a number", r#"{"boom":{"length_m":"long"}}"#.into(), 400, "/boom/length_m", "invalid type"),
        ("fraction for a count", r#"{"output":{"modes":2.5}}"#.into(), 400, "/output/modes", "invalid type"),
        ("negative count", r#"{"model":{"elements":{"count":-3}}}"#.into(), 400, "/model/elements/count", "invalid"),
        ("zero modes", r#"{"output":{"modes":0}}"#.into(), 422, "/output/modes", "allowed 1..=20"),
        ("too many modes", r#"{"output":{"modes":21}}"#.into(), 422, "/output/modes", "allowed 1..=20"),
        ("unknown top-level field", r#"{"colour":"red"}"#.into(), 400, "/colour", "unknown field"),
        ("unknown nested field", r#"{"material":{"youngs_modulus_pa":2e11,"yield_pa":1}}"#.into(), 400, "/material/yield_pa", "unknown field"),
        ("unknown section kind", r#"{"boom":{"section":{"kind":"hexagon"}}}"#.into(), 400, "/boom/section/kind", "unknown variant"),
        ("open arc of 7 rad", arc("7"), 422, "/boom/section/angle_rad", "use closed_tube"),
        ("open arc of exactly 2 pi", arc(&two_pi), 422, "/boom/section/angle_rad", "allowed [0.001, 6.28"),
        ("open arc of 0 rad", arc("0"), 422, "/boom/section/angle_rad", "allowed"),
        ("wall thicker than radius", r#"{"boom":{"section":{"kind":"closed_tube","radius_m":0.01,"thickness_m":0.02}}}"#.into(), 422, "/boom/section/thickness_m", "smaller than radius_m"),
        ("Poisson ratio 0.5", r#"{"material":{"poisson_ratio":0.5}}"#.into(), 422, "/material/poisson_ratio", "allowed [-0.999, 0.4999]"),
        ("too many DOFs", "{}".into(), 422, "/model", "the limit is 5000"),
        ("too many spin points", r#"{"model":{"expansion":{"order":2}},"spin":{"from_rad_s":0,"to_rad_s":10,"steps":51}}"#.into(), 422, "/spin/steps", "allowed 1..=50"),
        ("decreasing spin range", r#"{"model":{"expansion":{"order":2}},"spin":{"from_rad_s":10,"to_rad_s":5,"steps":3}}"#.into(), 422, "/spin/to_rad_s", "larger than from_rad_s"),
        ("incomplete spin range", r#"{"model":{"expansion":{"order":2}},"spin":{"steps":3}}"#.into(), 422, "/spin", "needs all of"),
        ("two tip masses", r#"{"model":{"expansion":{"order":2}},"tip_load":{"mass_kg":1,"mass_ratio":1}}"#.into(), 422, "/tip_load/mass_ratio", "not both"),
        ("order 11", r#"{"model":{"expansion":{"order":11},"elements":{"count":1}}}"#.into(), 422, "/model/expansion/order", "allowed 1..=10"),
        ("an array, not an object", "[]".into(), 400, "/", "JSON object"),
        ("not JSON", "boom!".into(), 400, "/", "JSON object"),
        ("truncated JSON", r#"{"boom":{"length_m":1"#.into(), 400, "/boom", "EOF"),
        ("empty body", String::new(), 400, "/", ""),
    ];
    let mut failures = Vec::new();
    for (what, body, status, pointer, words) in &cases {
        let r = post_json(&c, &s.url("/v1/analyses"), body);
        let code = r.status().as_u16();
        let ct = r
            .headers()
            .get("content-type")
            .map(|v| v.to_str().unwrap_or("").to_string())
            .unwrap_or_default();
        let v: Value = r.json().unwrap_or(Value::Null);
        let ptrs = pointers(&v);
        let message = v["errors"]
            .as_array()
            .and_then(|a| {
                a.iter()
                    .find(|e| e["pointer"] == *pointer)
                    .map(|e| e["message"].as_str().unwrap_or("").to_string())
            })
            .unwrap_or_default();
        let ok = code == *status
            && ct == "application/problem+json"
            && v["status"] == *status
            && v["type"]
                .as_str()
                .is_some_and(|t| t.starts_with("urn:boomcuf:problem:"))
            && v["title"].is_string()
            && v["detail"].is_string()
            && ptrs.iter().any(|p| p == pointer)
            && !message.is_empty()
            && message.contains(words);
        if !ok {
            failures.push(format!(
                "{what}: expected {status} at {pointer} mentioning `{words}`, got {code} {ct} {v}"
            ));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));

    // Wrong media type.
    let r = c
        .post(s.url("/v1/analyses"))
        .header("content-type", "text/plain")
        .body("{}")
        .send()
        .unwrap();
    expect_problem(r, 415);

    // Nothing was queued; every rejection was counted; the service is still ready.
    let (_, list) = get_json(&c, &s.url("/v1/analyses"));
    assert_eq!(list["items"].as_array().unwrap().len(), 0);
    let text = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    let want = format!(
        "boomcuf_submissions_rejected_invalid_total {}",
        cases.len() + 1
    );
    assert!(text.lines().any(|l| l == want), "missing `{want}`:\n{text}");
    let (code, _) = get_json(&c, &s.url("/readyz"));
    assert_eq!(code, 200);
    // Several errors at once are all reported.
    let r = post_json(
        &c,
        &s.url("/v1/analyses"),
        r#"{"boom":{"length_m":-1},"material":{"poisson_ratio":2},"model":{"expansion":{"order":2}},"output":{"modes":0}}"#,
    );
    let p = expect_problem(r, 422);
    let mut ptrs = pointers(&p);
    ptrs.sort();
    assert_eq!(
        ptrs,
        ["/boom/length_m", "/material/poisson_ratio", "/output/modes"]
    );
}

/// Defects: a duplicate query parameter was reported at pointer `/query/.` with an empty
/// message; a token put in the query string was logged with the URL. Now the duplicate is
/// named with its range, and secret-looking parameters are logged as `REDACTED`.
#[test]
fn duplicate_query_parameters_are_named_and_secrets_are_not_logged() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let r = c.get(s.url("/v1/analyses?limit=5&limit=6")).send().unwrap();
    let p = expect_problem(r, 400);
    assert_eq!(pointers(&p), ["/query/limit"], "{p}");
    let message = p["errors"][0]["message"].as_str().unwrap_or("");
    assert!(
        message.contains("more than once") && message.contains("1..=100"),
        "{p}"
    );

    let r = c
        .get(s.url("/v1/analyses?access_token=SECRET-4711&limit=1"))
        .send()
        .unwrap();
    expect_problem(r, 400);
    let r = c
        .get(s.url("/v1/analyses?limit=1&api_key=SECRET-4712"))
        .send()
        .unwrap();
    expect_problem(r, 400);
    let log = s.log_text();
    assert!(log.contains("access_token=REDACTED"), "{log}");
    assert!(
        !log.contains("SECRET-4711") && !log.contains("SECRET-4712"),
        "{log}"
    );
}
