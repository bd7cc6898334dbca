//! Reads the maps ROS's map_server saves: a YAML file of metadata naming an image, PGM
//! (P5 or P2) or PNG, into a [`geometry::OccupancyGrid`].
//!
//! The YAML keys are map_server's: `image` (relative to the YAML file), `resolution`,
//! `origin` `[x, y, yaw]`, `negate`, `occupied_thresh`, `free_thresh` (all required, as
//! Nav2 requires them) and `mode` (`trinary`, the default, `scale` or `raw`). Other keys
//! are ignored. As map_server's yaml-cpp does, a leading UTF-8 byte-order mark is skipped
//! and numbers may be quoted (`resolution: "0.05"`, `negate: "1"`). Aliases (`*name`) are
//! refused anywhere in the file: expanding nested ones is how a few hundred bytes become
//! gigabytes.
//!
//! The pixels are read as Nav2 Humble's map_server (`nav2_map_server/src/map_io.cpp`,
//! `loadMapFromFile`) reads them. A pixel's shade s ∈ [0, 1] is the mean of its red, green
//! and blue channels (a grey pixel is three equal ones) over the maximum; in `trinary` mode
//! an image with an alpha channel has its alpha averaged in as a fourth channel, so a fully
//! transparent white pixel has s = 0.75 (unknown at the usual thresholds). Its occupancy is
//! p = 1 − s, or s with `negate: 1`. Then:
//!
//! - `trinary`: p > occupied_thresh is occupied, p < free_thresh free, the rest unknown;
//! - `scale`: a pixel that is not fully opaque is unknown, otherwise as trinary (alpha
//!   not averaged in), and the in-between cells (map_server gives them a partial cost)
//!   count as unknown;
//! - `raw`: the colour's grey value v (0–255, alpha and `negate` ignored) is the occupancy
//!   in percent: v ≤ 100 is classified by the thresholds on v / 100, and v > 100 (255 is
//!   ROS's −1) is unknown.
//!
//! A non-zero origin yaw is refused: map_server itself ignores it, and planning on a map
//! turned under the robot would be silently wrong. So is a map larger than a room may be
//! ([`MAX_EXTENT`] a side) or placed beyond [`MAX_ORIGIN`].
//!
//! ```
//! let dir = tempfile::tempdir().unwrap();
//! std::fs::write(dir.path().join("room.pgm"), b"P2 3 2 255\n0 254 205\n254 254 254\n").unwrap();
//! std::fs::write(
//!     dir.path().join("room.yaml"),
//!     "image: room.pgm\nresolution: 0.5\norigin: [-1.0, 0.0, 0.0]\nnegate: 0\n\
//!      occupied_thresh: 0.65\nfree_thresh: 0.196\n",
//! )
//! .unwrap();
//! let grid = ros_map::load(&dir.path().join("room.yaml")).unwrap();
//! use geometry::Cell;
//! // The image's top row is the map's top (largest y).
//! assert_eq!(grid.cell(0, 1), Cell::Occupied);
//! assert_eq!(grid.cell(2, 1), Cell::Unknown);
//! assert_eq!(grid.cell(0, 0), Cell::Free);
//! assert_eq!(grid.origin(), [-1.0, 0.0]);
//! ```
#![warn(missing_docs)]

mod image;
mod meta;

use std::path::{Path, PathBuf};

use geometry::{Cell, OccupancyGrid};
use model::readable;

pub use image::{Image, decode};
pub use meta::{MAX_ORIGIN, MapMeta, Mode, parse_meta};

/// Largest map read, in cells: 2²⁷ (an 11 585-cell square, 580 m at 5 cm). Its distance
/// transform needs about 13 bytes a cell.
pub const MAX_CELLS: usize = 1 << 27;

/// Largest side of a map (m), cells times resolution: the bound a room's side has. The
/// planners, the smoother and the path file all scale with the extent, not the cells.
pub const MAX_EXTENT: f64 = 1000.0;

/// Largest YAML file read (bytes).
pub const MAX_YAML_BYTES: u64 = 1 << 20;

/// A map that cannot be used, located to the file and the key (or part of the image).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {key}: {problem}", file.display())]
pub struct MapError {
    /// The YAML or image file.
    pub file: PathBuf,
    /// The YAML key, or the part of the image (`header`, `pixels`, …).
    pub key: String,
    /// What is wrong.
    pub problem: String,
}

impl MapError {
    pub(crate) fn new(file: &Path, key: &str, problem: impl Into<String>) -> Self {
        Self {
            file: file.to_path_buf(),
            key: key.to_string(),
            problem: problem.into(),
        }
    }
}

/// Reads the YAML file and its image into a grid.
///
/// # Errors
/// [`MapError`] naming the file and key: unreadable files, malformed YAML, a missing or
/// out-of-range key, thresholds out of order, an image whose header or size is wrong.
pub fn load(yaml: &Path) -> Result<OccupancyGrid, MapError> {
    load_with_image(yaml).map(|(grid, _)| grid)
}

/// [`load`], also giving the image file the YAML names: an input of the command as much
/// as the YAML is.
///
/// # Errors
/// As [`load`].
pub fn load_with_image(yaml: &Path) -> Result<(OccupancyGrid, PathBuf), MapError> {
    let text = read_capped(yaml, MAX_YAML_BYTES, "(file)")?;
    let text =
        String::from_utf8(text).map_err(|_| MapError::new(yaml, "(file)", "is not UTF-8 text"))?;
    let meta = parse_meta(&text, yaml)?;
    // Four ASCII characters a pixel is the most a P2 file needs; PNG compresses.
    let bytes = read_capped(&meta.image, 4 * MAX_CELLS as u64 + (1 << 20), "image")?;
    let image = decode(&bytes, &meta.image)?;
    Ok((grid(&meta, &image)?, meta.image))
}

/// The grid `image` makes under `meta`'s thresholds and mode.
///
/// # Errors
/// When a side is longer than [`MAX_EXTENT`] (key `resolution`), or the grid's size is
/// refused by [`OccupancyGrid::new`].
pub fn grid(meta: &MapMeta, image: &Image) -> Result<OccupancyGrid, MapError> {
    let (w, h) = (image.width, image.height);
    let (width, height) = (w as f64 * meta.resolution, h as f64 * meta.resolution);
    if !(width <= MAX_EXTENT && height <= MAX_EXTENT) {
        return Err(MapError::new(
            &meta.yaml,
            "resolution",
            format!(
                "{} m a cell over {w} × {h} pixels makes a map {} m × {} m; \
                 a side may be at most {MAX_EXTENT} m, as a room's",
                readable(meta.resolution),
                readable(width),
                readable(height)
            ),
        ));
    }
    let mut cells = Vec::with_capacity(w * h);
    for row in 0..h {
        // Row 0 of the image is the top of the map.
        let src = (h - 1 - row) * w;
        for col in 0..w {
            cells.push(classify(meta, image, src + col));
        }
    }
    OccupancyGrid::new(
        w,
        h,
        meta.resolution,
        [meta.origin[0], meta.origin[1]],
        cells,
    )
    .map_err(|e| MapError::new(&meta.image, "image", e.to_string()))
}

fn classify(meta: &MapMeta, image: &Image, k: usize) -> Cell {
    let by_threshold = |p: f64| {
        if p > meta.occupied_thresh {
            Cell::Occupied
        } else if p < meta.free_thresh {
            Cell::Free
        } else {
            Cell::Unknown
        }
    };
    let shade = image.shade(k);
    match meta.mode {
        Mode::Raw => {
            let v = (shade * 255.0).round();
            if v <= 100.0 {
                by_threshold(v / 100.0)
            } else {
                Cell::Unknown
            }
        }
        Mode::Trinary => {
            let shade = image.shade_with_alpha(k);
            by_threshold(if meta.negate { shade } else { 1.0 - shade })
        }
        Mode::Scale => {
            if !image.opaque(k) {
                return Cell::Unknown;
            }
            by_threshold(if meta.negate { shade } else { 1.0 - shade })
        }
    }
}

/// Reads at most `cap` bytes of `file`; more is an error, not a truncation.
fn read_capped(file: &Path, cap: u64, key: &str) -> Result<Vec<u8>, MapError> {
    use std::io::Read;
    let f = std::fs::File::open(file).map_err(|e| MapError::new(file, key, e.to_string()))?;
    let mut out = Vec::new();
    f.take(cap + 1)
        .read_to_end(&mut out)
        .map_err(|e| MapError::new(file, key, e.to_string()))?;
    if out.len() as u64 > cap {
        return Err(MapError::new(
            file,
            key,
            format!("is larger than {cap} bytes"),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_map(dir: &Path, yaml: &str, image: &[u8]) -> PathBuf {
        std::fs::write(dir.join("m.pgm"), image).unwrap();
        let p = dir.join("m.yaml");
        std::fs::write(&p, yaml).unwrap();
        p
    }

    const YAML: &str = "image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

    #[test]
    fn thresholds_are_strict_as_map_server_has_them() {
        let dir = tempfile::tempdir().unwrap();
        // p = 1 − v/255: v = 89.25 would be exactly 0.65; 89 is above it, 90 below.
        let p = write_map(dir.path(), YAML, b"P2 4 1 255 89 90 205 255\n");
        let g = load(&p).unwrap();
        let cells: Vec<_> = (0..4).map(|c| g.cell(c, 0)).collect();
        assert_eq!(
            cells,
            [Cell::Occupied, Cell::Unknown, Cell::Unknown, Cell::Free]
        );
    }

    #[test]
    fn negate_swaps_black_and_white() {
        let dir = tempfile::tempdir().unwrap();
        let y = YAML.replace("negate: 0", "negate: 1");
        let p = write_map(dir.path(), &y, b"P5 2 1 255\n\x00\xff");
        let g = load(&p).unwrap();
        assert_eq!((g.cell(0, 0), g.cell(1, 0)), (Cell::Free, Cell::Occupied));
    }

    #[test]
    fn raw_mode_reads_percentages() {
        let dir = tempfile::tempdir().unwrap();
        let y = format!("{YAML}mode: raw\n");
        let p = write_map(dir.path(), &y, b"P2 4 1 255 0 100 50 255\n");
        let g = load(&p).unwrap();
        let cells: Vec<_> = (0..4).map(|c| g.cell(c, 0)).collect();
        assert_eq!(
            cells,
            [Cell::Free, Cell::Occupied, Cell::Unknown, Cell::Unknown]
        );
    }

    #[test]
    fn every_bad_key_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let pgm = b"P2 2 2 255 0 0 0 0\n";
        for (yaml, key) in [
            (
                YAML.replace("resolution: 0.1", "resolution: 0"),
                "resolution",
            ),
            (
                YAML.replace("resolution: 0.1", "resolution: .nan"),
                "resolution",
            ),
            (YAML.replace("resolution: 0.1\n", ""), "resolution"),
            (
                YAML.replace("free_thresh: 0.196", "free_thresh: 0.7"),
                "free_thresh",
            ),
            (
                YAML.replace("occupied_thresh: 0.65", "occupied_thresh: 1.5"),
                "occupied_thresh",
            ),
            (YAML.replace("[0, 0, 0]", "[0, 0]"), "origin"),
            (YAML.replace("[0, 0, 0]", "[0, 0, 0.3]"), "origin"),
            (YAML.replace("[0, 0, 0]", "[0, x, 0]"), "origin"),
            (YAML.replace("negate: 0", "negate: 2"), "negate"),
            (YAML.replace("m.pgm", "missing.pgm"), "image"),
            (format!("{YAML}mode: fancy\n"), "mode"),
            ("image: [1\n".to_string(), "(file)"),
            ("- 1\n- 2\n".to_string(), "(file)"),
        ] {
            let p = write_map(dir.path(), &yaml, pgm);
            let e = load(&p).unwrap_err();
            assert_eq!(e.key, key, "{yaml}: {e}");
        }
    }

    fn png_bytes(
        w: u32,
        h: u32,
        colour: png::ColorType,
        depth: png::BitDepth,
        data: &[u8],
    ) -> Vec<u8> {
        let mut out = Vec::new();
        let mut e = png::Encoder::new(&mut out, w, h);
        e.set_color(colour);
        e.set_depth(depth);
        e.write_header().unwrap().write_image_data(data).unwrap();
        out
    }

    #[test]
    fn png_images_in_every_colour_type_read_as_map_server_reads_them() {
        use png::{BitDepth, ColorType};
        let dir = tempfile::tempdir().unwrap();
        let yaml = YAML.replace("m.pgm", "m.png");
        for (img, want) in [
            (
                png_bytes(3, 1, ColorType::Grayscale, BitDepth::Eight, &[0, 205, 254]),
                [Cell::Occupied, Cell::Unknown, Cell::Free],
            ),
            // RGB is averaged: (0 + 0 + 255) / 3 = 85 is occupied (p = 0.67).
            (
                png_bytes(
                    3,
                    1,
                    ColorType::Rgb,
                    BitDepth::Eight,
                    &[0, 0, 255, 205, 205, 205, 254, 254, 254],
                ),
                [Cell::Occupied, Cell::Unknown, Cell::Free],
            ),
            // Trinary mode averages alpha in: (3 · 205 + 255) / 4 = 217.5 is free
            // (p = 0.147), (3 · 254 + 10) / 4 = 193 unknown (p = 0.243).
            (
                png_bytes(
                    3,
                    1,
                    ColorType::GrayscaleAlpha,
                    BitDepth::Eight,
                    &[0, 0, 205, 255, 254, 10],
                ),
                [Cell::Occupied, Cell::Free, Cell::Unknown],
            ),
            (
                png_bytes(
                    3,
                    1,
                    ColorType::Grayscale,
                    BitDepth::Sixteen,
                    &[0, 0, 205, 205, 254, 254],
                ),
                [Cell::Occupied, Cell::Unknown, Cell::Free],
            ),
        ] {
            std::fs::write(dir.path().join("m.png"), &img).unwrap();
            let p = dir.path().join("m.yaml");
            std::fs::write(&p, &yaml).unwrap();
            let g = load(&p).unwrap();
            assert_eq!([g.cell(0, 0), g.cell(1, 0), g.cell(2, 0)], want);
        }
        // Scale mode: a pixel that is not opaque is unknown.
        let img = png_bytes(
            2,
            1,
            ColorType::GrayscaleAlpha,
            BitDepth::Eight,
            &[254, 255, 254, 100],
        );
        std::fs::write(dir.path().join("m.png"), &img).unwrap();
        let p = dir.path().join("m.yaml");
        std::fs::write(&p, format!("{yaml}mode: scale\n")).unwrap();
        let g = load(&p).unwrap();
        assert_eq!([g.cell(0, 0), g.cell(1, 0)], [Cell::Free, Cell::Unknown]);
    }

    #[test]
    fn a_png_promising_more_pixels_than_it_could_hold_is_refused() {
        // A valid header for 10 000 × 10 000 pixels over a few bytes of data.
        let mut img = png_bytes(1, 1, png::ColorType::Grayscale, png::BitDepth::Eight, &[0]);
        img[16..24].copy_from_slice(&[0, 0, 0x27, 0x10, 0, 0, 0x27, 0x10]);
        let crc = png_crc(&img[12..29]);
        img[29..33].copy_from_slice(&crc.to_be_bytes());
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("m.png"), &img).unwrap();
        let p = dir.path().join("m.yaml");
        std::fs::write(&p, YAML.replace("m.pgm", "m.png")).unwrap();
        let e = load(&p).unwrap_err();
        assert_eq!(e.key, "png", "{e}");
    }

    /// CRC-32 of a PNG chunk's type and data.
    fn png_crc(bytes: &[u8]) -> u32 {
        let mut c = !0u32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 == 1 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }

    #[test]
    fn a_short_or_malformed_image_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        for (img, key) in [
            (&b"P5 3 3 255\n\x00\x00"[..], "pixels"),
            (b"P2 2 2 255 0 0 0\n", "pixels"),
            (b"P2 2 2 255 0 0 0 300\n", "pixels"),
            (b"P7 2 2 255\n", "header"),
            (b"P5 0 2 255\n", "header"),
            (b"P5 99999999 99999999 255\n", "header"),
            (b"P5 2 2 0\n\x00\x00\x00\x00", "header"),
            (b"\x89PNG\r\n\x1a\nxx", "png"),
            (b"", "header"),
        ] {
            let p = write_map(dir.path(), YAML, img);
            let e = load(&p).unwrap_err();
            assert_eq!(e.key, key, "{:?}: {e}", String::from_utf8_lossy(img));
            assert!(e.file.ends_with("m.pgm"));
        }
    }
}
