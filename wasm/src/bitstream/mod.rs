//! The container every codec writes: header, skeleton block, segment index, CRC'd segments.
//!
//! - [`bytes`]: bounds-checked little-endian reading/writing with varints.
//! - [`container`]: the versioned container; its layout is specified in `FORMAT.md`.

pub mod bytes;
pub mod container;

pub use bytes::{ByteReader, ByteWriter};
pub use container::{
    read_container, read_index, read_segment, size_report, write_container, Container,
    ContainerIndex, Segment, SegmentEntry, SizeReport, StreamHeader,
};
