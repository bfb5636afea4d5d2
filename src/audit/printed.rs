//! A number as the paper prints it: its value and its printed precision.
//!
//! The audit calls a recomputed value *agreeing* when it lies within half a unit of the last
//! printed digit (times a slack factor), widened only by the propagated rounding of the printed
//! inputs where that applies. [`Printed`] keeps the number of decimals from the CSV text so that
//! precision is data, not a guess.

use serde::{Deserialize, Deserializer};

/// A printed number: value and absolute resolution (one unit of the last printed digit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Printed {
    /// The value.
    pub value: f64,
    /// One unit in the last printed place (0.01 for `4.26`, 1e-10 for `7.68E-08`, 1 for `12`).
    pub ulp: f64,
}

impl Printed {
    /// Parse `"4.26"`, `"7.68E-08"`, `"-117.3365"`, `"100"`.
    pub fn parse(s: &str) -> Option<Self> {
        let t = s.trim();
        let value: f64 = t.parse().ok()?;
        let (mant, exp) = match t.find(['e', 'E']) {
            Some(i) => (&t[..i], t[i + 1..].parse::<i32>().ok()?),
            None => (t, 0),
        };
        let decimals = mant.find('.').map(|i| (mant.len() - i - 1) as i32).unwrap_or(0);
        Some(Self { value, ulp: 10f64.powi(exp - decimals) })
    }

    /// Half a unit in the last place: the largest rounding error of the print.
    pub fn half_ulp(&self) -> f64 {
        0.5 * self.ulp
    }
}

impl<'de> Deserialize<'de> for Printed {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Printed::parse(&s).ok_or_else(|| serde::de::Error::custom(format!("not a number: `{s}`")))
    }
}
