//! Single-band GeoTIFF rasters (striped or tiled; f32, f64 or integer samples; uncompressed,
//! LZW or Deflate), read into a [`Raster`] and written from per-cell values, with the pure
//! Rust `tiff` crate. The georeferencing is the GeoTIFF one: `ModelPixelScale` (square
//! pixels) and `ModelTiepoint` (or a `ModelTransformation` without rotation), the raster
//! type key (pixel is area or point) of the `GeoKeyDirectory`, and GDAL's `NODATA` tag.

use std::io::Cursor;
use std::path::Path;

use tiff::ColorType;
use tiff::decoder::{Decoder, DecodingResult};
use tiff::encoder::{TiffEncoder, colortype::Gray64Float};
use tiff::tags::Tag;

use super::crs::{Crs, MODEL_TYPE_KEY};
use super::esri::EsriGrid;
use super::raster::{Raster, RasterError};

/// GTRasterTypeGeoKey and its value for "pixel is point".
const RASTER_TYPE_KEY: u16 = 1025;
const PIXEL_IS_POINT: u16 = 2;

/// Reads a GeoTIFF raster; errors name the file and what is missing or unsupported.
pub fn load(path: &Path) -> Result<Raster, RasterError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| RasterError::unread(&file, &e))?;
    parse(&bytes, &file)
}

/// Parses GeoTIFF bytes; `file` names them in errors.
pub fn parse(bytes: &[u8], file: &str) -> Result<Raster, RasterError> {
    // The decoder panics on some malformed files (an empty SampleFormat tag, found by
    // `tests/fuzz.rs`): such a panic is an error about the file, not a crash.
    std::panic::catch_unwind(|| parse_unchecked(bytes, file)).unwrap_or_else(|p| {
        let what = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(RasterError {
            file: file.to_string(),
            line: 0,
            message: format!("malformed TIFF: the decoder failed ({what})"),
        })
    })
}

fn parse_unchecked(bytes: &[u8], file: &str) -> Result<Raster, RasterError> {
    let err = |message: String| RasterError {
        file: file.to_string(),
        line: 0,
        message,
    };
    let tiff = |what: &str, e: tiff::TiffError| err(format!("{what}: {e}"));
    let mut d = Decoder::new(Cursor::new(bytes)).map_err(|e| tiff("not a readable TIFF", e))?;
    let (w, h) = d.dimensions().map_err(|e| tiff("no image size", e))?;
    match d.colortype().map_err(|e| tiff("unsupported samples", e))? {
        ColorType::Gray(_) => {}
        other => {
            return Err(err(format!(
                "expected a single band (grey) raster, found {other:?}"
            )));
        }
    }
    let f64s =
        |d: &mut Decoder<Cursor<&[u8]>>, tag: Tag| -> Result<Option<Vec<f64>>, RasterError> {
            match d.find_tag(tag) {
                Ok(None) => Ok(None),
                Ok(Some(v)) => v
                    .into_f64_vec()
                    .map(Some)
                    .map_err(|e| tiff(&format!("tag {tag:?}"), e)),
                Err(e) => Err(tiff(&format!("tag {tag:?}"), e)),
            }
        };
    let scale = f64s(&mut d, Tag::ModelPixelScaleTag)?;
    let tie = f64s(&mut d, Tag::ModelTiepointTag)?;
    let transform = f64s(&mut d, Tag::ModelTransformationTag)?;
    // (pixel width, pixel height, x and y of the raster point (i, j) = (ti, tj)).
    let (sx, sy, ti, tj, tx, ty) = match (scale, tie, transform) {
        (Some(s), Some(t), _) if s.len() >= 2 && t.len() >= 6 => {
            (s[0], s[1], t[0], t[1], t[3], t[4])
        }
        (_, _, Some(m)) if m.len() >= 16 => {
            if m[1] != 0.0 || m[4] != 0.0 {
                return Err(err(
                    "unsupported: a ModelTransformation with rotation or shear".into(),
                ));
            }
            (m[0], -m[5], 0.0, 0.0, m[3], m[7])
        }
        _ => {
            return Err(err(
                "expected the GeoTIFF tags ModelPixelScale and ModelTiepoint (or \
                 ModelTransformation) for the pixel size and origin"
                    .into(),
            ));
        }
    };
    if !(sx > 0.0 && sx.is_finite() && sy > 0.0 && sy.is_finite()) {
        return Err(err(format!(
            "expected positive pixel sizes, found {sx} × {sy}"
        )));
    }
    let (point, crs) = match d.find_tag(Tag::GeoKeyDirectoryTag) {
        Ok(Some(v)) => {
            let keys = v
                .into_u16_vec()
                .map_err(|e| tiff("tag GeoKeyDirectory", e))?;
            let keys = keys.get(4..).unwrap_or(&[]);
            (
                keys.chunks_exact(4)
                    .any(|k| k[0] == RASTER_TYPE_KEY && k[1] == 0 && k[3] == PIXEL_IS_POINT),
                Crs::from_geokeys(keys),
            )
        }
        Ok(None) => (false, None),
        Err(e) => return Err(tiff("tag GeoKeyDirectory", e)),
    };
    let nodata = match d.find_tag(Tag::GdalNodata) {
        Ok(Some(v)) => {
            let s = v.into_string().map_err(|e| tiff("tag GDAL_NODATA", e))?;
            let s = s.trim_matches(|c: char| c == '\0' || c.is_whitespace());
            Some(s.parse::<f64>().map_err(|_| {
                err(format!(
                    "expected a number in the GDAL_NODATA tag, found '{s}'"
                ))
            })?)
        }
        Ok(None) => None,
        Err(e) => return Err(tiff("tag GDAL_NODATA", e)),
    };
    let data: Vec<f64> = match d
        .read_image()
        .map_err(|e| tiff("cannot decode the image", e))?
    {
        DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F64(v) => v,
        DecodingResult::U8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I32(v) => v.into_iter().map(f64::from).collect(),
        _ => {
            return Err(err(
                "unsupported sample type (expected f32, f64 or integers up to 32 bits)".into(),
            ));
        }
    };
    let (ncols, nrows) = (w as usize, h as usize);
    if data.len() != ncols * nrows {
        return Err(err(format!(
            "expected {ncols} × {nrows} samples, found {}",
            data.len()
        )));
    }
    // The model point of the raster point (ti, tj); with "pixel is point" raster points are
    // pixel centres, else pixel corners.
    let shift = if point { 0.5 } else { 0.0 };
    let x0 = tx - (ti + shift) * sx;
    let y_top = ty + (tj + shift) * sy;
    let y0 = y_top - nrows as f64 * sy;
    let mut values = Vec::with_capacity(data.len());
    for j in (0..nrows).rev() {
        for i in 0..ncols {
            let v = data[j * ncols + i];
            if nodata.is_some_and(|n| n == v || (n.is_nan() && v.is_nan())) {
                values.push(None);
            } else if v.is_finite() {
                values.push(Some(v));
            } else {
                return Err(err(format!(
                    "expected finite values, found {v} at column {}, row {} (from the top)",
                    i + 1,
                    j + 1
                )));
            }
        }
    }
    Ok(Raster {
        file: file.to_string(),
        grid: EsriGrid {
            ncols,
            nrows,
            x0,
            y0,
            dx: sx,
            dy: sy,
            nodata,
            values,
        },
        crs,
    })
}

/// Encodes `values` (row-major from the southern row) as a Float64 GeoTIFF with lower-left
/// corner (`x0`, `y0`), pixels `dx` × `dy`, pixel-is-area, `nodata` in GDAL's tag and the
/// CRS's GeoKeys (`crs`; none: "projected", no code).
#[allow(clippy::too_many_arguments)]
pub fn encode(
    ncols: usize,
    nrows: usize,
    x0: f64,
    y0: f64,
    dx: f64,
    dy: f64,
    values: &[f64],
    nodata: f64,
    crs: Option<&Crs>,
) -> Result<Vec<u8>, String> {
    let mut north_first = Vec::with_capacity(values.len());
    for j in (0..nrows).rev() {
        north_first.extend_from_slice(&values[j * ncols..(j + 1) * ncols]);
    }
    let mut buf = Cursor::new(Vec::new());
    let e = |e: tiff::TiffError| e.to_string();
    {
        let mut enc = TiffEncoder::new(&mut buf).map_err(e)?;
        let mut img = enc
            .new_image::<Gray64Float>(ncols as u32, nrows as u32)
            .map_err(e)?;
        let dir = img.encoder();
        dir.write_tag(Tag::ModelPixelScaleTag, &[dx, dy, 0.0][..])
            .map_err(e)?;
        dir.write_tag(
            Tag::ModelTiepointTag,
            &[0.0, 0.0, 0.0, x0, y0 + nrows as f64 * dy, 0.0][..],
        )
        .map_err(e)?;
        // Version 1.1.0; GTModelType (projected, 1, unless the CRS is geographic),
        // GTRasterType pixel is area (1), the CRS's EPSG code; keys in ascending order.
        let mut keys = crs.map_or_else(|| vec![(MODEL_TYPE_KEY, 1)], Crs::geokeys);
        keys.push((RASTER_TYPE_KEY, 1));
        keys.sort();
        let mut dirv = vec![1u16, 1, 0, keys.len() as u16];
        for (k, v) in keys {
            dirv.extend([k, 0, 1, v]);
        }
        dir.write_tag(Tag::GeoKeyDirectoryTag, &dirv[..])
            .map_err(e)?;
        dir.write_tag(Tag::GdalNodata, &*format!("{nodata:?}"))
            .map_err(e)?;
        img.write_data(&north_first).map_err(e)?;
    }
    Ok(buf.into_inner())
}
