//! Logging: the declared log categories and the importer's logger, as each standard passes it.
//! Which lines reach it (the enabled categories, debug logging) is the instance's decision
//! (`Instance::log` in `core.rs`).

use super::states::{Standard, Status};
use std::ffi::{CString, c_void};

/// Declared log categories (modelDescription `LogCategories`), in bit order.
pub const LOG_CATEGORIES: [&str; 6] =
    ["logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal", "logFmiCalls"];
/// Log category index of logEvents.
pub const CAT_EVENTS: usize = 0;
/// Every declared category's bit.
pub const ALL_CATEGORIES: u32 = (1 << LOG_CATEGORIES.len()) - 1;
/// Log category index of logFmiCalls (every call, with its arguments).
pub const CAT_FMI_CALLS: usize = 5;
/// FMI 3.0's vendor-defined set that `loggingOn = true` at instantiation enables: every declared
/// category but `logFmiCalls`.
pub const FMI3_DEFAULT_CATEGORIES: u32 = ALL_CATEGORIES & !(1 << CAT_FMI_CALLS);

/// The importer's logger, as each standard passes it.
#[derive(Clone, Copy)]
pub enum Logger {
    /// FMI 2.0: variadic, with the instance name and a format string.
    /// An FMI 2.0 host's logger and its component environment.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Fmi2 { logger: fmi_sys::fmi2::fmi2CallbackLogger, env: *mut c_void },
    /// FMI 3.0: a finished message.
    /// An FMI 3.0 host's log-message callback and its instance environment.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Fmi3 { logger: fmi_sys::fmi3::fmi3LogMessageCallback, env: *mut c_void },
}

impl Logger {
    /// The standard of the host's callback.
    pub fn standard(&self) -> Standard {
        match self {
            Logger::Fmi2 { .. } => Standard::Fmi2,
            Logger::Fmi3 { .. } => Standard::Fmi3,
        }
    }

    /// Log one line (FMI 2.0 always with "%s" as the format).
    pub fn log(&self, name: &CString, status: Status, category: &str, msg: &str) {
        let cat = cstring(category);
        let m = cstring(msg);
        match *self {
            Logger::Fmi2 { logger: Some(logger), env } => {
                // SAFETY: the importer's variadic callback; "%s" consumes exactly the one C string
                // passed, and every pointer is valid for the duration of the call.
                unsafe { logger(env, name.as_ptr(), status as u32, cat.as_ptr(), c"%s".as_ptr(), m.as_ptr()) };
            }
            Logger::Fmi3 { logger: Some(logger), env } => {
                // SAFETY: the importer's callback; both strings are valid for the call.
                unsafe { logger(env, status as u32, cat.as_ptr(), m.as_ptr()) };
            }
            _ => {}
        }
    }
}

/// `s` as a C string; interior NUL bytes are replaced so the message is never lost.
pub fn cstring(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("no NUL")
}
