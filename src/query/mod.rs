//! The renderer's side of a cache lookup: the shading point ([`CacheQuery`],
//! [`QueryPoint`]), motion ([`Reprojection`]), last-query reuse ([`QueryReuse`],
//! [`ImageReuse`]) and what the contrast rule sees of an answer ([`Contributors`]).

mod contributors;
mod motion;
mod point;
mod reuse;

pub use contributors::Contributors;
pub use motion::{NoMotion, Reprojection};
pub use point::{CacheQuery, GRAZING_COS_FLOOR, QueryPoint, pinhole_pixel_size};
pub use reuse::{ImageReuse, QueryReuse, ReuseRow};
