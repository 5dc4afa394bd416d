//! Reference shapes of bodies as signed distance functions φ₀(X), negative inside
//! (SPEC §4), in reference coordinates (lattice units, node (i, j) at (i + ½, j + ½)).

use crate::error::{Error, Result};
use std::f64::consts::PI;

/// The reference shape of a body.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyShape {
    /// Every node of a domain periodic in x and y is solid.
    WholeDomain,
    /// An axis-aligned rectangle.
    Rectangle {
        /// Centre.
        center: [f64; 2],
        /// Extent along x.
        width: f64,
        /// Extent along y.
        height: f64,
    },
    /// A disc.
    Disc {
        /// Centre.
        center: [f64; 2],
        /// Radius.
        radius: f64,
    },
    /// A seven-pointed star: the 14-vertex polygon alternating tips and valleys, the
    /// first tip on the +x axis from the centre.
    Star {
        /// Centre.
        center: [f64; 2],
        /// Distance of the tips from the centre.
        tip_radius: f64,
        /// Distance of the valleys from the centre (less than the tips').
        valley_radius: f64,
    },
    /// A simple polygon, its vertices in order (either orientation).
    Polygon {
        /// The vertices.
        vertices: Vec<[f64; 2]>,
    },
}

/// Tips of the star.
pub const STAR_POINTS: usize = 7;

impl BodyShape {
    /// The star's vertices: tip k at angle 2πk/7, valley k half-way to the next tip.
    pub fn star_vertices(center: [f64; 2], tip_radius: f64, valley_radius: f64) -> Vec<[f64; 2]> {
        (0..2 * STAR_POINTS)
            .map(|k| {
                let r = if k % 2 == 0 {
                    tip_radius
                } else {
                    valley_radius
                };
                let a = PI * k as f64 / STAR_POINTS as f64;
                [center[0] + r * a.cos(), center[1] + r * a.sin()]
            })
            .collect()
    }

    /// Checks the shape's parameters; `name` prefixes the parameter names in errors.
    pub fn validate(&self, name: &str) -> Result<()> {
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::out_of_range(
                    format!("{name}.{field}"),
                    v,
                    "must be a finite number > 0",
                ))
            }
        };
        let finite_point = |field: &str, p: [f64; 2]| {
            if p.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err(Error::out_of_range(
                    format!("{name}.{field}"),
                    format!("{p:?}"),
                    "must be finite",
                ))
            }
        };
        match self {
            BodyShape::WholeDomain => Ok(()),
            BodyShape::Rectangle {
                center,
                width,
                height,
            } => {
                finite_point("center", *center)?;
                positive("width", *width)?;
                positive("height", *height)
            }
            BodyShape::Disc { center, radius } => {
                finite_point("center", *center)?;
                positive("radius", *radius)
            }
            BodyShape::Star {
                center,
                tip_radius,
                valley_radius,
            } => {
                finite_point("center", *center)?;
                positive("tip_radius", *tip_radius)?;
                positive("valley_radius", *valley_radius)?;
                if valley_radius >= tip_radius {
                    return Err(Error::out_of_range(
                        format!("{name}.valley_radius"),
                        valley_radius,
                        format!("must be less than tip_radius = {tip_radius}"),
                    ));
                }
                Ok(())
            }
            BodyShape::Polygon { vertices } => {
                if vertices.len() < 3 {
                    return Err(Error::out_of_range(
                        format!("{name}.vertices"),
                        format!("{} vertices", vertices.len()),
                        "a polygon needs at least 3",
                    ));
                }
                for (k, v) in vertices.iter().enumerate() {
                    finite_point(&format!("vertices[{k}]"), *v)?;
                }
                if signed_area(vertices).abs() < 1e-12 {
                    return Err(Error::out_of_range(
                        format!("{name}.vertices"),
                        "zero area",
                        "the polygon must enclose an area",
                    ));
                }
                if let Some((a, b)) = crossing_edges(vertices) {
                    return Err(Error::out_of_range(
                        format!("{name}.vertices"),
                        format!("edges {a} and {b} cross"),
                        "the polygon must be simple",
                    ));
                }
                Ok(())
            }
        }
    }

    /// The smallest axis-aligned box holding the shape, `(min, max)`; `None` for the
    /// whole domain.
    pub fn bounding_box(&self) -> Option<([f64; 2], [f64; 2])> {
        let around =
            |c: [f64; 2], hx: f64, hy: f64| Some(([c[0] - hx, c[1] - hy], [c[0] + hx, c[1] + hy]));
        let of_points = |v: &[[f64; 2]]| {
            let fold = |f: fn(f64, f64) -> f64, start: f64, k: usize| {
                v.iter().map(|p| p[k]).fold(start, f)
            };
            Some((
                [
                    fold(f64::min, f64::INFINITY, 0),
                    fold(f64::min, f64::INFINITY, 1),
                ],
                [
                    fold(f64::max, f64::NEG_INFINITY, 0),
                    fold(f64::max, f64::NEG_INFINITY, 1),
                ],
            ))
        };
        match self {
            BodyShape::WholeDomain => None,
            BodyShape::Rectangle {
                center,
                width,
                height,
            } => around(*center, width / 2.0, height / 2.0),
            BodyShape::Disc { center, radius } => around(*center, *radius, *radius),
            BodyShape::Star {
                center,
                tip_radius,
                valley_radius,
            } => of_points(&Self::star_vertices(*center, *tip_radius, *valley_radius)),
            BodyShape::Polygon { vertices } => of_points(vertices),
        }
    }

    /// The signed distance φ₀ at reference point `p` (negative inside); `None` for the
    /// whole domain, which has no boundary. For many points, `PreparedShape` does the
    /// same without rebuilding the shape each time.
    pub fn signed_distance(&self, p: [f64; 2]) -> Option<f64> {
        PreparedShape::new(self).map(|s| s.signed_distance(p))
    }
}

/// A shape made ready for the signed distance at many points (a body's every node,
/// every step): a star's vertices computed once, each edge with its direction and
/// inverse squared length.
#[derive(Clone, Debug)]
pub(crate) enum PreparedShape {
    Rectangle { center: [f64; 2], half: [f64; 2] },
    Disc { center: [f64; 2], radius: f64 },
    Polygon { edges: Vec<Edge> },
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Edge {
    start: [f64; 2],
    along: [f64; 2],
    /// y of the edge's end, exactly (start + along may round off it).
    end_y: f64,
    inverse_length_squared: f64,
    /// Δx/Δy of the edge, for the crossing test (unused where Δy = 0).
    run_per_rise: f64,
}

impl PreparedShape {
    /// `None` for the whole domain.
    pub(crate) fn new(shape: &BodyShape) -> Option<Self> {
        Some(match shape {
            BodyShape::WholeDomain => return None,
            BodyShape::Rectangle {
                center,
                width,
                height,
            } => PreparedShape::Rectangle {
                center: *center,
                half: [width / 2.0, height / 2.0],
            },
            BodyShape::Disc { center, radius } => PreparedShape::Disc {
                center: *center,
                radius: *radius,
            },
            BodyShape::Star {
                center,
                tip_radius,
                valley_radius,
            } => Self::polygon(&BodyShape::star_vertices(
                *center,
                *tip_radius,
                *valley_radius,
            )),
            BodyShape::Polygon { vertices } => Self::polygon(vertices),
        })
    }

    fn polygon(v: &[[f64; 2]]) -> Self {
        let n = v.len();
        let edges = (0..n)
            .map(|k| {
                let (a, b) = (v[k], v[(k + 1) % n]);
                let along = [b[0] - a[0], b[1] - a[1]];
                Edge {
                    start: a,
                    along,
                    end_y: b[1],
                    inverse_length_squared: 1.0 / (along[0] * along[0] + along[1] * along[1]),
                    run_per_rise: along[0] / along[1],
                }
            })
            .collect();
        PreparedShape::Polygon { edges }
    }

    /// φ₀ at reference point `p`, negative inside.
    #[inline]
    pub(crate) fn signed_distance(&self, p: [f64; 2]) -> f64 {
        match self {
            PreparedShape::Rectangle { center, half } => {
                let q = [
                    (p[0] - center[0]).abs() - half[0],
                    (p[1] - center[1]).abs() - half[1],
                ];
                let outside = norm(q[0].max(0.0), q[1].max(0.0));
                outside + q[0].max(q[1]).min(0.0)
            }
            PreparedShape::Disc { center, radius } => {
                norm(p[0] - center[0], p[1] - center[1]) - radius
            }
            PreparedShape::Polygon { edges } => polygon_distance(edges, p),
        }
    }
}

fn signed_area(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    0.5 * (0..n)
        .map(|k| v[k][0] * v[(k + 1) % n][1] - v[(k + 1) % n][0] * v[k][1])
        .sum::<f64>()
}

/// The first pair of non-adjacent edges that cross, if any.
fn crossing_edges(v: &[[f64; 2]]) -> Option<(usize, usize)> {
    let n = v.len();
    let orient = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    for a in 0..n {
        for b in a + 2..n {
            if a == 0 && b == n - 1 {
                continue; // adjacent through the closing edge
            }
            let (p, q, r, s) = (v[a], v[(a + 1) % n], v[b], v[(b + 1) % n]);
            let (d1, d2) = (orient(p, q, r), orient(p, q, s));
            let (d3, d4) = (orient(r, s, p), orient(r, s, q));
            if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
                return Some((a, b));
            }
        }
    }
    None
}

/// Distance to the nearest edge, negative inside (even–odd rule).
/// |(a, b)|. The relabelling evaluates a shape at every node of a body each step, and
/// `f64::hypot` (which guards against overflow that node coordinates cannot reach) costs
/// several times a square root.
#[inline]
fn norm(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

fn polygon_distance(edges: &[Edge], p: [f64; 2]) -> f64 {
    // The nearest edge by squared distance: one square root per point, not per edge.
    let mut nearest = f64::INFINITY;
    let mut inside = false;
    for e in edges {
        let (a, [ex, ey]) = (e.start, e.along);
        let (wx, wy) = (p[0] - a[0], p[1] - a[1]);
        let t = ((wx * ex + wy * ey) * e.inverse_length_squared).clamp(0.0, 1.0);
        let (qx, qy) = (wx - t * ex, wy - t * ey);
        nearest = nearest.min(qx * qx + qy * qy);
        if (a[1] > p[1]) != (e.end_y > p[1]) && p[0] < a[0] + (p[1] - a[1]) * e.run_per_rise {
            inside = !inside;
        }
    }
    let nearest = nearest.sqrt();
    if inside { -nearest } else { nearest }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disc_and_rectangle_have_their_closed_form_distances() {
        let disc = BodyShape::Disc {
            center: [10.0, 20.0],
            radius: 4.0,
        };
        assert_eq!(disc.signed_distance([10.0, 20.0]), Some(-4.0));
        assert!((disc.signed_distance([13.0, 24.0]).unwrap() - 1.0).abs() < 1e-15);
        let rect = BodyShape::Rectangle {
            center: [0.0, 0.0],
            width: 6.0,
            height: 2.0,
        };
        assert_eq!(rect.signed_distance([0.0, 0.0]), Some(-1.0));
        assert_eq!(rect.signed_distance([2.5, 0.0]), Some(-0.5));
        assert_eq!(rect.signed_distance([5.0, 0.0]), Some(2.0));
        assert!((rect.signed_distance([6.0, 5.0]).unwrap() - 5.0).abs() < 1e-15); // corner (3, 1): (3, 4) away
    }

    #[test]
    fn a_polygon_square_matches_the_rectangle_everywhere() {
        let rect = BodyShape::Rectangle {
            center: [1.0, -2.0],
            width: 3.0,
            height: 5.0,
        };
        let corners = vec![[-0.5, -4.5], [2.5, -4.5], [2.5, 0.5], [-0.5, 0.5]];
        for vertices in [corners.clone(), corners.into_iter().rev().collect()] {
            let poly = BodyShape::Polygon { vertices };
            for k in 0..400 {
                let p = [-4.0 + 0.023 * k as f64, -7.0 + 0.0371 * k as f64];
                let (a, b) = (
                    rect.signed_distance(p).unwrap(),
                    poly.signed_distance(p).unwrap(),
                );
                assert!(
                    (a - b).abs() < 1e-12,
                    "at {p:?}: rectangle {a}, polygon {b}"
                );
            }
        }
    }

    #[test]
    fn the_star_passes_through_its_tips_and_valleys_and_points_along_x_first() {
        let (center, tip, valley) = ([50.0, 40.0], 30.0, 15.0);
        let star = BodyShape::Star {
            center,
            tip_radius: tip,
            valley_radius: valley,
        };
        let vertices = BodyShape::star_vertices(center, tip, valley);
        assert_eq!(vertices.len(), 14);
        assert!(
            (vertices[0][0] - (center[0] + tip)).abs() < 1e-12
                && (vertices[0][1] - center[1]).abs() < 1e-12
        );
        for v in &vertices {
            assert!(star.signed_distance(*v).unwrap().abs() < 1e-12);
        }
        assert!(star.signed_distance(center).unwrap() < -valley * 0.5);
        for k in 0..STAR_POINTS {
            // Beyond a tip, radially, the nearest boundary point is the tip itself.
            let a = 2.0 * PI * k as f64 / STAR_POINTS as f64;
            let p = [
                center[0] + (tip + 2.0) * a.cos(),
                center[1] + (tip + 2.0) * a.sin(),
            ];
            assert!((star.signed_distance(p).unwrap() - 2.0).abs() < 1e-9);
        }
    }

    #[test]
    fn bad_shapes_are_refused_by_name() {
        let err = |s: BodyShape| s.validate("bodies[0].shape").unwrap_err().to_string();
        assert!(
            err(BodyShape::Disc {
                center: [0.0, 0.0],
                radius: 0.0
            })
            .contains("bodies[0].shape.radius = 0")
        );
        let star = BodyShape::Star {
            center: [0.0, 0.0],
            tip_radius: 1.0,
            valley_radius: 2.0,
        };
        assert!(err(star).contains("valley_radius = 2"));
        let bow_tie = BodyShape::Polygon {
            vertices: vec![[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 1.0]],
        };
        assert!(err(bow_tie).contains("must be simple"));
        let line = BodyShape::Polygon {
            vertices: vec![[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]],
        };
        assert!(err(line).contains("zero area"));
        let rect = BodyShape::Rectangle {
            center: [f64::NAN, 0.0],
            width: 1.0,
            height: 1.0,
        };
        assert!(err(rect).contains("center"));
    }
}
