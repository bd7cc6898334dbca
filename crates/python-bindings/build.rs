//! The same version stamp as the command line's (`0.0.0+g` and the commit), so the OMPL
//! logs a benchmark from Python writes name the same version as `diffbot bench`'s.
#[path = "../cli/build.rs"]
mod stamp;

fn main() {
    stamp::main();
}
