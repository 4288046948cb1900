//! The coordinate reference system of a run's grids, so that a GIS places them: read from
//! the bed raster (a GeoTIFF's EPSG GeoKeys, or the `.prj` beside an ESRI grid) or named
//! by the scene (`crs: "EPSG:2056"`, for a bed given as a formula), and written with the
//! outputs (GeoTIFF GeoKeys; a `.prj` beside each `.asc` where the WKT is known: the bed's
//! own `.prj`, or the text `scene::wkt` writes for the codes it knows).
//!
//! Only grids in the bed's own horizontal frame carry it: the general model's (its cells
//! are the raster's, or the formula's x, y), and an RPθ run's on a bed raster, which are
//! written on the raster's cells (`output::bed_frame`). Other RPθ grids are in the
//! reference plane's coordinates, which are not the DEM's, so they carry none.

/// GeoTIFF keys (GeoTIFF 1.1, section 7): GTModelTypeGeoKey, GeographicTypeGeoKey,
/// ProjectedCSTypeGeoKey.
pub const MODEL_TYPE_KEY: u16 = 1024;
pub const GEOGRAPHIC_KEY: u16 = 2048;
pub const PROJECTED_KEY: u16 = 3072;

/// A CRS: an EPSG code, the WKT of a `.prj`, or both.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Crs {
    pub epsg: Option<u32>,
    /// Geographic (longitude, latitude) rather than projected.
    pub geographic: bool,
    /// The `.prj` text (ESRI WKT), when one was read.
    pub wkt: Option<String>,
}

impl Crs {
    /// `EPSG:n`, as a scene names it: geographic and with the `.prj` text where the code is
    /// one that `scene::wkt` knows, else projected and without a `.prj`.
    pub fn parse(text: &str) -> Result<Crs, String> {
        let code = text
            .trim()
            .strip_prefix("EPSG:")
            .or_else(|| text.trim().strip_prefix("epsg:"))
            .and_then(|c| c.parse::<u32>().ok())
            .filter(|&c| (1024..=32767).contains(&c))
            .ok_or_else(|| format!("expected `EPSG:n` with n in 1024..=32767, found '{text}'"))?;
        Ok(Crs::of_code(code, false))
    }

    /// The CRS of an EPSG code; `geographic` is what the caller knows of it, overruled by
    /// `scene::wkt` for the codes it knows (whose `.prj` text it gives).
    pub fn of_code(code: u32, geographic: bool) -> Crs {
        match super::wkt::for_epsg(code) {
            Some((wkt, geographic)) => Crs {
                epsg: Some(code),
                geographic,
                wkt: Some(wkt),
            },
            None => Crs {
                epsg: Some(code),
                geographic,
                wkt: None,
            },
        }
    }

    /// The CRS of a `.prj` (WKT 1): its text, geographic when it starts with `GEOGCS`, and
    /// the EPSG code of its outermost `AUTHORITY["EPSG","n"]` (the last one in WKT 1), or
    /// the code whose ESRI WKT it is (`scene::wkt`), if any.
    pub fn from_prj(text: &str) -> Crs {
        let t = text.trim();
        let authority = t.rfind("AUTHORITY[\"EPSG\",").and_then(|at| {
            let rest = &t[at + 17..];
            let code: String = rest
                .trim_start_matches('"')
                .chars()
                .take_while(|c| c.is_ascii_digit())
                .collect();
            code.parse().ok()
        });
        let epsg = authority.or_else(|| super::wkt::epsg_of(t));
        Crs {
            epsg,
            geographic: t.starts_with("GEOGCS"),
            wkt: Some(t.to_string()),
        }
    }

    /// The GeoKeys of a GeoTIFF's directory (after its 4-value header), if they name an EPSG
    /// CRS (a user-defined one, 32767, is no code).
    pub fn from_geokeys(keys: &[u16]) -> Option<Crs> {
        let value = |key: u16| {
            keys.chunks_exact(4)
                .find(|k| k[0] == key && k[1] == 0 && k[2] == 1)
                .map(|k| k[3])
        };
        let (code, geographic) = match (value(PROJECTED_KEY), value(GEOGRAPHIC_KEY)) {
            (Some(p), _) if p != 32767 => (p, false),
            (_, Some(g)) if g != 32767 => (g, true),
            _ => return None,
        };
        Some(Crs::of_code(code as u32, geographic))
    }

    /// The GeoKeys that say this CRS: (key, value) pairs, GTModelType first.
    pub fn geokeys(&self) -> Vec<(u16, u16)> {
        let model = if self.geographic { 2 } else { 1 };
        let mut k = vec![(MODEL_TYPE_KEY, model)];
        if let Some(code) = self.epsg.and_then(|c| u16::try_from(c).ok()) {
            k.push((
                if self.geographic {
                    GEOGRAPHIC_KEY
                } else {
                    PROJECTED_KEY
                },
                code,
            ));
        }
        k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_prj_and_geokeys_round_trip() {
        let c = Crs::parse("EPSG:2056").unwrap();
        assert_eq!((c.epsg, c.geographic), (Some(2056), false));
        assert!(Crs::parse("2056").unwrap_err().contains("EPSG:n"));
        assert!(Crs::parse("EPSG:99999").is_err());
        let prj = "PROJCS[\"CH1903+ / LV95\",GEOGCS[\"CH1903+\",AUTHORITY[\"EPSG\",\"4150\"]],\
                   AUTHORITY[\"EPSG\",\"2056\"]]";
        let p = Crs::from_prj(prj);
        assert_eq!((p.epsg, p.geographic), (Some(2056), false));
        let g = Crs::from_prj("GEOGCS[\"WGS 84\",AUTHORITY[\"EPSG\",\"4326\"]]");
        assert_eq!((g.epsg, g.geographic), (Some(4326), true));
        let mut keys = Vec::new();
        for (k, v) in c.geokeys() {
            keys.extend([k, 0, 1, v]);
        }
        assert_eq!(Crs::from_geokeys(&keys), Some(c.clone()));
        // A known code brings its `.prj` text, and 4326 is geographic whatever is said.
        assert!(
            c.wkt
                .as_deref()
                .is_some_and(|w| w.starts_with("PROJCS[\"CH1903+_LV95\""))
        );
        let w = Crs::parse("EPSG:4326").unwrap();
        assert!(w.geographic && w.wkt.as_deref().is_some_and(|w| w.starts_with("GEOGCS")));
        assert_eq!(
            w.geokeys(),
            vec![(MODEL_TYPE_KEY, 2), (GEOGRAPHIC_KEY, 4326)]
        );
        let esri = Crs::from_prj(c.wkt.as_deref().unwrap());
        assert_eq!(
            esri.epsg,
            Some(2056),
            "an ESRI .prj without AUTHORITY, by its text"
        );
        let unknown = Crs::parse("EPSG:21781").unwrap();
        assert_eq!((unknown.epsg, unknown.wkt), (Some(21781), None));
        assert_eq!(Crs::from_geokeys(&[PROJECTED_KEY, 0, 1, 32767]), None);
    }
}
