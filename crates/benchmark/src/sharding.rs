//! What every kind of shard file shares: which shard ([`Shard`]: the k-th unit of work
//! of the canonical order goes to shard `k mod N + 1`), the envelope (what it is, which
//! shard, the options that define the work, a hash of every input), floats that survive
//! JSON exactly, and the checks that N files are the shards of one piece of work.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// Most shards one benchmark splits into.
pub const MAX_SHARDS: usize = 100_000;

/// Which part of a benchmark (or of the episodes) to run: shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1..=count.
    pub index: usize,
    /// How many shards the benchmark is split into.
    pub count: usize,
}

impl Shard {
    /// The whole benchmark as one shard.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses `I/N` (1 ≤ I ≤ N ≤ [`MAX_SHARDS`]).
    ///
    /// # Errors
    /// A message saying what is wrong with `text`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| format!("{text:?}: expected I/N, as 1/4"))?;
        let number = |t: &str| {
            t.trim()
                .parse::<usize>()
                .map_err(|_| format!("{text:?}: {t:?} is not a whole number"))
        };
        let (index, count) = (number(i)?, number(n)?);
        if !(1..=MAX_SHARDS).contains(&count) {
            return Err(format!(
                "{text:?}: the shard count must lie in 1..={MAX_SHARDS}"
            ));
        }
        if !(1..=count).contains(&index) {
            return Err(format!("{text:?}: the shard must lie in 1..={count}"));
        }
        Ok(Self { index, count })
    }

    /// Whether the k-th run of the canonical order is this shard's.
    pub fn owns(self, k: usize) -> bool {
        k % self.count == self.index - 1
    }

    /// The shard file's name: `bench-shard-I-of-N.json`.
    pub fn file_name(self) -> String {
        format!("bench-shard-{}-of-{}.json", self.index, self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// A float as its shortest round-trip text, so `NaN` and infinities survive JSON.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Exact(pub(crate) f64);

impl Serialize for Exact {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.0.to_string())
    }
}

impl<'de> Deserialize<'de> for Exact {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        text.parse::<f64>()
            .map(Exact)
            .map_err(|_| serde::de::Error::custom(format!("{text:?} is not a number")))
    }
}

/// A shard file: the envelope every kind shares, and the kind's own `body`.
#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct Envelope<O, B> {
    pub format: String,
    pub format_version: u32,
    pub shard: [usize; 2],
    /// What defines the work (threads aside).
    pub options: O,
    /// Every input file and the FNV-1a hash of its bytes.
    pub inputs: Vec<(String, String)>,
    #[serde(flatten)]
    pub body: B,
}

/// A problem with a shard file (or an input it could not record): the file and what.
pub(crate) type Wrong = (PathBuf, String);

/// FNV-1a, 64 bits: enough to tell an edited input from the one a shard read.
fn fnv(bytes: &[u8]) -> String {
    let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    format!("{hash:016x}")
}

/// Every input with its hash.
pub(crate) fn hashed_inputs(inputs: &[&Path]) -> Result<Vec<(String, String)>, Wrong> {
    inputs
        .iter()
        .map(|f| {
            let bytes = std::fs::read(f).map_err(|e| {
                (
                    f.to_path_buf(),
                    format!("reading it again to record its hash: {e}"),
                )
            })?;
            Ok((f.display().to_string(), fnv(&bytes)))
        })
        .collect()
}

/// One shard file of `format` (version `version`): what it says it is is checked
/// before the rest is read, so another kind of file is named as such.
fn parse_one<O: DeserializeOwned, B: DeserializeOwned>(
    file: &Path,
    bytes: &[u8],
    format: &str,
    version: u32,
) -> Result<Envelope<O, B>, Wrong> {
    let wrong = |problem: String| (file.to_path_buf(), problem);
    let head: Envelope<serde::de::IgnoredAny, serde::de::IgnoredAny> =
        serde_json::from_slice(bytes).map_err(|e| wrong(format!("not a shard file: {e}")))?;
    if head.format != format || head.format_version != version {
        return Err(wrong(format!(
            "a shard of format {:?} version {}, not {format:?} version {version}",
            head.format, head.format_version
        )));
    }
    serde_json::from_slice(bytes).map_err(|e| wrong(format!("not a {format} file: {e}")))
}

/// A parsed shard file and the name it was given by.
pub(crate) type Named<'f, O, B> = (&'f PathBuf, Envelope<O, B>);

/// Shard files of `format` (version `version`) parsed, with their names, sorted by
/// index, checked to be shards 1..=N of one piece of work on the same inputs.
pub(crate) fn parse_all<'f, O, B>(
    files: &'f [(PathBuf, Vec<u8>)],
    format: &str,
    version: u32,
) -> Result<Vec<Named<'f, O, B>>, Wrong>
where
    O: PartialEq + DeserializeOwned,
    B: DeserializeOwned,
{
    let wrong = |file: &PathBuf, problem: String| (file.clone(), problem);
    let Some((first_name, _)) = files.first() else {
        return Err((PathBuf::from("-"), "no shard files given".to_string()));
    };
    let mut parsed: Vec<(usize, Envelope<O, B>)> = Vec::with_capacity(files.len());
    for (i, (file, bytes)) in files.iter().enumerate() {
        parsed.push((i, parse_one(file, bytes, format, version)?));
    }
    let count = parsed[0].1.shard[1];
    for (i, s) in &parsed {
        let [index, n] = s.shard;
        if n != parsed[0].1.shard[1] || s.options != parsed[0].1.options {
            return Err(wrong(
                &files[*i].0,
                format!(
                    "a shard of another benchmark than {}'s",
                    first_name.display()
                ),
            ));
        }
        if s.inputs != parsed[0].1.inputs {
            return Err(wrong(
                &files[*i].0,
                format!(
                    "its inputs differ from {}'s (a file changed between shards)",
                    first_name.display()
                ),
            ));
        }
        if !(1..=n).contains(&index) {
            return Err(wrong(
                &files[*i].0,
                format!("shard {index}/{n} is no shard"),
            ));
        }
    }
    parsed.sort_by_key(|(_, s)| s.shard[0]);
    if let Some(w) = parsed
        .windows(2)
        .find(|w| w[0].1.shard[0] == w[1].1.shard[0])
    {
        let problem = format!("shard {}/{count} is given twice", w[1].1.shard[0]);
        return Err(wrong(&files[w[1].0].0, problem));
    }
    if let Some(want) = (1..=count).find(|&k| parsed.get(k - 1).is_none_or(|p| p.1.shard[0] != k)) {
        let problem = format!(
            "shard {want}/{count} is missing ({} of {count} given)",
            parsed.len()
        );
        return Err(wrong(first_name, problem));
    }
    Ok(parsed.into_iter().map(|(i, s)| (&files[i].0, s)).collect())
}
