//! Signal transforms applied to one channel at a time: wavelets and angle unwrapping.
