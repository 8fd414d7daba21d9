//! The FMU library's panic hook is process-global: it must not take the host's panics away
//! (issue 10). In-process, through the exported `fmi2Instantiate` of the rlib (a host that links
//! the library, as a benchmark, a fuzzer or a Python module does). One test per binary: hooks
//! are global.

use std::sync::atomic::{AtomicUsize, Ordering};

static HOST_HOOK_CALLS: AtomicUsize = AtomicUsize::new(0);

#[test]
fn host_panics_still_reach_the_host_hook() {
    std::panic::set_hook(Box::new(|_| {
        HOST_HOOK_CALLS.fetch_add(1, Ordering::SeqCst);
    }));
    // Installs the library's hook (once); a NULL callback struct makes it return NULL.
    let c = unsafe {
        waverider::fmi::fmi2::fmi2Instantiate(
            c"host".as_ptr(),
            fmi_sys::fmi2::fmi2Type_fmi2CoSimulation,
            c"{none}".as_ptr(),
            c"".as_ptr(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
    let r = std::panic::catch_unwind(|| panic!("a panic of the host's own"));
    assert!(r.is_err());
    assert_eq!(HOST_HOOK_CALLS.load(Ordering::SeqCst), 1, "the host's hook saw its panic");
}
