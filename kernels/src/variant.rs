//! The named list of kernel variants, so tests, benches and the command line can iterate
//! over them and users can pick one by name.

use crate::fused::{STREAMING_AVAILABLE, Stores, Width};
use std::fmt;
use std::str::FromStr;

/// Which coefficients a fused kernel reads per node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Specialisation {
    /// Uniform force and τ, held in registers: pure fluid.
    Uniform,
    /// Force per node and τ from each node's material label.
    Field,
}

/// A way of computing the LB step. Every variant is held to [`Variant::Reference`] by the
/// agreement tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variant {
    /// Separate scalar passes (stream; moments; equilibrium and collision), written
    /// plainly: the yardstick.
    Reference,
    /// The fused one-pass row kernel of [`crate::fused`].
    Fused {
        /// Nodes per instruction.
        width: Width,
        /// Ordinary or streaming (non-temporal) population stores.
        stores: Stores,
        /// Which coefficients it reads per node.
        specialisation: Specialisation,
    },
}

const FUSED: [(Width, Stores, &str); 6] = [
    (Width::Scalar, Stores::Cached, "fused-scalar"),
    (Width::X4, Stores::Cached, "fused-f64x4"),
    (Width::X8, Stores::Cached, "fused-f64x8"),
    (Width::X8, Stores::Streaming, "fused-f64x8-nt"),
    (Width::X4, Stores::InPlace, "fused-f64x4-aa"),
    (Width::X8, Stores::InPlace, "fused-f64x8-aa"),
];

static ALL: std::sync::LazyLock<Vec<Variant>> = std::sync::LazyLock::new(|| {
    let mut all = vec![Variant::Reference];
    for (width, stores, _) in FUSED {
        if stores == Stores::Streaming && !STREAMING_AVAILABLE {
            continue;
        }
        for specialisation in [Specialisation::Uniform, Specialisation::Field] {
            all.push(Variant::Fused {
                width,
                stores,
                specialisation,
            });
        }
    }
    all
});

impl Variant {
    /// Every variant this build provides.
    pub fn all() -> &'static [Variant] {
        &ALL
    }

    /// The fused variants only.
    pub fn fused() -> impl Iterator<Item = Variant> {
        Self::all()
            .iter()
            .copied()
            .filter(|v| *v != Variant::Reference)
    }

    /// The variant's full name, as accepted by [`Variant::from_str`], e.g.
    /// `fused-f64x8/uniform`.
    pub fn name(self) -> String {
        match self {
            Variant::Reference => "reference".into(),
            Variant::Fused {
                width,
                stores,
                specialisation,
            } => {
                let family = FUSED
                    .iter()
                    .find(|(w, s, _)| *w == width && *s == stores)
                    .map_or("fused-unknown", |(_, _, name)| name);
                let suffix = match specialisation {
                    Specialisation::Uniform => "uniform",
                    Specialisation::Field => "field",
                };
                format!("{family}/{suffix}")
            }
        }
    }

    /// The specialisation of a fused variant; the reference handles any coefficients.
    pub fn specialisation(self) -> Option<Specialisation> {
        match self {
            Variant::Reference => None,
            Variant::Fused { specialisation, .. } => Some(specialisation),
        }
    }

    /// The same kernel with another specialisation (the reference is returned as is).
    pub fn with_specialisation(self, specialisation: Specialisation) -> Variant {
        match self {
            Variant::Reference => Variant::Reference,
            Variant::Fused { width, stores, .. } => Variant::Fused {
                width,
                stores,
                specialisation,
            },
        }
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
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
        assert!(Variant::all().len() >= 7);
        let err = "fused-f64x16".parse::<Variant>().unwrap_err();
        assert!(err.to_string().contains("fused-f64x16"));
        assert!(err.to_string().contains("fused-f64x8/uniform"));
    }
}
