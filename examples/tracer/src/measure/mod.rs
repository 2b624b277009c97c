//! Measuring a render against a converged reference: the time-vs-error harness's error
//! measures ([`metrics`]) and its references, rendered once and cached ([`reference`](mod@reference)),
//! and the suite's scenes and summary ([`suite`]).
//!
//! The reference is itself a Monte Carlo estimate; every error here has the reference's own
//! noise subtracted (relative RMSE, its blurred form, the worst-1 % share against deep
//! references), so a render more accurate than the reference is not credited with the
//! reference's noise.

// metrics (images in, numbers out) ← reference (renders them): no import runs back.
pub mod metrics;
pub mod reference;
pub mod suite;

pub use metrics::{DeepEstimates, Reference, relative_rmse, relative_rmse_with_noise};
pub use reference::{DeepKind, DeepReference, Footprint};
