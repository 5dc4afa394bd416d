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

/// A way of computing the LB step: the scalar reference or one of the fused kernels of
/// [`Variant::all`], chosen by name (`"fused-f64x8-aa/uniform".parse()`). Only the
/// listed kernels can be named or built. Every variant is held to
/// [`Variant::REFERENCE`] by the agreement tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Variant(Kind);

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Kind {
    Reference,
    Fused {
        family: usize,
        specialisation: Specialisation,
    },
}

/// The fused kernels: lane width, stores, name. A `Kind::Fused` indexes this table, so
/// every variant that exists is one of these.
const FUSED: [(Width, Stores, &str); 6] = [
    (Width::Scalar, Stores::Cached, "fused-scalar"),
    (Width::X4, Stores::Cached, "fused-f64x4"),
    (Width::X8, Stores::Cached, "fused-f64x8"),
    (Width::X8, Stores::Streaming, "fused-f64x8-nt"),
    (Width::X4, Stores::InPlace, "fused-f64x4-aa"),
    (Width::X8, Stores::InPlace, "fused-f64x8-aa"),
];

fn available(family: usize) -> bool {
    FUSED[family].1 != Stores::Streaming || STREAMING_AVAILABLE
}

static ALL: std::sync::LazyLock<Vec<Variant>> = std::sync::LazyLock::new(|| {
    let mut all = vec![Variant::REFERENCE];
    for family in (0..FUSED.len()).filter(|&f| available(f)) {
        for specialisation in [Specialisation::Uniform, Specialisation::Field] {
            all.push(Variant(Kind::Fused {
                family,
                specialisation,
            }));
        }
    }
    all
});

impl Variant {
    /// Separate scalar passes (stream; moments; equilibrium and collision), written
    /// plainly: the yardstick.
    pub const REFERENCE: Variant = Variant(Kind::Reference);

    /// Every variant this build provides.
    pub fn all() -> &'static [Variant] {
        &ALL
    }

    /// The fused variants only.
    pub fn fused() -> impl Iterator<Item = Variant> {
        Self::all()
            .iter()
            .copied()
            .filter(|v| *v != Variant::REFERENCE)
    }

    /// The fused kernel of this lane width and stores, if the build provides one.
    pub fn fused_kernel(
        width: Width,
        stores: Stores,
        specialisation: Specialisation,
    ) -> Option<Variant> {
        let family = FUSED
            .iter()
            .position(|&(w, s, _)| w == width && s == stores)?;
        available(family).then_some(Variant(Kind::Fused {
            family,
            specialisation,
        }))
    }

    /// A fused variant's lane width, stores and specialisation; `None` for the reference.
    pub fn fused_parts(self) -> Option<(Width, Stores, Specialisation)> {
        match self.0 {
            Kind::Reference => None,
            Kind::Fused {
                family,
                specialisation,
            } => Some((FUSED[family].0, FUSED[family].1, specialisation)),
        }
    }

    /// The variant's full name, as accepted by [`Variant::from_str`], e.g.
    /// `fused-f64x8/uniform`.
    pub fn name(self) -> String {
        match self.0 {
            Kind::Reference => "reference".into(),
            Kind::Fused {
                family,
                specialisation,
            } => {
                let suffix = match specialisation {
                    Specialisation::Uniform => "uniform",
                    Specialisation::Field => "field",
                };
                format!("{}/{suffix}", FUSED[family].2)
            }
        }
    }

    /// The specialisation of a fused variant; the reference handles any coefficients.
    pub fn specialisation(self) -> Option<Specialisation> {
        self.fused_parts().map(|(_, _, s)| s)
    }

    /// The same kernel with another specialisation (the reference is returned as is).
    pub fn with_specialisation(self, specialisation: Specialisation) -> Variant {
        match self.0 {
            Kind::Reference => self,
            Kind::Fused { family, .. } => Variant(Kind::Fused {
                family,
                specialisation,
            }),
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

    #[test]
    fn only_listed_kernels_can_be_built() {
        // Four lanes with streaming stores, scalar in place: not in the list.
        for (width, stores) in [
            (Width::X4, Stores::Streaming),
            (Width::Scalar, Stores::InPlace),
            (Width::Scalar, Stores::Streaming),
        ] {
            assert_eq!(
                Variant::fused_kernel(width, stores, Specialisation::Uniform),
                None
            );
        }
        for &v in Variant::all() {
            if let Some((w, s, spec)) = v.fused_parts() {
                assert_eq!(Variant::fused_kernel(w, s, spec), Some(v));
            }
            assert!(!v.name().contains("unknown"), "{v}");
        }
    }
}
