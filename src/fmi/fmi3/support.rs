//! What every file of the FMI 3.0 face (`mod.rs`, `unsupported.rs`) uses: [`call`], the core's
//! call wrapper for an FMI 3.0 function, and `pin!`, which pins an export to its header typedef.
//! It names neither of them, so they do not import each other through it.

use crate::fmi::core::{self, CallResult, Instance};
use crate::fmi::states::Standard;
use fmi_sys::fmi3::{fmi3Instance, fmi3Status};

/// The core's wrapper for an FMI 3.0 function.
pub(super) fn call(
    c: fmi3Instance,
    func: &str,
    allowed: u16,
    body: impl FnOnce(&mut Instance) -> CallResult,
) -> fmi3Status {
    core::call(c, Standard::Fmi3, func, allowed, body) as fmi3Status
}

// Each export is pinned to its header typedef so a wrong signature cannot compile.
macro_rules! pin {
    ($ty:ident, $f:ident) => {
        const _: $ty = Some($f);
    };
}
pub(super) use pin;
