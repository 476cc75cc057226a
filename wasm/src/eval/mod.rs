//! Honest numbers: compression ratio as the thesis counts it, bitrate, and the error metrics
//! every codec, test and front end shares (one implementation, as in ACL).

pub mod clock;
pub mod error_metrics;
pub mod report;
pub mod size;

pub use error_metrics::{compare, ErrorReport, JointError};
pub use report::{evaluate, EvalReport, Evaluation, Timings, Totals};
pub use size::SizeMetrics;
