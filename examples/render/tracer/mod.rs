//! Temporary shim (issue 23): the tracer is the crate `irradiance-cache-tracer` in
//! `examples/tracer/`. The time-vs-error harness still includes this file by `#[path]`
//! until it depends on the crate; delete this file then.
pub use irradiance_cache_tracer::*;
