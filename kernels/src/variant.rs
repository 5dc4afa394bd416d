//! The named list of kernel variants, so tests, benches and the command line can iterate
//! over them and users can pick one by name.

use std::fmt;
use std::str::FromStr;

/// A way of computing the LB step. Every variant is held to [`Variant::Reference`] by the
/// agreement tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variant {
    /// Separate scalar passes (stream; moments; equilibrium and collision), written
    /// plainly: the yardstick.
    Reference,
}

impl Variant {
    /// Every variant this build provides.
    pub fn all() -> &'static [Variant] {
        &[Variant::Reference]
    }

    /// The variant's name, as accepted by [`Variant::from_str`].
    pub fn name(self) -> &'static str {
        match self {
            Variant::Reference => "reference",
        }
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The error of parsing an unknown variant name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownVariant(pub String);

impl fmt::Display for UnknownVariant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<_> = Variant::all().iter().map(|v| v.name()).collect();
        write!(
            f,
            "kernel = {:?} is not a known variant: choose one of {}",
            self.0,
            names.join(", ")
        )
    }
}

impl std::error::Error for UnknownVariant {}

impl FromStr for Variant {
    type Err = UnknownVariant;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Variant::all()
            .iter()
            .copied()
            .find(|v| v.name() == s)
            .ok_or_else(|| UnknownVariant(s.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_are_refused() {
        for &v in Variant::all() {
            assert_eq!(v.name().parse::<Variant>(), Ok(v));
        }
        let err = "fused-f64x16".parse::<Variant>().unwrap_err();
        assert!(err.to_string().contains("fused-f64x16"));
        assert!(err.to_string().contains("reference"));
    }
}
