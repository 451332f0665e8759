//! `--recordings-mib`, the bound on a search's shelf of recorded runs, as
//! `solve` and `serve` both take it.

use clap::Args;

use crate::domain::optimizer::recordings::BUDGET_BYTES;

/// The default: [`BUDGET_BYTES`] in MiB.
const DEFAULT_MIB: u64 = (BUDGET_BYTES >> 20) as u64;
/// The largest value: 1 TiB.
const MAX_MIB: u64 = 1 << 20;

/// The bound on recorded runs.
#[derive(Debug, Clone, Args)]
pub struct RecordingsArgs {
    /// MiB of recorded simulation runs the bottleneck search may keep, per running search (0: none),
    /// so a service takes up to --workers times this. Speed and memory only: results do not change.
    #[arg(long = "recordings-mib", allow_negative_numbers = true, env = "WELDPATH_RECORDINGS_MIB",
        default_value_t = DEFAULT_MIB, value_parser = clap::value_parser!(u64).range(0..=MAX_MIB))]
    pub mib: u64,
}

impl RecordingsArgs {
    /// The bound in bytes (within the address space).
    pub fn bytes(&self) -> usize {
        usize::try_from(self.mib.saturating_mul(1 << 20)).unwrap_or(usize::MAX)
    }
}
