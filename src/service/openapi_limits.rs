//! The OpenAPI document made the contract: every range and item count the validator
//! enforces, written into the generated schemas (`analysis::validate::ranges` and the
//! server's limits), so that a request valid by the schema is one the server takes (up to the
//! cost limits, which involve several fields and are documented as `422`) and one it refuses
//! is invalid by the schema.

use crate::analysis::validate::ranges::{
    FieldRange, MAX_ENGINE_ORDER, MAX_ENGINE_ORDERS, MAX_ORDER, MAX_SECTION_POINTS,
    MAX_SHAPE_SPINS, MAX_STATIONS, SCHEMA_RANGES,
};
use crate::analysis::validate::satellite::MAX_BOOMS;
use crate::analysis::Limits;
use serde_json::{json, Value};

/// Writes the limits into a serialized OpenAPI document.
pub fn apply(doc: &mut Value, limits: &Limits) {
    for (schema, property, range) in SCHEMA_RANGES {
        if let Some(p) = property_mut(doc, schema, property) {
            set_range(p, range);
        }
    }
    let ints: [(&str, &str, u64, u64); 9] = [
        ("BoomPatternInput", "count", 1, MAX_BOOMS as u64),
        ("ExpansionInput", "order", 1, MAX_ORDER as u64),
        ("ElementsInput", "count", 1, limits.max_elements as u64),
        ("OutputInput", "modes", 1, limits.max_modes as u64),
        ("SpinInput", "steps", 1, limits.max_spin_points as u64),
        (
            "ModeShapeOutput",
            "stations_along_boom",
            2,
            MAX_STATIONS as u64,
        ),
        (
            "ModeShapeOutput",
            "points_across_section",
            2,
            MAX_SECTION_POINTS as u64,
        ),
        ("OutputInput", "engine_orders", 1, MAX_ENGINE_ORDER as u64),
        ("StudyOutputs", "modes", 1, limits.max_modes as u64),
    ];
    for (schema, property, lo, hi) in ints {
        if let Some(p) = property_mut(doc, schema, property) {
            set_integer(p, lo, hi);
        }
    }
    let counts: [(&str, &str, u64, u64); 12] = [
        ("HubInput", "spin_axis", 3, 3),
        ("SatelliteInput", "spin_axis", 3, 3),
        ("SatelliteInput", "booms", 1, MAX_BOOMS as u64),
        ("HubBodyInput", "centre_of_mass_m", 3, 3),
        ("HubBodyInput", "inertia_kg_m2", 3, 3),
        ("SatelliteBoomInput", "root_m", 3, 3),
        ("SatelliteBoomInput", "direction", 3, 3),
        ("BoomPatternInput", "first_direction", 3, 3),
        ("TipLoadInput", "offset_m", 3, 3),
        (
            "SpinInput",
            "values_rad_s",
            1,
            limits.max_spin_points as u64,
        ),
        ("OutputInput", "engine_orders", 0, MAX_ENGINE_ORDERS as u64),
        ("ModeShapeOutput", "spins_rad_s", 0, MAX_SHAPE_SPINS as u64),
    ];
    for (schema, property, lo, hi) in counts {
        if let Some(p) = property_mut(doc, schema, property) {
            p["minItems"] = json!(lo);
            p["maxItems"] = json!(hi);
        }
    }
    // The inertia tensor: three rows of three components, each in its range.
    if let Some(p) = property_mut(doc, "HubBodyInput", "inertia_kg_m2") {
        let row = &mut p["items"];
        row["minItems"] = json!(3);
        row["maxItems"] = json!(3);
        set_range(row, &crate::analysis::validate::ranges::HUB_INERTIA);
    }
    close_section_variants(doc);
    parameters(doc, limits);
    frequency_axis(doc);
    study_request(doc);
}

/// The Campbell picture's `f_min_hz` and `f_max_hz`: the ends of a frequency axis a picture
/// can show (`export::campbell` refuses others with 422; a schema-valid `f_max_hz=5e248` was
/// one). That the span is wide enough involves both, which JSON Schema cannot state: a
/// documented 422.
fn frequency_axis(doc: &mut Value) {
    use crate::export::campbell::{MAX_FREQUENCY_HZ, MIN_FREQUENCY_MAX_HZ};
    let Some(paths) = doc.get_mut("paths").and_then(Value::as_object_mut) else {
        return;
    };
    let params = paths
        .values_mut()
        .filter_map(Value::as_object_mut)
        .flat_map(|ops| ops.values_mut())
        .filter_map(|op| op.get_mut("parameters").and_then(Value::as_array_mut))
        .flatten();
    for p in params {
        let lowest = match p["name"].as_str() {
            Some("f_min_hz") => 0.0,
            Some("f_max_hz") => MIN_FREQUENCY_MAX_HZ,
            _ => continue,
        };
        p["schema"]["minimum"] = json!(lowest);
        p["schema"]["maximum"] = json!(MAX_FREQUENCY_HZ);
    }
}

/// `POST /v1/studies`: 1 to 8 parameters, exactly one of `grid` and `points`, each value list
/// or point non-empty, the values any JSON (what the pointer's field takes; the server
/// validates each point's request).
fn study_request(doc: &mut Value) {
    use crate::trade::MAX_PARAMETERS;
    let Some(s) = doc.pointer_mut("/components/schemas/StudyRequest") else {
        return;
    };
    let any =
        json!({"description": "A value for the parameter's field (any JSON; usually a number)."});
    if let Some(p) = s.pointer_mut("/properties/parameters") {
        p["minItems"] = json!(1);
        p["maxItems"] = json!(MAX_PARAMETERS);
    }
    if let Some(g) = s.pointer_mut("/properties/grid") {
        g["minItems"] = json!(1);
        g["maxItems"] = json!(MAX_PARAMETERS);
        g["items"] = json!({"type": "array", "minItems": 1, "items": any.clone()});
        g["description"] = json!(
            "One list of values per parameter, in the order of `parameters` (as many lists as \
             parameters): the points are their cartesian product, the last parameter varying \
             fastest."
        );
    }
    if let Some(p) = s.pointer_mut("/properties/points") {
        p["minItems"] = json!(1);
        p["items"] = json!({
            "type": "array",
            "minItems": 1,
            "maxItems": MAX_PARAMETERS,
            "items": any,
        });
        p["description"] =
            json!("One value per parameter (in the order of `parameters`) for each point.");
    }
    s["oneOf"] = json!([
        {"title": "grid", "required": ["grid"], "properties": {"grid": {"type": "array"}}},
        {"title": "points", "required": ["points"], "properties": {"points": {"type": "array"}}},
    ]);
}

/// The schema of `property` in the component `schema` (`Name::variant` for a variant of a
/// tagged `oneOf`, found by its `kind`).
fn property_mut<'a>(doc: &'a mut Value, schema: &str, property: &str) -> Option<&'a mut Value> {
    let (name, variant) = match schema.split_once("::") {
        Some((n, v)) => (n, Some(v)),
        None => (schema, None),
    };
    let s = doc.pointer_mut(&format!("/components/schemas/{name}"))?;
    let object = match variant {
        None => s,
        Some(v) => s["oneOf"]
            .as_array_mut()?
            .iter_mut()
            .find(|o| o.pointer("/properties/kind/enum/0").and_then(Value::as_str) == Some(v))?,
    };
    object.get_mut("properties")?.get_mut(property)
}

/// The numeric bounds on a number (or on the items of an array of numbers).
fn set_range(p: &mut Value, range: &FieldRange) {
    let target = if p.get("items").is_some() {
        &mut p["items"]
    } else {
        p
    };
    if range.lo_open {
        target["exclusiveMinimum"] = json!(range.lo);
    } else {
        target["minimum"] = json!(range.lo);
    }
    if range.hi_open {
        target["exclusiveMaximum"] = json!(range.hi);
    } else {
        target["maximum"] = json!(range.hi);
    }
}

fn set_integer(p: &mut Value, lo: u64, hi: u64) {
    let target = if p.get("items").is_some() {
        &mut p["items"]
    } else {
        p
    };
    target["minimum"] = json!(lo);
    target["maximum"] = json!(hi);
}

/// The section's variants take no other property than theirs (`deny_unknown_fields`).
fn close_section_variants(doc: &mut Value) {
    if let Some(variants) = doc
        .pointer_mut("/components/schemas/SectionInput/oneOf")
        .and_then(Value::as_array_mut)
    {
        for v in variants {
            v["additionalProperties"] = json!(false);
        }
    }
}

/// Path and query parameters: ids, mode numbers, resolutions, page sizes, cursors.
fn parameters(doc: &mut Value, limits: &Limits) {
    let rules = parameter_rules(limits);
    let Some(paths) = doc.get_mut("paths").and_then(Value::as_object_mut) else {
        return;
    };
    for item in paths.values_mut() {
        let Some(ops) = item.as_object_mut() else {
            continue;
        };
        for op in ops.values_mut() {
            let Some(params) = op.get_mut("parameters").and_then(Value::as_array_mut) else {
                continue;
            };
            for p in params {
                let name = p["name"].as_str().unwrap_or("").to_string();
                if let Some((_, schema)) = rules.iter().find(|(n, _)| *n == name) {
                    p["schema"] = schema.clone();
                }
            }
        }
    }
}

/// The schema of each path or query parameter, by name.
fn parameter_rules(limits: &Limits) -> Vec<(&'static str, Value)> {
    let statuses = "(queued|running|succeeded|failed|cancelled)";
    vec![
        ("id", json!({"type": "string", "pattern": "^[0-9a-f]{16}$"})),
        (
            "k",
            json!({"type": "integer", "minimum": 1, "maximum": limits.max_modes}),
        ),
        (
            "stations",
            json!({"type": "integer", "minimum": 2, "maximum": MAX_STATIONS}),
        ),
        (
            "points",
            json!({"type": "integer", "minimum": 2, "maximum": MAX_SECTION_POINTS}),
        ),
        (
            "limit",
            json!({"type": "integer", "minimum": 1, "maximum": 100}),
        ),
        (
            // An event id `ATTEMPT-POINTS-PHASE` or `ATTEMPT-POINTS` (events.rs), or empty: a new stream.
            "Last-Event-ID",
            json!({"type": "string", "pattern": "^([0-9]{1,9}-[0-9]{1,15}(-[0-9])?)?$"}),
        ),
        (
            "cursor",
            json!({"type": "string", "pattern": "^[1-9][0-9]{0,17}$"}),
        ),
        (
            "label",
            crate::service::label::label_schema(
                "Only the jobs with exactly this label (every character as submitted; no prefix or pattern matching).",
            ),
        ),
        (
            "status",
            json!({"type": "string", "pattern": format!("^{statuses}(,{statuses})*$")}),
        ),
        (
            "spin",
            json!({"type": "number", "format": "double", "minimum": 0.0, "maximum": crate::analysis::validate::MAX_SPIN_RAD_S}),
        ),
        // The study table's format (http/query.rs, StudyTableQuery).
        ("format", json!({"type": "string", "enum": ["json", "csv"]})),
        // The Campbell diagram's options (crate::export::campbell).
        (
            "spin_unit",
            json!({"type": "string", "enum": ["rad_s", "rpm"]}),
        ),
        (
            "frame",
            json!({"type": "string", "enum": crate::export::campbell::FRAMES}),
        ),
        (
            "model",
            json!({"type": "string", "enum": crate::export::campbell::MODELS}),
        ),
        (
            "f_min_hz",
            json!({"type": "number", "format": "double", "minimum": 0.0}),
        ),
        (
            "f_max_hz",
            json!({"type": "number", "format": "double", "minimum": 0.0}),
        ),
        (
            "spin_min_rad_s",
            json!({"type": "number", "format": "double", "minimum": 0.0, "maximum": crate::export::campbell::MAX_SPIN_AXIS_RAD_S}),
        ),
        (
            "spin_max_rad_s",
            json!({"type": "number", "format": "double", "minimum": 0.0, "maximum": crate::export::campbell::MAX_SPIN_AXIS_RAD_S}),
        ),
        (
            "modes",
            json!({"type": "integer", "minimum": 1, "maximum": limits.max_modes}),
        ),
        (
            "width",
            json!({"type": "number", "minimum": crate::export::campbell::MIN_SIZE_PX, "maximum": crate::export::campbell::MAX_SIZE_PX}),
        ),
        (
            "height",
            json!({"type": "number", "minimum": crate::export::campbell::MIN_SIZE_PX, "maximum": crate::export::campbell::MAX_SIZE_PX}),
        ),
    ]
}
