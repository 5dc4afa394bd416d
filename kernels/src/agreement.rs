//! The measure by which kernel variants are held to the reference (SPEC §8).

/// Below this magnitude, values are compared as if they were this large, so that a value
/// of 1e-300 against an exact zero does not count as billions of ulps.
pub const ABSOLUTE_FLOOR: f64 = 1e-15;

/// The distance between `a` and `b` in units in the last place of the larger of the two
/// magnitudes (floored at [`ABSOLUTE_FLOOR`]). Non-finite or differently signed infinite
/// values are infinitely far apart unless bitwise equal.
pub fn ulps(a: f64, b: f64) -> f64 {
    if a.to_bits() == b.to_bits() {
        return 0.0;
    }
    if !a.is_finite() || !b.is_finite() {
        return f64::INFINITY;
    }
    let scale = a.abs().max(b.abs()).max(ABSOLUTE_FLOOR);
    (a - b).abs() / ulp(scale)
}

/// The spacing of doubles at `x` (x > 0, finite).
pub fn ulp(x: f64) -> f64 {
    let x = x.abs();
    f64::from_bits(x.to_bits() + 1) - x
}

/// The largest [`ulps`] over two equally long slices.
pub fn max_ulps(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "compared slices differ in length");
    a.iter()
        .zip(b)
        .map(|(&x, &y)| ulps(x, y))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbours_are_one_ulp_apart_and_the_floor_applies_near_zero() {
        let x = 0.1_f64;
        let next = f64::from_bits(x.to_bits() + 1);
        assert_eq!(ulps(x, next), 1.0);
        assert_eq!(ulps(x, x), 0.0);
        assert_eq!(ulps(0.0, 1e-300), 1e-300 / ulp(ABSOLUTE_FLOOR));
        assert!(ulps(0.0, 1e-14) > 1e15);
        assert_eq!(ulps(f64::NAN, 0.0), f64::INFINITY);
    }
}
