//! End-to-end tests: the real `diffbot` binary on real files, each test in a fresh
//! temporary folder.
//!
//! - `seed`: both seed scenarios through `run`, and `plan` + `track` as separate steps;
//! - `bad_input`: broken scenarios and path files — exit code 2, a message naming file and
//!   field, and no output file left behind.

pub mod bad_input;
mod faults;
mod fuzz;
mod fuzz_maps;
mod hidden;
mod hostile;
mod identity;
mod interop;
mod live;
mod live_long;
mod localize;
mod maps;
mod never_damaged;
mod safety;
mod seed;
mod util;
