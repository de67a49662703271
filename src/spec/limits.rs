//! The one table of job size limits: what a job on the command line may ask for
//! ([`Limits::local`], the default) and what the service accepts unless its flags say
//! otherwise ([`Limits::service`]).

/// Resource limits a job must respect (the service makes them configurable).
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// Voxels in the specimen grid.
    pub max_voxels: u64,
    /// pixels × samples per pixel × sections × channels.
    pub max_samples: u64,
    /// Sensor pixels along either axis.
    pub max_pixels_per_axis: u32,
    /// Sections in a stack.
    pub max_sections: u32,
    /// Peak memory a job's build and render may take, bytes (docs/jobspec.md, "Memory").
    pub max_memory_bytes: u64,
}

impl Limits {
    /// `lsfm render` and `lsfm check`: bounded only by what the formats and counters hold.
    pub const fn local() -> Self {
        Self {
            max_voxels: 16_000_000_000,
            max_samples: 1 << 44,
            max_pixels_per_axis: 16384,
            max_sections: 100_000,
            // the command line sets what the machine has left (crate::machine)
            max_memory_bytes: u64::MAX,
        }
    }

    /// `lsfm serve`'s defaults: a job of 10⁹ voxels and 10¹² samples at most.
    pub const fn service() -> Self {
        Self {
            max_voxels: 1_000_000_000,
            max_samples: 1_000_000_000_000,
            max_pixels_per_axis: 8192,
            max_sections: 10_000,
            // `lsfm serve` sets half of what the machine has left unless --max-memory says
            max_memory_bytes: u64::MAX,
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Self::local()
    }
}
