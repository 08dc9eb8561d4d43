//! Reading back what serde_json wrote: it writes a non-finite number as null.

use serde::{Deserialize, Deserializer};

/// A number that is +∞ when there is nothing to bound (a lower bound, a gap with no mix found):
/// serde_json writes it as null, so null reads back as +∞.
pub(super) fn f64_or_infinity<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}
