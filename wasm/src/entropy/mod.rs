//! Lossless coding of quantised values: run-length coding of zero runs and adaptive
//! arithmetic coding.
