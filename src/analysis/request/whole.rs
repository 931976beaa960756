//! Whole numbers as JSON Schema reads them: `5` and `5.0` are the same integer (a fraction,
//! a negative number or one beyond the type is an error naming what was found). Also the
//! trade study's whole numbers (`crate::trade::spec`).

use serde::de::{Deserializer, Error, Unexpected};
use serde::Deserialize;

/// Any JSON number that is a whole number of the target type.
fn convert<T: TryFrom<u64>, E: Error>(v: serde_json::Number) -> Result<T, E> {
    let whole = if let Some(u) = v.as_u64() {
        Some(u)
    } else if let Some(f) = v.as_f64() {
        (f.fract() == 0.0 && f >= 0.0 && f <= u64::MAX as f64).then_some(f as u64)
    } else {
        None
    };
    let expected = &"a non-negative whole number";
    let u = whole.ok_or_else(|| match v.as_f64() {
        Some(f) => E::invalid_type(Unexpected::Float(f), expected),
        None => E::invalid_type(Unexpected::Other("number"), expected),
    })?;
    T::try_from(u).map_err(|_| E::invalid_value(Unexpected::Unsigned(u), &"a smaller whole number"))
}

pub fn number<'de, D: Deserializer<'de>, T: TryFrom<u64>>(d: D) -> Result<T, D::Error> {
    convert(serde_json::Number::deserialize(d)?)
}

pub fn optional<'de, D: Deserializer<'de>, T: TryFrom<u64>>(d: D) -> Result<Option<T>, D::Error> {
    Option::<serde_json::Number>::deserialize(d)?
        .map(convert)
        .transpose()
}

pub fn numbers<'de, D: Deserializer<'de>, T: TryFrom<u64>>(d: D) -> Result<Vec<T>, D::Error> {
    Vec::<serde_json::Number>::deserialize(d)?
        .into_iter()
        .map(convert)
        .collect()
}
