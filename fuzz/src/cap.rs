//! A global allocator that turns an allocation bomb into a crash afl reports: it aborts on any
//! single allocation over `MAX_ONE` and when the live total passes `MAX_TOTAL`, long before the
//! machine runs out of memory (afl's `-m` is the backstop).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The largest single allocation: 256 MiB.
pub const MAX_ONE: usize = 256 << 20;
/// The most live memory at once: 1 GiB.
pub const MAX_TOTAL: usize = 1 << 30;

/// The capped allocator; install it with `#[global_allocator]`.
pub struct Cap;

static LIVE: AtomicUsize = AtomicUsize::new(0);

fn over(size: usize) -> ! {
    // No allocation here: write a fixed message and abort (afl records a crash).
    let msg: &[u8] = if size > MAX_ONE {
        b"litpipe-fuzz: one allocation over 256 MiB: aborting\n"
    } else {
        b"litpipe-fuzz: over 1 GiB allocated: aborting\n"
    };
    // SAFETY: writing a static buffer to fd 2.
    unsafe {
        libc_write(2, msg.as_ptr(), msg.len());
    }
    std::process::abort()
}

unsafe extern "C" {
    #[link_name = "write"]
    fn libc_write(fd: i32, buf: *const u8, count: usize) -> isize;
}

fn reserve(size: usize) {
    if size > MAX_ONE {
        over(size);
    }
    let before = LIVE.fetch_add(size, Ordering::Relaxed);
    if before + size > MAX_TOTAL {
        over(before + size);
    }
}

// SAFETY: every call is forwarded to `System`; only the byte count is tracked.
unsafe impl GlobalAlloc for Cap {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        reserve(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        reserve(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() {
            reserve(new_size - layout.size());
        } else {
            LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}
