//! A job's label: the submitter's free-text name for it (`"label"` beside the analysis
//! request in `POST /v1/analyses`, the `label` filter of the job list). Job metadata, not
//! analysis input: it is taken off the body before the request is parsed, so it is no part of
//! the job's identity (docs/service.md, "Labels").

use crate::analysis::FieldError;
use serde_json::Value;

/// Longest label [characters, Unicode scalar values].
pub const MAX_LABEL_CHARS: usize = 200;

/// The rule, as the errors and the OpenAPI document state it.
pub const LABEL_RULE: &str = "1 to 200 characters, none of them a control character \
     (U+0000 to U+001F, U+007F to U+009F)";

/// The label's JSON Schema (the OpenAPI document's submission property and list parameter).
pub fn label_schema(description: &str) -> Value {
    serde_json::json!({
        "type": "string",
        "minLength": 1,
        "maxLength": MAX_LABEL_CHARS,
        "pattern": "^[^\\u0000-\\u001F\\u007F-\\u009F]*$",
        "description": description,
    })
}

/// Why `label` is not a label (the allowed range named), if it is not.
pub fn label_problem(label: &str) -> Option<String> {
    let n = label.chars().count();
    if n == 0 {
        return Some(format!(
            "an empty label is not allowed: allowed {LABEL_RULE} (leave `label` out for none)"
        ));
    }
    if n > MAX_LABEL_CHARS {
        return Some(format!(
            "{n} characters is out of range: allowed {LABEL_RULE}"
        ));
    }
    label
        .chars()
        .enumerate()
        .find(|(_, ch)| ch.is_control())
        .map(|(i, ch)| {
            format!(
                "control character U+{:04X} at character {} is not allowed: allowed {LABEL_RULE}",
                u32::from(ch),
                i + 1
            )
        })
}

/// A submission's body taken apart: its `label` (if the top-level object has one) and the
/// analysis request's JSON without it. `Err` is the field error of a `label` that is not a
/// string (400, malformed); a string that breaks the rule is returned for the caller to
/// report with the request's other range errors (422).
pub struct Submission {
    pub label: Option<String>,
    /// The request's text: the body itself when it has no `label`.
    pub request_json: Option<String>,
}

/// Takes `label` off a JSON object body. A body that is not JSON (or not an object) is left
/// to the request's own parse, which names what is wrong with it.
pub fn split_label(body: &str) -> Result<Submission, FieldError> {
    let none = Submission {
        label: None,
        request_json: None,
    };
    // Cheap test first: most bodies have no label.
    if !body.contains("\"label\"") {
        return Ok(none);
    }
    let Ok(Value::Object(mut map)) = serde_json::from_str::<Value>(body) else {
        return Ok(none);
    };
    let Some(label) = map.shift_remove("label") else {
        return Ok(none);
    };
    let Value::String(label) = label else {
        return Err(FieldError {
            pointer: "/label".to_string(),
            message: format!(
                "invalid type: {}, expected a string ({LABEL_RULE})",
                kind_of(&label)
            ),
        });
    };
    let rest = serde_json::to_string(&Value::Object(map)).map_err(|e| FieldError {
        pointer: "/".to_string(),
        message: format!("the request could not be re-encoded: {e}"),
    })?;
    Ok(Submission {
        label: Some(label),
        request_json: Some(rest),
    })
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule() {
        assert_eq!(label_problem("run 7: tip mass 0.5 — Ω sweep"), None);
        assert_eq!(label_problem(&"é".repeat(200)), None);
        let long = label_problem(&"a".repeat(201)).unwrap_or_default();
        assert!(long.starts_with("201 characters is out of range"), "{long}");
        assert!(label_problem("").is_some());
        let tab = label_problem("a\tb").unwrap_or_default();
        assert!(tab.contains("U+0009 at character 2"), "{tab}");
        assert!(label_problem("a\u{85}").is_some());
    }

    #[test]
    fn taken_off_the_body_in_order() {
        let s =
            split_label(r#"{"output":{"modes":3},"label":"x","spin":{"values_rad_s":[0,1.5]}}"#)
                .unwrap();
        assert_eq!(s.label.as_deref(), Some("x"));
        assert_eq!(
            s.request_json.as_deref(),
            Some(r#"{"output":{"modes":3},"spin":{"values_rad_s":[0,1.5]}}"#)
        );
        // Nested `label` keys are the request's business, not the job's.
        let s = split_label(r#"{"boom":{"label":"x"}}"#).unwrap();
        assert!(s.label.is_none() && s.request_json.is_none());
        let e = split_label(r#"{"label":7}"#).err().map(|e| e.pointer);
        assert_eq!(e.as_deref(), Some("/label"));
    }
}
