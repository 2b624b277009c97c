//! The octree's depth and growth limits.

/// Parameters of the PBRT-style octree that indexes the records ([`crate::CacheBuilder::octree`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OctreeParams {
    /// Deepest level below the root. A record is stored where a node's edge first falls below
    /// its support diameter, or here if it is smaller still. Default 20: a node there is
    /// 10⁻⁶ of the root's edge, far below any record's footprint. Values above 300 act as
    /// 300.
    pub max_depth: u32,
    /// How many times, over the tree's lifetime, the root may double to take in records
    /// outside it (default 64: a factor 1.8·10¹⁹); a record still outside is kept on a list
    /// every lookup visits. The root also stops growing where its `f64` corners would no
    /// longer hold the old root exactly (about 2⁵³ times the initial edge away from it).
    pub max_growth: u32,
}

impl Default for OctreeParams {
    fn default() -> Self {
        Self {
            max_depth: 20,
            max_growth: 64,
        }
    }
}
