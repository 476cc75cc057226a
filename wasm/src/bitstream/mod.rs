//! The container every codec writes: header, skeleton block, segment index, CRC'd segments.
