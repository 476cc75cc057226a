//! Symmetric padding of a slice to a length every wavelet level splits evenly, shared by the
//! transform codecs (`wavelet`, `spiht`).

/// Approximation bands are not split below this many coefficients.
const MIN_APPROX: usize = 4;

/// How a slice of `len` frames is transformed. The slice is extended symmetrically to
/// `padded` = a multiple of 2^levels, so every lifting step sees an even length: D4's
/// mirrored edges are only well conditioned there (on odd lengths a coefficient can
/// synthesise an edge wiggle 9× its size, and dropping the detail of a 99-frame tail slice
/// swung a decoded elbow by 150°). Padding adds no budget: codecs count real frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SliceLayout {
    pub len: usize,
    pub padded: usize,
    pub levels: usize,
    /// Approximation coefficients after `levels` steps.
    pub approx: usize,
}

impl SliceLayout {
    /// Levels are added while the approximation band exceeds [`MIN_APPROX`].
    pub fn new(len: usize) -> SliceLayout {
        let mut levels = 0;
        let mut approx = len;
        while approx > MIN_APPROX {
            approx = approx.div_ceil(2);
            levels += 1;
        }
        SliceLayout { len, padded: approx << levels, levels, approx }
    }

    /// The slice extended by whole-sample symmetric reflection to `padded` samples.
    pub fn extend(&self, slice: &[f64]) -> Vec<f64> {
        let period = 2 * self.len.saturating_sub(1);
        (0..self.padded)
            .map(|i| {
                let j = if period == 0 { 0 } else { i % period };
                slice[if j < self.len { j } else { period - j }]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slice_layout_pads_to_even_lengths_at_every_level() {
        let full = SliceLayout::new(256);
        assert_eq!((full.levels, full.padded, full.approx), (6, 256, 4));
        let tail = SliceLayout::new(99);
        assert_eq!((tail.levels, tail.padded, tail.approx), (5, 128, 4));
        let short = SliceLayout::new(3);
        assert_eq!((short.levels, short.padded), (0, 3));
        assert_eq!(
            SliceLayout::new(5).extend(&[0.0, 1.0, 2.0, 3.0, 4.0]),
            vec![0.0, 1.0, 2.0, 3.0, 4.0, 3.0]
        );
        assert_eq!(
            SliceLayout { len: 3, padded: 8, levels: 3, approx: 1 }.extend(&[0.0, 1.0, 2.0]),
            vec![0.0, 1.0, 2.0, 1.0, 0.0, 1.0, 2.0, 1.0]
        );
        assert_eq!(SliceLayout::new(6).extend(&[7.0; 6]).len(), 6);
        assert_eq!(SliceLayout::new(11).padded, 12);
        assert_eq!(
            SliceLayout { len: 1, padded: 4, levels: 2, approx: 1 }.extend(&[5.0]),
            vec![5.0; 4]
        );
    }
}
