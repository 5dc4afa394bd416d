//! VTK XML image data (`.vti`, binary) and the ParaView collection (`.pvd`) that lists a
//! run's frames with their physical times.
//!
//! The arrays go in one raw appended block, each as a little-endian `UInt64` byte count
//! followed by its `Float64` values, point-major: what ParaView and VTK read without
//! base64 or compression.

use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::Path;

/// One point array of a frame: a name and its values.
pub struct Array<'a> {
    /// The array's name in the file.
    pub name: &'a str,
    /// Components given per point: 1 (a scalar) or 2 (a vector in the plane, written
    /// with z = 0 as the 3 components VTK expects).
    pub components: usize,
    /// Point-major values, `points × components`, points row by row from (0, 0).
    pub values: &'a [f64],
}

/// The grid: `nx × ny` points at `origin + (i, j) spacing`.
#[derive(Clone, Copy, Debug)]
pub struct Grid {
    /// Points along x and y.
    pub n: [usize; 2],
    /// The first point, m.
    pub origin: [f64; 2],
    /// The node spacing, m.
    pub spacing: f64,
}

/// Writes one frame's arrays to `path`.
pub fn write_vti(path: &Path, grid: Grid, arrays: &[Array]) -> io::Result<()> {
    let points = grid.n[0] * grid.n[1];
    let mut header = String::new();
    let extent = format!("0 {} 0 {} 0 0", grid.n[0] - 1, grid.n[1] - 1);
    let _ = write!(
        header,
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <ImageData WholeExtent=\"{extent}\" Origin=\"{} {} 0\" Spacing=\"{s} {s} {s}\">\n    <Piece Extent=\"{extent}\">\n      <PointData>\n",
        grid.origin[0],
        grid.origin[1],
        s = grid.spacing
    );
    let mut offset = 0u64;
    for a in arrays {
        let components = if a.components == 1 { 1 } else { 3 };
        let _ = writeln!(
            header,
            "        <DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{components}\" format=\"appended\" offset=\"{offset}\"/>",
            a.name
        );
        offset += 8 + 8 * (points * components) as u64;
    }
    header.push_str(
        "      </PointData>\n    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n   _",
    );
    let mut out = io::BufWriter::new(std::fs::File::create(path)?);
    out.write_all(header.as_bytes())?;
    for a in arrays {
        let given = a.components;
        let components = if given == 1 { 1 } else { 3 };
        if a.values.len() != points * given {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "array {} has {} values for {points} points × {given}",
                    a.name,
                    a.values.len()
                ),
            ));
        }
        out.write_all(&((8 * points * components) as u64).to_le_bytes())?;
        for p in 0..points {
            for c in 0..components {
                let v = if c < given {
                    a.values[p * given + c]
                } else {
                    0.0
                };
                out.write_all(&v.to_le_bytes())?;
            }
        }
    }
    out.write_all(b"\n  </AppendedData>\n</VTKFile>\n")?;
    out.flush()
}

/// Writes the collection of `(time in s, file name)` frames to `path`.
pub fn write_pvd(path: &Path, frames: &[(f64, String)]) -> io::Result<()> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, file) in frames {
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    std::fs::write(path, s)
}
