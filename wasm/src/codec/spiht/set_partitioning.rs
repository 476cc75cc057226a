//! 1-D SPIHT (Said & Pearlman's set partitioning in hierarchical trees, thesis § 6.3.2) over
//! a forest of equally shaped coefficient trees, one per channel.
//!
//! # Trees
//! A tree holds one channel's `len` wavelet coefficients in the Mallat layout of
//! [`crate::transform::wavelet`], `approx` approximation coefficients first, `len = approx ·
//! 2^levels`. As in the thesis, a detail coefficient `j` is the parent of `2j` and `2j + 1`
//! (finest band: no children); the exceptions are the coarsest level, where approximation
//! coefficient `j` is the parent of the coarsest detail `j + approx`, and a *virtual root*
//! per tree whose children are the approximation coefficients. The virtual root is never a
//! coefficient itself; it only lets a whole insignificant channel cost one bit per bit plane
//! (the set D(root)) instead of one bit per approximation coefficient. Above the virtual
//! roots, channels are grouped in a binary heap of sets (see [`Channels`]).
//!
//! # Passes
//! Exactly the original algorithm: lists of insignificant points (LIP), insignificant sets
//! (LIS, type A = all descendants, type B = descendants below the children) and significant
//! points (LSP); per bit plane `n` from the largest down to 0 a sorting pass (LIP, then LIS
//! with sets split and appended in the same pass) and a refinement pass over the points that
//! were significant before this plane. Magnitudes are integers, so plane 0 is exact.
//!
//! # Embedding
//! The output is a plain bit sequence that may be cut anywhere: the encoder stops when its
//! [`BitWriter`] is full, the decoder when its [`BitReader`] ends, and every prefix decodes to
//! the coarser approximation the same bits describe. A significant point is reconstructed at
//! the middle of the interval its bits leave open.

use super::bits::{BitReader, BitWriter};

/// Bits of the header that stores the top bit plane + 1 (0 = every coefficient is zero).
pub const PLANE_BITS: u32 = 6;
/// Largest bit plane; magnitudes are clamped below 2^(MAX_PLANE + 1).
pub const MAX_PLANE: u32 = 62;

/// The shape shared by every tree of a forest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TreeShape {
    /// Coefficients per tree.
    pub len: usize,
    /// Approximation coefficients at the start of each tree (at least 1 when `len > 0`).
    pub approx: usize,
}

impl TreeShape {
    /// Nodes per tree: the virtual root (local 0) and one per coefficient (local `i + 1`).
    fn nodes(&self) -> usize {
        self.len + 1
    }

    /// Children of a local node as a range of local nodes.
    fn children(&self, local: usize) -> std::ops::Range<usize> {
        if local == 0 {
            return 1..self.approx.min(self.len) + 1;
        }
        let i = local - 1;
        if i < self.approx {
            let child = i + self.approx;
            if child < self.len {
                child + 1..child + 2
            } else {
                0..0
            }
        } else if 2 * i + 1 < self.len {
            2 * i + 1..2 * i + 3
        } else {
            0..0
        }
    }

    fn has_grandchildren(&self, local: usize) -> bool {
        self.children(local).any(|c| !self.children(c).is_empty())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SetKind {
    /// D(node): every descendant.
    All,
    /// L(node): descendants other than the children.
    BelowChildren,
    /// A group of channels: `node` is a position in the channel heap (see [`Channels`]).
    Group,
    Removed,
}

#[derive(Debug, Clone, Copy)]
struct SetEntry {
    node: u32,
    kind: SetKind,
}

/// The binary heap that groups whole channels above their virtual roots: positions
/// `0..channels − 1` are groups with children `2p + 1` and `2p + 2`, positions from
/// `channels − 1` on are the channels. A set of channels that is insignificant at a plane
/// then costs one bit, not one per channel — what makes short tail segments affordable.
#[derive(Debug, Clone, Copy)]
struct Channels {
    count: usize,
    per_tree: usize,
}

impl Channels {
    /// The LIS entry standing for heap position `p`.
    fn entry(self, p: usize) -> SetEntry {
        if p + 1 >= self.count {
            SetEntry { node: ((p + 1 - self.count) * self.per_tree) as u32, kind: SetKind::All }
        } else {
            SetEntry { node: p as u32, kind: SetKind::Group }
        }
    }

    fn initial(self) -> Vec<SetEntry> {
        if self.count == 0 {
            Vec::new()
        } else {
            vec![self.entry(0)]
        }
    }

    fn children(self, p: usize) -> impl Iterator<Item = SetEntry> {
        [2 * p + 1, 2 * p + 2]
            .into_iter()
            .filter(move |&q| q < 2 * self.count - 1)
            .map(move |q| self.entry(q))
    }
}

/// Where a global node lives.
fn split(node: usize, nodes_per_tree: usize) -> (usize, usize) {
    (node / nodes_per_tree, node % nodes_per_tree)
}

/// Encodes `trees` (signed integer coefficients, each `shape.len` long) into `out` until the
/// last bit plane is coded or `out` is full. Returns `true` if every plane was coded.
pub fn encode(trees: &[Vec<i64>], shape: TreeShape, out: &mut BitWriter) -> bool {
    let per_tree = shape.nodes();
    let limit = (1u64 << (MAX_PLANE + 1)) - 1;
    // Magnitude of every node (0 for virtual roots), and the largest magnitude among its
    // descendants (`below`) and among descendants past its children (`past_children`).
    let total = trees.len() * per_tree;
    let mut magnitude = vec![0u64; total];
    let mut below = vec![0u64; total];
    let mut past_children = vec![0u64; total];
    for (t, tree) in trees.iter().enumerate() {
        let base = t * per_tree;
        for (i, &c) in tree.iter().take(shape.len).enumerate() {
            magnitude[base + i + 1] = c.unsigned_abs().min(limit);
        }
        for local in (0..per_tree).rev() {
            let (mut d, mut g) = (0u64, 0u64);
            for child in shape.children(local) {
                d = d.max(magnitude[base + child]).max(below[base + child]);
                g = g.max(below[base + child]);
            }
            below[base + local] = d;
            past_children[base + local] = g;
        }
    }
    let groups = Channels { count: trees.len(), per_tree };
    let mut group_max = vec![0u64; trees.len().saturating_sub(1)];
    for p in (0..group_max.len()).rev() {
        group_max[p] = groups
            .children(p)
            .map(|e| match e.kind {
                SetKind::Group => group_max[e.node as usize],
                _ => below[e.node as usize],
            })
            .max()
            .unwrap_or(0);
    }
    let top = (0..trees.len()).map(|t| below[t * per_tree]).max().unwrap_or(0);
    if top == 0 {
        out.put_bits(0, PLANE_BITS);
        return true;
    }
    let top_plane = 63 - top.leading_zeros();
    if !out.put_bits(u64::from(top_plane + 1), PLANE_BITS) {
        return false;
    }
    let negative = |node: usize| {
        let (t, local) = split(node, per_tree);
        trees[t][local - 1] < 0
    };

    let mut lip: Vec<u32> = Vec::new();
    let mut lsp: Vec<u32> = Vec::new();
    let mut lis = groups.initial();
    for plane in (0..=top_plane).rev() {
        let significant = |value: u64| value >> plane != 0;
        let refine_count = lsp.len();
        let mut still = Vec::with_capacity(lip.len());
        for &node in &lip {
            let s = significant(magnitude[node as usize]);
            if !out.put(s) || (s && !out.put(negative(node as usize))) {
                return false;
            }
            if s {
                lsp.push(node);
            } else {
                still.push(node);
            }
        }
        lip = still;
        let mut k = 0;
        while k < lis.len() {
            let SetEntry { node, kind } = lis[k];
            let node = node as usize;
            let (t, local) = split(node, per_tree);
            let base = t * per_tree;
            match kind {
                SetKind::Group => {
                    let s = significant(group_max[node]);
                    if !out.put(s) {
                        return false;
                    }
                    if s {
                        lis[k].kind = SetKind::Removed;
                        lis.extend(groups.children(node));
                    }
                }
                SetKind::All => {
                    let s = significant(below[node]);
                    if !out.put(s) {
                        return false;
                    }
                    if s {
                        for child in shape.children(local) {
                            let child = base + child;
                            let cs = significant(magnitude[child]);
                            if !out.put(cs) || (cs && !out.put(negative(child))) {
                                return false;
                            }
                            if cs {
                                lsp.push(child as u32);
                            } else {
                                lip.push(child as u32);
                            }
                        }
                        lis[k].kind = SetKind::Removed;
                        if shape.has_grandchildren(local) {
                            lis.push(SetEntry { node: node as u32, kind: SetKind::BelowChildren });
                        }
                    }
                }
                SetKind::BelowChildren => {
                    let s = significant(past_children[node]);
                    if !out.put(s) {
                        return false;
                    }
                    if s {
                        lis[k].kind = SetKind::Removed;
                        for child in shape.children(local) {
                            lis.push(SetEntry { node: (base + child) as u32, kind: SetKind::All });
                        }
                    }
                }
                SetKind::Removed => {}
            }
            k += 1;
        }
        lis.retain(|e| e.kind != SetKind::Removed);
        for &node in &lsp[..refine_count] {
            if !out.put((magnitude[node as usize] >> plane) & 1 == 1) {
                return false;
            }
        }
    }
    true
}

/// Decodes what [`encode`] wrote for `tree_count` trees of `shape`, from as many bits as
/// `input` holds. Returns the reconstructed coefficients (integer units), tree after tree.
pub fn decode(tree_count: usize, shape: TreeShape, input: &mut BitReader) -> Vec<Vec<f64>> {
    decode_tallied(tree_count, shape, input, &mut ())
}

/// Told where the decoder's reader stands after each step, and which tree (channel) the bits
/// of that step describe (`None`: the plane header, channel-group sets and a last step the
/// input cut short). Lets [`super::spent`] count the bits every channel actually received.
pub trait BitTally {
    /// A reader starts at `position`; bits before it belong to no step of this decode.
    fn start(&mut self, position: usize);
    /// The bits from the previous position to `position` describe `tree`.
    fn charge(&mut self, tree: Option<usize>, position: usize);
}

/// No tally: [`decode`]'s calls compile away.
impl BitTally for () {
    #[inline(always)]
    fn start(&mut self, _position: usize) {}
    #[inline(always)]
    fn charge(&mut self, _tree: Option<usize>, _position: usize) {}
}

/// [`decode`], reporting every step's bits to `tally`.
pub fn decode_tallied<T: BitTally>(
    tree_count: usize,
    shape: TreeShape,
    input: &mut BitReader,
    tally: &mut T,
) -> Vec<Vec<f64>> {
    let per_tree = shape.nodes();
    let mut out = vec![vec![0.0; shape.len]; tree_count];
    tally.start(input.position());
    let top = input.get_bits(PLANE_BITS);
    tally.charge(None, input.position());
    let top = match top {
        Some(0) | None => return out,
        Some(v) => (v - 1) as u32,
    };
    let mut points = Points {
        low: vec![0; tree_count * per_tree],
        known_plane: vec![0; tree_count * per_tree],
        negative: vec![false; tree_count * per_tree],
        lsp: Vec::new(),
    };
    let mut lip: Vec<u32> = Vec::new();
    let groups = Channels { count: tree_count, per_tree };
    let mut lis = groups.initial();
    'planes: for plane in (0..=top).rev() {
        let refine_count = points.lsp.len();
        let mut still = Vec::with_capacity(lip.len());
        for &node in &lip {
            let bit = input.get();
            let complete = match bit {
                None => false,
                Some(true) => points.significant(node as usize, plane, input),
                Some(false) => {
                    still.push(node);
                    true
                }
            };
            tally.charge(Some(node as usize / per_tree), input.position());
            if !complete {
                break 'planes;
            }
        }
        lip = still;
        let mut k = 0;
        while k < lis.len() {
            let SetEntry { node, kind } = lis[k];
            let node = node as usize;
            let (t, local) = split(node, per_tree);
            let base = t * per_tree;
            match kind {
                SetKind::Group => match input.get() {
                    None => break 'planes,
                    Some(false) => {}
                    Some(true) => {
                        lis[k].kind = SetKind::Removed;
                        lis.extend(groups.children(node));
                    }
                },
                SetKind::All => match input.get() {
                    None => break 'planes,
                    Some(false) => {}
                    Some(true) => {
                        for child in shape.children(local) {
                            let child = base + child;
                            match input.get() {
                                None => break 'planes,
                                Some(true) => {
                                    if !points.significant(child, plane, input) {
                                        break 'planes;
                                    }
                                }
                                Some(false) => lip.push(child as u32),
                            }
                        }
                        lis[k].kind = SetKind::Removed;
                        if shape.has_grandchildren(local) {
                            lis.push(SetEntry { node: node as u32, kind: SetKind::BelowChildren });
                        }
                    }
                },
                SetKind::BelowChildren => match input.get() {
                    None => break 'planes,
                    Some(false) => {}
                    Some(true) => {
                        lis[k].kind = SetKind::Removed;
                        for child in shape.children(local) {
                            lis.push(SetEntry { node: (base + child) as u32, kind: SetKind::All });
                        }
                    }
                },
                SetKind::Removed => {}
            }
            tally.charge((kind != SetKind::Group).then_some(t), input.position());
            k += 1;
        }
        lis.retain(|e| e.kind != SetKind::Removed);
        for &node in &points.lsp[..refine_count] {
            let node = node as usize;
            match input.get() {
                None => break 'planes,
                Some(bit) => {
                    points.low[node] |= u64::from(bit) << plane;
                    points.known_plane[node] = plane;
                }
            }
            tally.charge(Some(node / per_tree), input.position());
        }
    }
    tally.charge(None, input.position());
    for &node in &points.lsp {
        let node = node as usize;
        let (t, local) = split(node, per_tree);
        // The open interval is [low, low + 2^plane); its middle in integers.
        let open = ((1u64 << points.known_plane[node]) - 1) as f64 / 2.0;
        let magnitude = points.low[node] as f64 + open;
        out[t][local - 1] = if points.negative[node] { -magnitude } else { magnitude };
    }
    out
}

/// What the decoder knows of the significant points.
struct Points {
    /// Known magnitude bits.
    low: Vec<u64>,
    /// The lowest plane those bits reach.
    known_plane: Vec<u32>,
    negative: Vec<bool>,
    lsp: Vec<u32>,
}

impl Points {
    /// Reads a newly significant point's sign; `false` when the input ended before it.
    fn significant(&mut self, node: usize, plane: u32, input: &mut BitReader) -> bool {
        match input.get() {
            Some(sign) => {
                self.negative[node] = sign;
                self.low[node] = 1 << plane;
                self.known_plane[node] = plane;
                self.lsp.push(node as u32);
                true
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape() -> TreeShape {
        TreeShape { len: 32, approx: 4 }
    }

    fn sample_trees() -> Vec<Vec<i64>> {
        let a: Vec<i64> = (0..32).map(|i| ((i * 37 % 23) as i64 - 11) * (32 - i) as i64).collect();
        let b: Vec<i64> = (0..32).map(|i| if i < 4 { 900 - 50 * i } else { (i % 3) - 1 }).collect();
        vec![a, b, vec![0; 32]]
    }

    #[test]
    fn tree_structure_follows_the_thesis() {
        let s = shape();
        assert_eq!(s.children(0), 1..5); // virtual root → approximation
        assert_eq!(s.children(1), 5..6); // approx 0 → coarsest detail 4
        assert_eq!(s.children(5), 9..11); // detail 4 → 8, 9
        assert_eq!(s.children(16), 31..33); // detail 15 → 30, 31
        assert!(s.children(17).is_empty()); // finest band (16..32): leaves
        let no_levels = TreeShape { len: 3, approx: 3 };
        assert!(no_levels.children(1).is_empty());
    }

    #[test]
    fn lossless_with_enough_bits_and_coarser_with_fewer() {
        let trees = sample_trees();
        let mut all = BitWriter::with_capacity(usize::MAX);
        assert!(encode(&trees, shape(), &mut all));
        let bits = all.len();
        let bytes = all.into_bytes();
        let decoded = decode(3, shape(), &mut BitReader::new(&bytes));
        for (d, t) in decoded.iter().zip(&trees) {
            for (a, b) in d.iter().zip(t) {
                assert_eq!(*a, *b as f64);
            }
        }
        let error = |budget: usize| {
            let mut w = BitWriter::with_capacity(budget);
            let done = encode(&trees, shape(), &mut w);
            assert_eq!(done, budget >= bits);
            assert_eq!(w.len(), budget.min(bits));
            // The prefix of the full stream is exactly what the capped encoder wrote.
            let cut = w.into_bytes();
            let mut reader = BitReader::window(&bytes, 0, budget);
            let from_prefix = decode(3, shape(), &mut reader);
            assert_eq!(from_prefix, decode(3, shape(), &mut BitReader::window(&cut, 0, budget)));
            from_prefix
                .iter()
                .zip(&trees)
                .flat_map(|(d, t)| d.iter().zip(t).map(|(a, b)| (a - *b as f64).powi(2)))
                .sum::<f64>()
        };
        let mut last = f64::INFINITY;
        for budget in [0, 6, 20, 60, 120, 250, bits] {
            let e = error(budget);
            assert!(e <= last, "budget {budget}: error {e} above {last}");
            last = e;
        }
        assert_eq!(last, 0.0);
    }
}
