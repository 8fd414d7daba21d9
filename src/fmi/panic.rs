//! Panic containment: no panic crosses the C ABI. Every call runs under `catch_unwind` (in the
//! core's `call`, or [`contained`] for instantiation and free), and a chained panic hook records
//! where a panic inside an FMI call happened, for the Fatal log line, without printing.

use std::cell::RefCell;
use std::panic::{AssertUnwindSafe, catch_unwind};

thread_local! {
    /// Where the last panic on this thread happened, for the Fatal log line.
    static PANIC_LOCATION: RefCell<Option<String>> = const { RefCell::new(None) };
    /// Depth of FMI calls on this thread's stack: the hook is silent only inside them.
    static IN_FMI_CALL: std::cell::Cell<u32> = const { std::cell::Cell::new(0) };
}

/// The panic hook is process-global, and this library may share its process with a host that
/// has its own (a Rust benchmark, a fuzzer, a Python interpreter with a native module). So it
/// is installed once, at the first instantiation of either standard, and wraps the hook that
/// was in place: a panic inside an FMI call (which `catch_unwind` turns into Fatal and a log
/// line) only records its location for that line and prints nothing; any other panic goes to
/// the previous hook unchanged, so the host sees its own panics exactly as before.
pub fn install_panic_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The previous hook lives in a static and the new hook is a plain function, so that
        // installing allocates nothing (std's default hook is a zero-sized box): a host that
        // unloads the library (dlclose) is left with no heap block that only the library's
        // statics referenced (valgrind would count it as lost).
        let _ = PREVIOUS_HOOK.set(std::panic::take_hook());
        std::panic::set_hook(Box::new(chained_hook));
    });
}

type PanicHook = Box<dyn Fn(&std::panic::PanicHookInfo<'_>) + Send + Sync + 'static>;

static PREVIOUS_HOOK: std::sync::OnceLock<PanicHook> = std::sync::OnceLock::new();

fn chained_hook(info: &std::panic::PanicHookInfo<'_>) {
    if IN_FMI_CALL.with(|d| d.get()) > 0 {
        let loc = info.location().map(|l| format!("{}:{}", l.file(), l.line()));
        PANIC_LOCATION.with(|p| *p.borrow_mut() = loc);
    } else if let Some(previous) = PREVIOUS_HOOK.get() {
        previous(info);
    }
}

/// Marks this thread as inside an FMI call while alive (also when unwinding).
pub struct InFmiCall;

impl InFmiCall {
    /// Mark the current thread as inside an FMI call until the guard drops.
    pub fn enter() -> Self {
        IN_FMI_CALL.with(|d| d.set(d.get() + 1));
        InFmiCall
    }
}

impl Drop for InFmiCall {
    fn drop(&mut self) {
        IN_FMI_CALL.with(|d| d.set(d.get().saturating_sub(1)));
    }
}

/// Where the last panic inside an FMI call on this thread happened (taken: the next call starts
/// empty).
pub fn take_panic_location() -> Option<String> {
    PANIC_LOCATION.with(|p| p.borrow_mut().take())
}

/// Run a closure with panics contained (instantiation and free, which have no instance yet or
/// any more): a panic gives `None`.
pub fn contained<T>(f: impl FnOnce() -> T) -> Option<T> {
    install_panic_hook();
    let _guard = InFmiCall::enter();
    catch_unwind(AssertUnwindSafe(f)).ok()
}
