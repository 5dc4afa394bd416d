//! A window's state in a checkpoint, read back into a body built from the same case.

use super::*;

impl WindowedBody {
    /// The state a checkpoint needs: the window's place and size, d, φ, the layers and
    /// the previous step's velocity over the window and its ring.
    pub fn save(&self, e: &mut crate::checkpoint::Encoder) {
        for axis in 0..2 {
            e.isize(self.origin[axis]);
            e.usize(self.size[axis]);
        }
        e.f64s(&self.d[0]);
        e.f64s(&self.d[1]);
        e.f64s(&self.phi);
        e.bytes(&self.layer);
        e.f64s(&self.previous_u[0]);
        e.f64s(&self.previous_u[1]);
    }

    /// Reads what [`WindowedBody::save`] wrote.
    pub fn load(&mut self, domain: &Domain, d: &mut crate::checkpoint::Decoder) -> Result<()> {
        let mut origin = [0; 2];
        let mut size = [0; 2];
        for axis in 0..2 {
            origin[axis] = d.isize("a window's origin")?;
            size[axis] = d.usize("a window's size")?;
            let n = domain.extent(axis);
            let fits = if self.span[axis] {
                origin[axis] == -self.images && size[axis] as isize == n + 2 * self.images
            } else if domain.periodic(axis) {
                size[axis] as isize <= n
            } else {
                origin[axis] >= 0 && origin[axis] + size[axis] as isize <= n
            };
            if !fits || size[axis] == 0 {
                return Err(Error::Checkpoint(format!(
                    "body {}'s window (origin {}, size {}) along axis {axis} does not fit this domain",
                    self.index, origin[axis], size[axis]
                )));
            }
        }
        let nodes = size[0] * size[1];
        let ring = (size[0] + 2 * RING as usize) * (size[1] + 2 * RING as usize);
        let dx = d.f64s("a body's displacement", Some(nodes))?;
        let dy = d.f64s("a body's displacement", Some(nodes))?;
        let phi = d.f64s("a body's level set", Some(nodes))?;
        let layer = d.bytes("a body's layers", Some(nodes))?;
        let ux = d.f64s("a body's previous velocity", Some(ring))?;
        let uy = d.f64s("a body's previous velocity", Some(ring))?;
        self.origin = origin;
        self.size = size;
        self.d = [dx, dy];
        self.phi = phi;
        self.layer = layer;
        self.work.flags_current = false;
        self.previous_u = [ux, uy];
        self.find_walls(domain);
        Ok(())
    }
}
