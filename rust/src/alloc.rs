//! Large zero-filled buffers: one calloc, advised onto transparent huge pages on Linux.
//! The interpolation kernels use them for systems of a million rows and more.

/// A zero-filled vector for large buffers, backed by transparent huge pages where the
/// system offers them on request (Linux `madvise(MADV_HUGEPAGE)`, as numpy does for its own
/// arrays of 4 MiB and more): a million-row system otherwise spends more time in the
/// kernel's page faults than in its arithmetic.
pub fn zeroed<T: Copy + Default + Zero>(n: usize) -> Vec<T> {
    // calloc: large blocks come straight from the kernel, already zero and not yet touched,
    // so the advice applies before the first page fault and nothing is written twice
    let v: Vec<T> = vec![T::ZERO; n];
    let bytes = n * std::mem::size_of::<T>();
    if bytes >= 4 << 20 {
        advise_huge(v.as_ptr() as usize, bytes);
    }
    v
}

/// Types whose all-zero bytes are their zero (so `vec![ZERO; n]` is one calloc).
pub trait Zero {
    const ZERO: Self;
}

impl Zero for f64 {
    const ZERO: f64 = 0.0;
}

impl Zero for usize {
    const ZERO: usize = 0;
}

/// Ask the kernel to back `len` bytes from `addr` with transparent huge pages (the whole
/// pages inside the range); advice only, so a refusal changes nothing but the speed.
#[cfg(target_os = "linux")]
pub fn advise_huge(addr: usize, len: usize) {
    extern "C" {
        fn madvise(addr: *mut std::ffi::c_void, len: usize, advice: i32) -> i32;
    }
    const PAGE: usize = 4096;
    const MADV_HUGEPAGE: i32 = 14;
    let start = addr.div_ceil(PAGE) * PAGE;
    let end = (addr + len) / PAGE * PAGE;
    if end > start {
        // advice only: a refusal (no THP support) changes nothing but the speed
        unsafe {
            madvise(start as *mut std::ffi::c_void, end - start, MADV_HUGEPAGE);
        }
    }
}

/// No huge-page advice off Linux.
#[cfg(not(target_os = "linux"))]
pub fn advise_huge(_addr: usize, _len: usize) {}
