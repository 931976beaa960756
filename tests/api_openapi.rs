//! The OpenAPI document: the committed `openapi/openapi.json` is the generated one, and it
//! describes every endpoint with its schemas and errors.

use serde_json::Value;

const COMMITTED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json");

#[test]
fn committed_document_matches_the_generated_one() {
    let generated = boomcuf::service::openapi::document().unwrap();
    let committed = std::fs::read_to_string(COMMITTED).unwrap_or_default();
    assert!(
        generated == committed,
        "openapi/openapi.json is stale: run `cargo run --release -- openapi --out openapi/openapi.json`"
    );
    // The command's own check agrees.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_boomcuf"))
        .args(["openapi", "--check", COMMITTED])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let other = tempfile::NamedTempFile::new().unwrap();
    std::fs::write(other.path(), "{}\n").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_boomcuf"))
        .args(["openapi", "--check"])
        .arg(other.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn document_describes_every_endpoint() {
    let doc: Value = serde_json::from_str(&boomcuf::service::openapi::document().unwrap()).unwrap();
    assert_eq!(doc["openapi"], "3.1.0");
    let paths = doc["paths"].as_object().unwrap();
    for (path, methods) in [
        ("/v1/analyses", &["post", "get"][..]),
        ("/v1/analyses/{id}", &["get", "delete"]),
        ("/v1/analyses/{id}/result", &["get"]),
        ("/v1/analyses/{id}/input", &["get"]),
        ("/v1/analyses/{id}/events", &["get"]),
        ("/v1/analyses/{id}/modes/{k}", &["get"]),
        ("/v1/presets", &["get"]),
        ("/v1/presets/{name}", &["get"]),
        ("/healthz", &["get"]),
        ("/readyz", &["get"]),
        ("/metrics", &["get"]),
    ] {
        for m in methods {
            let op = &paths[path][*m];
            assert!(op.is_object(), "{m} {path} missing");
            assert!(op["responses"].as_object().is_some_and(|r| !r.is_empty()));
        }
    }
    let post = &paths["/v1/analyses"]["post"];
    let body = &post["requestBody"]["content"]["application/json"];
    // The submission: the request's properties and the job's label (which the request
    // itself, as `input` returns it, does not have).
    assert_eq!(
        body["schema"]["$ref"],
        "#/components/schemas/AnalysisSubmission"
    );
    let submission = &doc["components"]["schemas"]["AnalysisSubmission"]["properties"];
    let request = &doc["components"]["schemas"]["AnalysisRequest"]["properties"];
    assert_eq!(submission["label"]["maxLength"], 200);
    assert!(request.get("label").is_none());
    for (name, schema) in request.as_object().unwrap() {
        assert_eq!(&submission[name], schema, "{name}");
    }
    let delete = &paths["/v1/analyses/{id}"]["delete"]["responses"];
    for code in ["200", "202", "204", "403", "404", "409"] {
        assert!(delete[code].is_object(), "DELETE {code}");
    }
    let list = paths["/v1/analyses"]["get"]["parameters"]
        .as_array()
        .unwrap();
    assert!(list.iter().any(|p| p["name"] == "label"));
    assert_eq!(body["example"]["model"]["expansion"]["order"], 6);
    for code in ["200", "202", "400", "413", "415", "422", "503"] {
        assert!(post["responses"][code].is_object(), "POST {code}");
    }
    assert!(post["responses"]["202"]["headers"]["Location"].is_object());
    assert!(post["responses"]["503"]["headers"]["Retry-After"].is_object());
    let problem = &post["responses"]["422"]["content"]["application/problem+json"];
    assert_eq!(problem["schema"]["$ref"], "#/components/schemas/Problem");
    assert!(problem["example"]["errors"][0]["pointer"].is_string());
    let schemas = doc["components"]["schemas"].as_object().unwrap();
    for name in [
        "AnalysisRequest",
        "AnalysisResult",
        "JobStatus",
        "JobList",
        "Problem",
        "ProblemField",
        "ModeShapeSet",
        "ProgressEvent",
        "PresetInfo",
        "Readiness",
    ] {
        assert!(schemas.contains_key(name), "schema {name} missing");
    }
    assert!(schemas["JobStatus"]["example"].is_object());
    assert!(schemas["Problem"]["example"].is_object());
}

/// What schemathesis with its default settings found missing: the rate limit's
/// `429` on `POST /v1/studies` (both submissions take from `--max-submissions-per-minute`)
/// and the frequency axis' allowed ends on the Campbell picture's `f_min_hz` / `f_max_hz`
/// (a schema-valid `f_max_hz=5e248` was refused with 422).
#[test]
fn submissions_document_their_429_and_the_frequency_axis_its_range() {
    let doc: Value = serde_json::from_str(&boomcuf::service::openapi::document().unwrap()).unwrap();
    for path in ["/v1/analyses", "/v1/studies"] {
        let r = &doc["paths"][path]["post"]["responses"]["429"];
        let text = r["description"].as_str().unwrap_or("");
        assert!(
            text.contains("--max-submissions-per-minute")
                && r["headers"]["Retry-After"].is_object(),
            "{path}: {r}"
        );
    }
    // The CSV has no axis: the SVG's.
    let params = doc["paths"]["/v1/analyses/{id}/campbell.svg"]["get"]["parameters"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    let schema = |name: &str| {
        params
            .iter()
            .find(|p| p["name"] == name)
            .map(|p| p["schema"].clone())
            .unwrap_or_else(|| panic!("campbell.svg: no parameter {name}"))
    };
    let (lo, hi) = (schema("f_min_hz"), schema("f_max_hz"));
    assert_eq!(lo["minimum"], 0.0, "{lo}");
    assert_eq!(lo["maximum"], 1e6, "{lo}");
    assert_eq!(hi["minimum"], 1e-3, "{hi}");
    assert_eq!(hi["maximum"], 1e6, "{hi}");
}
