//! Maps built to mislead or exhaust the reader: alpha read as map_server reads it, YAML as
//! yaml-cpp reads it (byte-order mark, quoted numbers), aliases that would expand without
//! bound, nesting that would overflow the stack, and extents no room may have.
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use geometry::Cell;
use png::{BitDepth, ColorType};
use proptest::prelude::*;

const YAML: &str = "image: m.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

fn png_bytes(w: u32, colour: ColorType, depth: BitDepth, data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut e = png::Encoder::new(&mut out, w, 1);
    e.set_color(colour);
    e.set_depth(depth);
    e.write_header().unwrap().write_image_data(data).unwrap();
    out
}

fn write(dir: &Path, yaml: &str, image_name: &str, image: &[u8]) -> PathBuf {
    std::fs::write(dir.join(image_name), image).unwrap();
    let p = dir.join("m.yaml");
    std::fs::write(&p, yaml).unwrap();
    p
}

/// The first row of the map at `yaml` over a one-row PNG.
fn row(yaml: &str, png: &[u8]) -> Vec<Cell> {
    let dir = tempfile::tempdir().unwrap();
    let g = ros_map::load(&write(dir.path(), yaml, "m.png", png)).unwrap();
    (0..g.cols()).map(|c| g.cell(c, 0)).collect()
}

#[test]
fn transparent_white_is_unknown_in_trinary_mode_as_map_server_reads_it() {
    use Cell::{Free, Occupied, Unknown};
    // Alpha is a fourth channel of the mean: white at alpha 0 is (3 · 255 + 0) / 4, a
    // shade of 0.75, p = 0.25: between the thresholds.
    let grey = png_bytes(
        4,
        ColorType::GrayscaleAlpha,
        BitDepth::Eight,
        &[255, 0, 255, 255, 0, 0, 205, 255],
    );
    assert_eq!(row(YAML, &grey), [Unknown, Free, Occupied, Free]);
    let rgba = png_bytes(
        2,
        ColorType::Rgba,
        BitDepth::Eight,
        &[255, 255, 255, 0, 255, 255, 255, 255],
    );
    assert_eq!(row(YAML, &rgba), [Unknown, Free]);
    // 16 bits: the same rule over 65535.
    let wide = png_bytes(
        2,
        ColorType::GrayscaleAlpha,
        BitDepth::Sixteen,
        &[255, 255, 0, 0, 255, 255, 255, 255],
    );
    assert_eq!(row(YAML, &wide), [Unknown, Free]);
    // negate reads the same shade the other way: p = 0.75 is occupied.
    let negated = YAML.replace("negate: 0", "negate: 1");
    assert_eq!(row(&negated, &rgba), [Occupied, Occupied]);
}

#[test]
fn scale_mode_makes_every_pixel_not_opaque_unknown_and_does_not_average_alpha() {
    use Cell::{Free, Occupied, Unknown};
    let scale = format!("{YAML}mode: scale\n");
    // Opaque white, white at alpha 254, opaque 205 (p = 0.196: in between, so unknown;
    // alpha averaged in would have made it free), opaque black.
    let img = png_bytes(
        4,
        ColorType::GrayscaleAlpha,
        BitDepth::Eight,
        &[255, 255, 255, 254, 205, 255, 0, 255],
    );
    assert_eq!(row(&scale, &img), [Free, Unknown, Unknown, Occupied]);
    // Raw mode ignores alpha: 0 and 100 percent, at any alpha.
    let raw = format!("{YAML}mode: raw\n");
    let img = png_bytes(
        2,
        ColorType::GrayscaleAlpha,
        BitDepth::Eight,
        &[0, 0, 100, 7],
    );
    assert_eq!(row(&raw, &img), [Free, Occupied]);
}

/// The conformance checker's reading of one 8-bit pixel in trinary mode, operation for
/// operation (`validate_map.py`, `read_png` and `load_map`).
fn checker(rgba: [u8; 4], grey: bool, negate: bool, occ: f64, free: f64) -> Cell {
    let mut a = if grey {
        f64::from(rgba[0]) / 255.0
    } else {
        (f64::from(rgba[0]) + f64::from(rgba[1]) + f64::from(rgba[2])) / 3.0 / 255.0
    };
    a = (3.0 * a + f64::from(rgba[3]) / 255.0) / 4.0;
    let p = if negate { a } else { 1.0 - a };
    if p > occ {
        Cell::Occupied
    } else if p < free {
        Cell::Free
    } else {
        Cell::Unknown
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn trinary_alpha_agrees_with_the_conformance_checker(
        pixels in proptest::collection::vec(any::<[u8; 4]>(), 1..40),
        grey in any::<bool>(),
        negate in any::<bool>(),
        // Thresholds on the 1/1020 grid land exactly on some pixels' occupancy.
        free_k in 0u32..500,
        gap in 1u32..500,
    ) {
        let (free, occ) = (f64::from(free_k) / 1020.0, f64::from(free_k + gap) / 1020.0);
        let yaml = format!(
            "image: m.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: {}\n\
             occupied_thresh: {occ}\nfree_thresh: {free}\n",
            u8::from(negate)
        );
        let data: Vec<u8> = if grey {
            pixels.iter().flat_map(|p| [p[0], p[3]]).collect()
        } else {
            pixels.iter().flatten().copied().collect()
        };
        let colour = if grey { ColorType::GrayscaleAlpha } else { ColorType::Rgba };
        let img = png_bytes(pixels.len() as u32, colour, BitDepth::Eight, &data);
        let want: Vec<Cell> = pixels.iter().map(|&p| checker(p, grey, negate, occ, free)).collect();
        prop_assert_eq!(row(&yaml, &img), want);
    }
}

#[test]
fn a_byte_order_mark_and_quoted_numbers_read_as_the_plain_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), YAML, "m.png", b"");
    let plain = ros_map::parse_meta(YAML, &file).unwrap();
    let quoted = "\u{feff}image: \"m.png\"\nresolution: \"0.1\"\norigin: [\"0\", '0', 0.0]\n\
                  negate: \"0\"\noccupied_thresh: '0.65'\nfree_thresh: \"0.196\"\n";
    assert_eq!(ros_map::parse_meta(quoted, &file).unwrap(), plain);
    let negated = ros_map::parse_meta(&YAML.replace("negate: 0", "negate: \"1\""), &file);
    assert!(negated.unwrap().negate);
    // A quoted word is still no number.
    let e = ros_map::parse_meta(
        &YAML.replace("resolution: 0.1", "resolution: \"fine\""),
        &file,
    )
    .unwrap_err();
    assert_eq!(e.key, "resolution", "{e}");
}

#[test]
fn nested_aliases_are_refused_at_once_without_expanding_them() {
    // The billion laughs: nine levels of ten aliases each, 10⁹ strings once expanded, in a
    // key map_server never reads.
    let mut yaml = YAML.to_string();
    yaml.push_str("l0: &l0 \"lol\"\n");
    for level in 1..=9 {
        let refs = vec![format!("*l{}", level - 1); 10].join(", ");
        yaml.push_str(&format!("l{level}: &l{level} [{refs}]\n"));
    }
    assert!(yaml.len() < 1000);
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        &yaml,
        "m.png",
        &png_bytes(1, ColorType::Grayscale, BitDepth::Eight, &[0]),
    );
    let started = Instant::now();
    let e = ros_map::load(&p).unwrap_err();
    assert!(started.elapsed() < Duration::from_secs(5));
    assert_eq!(e.key, "(file)", "{e}");
    assert!(
        e.to_string().contains("m.yaml") && e.to_string().contains("alias"),
        "{e}"
    );
    // One alias, even of a key that is read, is refused as well.
    let one = YAML.replace("resolution: 0.1", "resolution: &r 0.1\nextra: *r");
    let e = ros_map::parse_meta(&one, &p).unwrap_err();
    assert!(e.problem.contains("line 3"), "{e}");
}

#[test]
fn deep_nesting_is_refused_without_overflowing_the_stack() {
    // `- - - … x`: sequences nested 200 000 deep in one line (flow nesting, `[[[…`, the
    // YAML scanner itself stops at 255).
    let depth = 200_000;
    for deep in [
        format!("- {}x", "- ".repeat(depth)),
        format!("{}{}", "[".repeat(depth), "]".repeat(depth)),
    ] {
        let yaml = format!("{YAML}deep:\n  {deep}\n");
        let dir = tempfile::tempdir().unwrap();
        let e = ros_map::parse_meta(&yaml, &dir.path().join("m.yaml")).unwrap_err();
        assert_eq!(e.key, "(file)", "{e}");
    }
}

#[test]
fn a_map_larger_than_a_room_or_beyond_the_coordinate_bounds_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let pgm = format!("P2 10 10 255\n{}\n", vec!["254"; 100].join(" "));
    let load = |yaml: String| ros_map::load(&write(dir.path(), &yaml, "m.pgm", pgm.as_bytes()));
    let yaml = YAML.replace("m.png", "m.pgm");
    // 10 cells of 100 m is a 1000 m side: the most a room may have.
    assert!(load(yaml.replace("resolution: 0.1", "resolution: 100")).is_ok());
    for resolution in ["100.001", "1e5", "1e300"] {
        let e = load(yaml.replace("resolution: 0.1", &format!("resolution: {resolution}")))
            .unwrap_err();
        assert_eq!(e.key, "resolution", "{e}");
        assert!(e.file.ends_with("m.yaml"), "{e}");
        assert!(e.problem.contains("1000 m"), "{e}");
    }
    let e = load(yaml.replace("[0, 0, 0]", "[-1e6, 1000001, 0]")).unwrap_err();
    assert_eq!(e.key, "origin", "{e}");
    assert!(load(yaml.replace("[0, 0, 0]", "[-1e6, 1e6, 0]")).is_ok());
}
