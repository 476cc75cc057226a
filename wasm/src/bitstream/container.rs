//! The versioned, checksummed container every codec writes (layout: `FORMAT.md`).
//!
//! A codec fills a [`Container`]: its registry name, its own parameter blob, the clip's rate
//! and size, the opaque skeleton block and one payload per segment of consecutive frames.
//! [`read_container`] validates everything; [`read_index`] reads only the header and the
//! segment index, so a streaming decoder can start at any segment, and a sender can drop
//! trailing packets, before [`read_segment`] checks one payload's CRC.
//!
//! The index stores lengths, not offsets (offsets follow from the lengths, so segments can
//! neither overlap nor leave gaps) and uses varints, so a segment costs about 8 bytes.
//! [`write_container`] does not validate; a container that breaks the rules below (frames
//! not contiguous, names or blobs over their limits, bad frame rate) is written as is and
//! refused by the reader with an error that names the problem.

use super::bytes::{ByteReader, ByteWriter};
use crate::error::{Error, Result};

/// First bytes of every container.
pub const MAGIC: &[u8; 6] = b"MOCAPC";
/// The format version this crate writes and the newest it reads.
pub const FORMAT_VERSION: u16 = 1;
/// Guards against hostile sizes, checked before anything is allocated.
pub const MAX_CODEC_NAME_BYTES: usize = 64;
pub const MAX_PARAMS_BYTES: usize = 1 << 20;
pub const MAX_SKELETON_BYTES: usize = 16 << 20;
pub const MAX_SEGMENTS: u64 = 1_000_000;
pub const MAX_CHANNELS: u32 = 100_000;
pub const MAX_SEGMENT_BYTES: u64 = 1 << 30;

/// The smallest encoded index entry (three one-byte varints and a CRC), used to refuse a
/// segment count the remaining bytes cannot hold before allocating for it.
const MIN_INDEX_ENTRY_BYTES: usize = 7;

/// What a decoder needs before any segment: which codec, its parameters, the clip's shape.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamHeader {
    /// Codec registry name, e.g. `"wavelet"`.
    pub codec: String,
    /// Codec-defined parameter bytes.
    pub params: Vec<u8>,
    /// Frames per second; finite and positive.
    pub frame_rate: f64,
    pub frame_count: u32,
    pub channel_count: u32,
}

/// One independently decodable run of frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub first_frame: u32,
    pub frame_count: u32,
    pub payload: Vec<u8>,
}

/// A whole stream in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Container {
    pub header: StreamHeader,
    /// Skeleton block, produced and read by the model layer; opaque here.
    pub skeleton: Vec<u8>,
    /// Segments in frame order, covering `0..header.frame_count` without gaps.
    pub segments: Vec<Segment>,
}

/// Header, skeleton and segment index, without the payloads.
#[derive(Debug, Clone, PartialEq)]
pub struct ContainerIndex {
    pub header: StreamHeader,
    pub skeleton: Vec<u8>,
    pub segments: Vec<SegmentEntry>,
}

/// Where one segment's payload lies; `offset` is absolute in the container's bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SegmentEntry {
    pub first_frame: u32,
    pub frame_count: u32,
    pub offset: usize,
    pub length: usize,
    pub crc32: u32,
}

/// Where a container's bytes go; `total = skeleton + header_and_index + segments`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SizeReport {
    pub total: usize,
    /// Skeleton block bytes (sent once per clip; reported apart from the motion payload).
    pub skeleton: usize,
    /// Everything that is neither skeleton block nor payload: magic, header, CRCs, index.
    pub header_and_index: usize,
    /// Sum of segment payload lengths.
    pub segments: usize,
}

/// Serialises a container (see `FORMAT.md`).
pub fn write_container(container: &Container) -> Vec<u8> {
    let header = &container.header;
    let mut w = ByteWriter::new();
    w.raw(MAGIC);
    w.u16(FORMAT_VERSION);
    w.string(&header.codec);
    w.blob(&header.params);
    w.f64(header.frame_rate);
    w.u32(header.frame_count);
    w.u32(header.channel_count);
    w.blob(&container.skeleton);
    w.u32(crc32fast::hash(w.as_slice()));

    let index_start = w.len();
    w.varint(container.segments.len() as u64);
    for segment in &container.segments {
        w.varint(u64::from(segment.first_frame));
        w.varint(u64::from(segment.frame_count));
        w.varint(segment.payload.len() as u64);
        w.u32(crc32fast::hash(&segment.payload));
    }
    w.u32(crc32fast::hash(w.as_slice().get(index_start..).unwrap_or_default()));
    for segment in &container.segments {
        w.raw(&segment.payload);
    }
    w.into_bytes()
}

/// Reads and validates a whole container: header and index rules, every segment's CRC, and
/// that the payloads end exactly where the bytes end.
pub fn read_container(bytes: &[u8]) -> Result<Container> {
    let (index, payload_start) = parse_index(bytes)?;
    check_payload_area(bytes, &index.segments, payload_start)?;
    let segments = index
        .segments
        .iter()
        .map(|entry| {
            Ok(Segment {
                first_frame: entry.first_frame,
                frame_count: entry.frame_count,
                payload: read_segment(bytes, entry)?.to_vec(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Container { header: index.header, skeleton: index.skeleton, segments })
}

/// Reads header, skeleton and segment index only; payloads may be missing (dropped packets).
pub fn read_index(bytes: &[u8]) -> Result<ContainerIndex> {
    parse_index(bytes).map(|(index, _)| index)
}

/// One segment's payload, checked against its CRC.
pub fn read_segment<'a>(bytes: &'a [u8], entry: &SegmentEntry) -> Result<&'a [u8]> {
    let what = format!("segment at frame {}", entry.first_frame);
    let payload = entry
        .offset
        .checked_add(entry.length)
        .and_then(|end| bytes.get(entry.offset..end))
        .ok_or_else(|| Error::Truncated {
            what: what.clone(),
            needed: entry.length as u64,
            available: bytes.len().saturating_sub(entry.offset) as u64,
        })?;
    if crc32fast::hash(payload) != entry.crc32 {
        return Err(Error::Corrupt { what: format!("{what}: CRC mismatch") });
    }
    Ok(payload)
}

/// Splits a complete container's size into skeleton, header + index, and payload bytes.
pub fn size_report(bytes: &[u8]) -> Result<SizeReport> {
    let (index, payload_start) = parse_index(bytes)?;
    let segments = check_payload_area(bytes, &index.segments, payload_start)?;
    let skeleton = index.skeleton.len();
    Ok(SizeReport {
        total: bytes.len(),
        skeleton,
        header_and_index: bytes.len() - segments - skeleton,
        segments,
    })
}

/// Parses magic, header, skeleton and index; returns the index and where payloads start.
fn parse_index(bytes: &[u8]) -> Result<(ContainerIndex, usize)> {
    let mut r = ByteReader::new(bytes);
    check_magic(bytes)?;
    r.raw(MAGIC.len(), "magic")?;
    let version = r.u16("format version")?;
    if version > FORMAT_VERSION {
        return Err(Error::FutureVersion {
            found: u32::from(version),
            supported: u32::from(FORMAT_VERSION),
        });
    }
    if version == 0 {
        return Err(Error::malformed_bytes("bitstream", "format version 0 does not exist"));
    }
    let codec = r.string("codec name", MAX_CODEC_NAME_BYTES)?;
    let params = r.blob("codec parameters", MAX_PARAMS_BYTES)?.to_vec();
    let frame_rate = r.f64("frame rate")?;
    let frame_count = r.u32("frame count")?;
    let channel_count = r.u32("channel count")?;
    let skeleton = r.blob("skeleton block", MAX_SKELETON_BYTES)?.to_vec();
    let header_end = r.position();
    let header_crc = r.u32("header CRC")?;
    if crc32fast::hash(bytes.get(..header_end).unwrap_or_default()) != header_crc {
        return Err(Error::Corrupt { what: "header: CRC mismatch".into() });
    }
    if !(frame_rate.is_finite() && frame_rate > 0.0) {
        return Err(Error::Corrupt {
            what: format!("frame rate {frame_rate} is not finite and positive"),
        });
    }
    Error::check_limit("channel count", u64::from(channel_count), u64::from(MAX_CHANNELS))?;
    let header = StreamHeader { codec, params, frame_rate, frame_count, channel_count };

    let index_start = r.position();
    let count = r.varint_at_most("segment count", MAX_SEGMENTS)? as usize;
    let needed = count.saturating_mul(MIN_INDEX_ENTRY_BYTES);
    if needed > r.remaining() {
        return Err(Error::Truncated {
            what: "segment index".into(),
            needed: needed as u64,
            available: r.remaining() as u64,
        });
    }
    let mut raw_entries = Vec::with_capacity(count);
    for _ in 0..count {
        let first_frame = r.varint_at_most("segment first frame", u64::from(u32::MAX))? as u32;
        let frames = r.varint_at_most("segment frame count", u64::from(u32::MAX))? as u32;
        let length = r.varint_at_most("segment length", MAX_SEGMENT_BYTES)?;
        let crc32 = r.u32("segment CRC")?;
        raw_entries.push((first_frame, frames, length, crc32));
    }
    let index_end = r.position();
    let index_crc = r.u32("segment index CRC")?;
    if crc32fast::hash(bytes.get(index_start..index_end).unwrap_or_default()) != index_crc {
        return Err(Error::Corrupt { what: "segment index: CRC mismatch".into() });
    }

    let payload_start = r.position();
    let segments = place_segments(&raw_entries, frame_count, payload_start)?;
    Ok((ContainerIndex { header, skeleton, segments }, payload_start))
}

/// Wrong leading bytes are [`Error::Malformed`] (not a container); a correct but short prefix
/// is [`Error::Truncated`].
fn check_magic(bytes: &[u8]) -> Result<()> {
    let prefix = &bytes[..bytes.len().min(MAGIC.len())];
    if !MAGIC.starts_with(prefix) {
        return Err(Error::malformed_bytes("bitstream", "not a mocap container (bad magic)"));
    }
    Ok(())
}

/// Checks frame contiguity and coverage and turns lengths into absolute offsets.
fn place_segments(
    raw: &[(u32, u32, u64, u32)],
    frame_count: u32,
    payload_start: usize,
) -> Result<Vec<SegmentEntry>> {
    let mut next_frame = 0u64;
    let mut offset = payload_start as u64;
    let mut entries = Vec::with_capacity(raw.len());
    for (number, &(first_frame, frames, length, crc32)) in raw.iter().enumerate() {
        if u64::from(first_frame) != next_frame {
            return Err(Error::Corrupt {
                what: format!("segment {number} starts at frame {first_frame}, expected {next_frame} (segments must be contiguous)"),
            });
        }
        if frames == 0 {
            return Err(Error::Corrupt { what: format!("segment {number} has no frames") });
        }
        next_frame += u64::from(frames);
        let (start, length) = match (usize::try_from(offset), usize::try_from(length)) {
            (Ok(start), Ok(length)) => (start, length),
            _ => {
                return Err(Error::Limit {
                    field: "segment offset".into(),
                    value: offset,
                    max: usize::MAX as u64,
                })
            }
        };
        entries.push(SegmentEntry {
            first_frame,
            frame_count: frames,
            offset: start,
            length,
            crc32,
        });
        offset += length as u64;
    }
    if next_frame != u64::from(frame_count) {
        return Err(Error::Corrupt {
            what: format!("segments cover {next_frame} frames, header says {frame_count}"),
        });
    }
    Ok(entries)
}

/// The payload area must hold exactly the indexed segments; returns its length.
fn check_payload_area(bytes: &[u8], entries: &[SegmentEntry], start: usize) -> Result<usize> {
    let end = entries.last().map_or(start, |e| e.offset.saturating_add(e.length));
    if end > bytes.len() {
        return Err(Error::Truncated {
            what: "segment payloads".into(),
            needed: (end - start) as u64,
            available: bytes.len().saturating_sub(start) as u64,
        });
    }
    if end < bytes.len() {
        return Err(Error::Corrupt {
            what: format!("{} bytes after the last segment", bytes.len() - end),
        });
    }
    Ok(end - start)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sample() -> Container {
        Container {
            header: StreamHeader {
                codec: "wavelet".into(),
                params: vec![9, 128, 1],
                frame_rate: 120.0,
                frame_count: 300,
                channel_count: 62,
            },
            skeleton: b"root hips".to_vec(),
            segments: vec![
                Segment { first_frame: 0, frame_count: 128, payload: vec![1, 2, 3, 4] },
                Segment { first_frame: 128, frame_count: 128, payload: vec![] },
                Segment { first_frame: 256, frame_count: 44, payload: vec![5; 20] },
            ],
        }
    }

    #[test]
    fn round_trip_and_sizes() {
        let container = sample();
        let bytes = write_container(&container);
        assert_eq!(read_container(&bytes).unwrap(), container);
        let report = size_report(&bytes).unwrap();
        assert_eq!(report.total, bytes.len());
        assert_eq!(report.skeleton, 9);
        assert_eq!(report.segments, 24);
        assert_eq!(report.skeleton + report.header_and_index + report.segments, report.total);
        // magic 6 + version 2 + codec 8 + params 4 + rate 8 + counts 8 + skeleton prefix 1 +
        // header CRC 4 + segment count 1 + 3 entries of 7–9 bytes + index CRC 4.
        assert!(report.header_and_index <= 46 + 3 * 9, "{report:?}");
    }

    #[test]
    fn index_alone_locates_segments_even_without_payloads() {
        let container = sample();
        let bytes = write_container(&container);
        let index = read_index(&bytes).unwrap();
        assert_eq!(index.header, container.header);
        for (entry, segment) in index.segments.iter().zip(&container.segments) {
            assert_eq!(read_segment(&bytes, entry).unwrap(), segment.payload.as_slice());
            assert_eq!(
                (entry.first_frame, entry.frame_count),
                (segment.first_frame, segment.frame_count)
            );
        }
        // Dropping the last packet keeps the index and the earlier segments readable.
        let cut = &bytes[..bytes.len() - 20];
        let index = read_index(cut).unwrap();
        assert!(read_segment(cut, &index.segments[0]).is_ok());
        assert!(matches!(read_segment(cut, &index.segments[2]), Err(Error::Truncated { .. })));
        assert!(matches!(read_container(cut), Err(Error::Truncated { .. })));
    }

    #[test]
    fn every_truncation_is_an_error() {
        let bytes = write_container(&sample());
        for len in 0..bytes.len() {
            match read_container(&bytes[..len]) {
                Err(Error::Truncated { .. }) => {}
                other => panic!("length {len}: {other:?}"),
            }
        }
    }

    #[test]
    fn every_byte_flip_is_detected() {
        let bytes = write_container(&sample());
        for position in 0..bytes.len() {
            for flip in [0x01, 0x80, 0xff] {
                let mut corrupted = bytes.clone();
                corrupted[position] ^= flip;
                assert!(
                    read_container(&corrupted).is_err(),
                    "flip {flip:#x} at {position} accepted"
                );
            }
        }
    }

    #[test]
    fn typed_errors() {
        let mut bytes = write_container(&sample());
        assert!(matches!(read_container(b"RIFF0000"), Err(Error::Malformed { .. })));
        bytes[6] = 2;
        assert_eq!(read_container(&bytes), Err(Error::FutureVersion { found: 2, supported: 1 }));

        let mut payload_flip = write_container(&sample());
        let last = payload_flip.len() - 1;
        payload_flip[last] ^= 1;
        assert!(
            matches!(read_container(&payload_flip), Err(Error::Corrupt { what }) if what.contains("frame 256"))
        );

        let mut extra = write_container(&sample());
        extra.push(0);
        assert!(matches!(read_container(&extra), Err(Error::Corrupt { .. })));
    }

    #[test]
    fn writer_mistakes_are_refused_on_read() {
        let mut gap = sample();
        gap.segments[1].first_frame = 129;
        assert!(matches!(read_container(&write_container(&gap)), Err(Error::Corrupt { .. })));
        let mut short = sample();
        short.header.frame_count = 301;
        assert!(matches!(read_container(&write_container(&short)), Err(Error::Corrupt { .. })));
        let mut rate = sample();
        rate.header.frame_rate = f64::NAN;
        assert!(matches!(read_container(&write_container(&rate)), Err(Error::Corrupt { .. })));
        let mut name = sample();
        name.header.codec = "x".repeat(65);
        assert!(matches!(read_container(&write_container(&name)), Err(Error::Limit { .. })));
        let empty = Container {
            segments: vec![],
            header: StreamHeader { frame_count: 0, ..sample().header },
            ..sample()
        };
        assert_eq!(read_container(&write_container(&empty)).unwrap(), empty);
    }

    #[test]
    fn hostile_segment_count_is_refused_before_allocating() {
        let empty = Container {
            segments: vec![],
            header: StreamHeader { frame_count: 0, ..sample().header },
            ..sample()
        };
        let mut bytes = write_container(&empty);
        let count_at = bytes.len() - 5;
        bytes.truncate(count_at);
        bytes.extend([0xff, 0xff, 0x3f]); // 1 048 575 segments
        assert!(
            matches!(read_index(&bytes), Err(Error::Limit { field, .. }) if field == "segment count")
        );
    }

    proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
            let _ = read_container(&bytes);
            let _ = size_report(&bytes);
            if let Ok(index) = read_index(&bytes) {
                index.segments.iter().for_each(|e| { let _ = read_segment(&bytes, e); });
            }
        }

        #[test]
        fn mutated_containers_never_panic(position in 0usize..80, value in any::<u8>(), cut in 0usize..80) {
            let mut bytes = write_container(&sample());
            let len = bytes.len();
            bytes[position % len] = value;
            bytes.truncate(len - cut % len);
            let _ = read_container(&bytes);
        }
    }
}
