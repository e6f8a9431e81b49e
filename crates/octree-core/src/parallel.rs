//! How often the builds took their parallel branches: a process-wide
//! count, for tests and diagnostics.
//!
//! Every build in this crate goes parallel only above a size threshold
//! (triangles, gray leaves, buckets); below it the serial branch runs, with
//! the same result. A test that wants to know that 1 and N threads were
//! really compared reads [`branches_taken`] before and after a build.

use std::sync::atomic::{AtomicU64, Ordering};

static TAKEN: AtomicU64 = AtomicU64::new(0);

/// How many times, in this process, a build has chosen a parallel branch.
///
/// Builds running at the same time (tests in one binary, say) add to the
/// same count.
#[must_use]
pub fn branches_taken() -> u64 {
    TAKEN.load(Ordering::Relaxed)
}

/// `parallel`, counted when true: the decision at a parallel branch.
pub(crate) fn take(parallel: bool) -> bool {
    if parallel {
        TAKEN.fetch_add(1, Ordering::Relaxed);
    }
    parallel
}
