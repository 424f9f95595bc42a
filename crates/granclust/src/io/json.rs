//! JSON helpers: serde_json writes a non-finite f64 (NaN for an error that was not estimated)
//! as `null`; reading such a file back must give NaN, not a type error.

use serde::{Deserialize, Deserializer};

/// Deserializes an f64 that may have been written as `null` (NaN or ±∞) as NaN.
pub fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}
