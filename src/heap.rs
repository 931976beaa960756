//! The process' one allocator setting: freed memory stays in the heap for the next solve.
//!
//! glibc's `malloc` gives every block above its mmap threshold (128 KiB at start, raised
//! dynamically up to 32 MiB) its own fresh pages and returns them to the system when freed, and
//! trims the heap's free top beyond 128 KiB. A solve allocates and frees tens of such blocks
//! (the paper's boom: the 17 MB band of `K_e`, its row indices, the factor's values, the bases),
//! so the next solve takes every page again through a page fault and the kernel's zeroing: on
//! this machine that was a third of a static modal solve's assembly and factorization
//! (docs/performance.md). Called first by `main` and by the examples
//! that measure; the solver itself does not depend on it.
//!
//! What it costs: the process keeps the high-water mark of its heap (up to
//! [`TRIM_THRESHOLD_BYTES`] of free memory) instead of handing it back after each job; the
//! peak, which the service's memory limit bounds, is the same.

/// Blocks up to this size come from the heap (glibc's largest allowed threshold on 64-bit
/// systems, `4 * 1024 * 1024 * sizeof(long)`; `mallopt` refuses more).
pub const MMAP_THRESHOLD_BYTES: i32 = 32 * 1024 * 1024;

/// Free memory at the heap's top kept rather than returned to the system.
pub const TRIM_THRESHOLD_BYTES: i32 = 1024 * 1024 * 1024;

/// Sets glibc's mmap and trim thresholds ([`MMAP_THRESHOLD_BYTES`], [`TRIM_THRESHOLD_BYTES`]);
/// `true` when both were accepted, `false` elsewhere (another C library, another system), where
/// nothing changes.
pub fn keep_freed_memory() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        // SAFETY: `mallopt` only sets two of glibc's allocator parameters, under its own lock;
        // it takes no pointers and is valid at any time, before or after threads start.
        unsafe {
            libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES) == 1
                && libc::mallopt(libc::M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES) == 1
        }
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    #[test]
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    fn glibc_accepts_both_thresholds() {
        assert!(super::keep_freed_memory());
    }
}
