//! A field that is absent (`None`), `null` (`Some(None)`) or a value (`Some(Some(v))`).

use serde::{Deserialize, Deserializer};

pub fn option<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
) -> Result<Option<Option<T>>, D::Error> {
    Option::<T>::deserialize(d).map(Some)
}
