//! Canonical JSON of a validated request: the identity of a job (with the solver version).
//!
//! The request is parsed into its typed form first, so defaults are filled in and field
//! order, whitespace and number spelling (`1`, `1.0`, `1e0`) of the submission do not matter;
//! object keys are then written sorted, with no whitespace.

use crate::analysis::AnalysisRequest;
use serde_json::Value;

pub fn canonical_json(req: &AnalysisRequest) -> Result<String, serde_json::Error> {
    let value = serde_json::to_value(req)?;
    let mut out = String::new();
    write(&value, &mut out)?;
    Ok(out)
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
}
