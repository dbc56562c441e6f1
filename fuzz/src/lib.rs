//! Shared by every fuzz target: an allocator that aborts on any single allocation above
//! [`MAX_ALLOCATION`], so that a length field claiming gigabytes is a crash libFuzzer
//! records even when the pages would never be touched (`-rss_limit_mb` only sees touched
//! pages, and `-malloc_limit_mb` needs a sanitizer's allocator hooks, which `-s none`
//! builds lack). The targets' checks are `usv_engine::fuzz_checks`.

use std::alloc::{GlobalAlloc, Layout, System};

/// The largest single allocation a target may make: above the readers' own caps (the
/// `.usvp` reader's 2²⁴ swath cells = 128 MiB, a 10⁸-cell map at one byte a cell, the
/// 256 MiB interlaced-PNG frame) and far below what a hostile length field could ask.
pub const MAX_ALLOCATION: usize = 512 << 20;

struct Limited;

fn too_large(size: usize) -> ! {
    // No allocation here: a fixed message, then the size in hexadecimal by hand.
    let mut msg =
        *b"fuzz allocator: single allocation of 0x0000000000000000 bytes (limit 512 MiB)\n";
    let at = 39;
    for k in 0..16 {
        let nibble = (size >> (60 - 4 * k)) & 0xf;
        msg[at + k] = b"0123456789abcdef"[nibble];
    }
    use std::io::Write;
    let _ = std::io::stderr().write_all(&msg);
    std::process::abort();
}

// SAFETY: forwards to the system allocator unchanged, after a size check that aborts.
unsafe impl GlobalAlloc for Limited {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if layout.size() > MAX_ALLOCATION {
            too_large(layout.size());
        }
        // SAFETY: the caller's contract is System's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if layout.size() > MAX_ALLOCATION {
            too_large(layout.size());
        }
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > MAX_ALLOCATION {
            too_large(new_size);
        }
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Limited = Limited;
