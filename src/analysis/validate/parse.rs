//! The strict reading of a request: exactly one JSON value, an object, with nothing after it,
//! and objects wherever the schema has objects (serde would otherwise accept a struct's
//! fields as an array, `{"spin": [0, 20, 21]}`, positionally).

use super::FieldError;
use crate::analysis::request::AnalysisRequest;
use serde_json::Value;

/// Parses JSON into a request, reporting the failing field as a JSON pointer.
pub fn parse_request(json: &str) -> Result<AnalysisRequest, FieldError> {
    let mut de = serde_json::Deserializer::from_str(json);
    let request: AnalysisRequest = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let pointer = path_to_pointer(e.path());
        let message = for_a_person(&e.into_inner().to_string(), pointer != "/");
        FieldError { pointer, message }
    })?;
    de.end().map_err(|e| FieldError {
        pointer: "/".to_string(),
        message: format!("{e}: exactly one JSON object is expected, with nothing after it"),
    })?;
    // Both parses succeed here: the first one did.
    let input: Value = serde_json::from_str(json).map_err(|e| FieldError {
        pointer: "/".to_string(),
        message: e.to_string(),
    })?;
    let typed = serde_json::to_value(&request).map_err(|e| FieldError {
        pointer: "/".to_string(),
        message: format!("the request could not be re-encoded: {e}"),
    })?;
    if let Some(pointer) = array_for_object(&input, &typed, String::new()) {
        let at = if pointer.is_empty() {
            "/".to_string()
        } else {
            pointer
        };
        return Err(FieldError {
            message: "invalid type: an array, expected an object (give the fields by name)"
                .to_string(),
            pointer: at,
        });
    }
    Ok(request)
}

/// serde's message as a person reads it: without serde_json's `at line 1 column 399` where the
/// pointer already names the field (`located`), and with the JSON kinds instead of Rust's
/// (`expected f64` -> `expected a number`).
fn for_a_person(message: &str, located: bool) -> String {
    let mut m = message.to_string();
    if located {
        if let Some(i) = m.rfind(" at line ") {
            let tail = &m[i + " at line ".len()..];
            let mut words = tail.split(' ');
            let positional = matches!(
                (words.next(), words.next(), words.next(), words.next()),
                (Some(l), Some("column"), Some(c), None)
                    if l.bytes().all(|b| b.is_ascii_digit()) && c.bytes().all(|b| b.is_ascii_digit())
            );
            if positional {
                m.truncate(i);
            }
        }
    }
    for (rust, json) in [
        ("expected f64", "expected a number"),
        ("expected u32", "expected a whole number"),
        ("expected u64", "expected a whole number"),
        ("expected usize", "expected a whole number"),
        ("expected u16", "expected a whole number"),
        ("expected u8", "expected a whole number"),
    ] {
        m = m.replace(rust, json);
    }
    m
}

/// The first place where the input has an array and the typed request (re-encoded) an
/// object: serde took a struct's fields positionally.
fn array_for_object(input: &Value, typed: &Value, at: String) -> Option<String> {
    match (input, typed) {
        (Value::Array(_), Value::Object(_)) => Some(at),
        (Value::Object(a), Value::Object(b)) => a.iter().find_map(|(k, v)| {
            let child = format!("{at}/{}", escape(k));
            b.get(k).and_then(|t| array_for_object(v, t, child))
        }),
        (Value::Array(a), Value::Array(b)) => a
            .iter()
            .zip(b)
            .enumerate()
            .find_map(|(i, (v, t))| array_for_object(v, t, format!("{at}/{i}"))),
        _ => None,
    }
}

fn escape(key: &str) -> String {
    key.replace('~', "~0").replace('/', "~1")
}

fn path_to_pointer(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for seg in path.iter() {
        match seg {
            Segment::Seq { index } => out.push_str(&format!("/{index}")),
            Segment::Map { key } => out.push_str(&format!("/{}", escape(key))),
            Segment::Enum { variant } => out.push_str(&format!("/{variant}")),
            Segment::Unknown => {}
        }
    }
    if out.is_empty() {
        "/".to_string()
    } else {
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pointer_of(json: &str) -> String {
        parse_request(json)
            .map(|_| String::new())
            .unwrap_or_else(|e| e.pointer)
    }

    #[test]
    fn one_object_with_named_fields_and_nothing_after_it() {
        assert!(parse_request(r#"{"output":{"modes":3}}"#).is_ok());
        assert_eq!(pointer_of(r#"{"output":{"modes":3}} x"#), "/");
        assert_eq!(pointer_of(r#"{} {}"#), "/");
        assert_eq!(pointer_of(r#"{"spin":[0,20,21]}"#), "/spin");
        assert_eq!(pointer_of(r#"{"boom":[1.2]}"#), "/boom");
        assert_eq!(pointer_of(r#"{"spin":[null,null]}"#), "/spin");
        assert_eq!(pointer_of("[]"), "/");
        assert_eq!(pointer_of(r#"{"boom":{"section":[]}}"#), "/boom/section");
        // The pointer names the field: no serde position, JSON's kinds.
        let e = parse_request(r#"{"spin":{"from_rad_s":"abc","to_rad_s":1,"steps":3}}"#)
            .expect_err("a string for a number");
        assert_eq!(e.pointer, "/spin/from_rad_s");
        assert_eq!(e.message, "invalid type: string \"abc\", expected a number");
        // Arrays the schema has stay arrays.
        assert!(
            parse_request(r#"{"hub":{"spin_axis":[0,0,1]},"spin":{"values_rad_s":[1,2]}}"#).is_ok()
        );
    }
}
