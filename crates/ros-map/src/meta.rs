//! The map's YAML file: map_server's keys, each checked by name.

use std::path::{Path, PathBuf};

use yaml_rust2::parser::{Event, Parser};
use yaml_rust2::{Yaml, YamlLoader};

use model::readable;

use crate::MapError;

/// Largest |x| and |y| of a map's origin (m): the bound start and goal coordinates have.
pub const MAX_ORIGIN: f64 = 1e6;

/// Deepest nesting of lists and mappings read; a map's YAML needs two levels.
const MAX_DEPTH: usize = 32;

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
    /// The YAML file it was read from (errors about its keys name it).
    pub yaml: PathBuf,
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
/// or out of range, thresholds out of order, a rotated origin or one beyond
/// [`MAX_ORIGIN`], an alias (`*name`) anywhere in the file.
pub fn parse_meta(text: &str, file: &Path) -> Result<MapMeta, MapError> {
    let doc = document(text, file)?;
    let keys = Keys { doc: &doc, file };
    let image = keys.image()?;
    let resolution = keys.resolution()?;
    let origin = origin(keys.get("origin")?).map_err(|p| keys.err("origin", p))?;
    let negate =
        negate(keys.get("negate")?).ok_or_else(|| keys.err("negate", "must be 0 or 1".into()))?;
    let [occupied_thresh, free_thresh] = keys.thresholds()?;
    let mode = mode(&doc["mode"]).map_err(|p| keys.err("mode", p))?;
    Ok(MapMeta {
        yaml: file.to_path_buf(),
        image,
        resolution,
        origin,
        negate,
        occupied_thresh,
        free_thresh,
        mode,
    })
}

/// The file's one YAML mapping, checked for aliases and depth before it is built.
fn document(text: &str, file: &Path) -> Result<Yaml, MapError> {
    let err = |problem: String| MapError::new(file, "(file)", problem);
    // yaml-cpp (map_server's reader) skips a UTF-8 byte-order mark; so does this.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    check_events(text).map_err(err)?;
    let docs = YamlLoader::load_from_str(text).map_err(|e| err(format!("not YAML: {e}")))?;
    match <[Yaml; 1]>::try_from(docs) {
        Ok([d @ Yaml::Hash(_)]) => Ok(d),
        _ => Err(err("must be one YAML mapping of keys to values".into())),
    }
}

/// The keys of the YAML file `file`, and errors that name them.
struct Keys<'a> {
    doc: &'a Yaml,
    file: &'a Path,
}

impl Keys<'_> {
    fn err(&self, key: &str, problem: String) -> MapError {
        MapError::new(self.file, key, problem)
    }

    fn get(&self, key: &str) -> Result<&Yaml, MapError> {
        match &self.doc[key] {
            Yaml::BadValue => Err(self.err(key, "is missing".into())),
            v => Ok(v),
        }
    }

    /// `image`, resolved against the YAML file's folder: it must be there.
    fn image(&self) -> Result<PathBuf, MapError> {
        let image = match self.get("image")? {
            Yaml::String(s) if !s.is_empty() => s,
            _ => return Err(self.err("image", "must be a file name".into())),
        };
        let image = self.file.parent().unwrap_or(Path::new("")).join(image);
        if !image.is_file() {
            return Err(self.err(
                "image",
                format!("{} is not a readable file", image.display()),
            ));
        }
        Ok(image)
    }

    fn resolution(&self) -> Result<f64, MapError> {
        let resolution = number(self.get("resolution")?)
            .ok_or_else(|| self.err("resolution", "must be a number".into()))?;
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(self.err(
                "resolution",
                format!(
                    "must be a positive finite number, got {}",
                    readable(resolution)
                ),
            ));
        }
        Ok(resolution)
    }

    /// `[occupied_thresh, free_thresh]`, each in [0, 1], free below occupied.
    fn thresholds(&self) -> Result<[f64; 2], MapError> {
        let threshold = |key: &str| -> Result<f64, MapError> {
            let v =
                number(self.get(key)?).ok_or_else(|| self.err(key, "must be a number".into()))?;
            if (0.0..=1.0).contains(&v) {
                Ok(v)
            } else {
                Err(self.err(key, format!("must lie in [0, 1], got {}", readable(v))))
            }
        };
        let occupied = threshold("occupied_thresh")?;
        let free = threshold("free_thresh")?;
        if free >= occupied {
            return Err(self.err(
                "free_thresh",
                format!(
                    "{} must be below occupied_thresh {}",
                    readable(free),
                    readable(occupied)
                ),
            ));
        }
        Ok([occupied, free])
    }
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

/// Walks the file's events before anything is built from them. An alias makes the loader
/// copy its anchor's node, so a few hundred bytes of nested aliases would expand into
/// gigabytes: aliases are refused (map files have no use for them), which keeps the loaded
/// document no larger than its text. Nesting is bounded too, since the loader recurses.
fn check_events(text: &str) -> Result<(), String> {
    let mut parser = Parser::new_from_str(text);
    let mut depth = 0usize;
    loop {
        let (event, mark) = parser.next_token().map_err(|e| format!("not YAML: {e}"))?;
        let at = format!("line {} column {}", mark.line(), mark.col() + 1);
        match event {
            Event::StreamEnd => return Ok(()),
            Event::Alias(_) => {
                return Err(format!(
                    "{at}: holds an alias (*name); aliases are not supported in map files, \
                     write the value out"
                ));
            }
            Event::SequenceStart(..) | Event::MappingStart(..) => {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Err(format!(
                        "{at}: lists and mappings nest deeper than {MAX_DEPTH} levels"
                    ));
                }
            }
            Event::SequenceEnd | Event::MappingEnd => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
}

/// A number, or a string holding one: yaml-cpp's `as<double>()` reads `"0.05"` as 0.05,
/// so map_server accepts quoted numbers.
fn number(v: &Yaml) -> Option<f64> {
    match v {
        Yaml::Integer(i) => Some(*i as f64),
        Yaml::Real(_) => v.as_f64(),
        Yaml::String(s) => s.trim().parse().ok(),
        _ => None,
    }
}

/// `negate`: 0 or 1, as an integer, a boolean, or a string holding either (map_server
/// tries yaml-cpp's `as<int>()`, then `as<bool>()`, both of which read quoted values).
fn negate(v: &Yaml) -> Option<bool> {
    match v {
        Yaml::Integer(0) | Yaml::Boolean(false) => Some(false),
        Yaml::Integer(1) | Yaml::Boolean(true) => Some(true),
        Yaml::String(s) => match s.trim() {
            "0" | "false" | "False" | "FALSE" | "no" | "No" | "NO" | "off" | "Off" | "OFF"
            | "n" | "N" => Some(false),
            "1" | "true" | "True" | "TRUE" | "yes" | "Yes" | "YES" | "on" | "On" | "ON" | "y"
            | "Y" => Some(true),
            _ => None,
        },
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
    if out[0].abs() > MAX_ORIGIN || out[1].abs() > MAX_ORIGIN {
        return Err(format!(
            "({}, {}) lies beyond ±{} m, the bound start and goal coordinates have",
            readable(out[0]),
            readable(out[1]),
            readable(MAX_ORIGIN)
        ));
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
