//! A study's points: the base request with each point's values set at the parameters'
//! pointers, each parsed and validated exactly as `POST /v1/analyses` would, and the study
//! as a whole checked against its limits. Every problem names a JSON pointer into the study
//! body and, for a point's problem, the point's index.

use super::spec::StudyRequest;
use crate::analysis::cost::estimate;
use crate::analysis::{parse_request, validate, AnalysisRequest, FieldError, Limits};
use serde_json::Value;

/// Most varied parameters of one study: a table of more columns of inputs is not a trade
/// study but a batch (submit the points explicitly, several studies).
pub const MAX_PARAMETERS: usize = 8;

/// Most problems reported for one study; the last entry then says how many were left out
/// (a grid of a thousand points with one bad base field would otherwise answer a thousand).
pub const MAX_REPORTED_ERRORS: usize = 100;

/// Two spin rates are the same sweep point when they differ by less than this, relative to
/// the larger (or absolutely below 1 rad/s): the rates of a range are computed as
/// `a + (b - a) i / (n - 1)`, a few ulp from the decimal the user wrote.
pub const SPIN_MATCH_TOLERANCE: f64 = 1e-9;

/// Limits of one study.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyLimits {
    /// The limits of each point (those of a single analysis).
    pub analysis: Limits,
    /// Most points of one study.
    pub max_points: usize,
    /// Largest estimated work of all the points together on the reference machine [s]
    /// (`analysis::cost`, summed over the points).
    pub max_work_s: f64,
    /// Longest time the validation of the points may take [s]: each point is validated like
    /// an analysis (physical checks included); a study whose checks take longer is refused
    /// before they end, not after seconds of CPU.
    pub max_validation_s: f64,
}

impl Default for StudyLimits {
    fn default() -> Self {
        StudyLimits {
            analysis: Limits::default(),
            max_points: 1000,
            max_work_s: 86_400.0,
            max_validation_s: 5.0,
        }
    }
}

/// One point of a study, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyPoint {
    /// Position in the study (grid order: the last parameter varies fastest).
    pub index: usize,
    /// The value of each parameter, in the order of `parameters`.
    pub values: Vec<Value>,
    /// The analysis of this point.
    pub request: AnalysisRequest,
    /// Its estimated work on the reference machine [s].
    pub work_s: f64,
}

/// Checks the study as a whole and returns its points, or every problem found (at most
/// [`MAX_REPORTED_ERRORS`]).
pub fn expand(
    study: &StudyRequest,
    limits: &StudyLimits,
) -> Result<Vec<StudyPoint>, Vec<FieldError>> {
    let mut errors = Vec::new();
    check_shape(study, limits, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    let mut points = Vec::new();
    let started = std::time::Instant::now();
    let count = study.point_count();
    for (index, values) in point_values(study).enumerate() {
        let spent_s = started.elapsed().as_secs_f64();
        if spent_s > limits.max_validation_s {
            return Err(vec![FieldError {
                pointer: values_pointer(study).to_string(),
                message: format!(
                    "checking the points took over {} s ({index} of {count} points checked \
                     in {spent_s:.1} s; --max-study-validation-s): use fewer points or smaller \
                     models, or split the study",
                    limits.max_validation_s
                ),
            }]);
        }
        match point(study, limits, index, values) {
            Ok(p) => points.push(p),
            Err(mut e) => errors.append(&mut e),
        }
        if errors.len() > MAX_REPORTED_ERRORS {
            break;
        }
    }
    if errors.is_empty() {
        let work: f64 = points.iter().map(|p| p.work_s).sum();
        if work > limits.max_work_s {
            errors.push(FieldError {
                pointer: values_pointer(study).to_string(),
                message: format!(
                    "the {} points would take about {work:.0} s together on the reference \
                     machine (limit {:.0} s); use fewer points or smaller models",
                    points.len(),
                    limits.max_work_s
                ),
            });
        }
    }
    if errors.len() > MAX_REPORTED_ERRORS {
        errors.truncate(MAX_REPORTED_ERRORS);
        errors.push(FieldError {
            pointer: values_pointer(study).to_string(),
            message: format!(
                "more problems were found; only the first {MAX_REPORTED_ERRORS} are listed"
            ),
        });
    }
    if errors.is_empty() {
        Ok(points)
    } else {
        Err(errors)
    }
}

fn fail(errors: &mut Vec<FieldError>, pointer: impl Into<String>, message: impl Into<String>) {
    errors.push(FieldError {
        pointer: pointer.into(),
        message: message.into(),
    });
}

/// `/grid` or `/points`: where the values are.
fn values_pointer(study: &StudyRequest) -> &'static str {
    if study.grid.is_some() {
        "/grid"
    } else {
        "/points"
    }
}

/// The study's own fields: parameters, the grid or the points, their count, the outputs.
fn check_shape(study: &StudyRequest, limits: &StudyLimits, errors: &mut Vec<FieldError>) {
    if !study.base.is_object() {
        fail(
            errors,
            "/base",
            "must be a JSON object (an analysis request)",
        );
    }
    let n = study.parameters.len();
    if n == 0 || n > MAX_PARAMETERS {
        fail(
            errors,
            "/parameters",
            format!("{n} parameters: allowed 1..={MAX_PARAMETERS}"),
        );
    }
    check_parameters(study, errors);
    if !check_values(study, n, errors) {
        return;
    }
    let count = study.point_count();
    if count == 0 || count > limits.max_points {
        fail(
            errors,
            values_pointer(study),
            format!("{count} points: allowed 1..={}", limits.max_points),
        );
    }
    let o = &study.outputs;
    if o.modes == 0 {
        fail(
            errors,
            "/outputs/modes",
            "0 is out of range: allowed 1 to the analysis' output.modes",
        );
    }
    for (k, w) in o.frequencies_at_spin_rad_s.iter().enumerate() {
        if !w.is_finite() {
            fail(
                errors,
                format!("/outputs/frequencies_at_spin_rad_s/{k}"),
                "must be a finite number",
            );
        }
    }
}

/// Each parameter's name (allowed characters, unique) and pointer (a JSON pointer
/// overlapping no earlier one).
fn check_parameters(study: &StudyRequest, errors: &mut Vec<FieldError>) {
    for (k, p) in study.parameters.iter().enumerate() {
        let name_ok = !p.name.is_empty()
            && p.name.len() <= 64
            && p.name
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b"_.-".contains(&b));
        if !name_ok {
            fail(
                errors,
                format!("/parameters/{k}/name"),
                "allowed: 1 to 64 of A-Z a-z 0-9 _ . -",
            );
        }
        if study.parameters[..k].iter().any(|q| q.name == p.name) {
            fail(
                errors,
                format!("/parameters/{k}/name"),
                format!("`{}` names an earlier parameter too", p.name),
            );
        }
        if !p.pointer.starts_with('/') || tokens(&p.pointer).is_none() {
            fail(
                errors,
                format!("/parameters/{k}/pointer"),
                "must be a JSON pointer (RFC 6901) starting with `/`, `~` only as `~0` or `~1`",
            );
        }
        let overlaps = study.parameters[..k].iter().any(|q| {
            let (a, b) = (q.pointer.as_str(), p.pointer.as_str());
            a == b || b.starts_with(&format!("{a}/")) || a.starts_with(&format!("{b}/"))
        });
        if overlaps {
            fail(
                errors,
                format!("/parameters/{k}/pointer"),
                "overlaps an earlier parameter's pointer (one would overwrite the other)",
            );
        }
    }
}

/// The grid's value lists or the points' values, one per each of the `n` parameters; `false`
/// when the study has both or neither (nothing more to check then).
fn check_values(study: &StudyRequest, n: usize, errors: &mut Vec<FieldError>) -> bool {
    match (&study.grid, &study.points) {
        (Some(_), Some(_)) | (None, None) => {
            fail(errors, "/", "give exactly one of `grid` and `points`");
            return false;
        }
        (Some(grid), None) => {
            if grid.len() != n {
                fail(
                    errors,
                    "/grid",
                    format!("{} value lists for {n} parameters", grid.len()),
                );
            }
            for (k, values) in grid.iter().enumerate() {
                if values.is_empty() {
                    fail(errors, format!("/grid/{k}"), "needs at least one value");
                }
            }
        }
        (None, Some(points)) => {
            for (i, values) in points.iter().enumerate() {
                if values.len() != n {
                    fail(
                        errors,
                        format!("/points/{i}"),
                        format!("{} values for {n} parameters", values.len()),
                    );
                }
            }
        }
    }
    true
}

/// Each point's values, in order (grid: the last parameter fastest).
fn point_values(study: &StudyRequest) -> Box<dyn Iterator<Item = Vec<Value>> + '_> {
    match (&study.grid, &study.points) {
        (Some(grid), _) => {
            let count = study.point_count();
            Box::new((0..count).map(move |mut i| {
                let mut values = vec![Value::Null; grid.len()];
                for (k, list) in grid.iter().enumerate().rev() {
                    values[k] = list[i % list.len()].clone();
                    i /= list.len();
                }
                values
            }))
        }
        (None, Some(points)) => Box::new(points.iter().cloned()),
        (None, None) => Box::new(std::iter::empty()),
    }
}

/// Where point `index`'s value of parameter `k` is in the study body.
fn value_pointer(study: &StudyRequest, index: usize, k: usize) -> String {
    match &study.grid {
        Some(grid) => {
            // The position of the point's value in the k-th list.
            let stride: usize = grid[k + 1..].iter().map(|l| l.len()).product();
            format!(
                "/grid/{k}/{}",
                (index / stride.max(1)) % grid[k].len().max(1)
            )
        }
        None => format!("/points/{index}/{k}"),
    }
}

/// The study-body pointer of a problem at `pointer` inside point `index`'s request: the
/// value that set it when a parameter did, else the base's field.
fn body_pointer(study: &StudyRequest, index: usize, pointer: &str) -> String {
    for (k, p) in study.parameters.iter().enumerate() {
        if pointer == p.pointer || pointer.starts_with(&format!("{}/", p.pointer)) {
            return value_pointer(study, index, k);
        }
    }
    if pointer == "/" {
        "/base".to_string()
    } else {
        format!("/base{pointer}")
    }
}

/// One point: the request built, parsed, validated, its outputs checked against its sweep.
fn point(
    study: &StudyRequest,
    limits: &StudyLimits,
    index: usize,
    values: Vec<Value>,
) -> Result<StudyPoint, Vec<FieldError>> {
    let label = label(study, index, &values);
    let mut body = study.base.clone();
    for (k, (p, v)) in study.parameters.iter().zip(&values).enumerate() {
        if let Err(why) = set_pointer(&mut body, &p.pointer, v.clone()) {
            return Err(vec![FieldError {
                pointer: format!("/parameters/{k}/pointer"),
                message: format!("{label}: {why}"),
            }]);
        }
    }
    let at = |e: FieldError| FieldError {
        pointer: body_pointer(study, index, &e.pointer),
        message: format!("{label}: {} (field {})", e.message, e.pointer),
    };
    let text = body.to_string();
    let request = parse_request(&text).map_err(|e| vec![at(e)])?;
    validate(&request, &limits.analysis).map_err(|e| e.into_iter().map(at).collect::<Vec<_>>())?;
    let mut errors = Vec::new();
    let o = &study.outputs;
    if o.modes > request.output.modes {
        fail(
            &mut errors,
            "/outputs/modes",
            format!(
                "{label}: {} frequencies asked, the analysis computes {} (output.modes)",
                o.modes, request.output.modes
            ),
        );
    }
    let rates = request.spin.rates();
    for (k, &w) in o.frequencies_at_spin_rad_s.iter().enumerate() {
        if sweep_index(&rates, w).is_none() {
            fail(
                &mut errors,
                format!("/outputs/frequencies_at_spin_rad_s/{k}"),
                format!(
                    "{label}: {w} rad/s is not a spin rate of the sweep ({} points from {} to \
                     {} rad/s); give it in `spin`",
                    rates.len(),
                    rates.first().copied().unwrap_or(0.0),
                    rates.last().copied().unwrap_or(0.0)
                ),
            );
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let work_s = estimate(&request).work_seconds;
    Ok(StudyPoint {
        index,
        values,
        request,
        work_s,
    })
}

/// `point 3 (length_m=1, tip_mass_kg=0.2)`.
fn label(study: &StudyRequest, index: usize, values: &[Value]) -> String {
    let parts: Vec<String> = study
        .parameters
        .iter()
        .zip(values)
        .map(|(p, v)| format!("{}={v}", p.name))
        .collect();
    format!("point {index} ({})", parts.join(", "))
}

/// The index of the sweep point at spin rate `w` (within [`SPIN_MATCH_TOLERANCE`]).
pub(crate) fn sweep_index(rates: &[f64], w: f64) -> Option<usize> {
    rates
        .iter()
        .position(|&r| (r - w).abs() <= SPIN_MATCH_TOLERANCE * r.abs().max(w.abs()).max(1.0))
}

/// The reference tokens of a JSON pointer (`~1` is `/`, `~0` is `~`); `None` if malformed.
fn tokens(pointer: &str) -> Option<Vec<String>> {
    let rest = pointer.strip_prefix('/')?;
    rest.split('/')
        .map(|t| {
            let mut out = String::new();
            let mut chars = t.chars();
            while let Some(c) = chars.next() {
                if c == '~' {
                    match chars.next() {
                        Some('0') => out.push('~'),
                        Some('1') => out.push('/'),
                        _ => return None,
                    }
                } else {
                    out.push(c);
                }
            }
            Some(out)
        })
        .collect()
}

/// Sets `value` at `pointer` in `doc`, creating missing object members on the way (a
/// `null` on the way counts as missing); an array element must exist.
pub fn set_pointer(doc: &mut Value, pointer: &str, value: Value) -> Result<(), String> {
    let tokens = tokens(pointer).ok_or_else(|| format!("`{pointer}` is not a JSON pointer"))?;
    let Some((last, path)) = tokens.split_last() else {
        return Err("the pointer names the whole request".to_string());
    };
    let mut at = doc;
    for t in path {
        if at.is_null() {
            *at = Value::Object(serde_json::Map::new());
        }
        at = step(at, t, pointer)?;
    }
    if at.is_null() {
        *at = Value::Object(serde_json::Map::new());
    }
    match at {
        Value::Object(map) => {
            map.insert(last.clone(), value);
            Ok(())
        }
        Value::Array(items) => {
            let slot = last
                .parse::<usize>()
                .ok()
                .and_then(|i| items.get_mut(i))
                .ok_or_else(|| format!("`{pointer}`: no element `{last}` in the array"))?;
            *slot = value;
            Ok(())
        }
        _ => Err(format!(
            "`{pointer}` goes through a value that is not an object"
        )),
    }
}

fn step<'a>(at: &'a mut Value, token: &str, pointer: &str) -> Result<&'a mut Value, String> {
    match at {
        Value::Object(map) => Ok(map.entry(token.to_string()).or_insert(Value::Null)),
        Value::Array(items) => token
            .parse::<usize>()
            .ok()
            .and_then(|i| items.get_mut(i))
            .ok_or_else(|| format!("`{pointer}`: no element `{token}` in the array")),
        _ => Err(format!(
            "`{pointer}` goes through a value that is not an object"
        )),
    }
}

#[cfg(test)]
mod tests;
