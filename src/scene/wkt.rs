//! The ESRI WKT of the `.prj` files for the EPSG codes Repose knows without the EPSG
//! database, so that an ESRI grid can carry a CRS that a scene names by its code alone
//! (`crs: "EPSG:32632"`) or that a GeoTIFF bed gives as GeoKeys:
//!
//! - WGS 84 geographic (4326), ETRS89 (4258) and NAD83 (4269) geographic;
//! - WGS 84 / Pseudo-Mercator (3857);
//! - the UTM zones of WGS 84 (32601–32660 north, 32701–32760 south), ETRS89 (25828–25838)
//!   and NAD83 (26901–26923);
//! - CH1903+ / LV95 (2056), the Swiss grid.
//!
//! The text is ESRI's WKT 1 (`GEOGCS`/`PROJCS` with ESRI's names, no `AUTHORITY` nodes,
//! numbers to 15 digits), the form GDAL writes beside an ESRI grid and identifies by its
//! parameters: for every code above it is the text of GDAL 3.10's
//! `CRS.from_epsg(code).to_wkt("WKT1_ESRI")`, and GDAL reads each projected one back as its
//! code (checked with rasterio; the geographic ones read back as their datum, with the
//! longitude-first axes of ESRI grids and no code, as GDAL's own `.prj` of them do).
//! Other codes have no `.prj` (said where the outputs are written); their GeoTIFFs still
//! carry the code.

/// A geodetic datum as ESRI's WKT names it: `GCS_` and `D_` before its name.
struct Datum {
    name: &'static str,
    /// Spheroid name, semi-major axis (m), inverse flattening.
    spheroid: (&'static str, &'static str, &'static str),
}

const fn datum(name: &'static str, spheroid: (&'static str, &'static str, &'static str)) -> Datum {
    Datum { name, spheroid }
}

const WGS84: Datum = datum("WGS_1984", ("WGS_1984", "6378137.0", "298.257223563"));
const ETRS89: Datum = datum("ETRS_1989", ("GRS_1980", "6378137.0", "298.257222101"));
const NAD83: Datum = datum(
    "North_American_1983",
    ("GRS_1980", "6378137.0", "298.257222101"),
);
const CH1903_PLUS: Datum = datum("CH1903+", ("Bessel_1841", "6377397.155", "299.1528128"));

fn geogcs(d: &Datum) -> String {
    format!(
        "GEOGCS[\"GCS_{}\",DATUM[\"D_{}\",SPHEROID[\"{}\",{},{}]],PRIMEM[\"Greenwich\",0.0],\
         UNIT[\"Degree\",0.0174532925199433]]",
        d.name, d.name, d.spheroid.0, d.spheroid.1, d.spheroid.2
    )
}

/// `PROJCS[name, GEOGCS, PROJECTION, PARAMETERs, UNIT["Meter",1.0]]`.
fn projcs(name: &str, d: &Datum, projection: &str, params: &[(&str, f64)]) -> String {
    let p: String = params
        .iter()
        .map(|(k, v)| format!(",PARAMETER[\"{k}\",{v:?}]"))
        .collect();
    format!(
        "PROJCS[\"{name}\",{},PROJECTION[\"{projection}\"]{p},UNIT[\"Meter\",1.0]]",
        geogcs(d)
    )
}

/// A UTM zone (1–60) of a datum, north or south.
fn utm(prefix: &str, d: &Datum, zone: u32, north: bool) -> String {
    let name = format!("{prefix}_UTM_Zone_{zone}{}", if north { "N" } else { "S" });
    let central = -183.0 + 6.0 * zone as f64;
    projcs(
        &name,
        d,
        "Transverse_Mercator",
        &[
            ("False_Easting", 500000.0),
            ("False_Northing", if north { 0.0 } else { 10000000.0 }),
            ("Central_Meridian", central),
            ("Scale_Factor", 0.9996),
            ("Latitude_Of_Origin", 0.0),
        ],
    )
}

/// The ESRI WKT of EPSG `code` and whether it is geographic, for the codes listed above.
pub fn for_epsg(code: u32) -> Option<(String, bool)> {
    Some(match code {
        4326 => (geogcs(&WGS84), true),
        4258 => (geogcs(&ETRS89), true),
        4269 => (geogcs(&NAD83), true),
        3857 => (
            projcs(
                "WGS_1984_Web_Mercator_Auxiliary_Sphere",
                &WGS84,
                "Mercator_Auxiliary_Sphere",
                &[
                    ("False_Easting", 0.0),
                    ("False_Northing", 0.0),
                    ("Central_Meridian", 0.0),
                    ("Standard_Parallel_1", 0.0),
                    ("Auxiliary_Sphere_Type", 0.0),
                ],
            ),
            false,
        ),
        32601..=32660 => (utm("WGS_1984", &WGS84, code - 32600, true), false),
        32701..=32760 => (utm("WGS_1984", &WGS84, code - 32700, false), false),
        25828..=25838 => (utm("ETRS_1989", &ETRS89, code - 25800, true), false),
        26901..=26923 => (utm("NAD_1983", &NAD83, code - 26900, true), false),
        2056 => (
            projcs(
                "CH1903+_LV95",
                &CH1903_PLUS,
                "Hotine_Oblique_Mercator_Azimuth_Center",
                &[
                    ("False_Easting", 2600000.0),
                    ("False_Northing", 1200000.0),
                    ("Scale_Factor", 1.0),
                    ("Azimuth", 90.0),
                    ("Longitude_Of_Center", 7.43958333333333),
                    ("Latitude_Of_Center", 46.9524055555556),
                ],
            ),
            false,
        ),
        _ => return None,
    })
}

/// The EPSG code of a `.prj` text that is, but for spaces and line breaks, the WKT
/// [`for_epsg`] writes for one of its codes.
pub fn epsg_of(text: &str) -> Option<u32> {
    let squeeze = |s: &str| s.chars().filter(|c| !c.is_whitespace()).collect::<String>();
    let t = squeeze(text);
    // Every EPSG code; `for_epsg` returns at once for those it does not know.
    (1024..=32767).find(|&c| for_epsg(c).is_some_and(|(w, _)| squeeze(&w) == t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utm_zones_have_their_central_meridian_and_false_northing() {
        let (w, geo) = for_epsg(32632).unwrap();
        assert!(!geo);
        assert!(w.starts_with("PROJCS[\"WGS_1984_UTM_Zone_32N\",GEOGCS[\"GCS_WGS_1984\""));
        assert!(w.contains("PARAMETER[\"Central_Meridian\",9.0]"), "{w}");
        assert!(w.contains("PARAMETER[\"False_Northing\",0.0]"));
        let (s, _) = for_epsg(32733).unwrap();
        assert!(s.contains("Zone_33S") && s.contains("PARAMETER[\"Central_Meridian\",15.0]"));
        assert!(s.contains("PARAMETER[\"False_Northing\",10000000.0]"));
        let (z1, _) = for_epsg(32601).unwrap();
        assert!(z1.contains("PARAMETER[\"Central_Meridian\",-177.0]"));
        assert!(for_epsg(4326).unwrap().1, "4326 is geographic");
        assert_eq!(for_epsg(32661), None);
        assert_eq!(for_epsg(21781), None, "not in the list");
    }

    #[test]
    fn every_known_text_names_its_own_code() {
        for c in [
            4326, 4258, 4269, 3857, 2056, 32601, 32660, 32701, 32760, 25832, 26910,
        ] {
            let (w, _) = for_epsg(c).unwrap();
            assert_eq!(epsg_of(&w), Some(c), "{w}");
            assert_eq!(epsg_of(&w.replace(',', ", ")), Some(c));
        }
        assert_eq!(epsg_of("PROJCS[\"unknown\"]"), None);
    }
}
