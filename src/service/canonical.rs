//! Canonical JSON of a validated request: the identity of a job (with the solver version),
//! stored as the job's input, returned by `GET /v1/analyses/{id}/input` and computed.
//!
//! The request is parsed into its typed form first, so defaults are filled in and field
//! order, whitespace and number spelling (`1`, `1.0`, `1e0`) of the submission do not matter.
//! What the typed form still tells apart although the analysis does not is then written one
//! way ([`canonical_request`]): a zero base radius, given in m or as a ratio, is the default
//! (none given), and `-0` is `0`. Object keys are written sorted, with no whitespace.

use crate::analysis::AnalysisRequest;
use serde_json::Value;

pub fn canonical_json(req: &AnalysisRequest) -> Result<String, serde_json::Error> {
    let value = serde_json::to_value(canonical_request(req))?;
    let mut out = String::new();
    write(&value, &mut out)?;
    Ok(out)
}

/// The request with each spelling of one analysis written the same way. The base radius is
/// `r0 = base_radius_m`, or `base_radius_ratio * L`, or 0 with neither
/// (`analysis::plan::base_radius_m`): 0 in either field is neither. (With a satellite both
/// must be absent, so a request valid before is valid after.)
pub fn canonical_request(req: &AnalysisRequest) -> AnalysisRequest {
    let mut r = req.clone();
    let zero = |v: Option<f64>| v.filter(|x| *x != 0.0);
    r.hub.base_radius_m = zero(r.hub.base_radius_m);
    if r.hub.base_radius_m.is_none() {
        r.hub.base_radius_ratio = zero(r.hub.base_radius_ratio);
    }
    r
}

fn write(v: &Value, out: &mut String) -> Result<(), serde_json::Error> {
    match v {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            out.push('{');
            for (i, k) in keys.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&serde_json::to_string(k)?);
                out.push(':');
                if let Some(child) = map.get(k) {
                    write(child, out)?;
                }
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write(item, out)?;
            }
            out.push(']');
        }
        // `-0.0` is `0.0` (every range check and product treats them alike).
        Value::Number(n) if n.as_f64() == Some(0.0) && n.is_f64() => out.push_str("0.0"),
        other => out.push_str(&serde_json::to_string(other)?),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::parse_request;

    #[test]
    fn spelling_and_defaults_do_not_matter() {
        let a = parse_request(r#"{"boom":{"length_m":1,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.005}},"output":{"modes":3}}"#).unwrap();
        let b = parse_request(r#"{ "output": {"modes": 3, "engine_orders": [1,2,3]},
            "boom": {"section": {"height_m": 5e-3, "width_m": 1.0e-2, "kind": "rectangle", "rotation_rad": 0}, "length_m": 1.0}}"#).unwrap();
        assert_eq!(canonical_json(&a).unwrap(), canonical_json(&b).unwrap());
        let c = parse_request(r#"{"output":{"modes":4}}"#).unwrap();
        assert_ne!(canonical_json(&a).unwrap(), canonical_json(&c).unwrap());
        // It round-trips to the same request.
        let text = canonical_json(&a).unwrap();
        assert_eq!(parse_request(&text).unwrap(), a);
        assert!(!text.contains(' '));
    }

    #[test]
    fn a_zero_base_radius_is_the_default_in_either_field() {
        let omitted = parse_request(r#"{"output":{"modes":3}}"#).unwrap();
        let spellings = [
            r#"{"output":{"modes":3},"hub":{"base_radius_ratio":0}}"#,
            r#"{"hub":{"base_radius_m":0.0},"output":{"modes":3}}"#,
            r#"{"hub":{"base_radius_m":-0.0,"spin_axis":[1,0,-0]},"output":{"modes":3}}"#,
        ];
        let expected = canonical_json(&omitted).unwrap();
        assert!(!expected.contains("base_radius"), "{expected}");
        for text in spellings {
            let r = parse_request(text).unwrap();
            assert_ne!(r, omitted, "the typed forms differ: {text}");
            assert_eq!(canonical_json(&r).unwrap(), expected, "{text}");
        }
        // A radius that is not zero stays as given, in its own field.
        let ratio = parse_request(r#"{"hub":{"base_radius_ratio":1}}"#).unwrap();
        assert!(canonical_json(&ratio)
            .unwrap()
            .contains(r#""base_radius_ratio":1.0"#));
        // Both given stays both given, for validation to refuse as before.
        let both = parse_request(r#"{"hub":{"base_radius_m":0.5,"base_radius_ratio":0}}"#).unwrap();
        let c = canonical_request(&both);
        assert_eq!(
            (c.hub.base_radius_m, c.hub.base_radius_ratio),
            (Some(0.5), Some(0.0))
        );
    }
}
