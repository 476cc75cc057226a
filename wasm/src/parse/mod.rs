//! File formats: CMU ASF (skeleton) + AMC (motion) and BVH, read into the [`crate::model`]
//! and written back.
