//! Map images: binary (P5) and ASCII (P2) PGM, and 8- or 16-bit PNG in grey, grey with
//! alpha, RGB or RGBA (palettes are expanded).

use std::path::Path;

use crate::{MAX_CELLS, MapError};

/// A decoded image, each pixel's channels as map_server's image library hands them over:
/// red, green and blue (a grey pixel is three equal ones) and, when the image has one,
/// alpha.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Pixels across.
    pub width: usize,
    /// Pixels down.
    pub height: usize,
    /// Per pixel, row by row from the top: red + green + blue.
    pub level: Vec<u32>,
    /// The largest value of one channel (255 for 8-bit images).
    pub max: u32,
    /// Per pixel, its alpha (`max` is opaque); `None` without an alpha channel.
    pub alpha: Option<Vec<u16>>,
}

impl Image {
    /// Pixel `k`'s shade in [0, 1] from its colour alone (0 black, 1 white): the mean of
    /// its three colour channels over the maximum.
    pub fn shade(&self, k: usize) -> f64 {
        f64::from(self.level[k]) / 3.0 / f64::from(self.max)
    }

    /// Pixel `k`'s shade with its alpha averaged in as a fourth channel, as map_server does
    /// in trinary mode (so a transparent white pixel is only three-quarters white); the
    /// colour shade when there is no alpha. The arithmetic is the conformance checker's,
    /// step for step, so that the two agree even where p lands exactly on a threshold.
    pub fn shade_with_alpha(&self, k: usize) -> f64 {
        match &self.alpha {
            Some(a) => (3.0 * self.shade(k) + f64::from(a[k]) / f64::from(self.max)) / 4.0,
            None => self.shade(k),
        }
    }

    /// True when pixel `k` is fully opaque (always, without an alpha channel).
    pub fn opaque(&self, k: usize) -> bool {
        self.alpha
            .as_ref()
            .is_none_or(|a| u32::from(a[k]) == self.max)
    }
}

/// Decodes a PGM or PNG image; `file` names it in errors.
///
/// # Errors
/// [`MapError`] with key `header`, `pixels` or `png`.
pub fn decode(bytes: &[u8], file: &Path) -> Result<Image, MapError> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        png(bytes, file)
    } else {
        pgm(bytes, file)
    }
}

fn check_size(width: usize, height: usize, file: &Path, key: &str) -> Result<(), MapError> {
    if width == 0 || height == 0 {
        return Err(MapError::new(
            file,
            key,
            format!("{width} × {height} pixels is empty"),
        ));
    }
    match width.checked_mul(height) {
        Some(n) if n <= MAX_CELLS => Ok(()),
        _ => Err(MapError::new(
            file,
            key,
            format!("{width} × {height} pixels is more than the {MAX_CELLS} cells a map may have"),
        )),
    }
}

fn pgm(bytes: &[u8], file: &Path) -> Result<Image, MapError> {
    let mut at = 0;
    let (ascii, width, height, max) = pgm_header(bytes, &mut at, file)?;
    let n = width * height;
    let pixels = |p: String| MapError::new(file, "pixels", p);
    let level = if ascii {
        ascii_samples(bytes, &mut at, n, max).map_err(pixels)?
    } else {
        // One whitespace byte ends the header; the samples follow.
        binary_samples(bytes.get(at + 1..).unwrap_or(&[]), n, max).map_err(pixels)?
    };
    if level.len() != n {
        return Err(pixels(format!(
            "{} values, but {width} × {height} pixels need {n}",
            level.len()
        )));
    }
    Ok(Image {
        width,
        height,
        // A grey pixel is three equal colour channels.
        level: level.into_iter().map(|v| 3 * v).collect(),
        max: max as u32,
        alpha: None,
    })
}

/// The magic number (P2 is ASCII), width, height and maximum value.
fn pgm_header(
    bytes: &[u8],
    at: &mut usize,
    file: &Path,
) -> Result<(bool, usize, usize, usize), MapError> {
    let bad = |p: String| MapError::new(file, "header", p);
    let ascii = match token(bytes, at) {
        Some(b"P5") => false,
        Some(b"P2") => true,
        _ => return Err(bad("is not a PGM (P5 or P2) or PNG image".into())),
    };
    let mut fields = [0usize; 3];
    for (f, name) in fields.iter_mut().zip(["width", "height", "maximum value"]) {
        let t = token(bytes, at).ok_or_else(|| bad(format!("has no {name}")))?;
        *f = number(t).ok_or_else(|| {
            bad(format!(
                "{name} {:?} is not a whole number",
                String::from_utf8_lossy(t)
            ))
        })?;
    }
    let [width, height, max] = fields;
    check_size(width, height, file, "header")?;
    if !(1..=65535).contains(&max) {
        return Err(bad(format!("maximum value {max} is not in 1..=65535")));
    }
    Ok((ascii, width, height, max))
}

fn number(t: &[u8]) -> Option<usize> {
    std::str::from_utf8(t).ok()?.parse().ok()
}

/// P2's samples: whitespace-separated decimals, each at most `max`, no more than `n`.
fn ascii_samples(bytes: &[u8], at: &mut usize, n: usize, max: usize) -> Result<Vec<u32>, String> {
    // Each value takes two bytes at least: the capacity never exceeds what the file holds.
    let mut out = Vec::with_capacity(n.min(bytes.len() / 2 + 1));
    while let Some(t) = token(bytes, at) {
        let v = number(t).filter(|&v| v <= max).ok_or_else(|| {
            format!(
                "value {:?} at pixel {} is not in 0..={max}",
                String::from_utf8_lossy(t),
                out.len()
            )
        })?;
        if out.len() == n {
            return Err(format!("more than the {n} values the header gives"));
        }
        out.push(v as u32);
    }
    Ok(out)
}

/// P5's samples: one byte each, or two big-endian bytes when `max` is above 255.
fn binary_samples(data: &[u8], n: usize, max: usize) -> Result<Vec<u32>, String> {
    let per = if max < 256 { 1 } else { 2 };
    if data.len() != n * per {
        return Err(format!(
            "{} bytes of samples, but {n} pixels need {}",
            data.len(),
            n * per
        ));
    }
    let out: Vec<u32> = if per == 1 {
        data.iter().map(|&b| u32::from(b)).collect()
    } else {
        data.chunks_exact(2)
            .map(|c| u32::from(u16::from_be_bytes([c[0], c[1]])))
            .collect()
    };
    match out.iter().position(|&v| v as usize > max) {
        Some(k) => Err(format!("pixel {k} is {}, above the maximum {max}", out[k])),
        None => Ok(out),
    }
}

/// The next whitespace-separated token, skipping `#` comments to the end of their line.
fn token<'a>(bytes: &'a [u8], at: &mut usize) -> Option<&'a [u8]> {
    loop {
        while *at < bytes.len() && bytes[*at].is_ascii_whitespace() {
            *at += 1;
        }
        if *at < bytes.len() && bytes[*at] == b'#' {
            while *at < bytes.len() && bytes[*at] != b'\n' && bytes[*at] != b'\r' {
                *at += 1;
            }
            continue;
        }
        break;
    }
    let start = *at;
    while *at < bytes.len() && !bytes[*at].is_ascii_whitespace() {
        *at += 1;
    }
    (*at > start).then(|| &bytes[start..*at])
}

fn png(bytes: &[u8], file: &Path) -> Result<Image, MapError> {
    let bad = |e: String| MapError::new(file, "png", e);
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND);
    decoder.set_limits(png::Limits {
        bytes: 8 * MAX_CELLS + (1 << 20),
    });
    let mut reader = decoder.read_info().map_err(|e| bad(e.to_string()))?;
    let info = reader.info();
    let (width, height) = (info.width as usize, info.height as usize);
    check_size(width, height, file, "png")?;
    // zlib expands at most about 1032 times: a header that promises more pixels than the
    // file could hold is refused before its buffer is allocated.
    let need = reader.output_buffer_size();
    if need > 1100 * bytes.len() + (1 << 20) {
        return Err(bad(format!(
            "{width} × {height} pixels cannot come from {} bytes",
            bytes.len()
        )));
    }
    let mut buf = vec![0; need];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| bad(e.to_string()))?;
    let (colour, depth) = (frame.color_type, frame.bit_depth);
    let wide = depth == png::BitDepth::Sixteen;
    let max: u32 = if wide { 65535 } else { 255 };
    let channels = colour.samples();
    let sample = |k: usize| -> u32 {
        if wide {
            u32::from(u16::from_be_bytes([buf[2 * k], buf[2 * k + 1]]))
        } else {
            u32::from(buf[k])
        }
    };
    let colours = match colour {
        png::ColorType::Grayscale | png::ColorType::GrayscaleAlpha => 1,
        png::ColorType::Rgb | png::ColorType::Rgba => 3,
        png::ColorType::Indexed => return Err(bad("palette was not expanded".into())),
    };
    let has_alpha = matches!(
        colour,
        png::ColorType::GrayscaleAlpha | png::ColorType::Rgba
    );
    let n = width * height;
    let mut level = Vec::with_capacity(n);
    let mut alpha = has_alpha.then(|| Vec::with_capacity(n));
    for p in 0..n {
        let base = p * channels;
        let sum: u32 = (0..colours).map(|c| sample(base + c)).sum();
        // A grey pixel is three equal colour channels.
        level.push(if colours == 1 { 3 * sum } else { sum });
        if let Some(a) = alpha.as_mut() {
            // A sample is at most 65535.
            a.push(sample(base + channels - 1) as u16);
        }
    }
    Ok(Image {
        width,
        height,
        level,
        max,
        alpha,
    })
}
