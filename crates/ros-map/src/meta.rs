//! The map's YAML file: map_server's keys, each checked by name.

use std::path::{Path, PathBuf};

use yaml_rust2::{Yaml, YamlLoader};

use crate::MapError;

/// How pixel values become occupancy (map_server's `mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Occupied, free or unknown by the two thresholds (the default).
    Trinary,
    /// As trinary, with transparent pixels unknown and in-between costs unknown here.
    Scale,
    /// The grey value is the occupancy in percent; above 100 is unknown.
    Raw,
}

/// A map's metadata, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct MapMeta {
    /// The image, resolved against the YAML file's folder.
    pub image: PathBuf,
    /// Cell side (m).
    pub resolution: f64,
    /// The lower-left pixel's pose `[x, y, yaw]` (yaw is 0: others are refused).
    pub origin: [f64; 3],
    /// White is occupied instead of free.
    pub negate: bool,
    /// Occupancy above which a cell is occupied.
    pub occupied_thresh: f64,
    /// Occupancy below which a cell is free.
    pub free_thresh: f64,
    /// How pixels are read.
    pub mode: Mode,
}

/// Reads the metadata from the text of `file`.
///
/// # Errors
/// [`MapError`] naming the key: malformed YAML, a missing key, a value of the wrong type
/// or out of range, thresholds out of order, a rotated origin.
pub fn parse_meta(text: &str, file: &Path) -> Result<MapMeta, MapError> {
    let err = |key: &str, problem: String| MapError::new(file, key, problem);
    let docs =
        YamlLoader::load_from_str(text).map_err(|e| err("(file)", format!("not YAML: {e}")))?;
    let doc = match docs.as_slice() {
        [d @ Yaml::Hash(_)] => d,
        _ => {
            return Err(err(
                "(file)",
                "must be one YAML mapping of keys to values".into(),
            ));
        }
    };
    let get = |key: &str| match &doc[key] {
        Yaml::BadValue => Err(err(key, "is missing".into())),
        v => Ok(v),
    };
    let image = match get("image")? {
        Yaml::String(s) if !s.is_empty() => s.clone(),
        _ => return Err(err("image", "must be a file name".into())),
    };
    let folder = file.parent().unwrap_or(Path::new(""));
    let image = folder.join(image);
    if !image.is_file() {
        return Err(err(
            "image",
            format!("{} is not a readable file", image.display()),
        ));
    }
    let resolution =
        number(get("resolution")?).ok_or_else(|| err("resolution", "must be a number".into()))?;
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(err(
            "resolution",
            format!("must be a positive finite number, got {resolution}"),
        ));
    }
    let origin = origin(get("origin")?).map_err(|p| err("origin", p))?;
    let negate = match get("negate")? {
        Yaml::Integer(0) | Yaml::Boolean(false) => false,
        Yaml::Integer(1) | Yaml::Boolean(true) => true,
        _ => return Err(err("negate", "must be 0 or 1".into())),
    };
    let threshold = |key: &str| -> Result<f64, MapError> {
        let v = number(get(key)?).ok_or_else(|| err(key, "must be a number".into()))?;
        if (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err(err(key, format!("must lie in [0, 1], got {v}")))
        }
    };
    let occupied_thresh = threshold("occupied_thresh")?;
    let free_thresh = threshold("free_thresh")?;
    if free_thresh >= occupied_thresh {
        return Err(err(
            "free_thresh",
            format!("{free_thresh} must be below occupied_thresh {occupied_thresh}"),
        ));
    }
    let mode = mode(&doc["mode"]).map_err(|p| err("mode", p))?;
    Ok(MapMeta {
        image,
        resolution,
        origin,
        negate,
        occupied_thresh,
        free_thresh,
        mode,
    })
}

/// `mode`: absent is trinary.
fn mode(v: &Yaml) -> Result<Mode, String> {
    match v {
        Yaml::BadValue => Ok(Mode::Trinary),
        Yaml::String(s) => match s.as_str() {
            "trinary" => Ok(Mode::Trinary),
            "scale" => Ok(Mode::Scale),
            "raw" => Ok(Mode::Raw),
            other => Err(format!("{other:?} is not trinary, scale or raw")),
        },
        _ => Err("must be trinary, scale or raw".into()),
    }
}

fn number(v: &Yaml) -> Option<f64> {
    match v {
        Yaml::Integer(i) => Some(*i as f64),
        Yaml::Real(_) => v.as_f64(),
        _ => None,
    }
}

fn origin(v: &Yaml) -> Result<[f64; 3], String> {
    let Yaml::Array(items) = v else {
        return Err("must be a list [x, y, yaw]".into());
    };
    if items.len() != 3 {
        return Err(format!(
            "must be a list [x, y, yaw], got {} values",
            items.len()
        ));
    }
    let mut out = [0.0; 3];
    for (o, item) in out.iter_mut().zip(items) {
        *o = number(item)
            .filter(|x| x.is_finite())
            .ok_or_else(|| "must hold three finite numbers".to_string())?;
    }
    if out[2] != 0.0 {
        return Err(format!(
            "yaw {} rad: rotated maps are not supported (map_server ignores the yaw too); \
             rotate the image and set the yaw to 0",
            out[2]
        ));
    }
    Ok(out)
}
