//! ParaView files: VTK XML image data (`.vti`) of every field per snapshot, a structured
//! grid (`.vts`) of the bed surface with the fields for the general model, and the `.pvd`
//! collection that makes ParaView open a run as an animation. The data arrays are Float64,
//! little endian, inline base64 (`format="binary"`, a UInt64 byte count before the values).
//!
//! The fields are *cell* data on a grid of cell corners, as finite volumes hold them: an
//! nx × ny run is nx × ny VTK cells over (nx + 1) × (ny + 1) points, so ParaView draws the
//! whole domain, each cell one flat colour, without interpolating between cell averages. A
//! 1D run is one row of square cells of ΔX centred on Y = 0 (as its ESRI grids).

use std::io::{self, Write};

use crate::solver::Solver;

/// The fields written per cell, in order.
pub const FIELDS: [&str; 9] = ["H", "U", "V", "speed", "b", "eta", "J", "C", "moving"];

/// The fields of cell `k` = (i, j), in the order of [`FIELDS`].
pub fn cell_fields(s: &Solver, i: usize, j: usize) -> [f64; 9] {
    let k = s.grid.idx(i, j);
    let h = s.state.h[k];
    let (u, v) = s.state.velocity(k);
    let (b, eta) = (s.point(i, j, 0.0).1, s.point(i, j, h).1);
    [
        h,
        u,
        v,
        s.speed(k),
        b,
        eta,
        s.jacobian[k],
        s.correction[k],
        s.moving[k] as f64,
    ]
}

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 with padding.
pub fn base64(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for (q, keep) in [(18, true), (12, true), (6, c.len() > 1), (0, c.len() > 2)] {
            out.push(if keep {
                B64[(n >> q & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    out
}

/// Decodes standard base64 (whitespace ignored); `None` on a bad character.
pub fn unbase64(text: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let (mut acc, mut bits) = (0u32, 0);
    for ch in text.bytes() {
        let v = match ch {
            b'A'..=b'Z' => ch - b'A',
            b'a'..=b'z' => ch - b'a' + 26,
            b'0'..=b'9' => ch - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            b'=' | b' ' | b'\n' | b'\r' | b'\t' => continue,
            _ => return None,
        };
        acc = acc << 6 | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits & 0xff) as u8);
        }
    }
    Some(out)
}

/// One data array: a UInt64 byte count and the values, base64 together.
fn data_array(w: &mut dyn Write, name: &str, components: usize, values: &[f64]) -> io::Result<()> {
    let mut bytes = Vec::with_capacity(8 + 8 * values.len());
    bytes.extend_from_slice(&((8 * values.len()) as u64).to_le_bytes());
    for v in values {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    let name = if name.is_empty() {
        String::new()
    } else {
        format!(" Name=\"{name}\"")
    };
    writeln!(
        w,
        "        <DataArray type=\"Float64\"{name} NumberOfComponents=\"{components}\" \
         format=\"binary\">{}</DataArray>",
        base64(&bytes)
    )
}

fn header(w: &mut dyn Write, kind: &str) -> io::Result<()> {
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">"
    )
}

fn cell_data(s: &Solver, w: &mut dyn Write) -> io::Result<()> {
    let g = &s.grid;
    let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(g.cells()); FIELDS.len()];
    for j in 0..g.ny {
        for i in 0..g.nx {
            for (c, v) in columns.iter_mut().zip(cell_fields(s, i, j)) {
                c.push(v);
            }
        }
    }
    writeln!(w, "      <CellData Scalars=\"H\">")?;
    for (name, c) in FIELDS.iter().zip(&columns) {
        data_array(w, name, 1, c)?;
    }
    writeln!(w, "      </CellData>")
}

/// Cells along Y in the VTK files: the grid's, or one in 1D.
fn rows(s: &Solver) -> usize {
    if s.grid.is_2d() { s.grid.ny } else { 1 }
}

/// The point extent: cell corners 0..=nx by 0..=rows.
fn extent(s: &Solver) -> String {
    format!("0 {} 0 {} 0 0", s.grid.nx, rows(s))
}

/// Image data over the model coordinates (X, Y): the cells' corners from (X_min, Y_min)
/// (Y = −ΔX/2 in 1D) with every field of [`FIELDS`] as cell data and the time in the field
/// data.
pub fn write_vti(s: &Solver, w: &mut dyn Write) -> io::Result<()> {
    let g = &s.grid;
    header(w, "ImageData")?;
    let e = extent(s);
    let (y0, dy) = if g.is_2d() {
        (g.y_min, g.dy)
    } else {
        (-0.5 * g.dx, g.dx)
    };
    writeln!(
        w,
        "  <ImageData WholeExtent=\"{e}\" Origin=\"{:?} {:?} 0\" Spacing=\"{:?} {:?} 1\">",
        g.x_min, y0, g.dx, dy
    )?;
    writeln!(w, "    <FieldData>")?;
    data_array(w, "TimeValue", 1, &[s.time()])?;
    writeln!(w, "    </FieldData>")?;
    writeln!(w, "    <Piece Extent=\"{e}\">")?;
    cell_data(s, w)?;
    writeln!(w, "    </Piece>\n  </ImageData>\n</VTKFile>")
}

/// The bed surface point (x, y, z up) at fractional cell indices (`fi`, `fj`) (cell centres
/// at whole numbers): bilinear between the four nearest centres' points (`Solver::point`),
/// extrapolated half a cell beyond the outer ones; in 1D the row is extended ±ΔX/2 in y.
fn surface_point(s: &Solver, fi: f64, fj: f64) -> [f64; 3] {
    let g = &s.grid;
    let at = |i: usize, j: usize| {
        let (x, z, y) = s.point(i, j, 0.0);
        [x, y, z]
    };
    let span = |f: f64, n: usize| {
        if n < 2 {
            return (0, 0, 0.0);
        }
        let i0 = (f.floor().max(0.0) as usize).min(n - 2);
        (i0, i0 + 1, f - i0 as f64)
    };
    let (i0, i1, ti) = span(fi, g.nx);
    let lerp = |a: [f64; 3], b: [f64; 3], t: f64| [0, 1, 2].map(|c| a[c] + t * (b[c] - a[c]));
    if !g.is_2d() {
        let mut p = lerp(at(i0, 0), at(i1, 0), ti);
        p[1] += fj * g.dx;
        return p;
    }
    let (j0, j1, tj) = span(fj, g.ny);
    lerp(
        lerp(at(i0, j0), at(i1, j0), ti),
        lerp(at(i0, j1), at(i1, j1), ti),
        tj,
    )
}

/// A structured grid of the bed surface in Cartesian coordinates (x, y, z up): its points
/// the cells' corners ([`surface_point`] at half indices), every field of [`FIELDS`] as cell
/// data.
pub fn write_vts(s: &Solver, w: &mut dyn Write) -> io::Result<()> {
    let g = &s.grid;
    header(w, "StructuredGrid")?;
    let e = extent(s);
    writeln!(w, "  <StructuredGrid WholeExtent=\"{e}\">")?;
    writeln!(w, "    <FieldData>")?;
    data_array(w, "TimeValue", 1, &[s.time()])?;
    writeln!(w, "    </FieldData>")?;
    writeln!(w, "    <Piece Extent=\"{e}\">")?;
    cell_data(s, w)?;
    let mut points = Vec::with_capacity(3 * (g.nx + 1) * (rows(s) + 1));
    for j in 0..=rows(s) {
        for i in 0..=g.nx {
            points.extend(surface_point(s, i as f64 - 0.5, j as f64 - 0.5));
        }
    }
    writeln!(w, "      <Points>")?;
    data_array(w, "Points", 3, &points)?;
    writeln!(w, "      </Points>")?;
    writeln!(w, "    </Piece>\n  </StructuredGrid>\n</VTKFile>")
}

/// A `.pvd` collection of (time, file name) pairs.
pub fn write_pvd(entries: &[(f64, String)], w: &mut dyn Write) -> io::Result<()> {
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
    )?;
    writeln!(w, "  <Collection>")?;
    for (t, file) in entries {
        writeln!(
            w,
            "    <DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        )?;
    }
    writeln!(w, "  </Collection>\n</VTKFile>")
}

/// The named Float64 arrays of a file written by [`write_vti`] or [`write_vts`] (a small
/// reader for tests and checks): (name, values).
pub fn read_arrays(text: &str) -> Result<Vec<(String, Vec<f64>)>, String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find("<DataArray") {
        rest = &rest[start..];
        let open_end = rest.find('>').ok_or("unterminated <DataArray")?;
        let tag = &rest[..open_end];
        if !tag.contains("type=\"Float64\"") || !tag.contains("format=\"binary\"") {
            return Err(format!("unsupported data array: {tag}>"));
        }
        let name = tag
            .split("Name=\"")
            .nth(1)
            .and_then(|t| t.split('"').next())
            .unwrap_or("")
            .to_string();
        // The closing tag is sought after the opening one: a damaged '>' must not make the
        // body's slice run backwards.
        let close = open_end
            + 1
            + rest[open_end + 1..]
                .find("</DataArray>")
                .ok_or("missing </DataArray>")?;
        let bytes = unbase64(&rest[open_end + 1..close]).ok_or("bad base64")?;
        if bytes.len() < 8 {
            return Err(format!("{name}: no byte count"));
        }
        let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
        if n != bytes.len() - 8 || !n.is_multiple_of(8) {
            return Err(format!(
                "{name}: the byte count {n} does not match the {} bytes",
                bytes.len() - 8
            ));
        }
        let values = bytes[8..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        out.push((name, values));
        rest = &rest[close..];
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips() {
        for n in 0..20 {
            let bytes: Vec<u8> = (0..n).map(|i| (i * 37 + 11) as u8).collect();
            assert_eq!(unbase64(&base64(&bytes)).unwrap(), bytes);
        }
        assert_eq!(base64(b"Man"), "TWFu");
        assert_eq!(base64(b"Ma"), "TWE=");
        assert_eq!(base64(b"M"), "TQ==");
    }
}
