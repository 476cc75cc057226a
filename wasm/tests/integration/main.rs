//! The crate's integration tests, one module per subject, in one test binary: as separate
//! binaries each linked the whole crate again (thin LTO in `cargo test --release`), 20–30 s
//! of build apiece.

mod common;

mod cli;
mod codec_real_clips;
mod parse_real_clips;
mod primitives_real_clips;
mod spiht_allocation_real_clips;
mod spiht_cut_segments;
mod spiht_real_clips;
