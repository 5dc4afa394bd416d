//! Fixed obstacles (SPEC §10): rigid shapes inside the domain whose surface is a no-slip
//! wall, met by interpolated bounce-back (Bouzidi, Firdaouss & Lallemand 2001) at the
//! exact wall distance of each link, and whose force is the momentum exchanged over
//! those links.
//!
//! The nodes inside an obstacle stay in the grid and in the fused kernels (which stay
//! free of per-node branches); nothing a fluid node reads from them survives: every
//! population a fluid node pulls from an obstacle node is overwritten by the link pass
//! ([`links`]) before the pull. Their ρ and u are set to 1 and 0 after every step, and
//! the mass and momentum sums leave them out.

use crate::boundary::Boundaries;
use crate::error::{Error, Result};
use crate::solid::BodyShape;
use crate::solid::shape::PreparedShape;

pub(crate) mod links;

/// A rigid obstacle, in lattice units (node (i, j) at (i + ½, j + ½)).
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Its shape: a disc, rectangle, star or polygon (not the whole domain).
    pub shape: BodyShape,
}

impl Obstacle {
    /// An obstacle of this shape.
    pub fn new(shape: BodyShape) -> Self {
        Obstacle { shape }
    }
}

/// Checks the obstacles against the grid: a shape each, inside the domain, at least a
/// node away from a periodic side (links are not followed across one), covering a node
/// and no node another covers. Returns, row-major, the obstacle (index + 1) covering each
/// node, 0 for fluid.
pub(crate) fn cover(
    obstacles: &[Obstacle],
    (nx, ny): (usize, usize),
    boundaries: &Boundaries,
) -> Result<Vec<u16>> {
    if obstacles.len() >= usize::from(u16::MAX) {
        return Err(Error::out_of_range(
            "obstacles",
            format!("{} entries", obstacles.len()),
            format!("at most {}", u16::MAX - 1),
        ));
    }
    let mut cover = vec![0u16; nx * ny];
    for (k, obstacle) in obstacles.iter().enumerate() {
        let name = format!("obstacles[{k}]");
        let shape = &obstacle.shape;
        shape.validate(&format!("{name}.shape"))?;
        let Some(((lo, hi), prepared)) = shape.bounding_box().zip(PreparedShape::new(shape)) else {
            return Err(Error::out_of_range(
                format!("{name}.shape"),
                "whole_domain",
                "an obstacle is a disc, rectangle, star or polygon",
            ));
        };
        let size = [nx as f64, ny as f64];
        let periodic = [boundaries.periodic_x(), boundaries.periodic_y()];
        for axis in 0..2 {
            // One node clear of a periodic side: a link never wraps around the grid.
            let margin = if periodic[axis] { 1.0 } else { 0.0 };
            if lo[axis] < margin || hi[axis] > size[axis] - margin {
                return Err(Error::out_of_range(
                    format!("{name}.shape"),
                    format!(
                        "{} from {:.3} to {:.3} nodes",
                        ["x", "y"][axis],
                        lo[axis],
                        hi[axis]
                    ),
                    if periodic[axis] {
                        format!(
                            "must lie inside the domain, 0 to {}, at least a node from its periodic sides",
                            size[axis]
                        )
                    } else {
                        format!("must lie inside the domain, 0 to {}", size[axis])
                    },
                ));
            }
        }
        let (i0, i1) = (
            lo[0].floor().max(0.0) as usize,
            (hi[0].ceil() as usize).min(nx),
        );
        let (j0, j1) = (
            lo[1].floor().max(0.0) as usize,
            (hi[1].ceil() as usize).min(ny),
        );
        let mut covered = 0usize;
        for j in j0..j1 {
            for i in i0..i1 {
                if prepared.signed_distance(node_position(i, j)) > 0.0 {
                    continue;
                }
                let at = &mut cover[j * nx + i];
                if *at != 0 {
                    return Err(Error::Conflict {
                        first: format!("obstacles[{}]", *at - 1),
                        second: name,
                        why: format!("both cover node ({i}, {j}): obstacles must not overlap"),
                    });
                }
                *at = k as u16 + 1;
                covered += 1;
            }
        }
        if covered == 0 {
            return Err(Error::out_of_range(
                format!("{name}.shape"),
                format!(
                    "{:.2} × {:.2} nodes, covering none",
                    hi[0] - lo[0],
                    hi[1] - lo[1]
                ),
                "must cover at least one node: a finer domain.dx",
            ));
        }
    }
    Ok(cover)
}

/// Where node (i, j) lies, in lattice units.
pub(crate) fn node_position(i: usize, j: usize) -> [f64; 2] {
    [i as f64 + 0.5, j as f64 + 0.5]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disc(center: [f64; 2], radius: f64) -> Obstacle {
        Obstacle::new(BodyShape::Disc { center, radius })
    }

    #[test]
    fn a_disc_covers_the_nodes_inside_its_circle() {
        let cover = cover(&[disc([10.0, 8.0], 3.0)], (20, 16), &Boundaries::channel()).unwrap();
        for j in 0..16 {
            for i in 0..20 {
                let [x, y] = node_position(i, j);
                let inside = (x - 10.0).hypot(y - 8.0) <= 3.0;
                assert_eq!(cover[j * 20 + i] == 1, inside, "node ({i}, {j})");
            }
        }
    }

    #[test]
    fn overlapping_outside_empty_and_whole_domain_obstacles_are_refused() {
        let grid = (40, 20);
        let channel = Boundaries::channel();
        let text = |r: Result<Vec<u16>>| r.unwrap_err().to_string();
        let both = text(cover(
            &[disc([10.0, 10.0], 4.0), disc([15.0, 10.0], 3.0)],
            grid,
            &channel,
        ));
        assert!(
            both.contains("obstacles[0]") && both.contains("obstacles[1]"),
            "{both}"
        );
        let outside = text(cover(&[disc([38.0, 10.0], 4.0)], grid, &channel));
        assert!(outside.contains("inside the domain"), "{outside}");
        // Channel: x is periodic, so an obstacle must keep a node from x = 0.
        let edge = text(cover(&[disc([4.5, 10.0], 4.0)], grid, &channel));
        assert!(edge.contains("periodic"), "{edge}");
        let tiny = text(cover(&[disc([10.0, 10.0], 0.1)], grid, &channel));
        assert!(tiny.contains("at least one node"), "{tiny}");
        let whole = text(cover(
            &[Obstacle::new(BodyShape::WholeDomain)],
            grid,
            &channel,
        ));
        assert!(whole.contains("obstacles[0].shape"), "{whole}");
    }
}
