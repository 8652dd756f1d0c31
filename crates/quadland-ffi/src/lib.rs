//! # quadland-ffi: the landing loop through a C ABI
//!
//! `extern "C"` functions over [`quadland_core::Lander<f32>`] for flight stacks written in C
//! or C++ (PX4 modules, ArduPilot libraries). The header is `include/quadland.h`,
//! generated from this crate by cbindgen; link `libquadland_ffi.a`.
//!
//! * **Caller-owned storage, no heap.** A [`QuadlandLander`] is a plain struct of
//!   `QUADLAND_LANDER_SIZE` bytes aligned to `QUADLAND_LANDER_ALIGN` that the caller
//!   declares (static, on its own stack, or in its module object);
//!   [`quadland_lander_init`] writes the lander into it. Nothing allocates.
//! * **Errors are codes.** Every function returns a [`QuadlandStatus`]; on failure it has
//!   changed nothing (neither the lander nor any output) and, given a [`QuadlandError`],
//!   fills in the field or input, the bound it broke, the value and the message. NULL
//!   pointers, storage that is misaligned or was never initialised, an invalid
//!   configuration, NaN/Inf inputs and `dt <= 0` all return codes.
//! * **Nothing panics or unwinds across the boundary.** The core is panic-free (the
//!   Rust firmware example proves it at link time); these wrappers unwrap nothing, their
//!   only indexing (text copied into fixed buffers) is bounded by the length checked just
//!   before, and an `extern "C"` function aborts rather than unwinds in any case.
//!
//! ```c
//! #include "quadland.h"
//! static QuadlandLander lander;                       /* caller-owned, no heap */
//! QuadlandConfig cfg = quadland_config_default();
//! cfg.arc.mass = 1.2f;                                 /* the vehicle */
//! QuadlandError err;
//! if (quadland_lander_init(&lander, &cfg, &err) != QUADLAND_STATUS_OK) { puts((char *)err.message); }
//! quadland_lander_request_landing(&lander);
//! /* every control period: */
//! QuadlandCommand cmd;
//! quadland_lander_step(&lander, dt, accel_up, range, range_fresh, &cmd, &err);
//! ```

#![no_std]

// Hosts link std (its panic runtime; nothing here allocates or uses it otherwise). A
// bare-metal build (`--no-default-features`) brings its own handler, never reached: the
// core and these wrappers are panic-free.
#[cfg(feature = "std")]
extern crate std;

#[cfg(not(feature = "std"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {}
}

mod config;
mod error;
mod types;

pub use config::*;
pub use error::*;
pub use types::*;

use core::ffi::c_char;
use core::mem::MaybeUninit;
use quadland_core::{Lander, LanderConfig, ModeChange};

/// Version of this C ABI: changes whenever a struct's layout or a function's signature
/// changes.
pub const QUADLAND_ABI_VERSION: u32 = 1;
/// Bytes of a [`QuadlandLander`] (what the lander needs, rounded up so that small changes
/// of the core keep the ABI).
pub const QUADLAND_LANDER_SIZE: usize = 12288;
/// Alignment of a [`QuadlandLander`], bytes.
pub const QUADLAND_LANDER_ALIGN: usize = 8;
/// `QUADLAND_LANDER_SIZE` in 8-byte words.
pub const QUADLAND_LANDER_WORDS: usize = 1536;

/// Storage for one lander: declare it (static, on the stack, or inside a module object)
/// and pass its address to [`quadland_lander_init`]. Its contents are private.
#[repr(C)]
pub struct QuadlandLander {
    /// Opaque.
    pub storage: [u64; QUADLAND_LANDER_WORDS],
}

/// Marks storage that [`quadland_lander_init`] wrote ("QLAND" + ABI version).
const MAGIC: u64 = 0x514c_414e_4400_0000 | QUADLAND_ABI_VERSION as u64;

/// What the storage holds once initialised.
struct Inner {
    magic: u64,
    lander: Lander<f32>,
    last_change: Option<ModeChange>,
}

const _: () = assert!(QUADLAND_LANDER_WORDS * 8 == QUADLAND_LANDER_SIZE);
const _: () = assert!(core::mem::size_of::<QuadlandLander>() == QUADLAND_LANDER_SIZE);
const _: () = assert!(core::mem::align_of::<QuadlandLander>() <= QUADLAND_LANDER_ALIGN);
const _: () = assert!(
    core::mem::size_of::<Inner>() <= QUADLAND_LANDER_SIZE,
    "Lander<f32> outgrew QUADLAND_LANDER_SIZE: raise it (and QUADLAND_ABI_VERSION)"
);
const _: () = assert!(core::mem::align_of::<Inner>() <= QUADLAND_LANDER_ALIGN);

/// Writes `e` to `out` if `out` is not NULL; returns `e.status`.
///
/// # Safety
/// `out` is NULL or valid for a write of a `QuadlandError`.
unsafe fn report(out: *mut QuadlandError, e: QuadlandError) -> QuadlandStatus {
    if !out.is_null() {
        // SAFETY: non-NULL, and the caller guarantees it is valid for writes.
        unsafe { out.write(e) };
    }
    e.status
}

/// Why a lander pointer was refused: the status and its words.
type Refusal = (QuadlandStatus, &'static str);

/// The error record of a refusal.
fn refused((status, what): Refusal) -> QuadlandError {
    QuadlandError::plain(status, what)
}

/// Checks a lander pointer: not NULL, aligned, initialised.
fn check_lander(p: *const QuadlandLander) -> Result<*const Inner, Refusal> {
    if p.is_null() {
        return Err((QuadlandStatus::NullPointer, "lander is NULL"));
    }
    if (p as usize) % QUADLAND_LANDER_ALIGN != 0 {
        return Err((
            QuadlandStatus::Misaligned,
            "lander storage is not aligned to QUADLAND_LANDER_ALIGN",
        ));
    }
    let inner = p.cast::<Inner>();
    // SAFETY: non-NULL and aligned; the caller guarantees QUADLAND_LANDER_SIZE readable
    // bytes, and `magic` is the first field of `Inner`, a plain u64 (any bit pattern is a
    // valid u64).
    let magic = unsafe { core::ptr::addr_of!((*inner).magic).read() };
    if magic != MAGIC {
        return Err((
            QuadlandStatus::NotInitialised,
            "lander storage was not initialised by quadland_lander_init",
        ));
    }
    Ok(inner)
}

/// The core's default configuration (the paper's lab settings; see the README for the
/// sea settings).
#[unsafe(no_mangle)]
pub extern "C" fn quadland_config_default() -> QuadlandConfig {
    QuadlandConfig::from(&LanderConfig::<f32>::default())
}

/// Checks `config` against every bound the lander enforces, without building a lander:
/// `QUADLAND_STATUS_OK`, or `QUADLAND_STATUS_INVALID_CONFIG` with the field and bound in
/// `error` (may be NULL).
///
/// # Safety
/// `config` is NULL or points to a valid `QuadlandConfig`; `error` is NULL or valid for a
/// write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn quadland_config_validate(
    config: *const QuadlandConfig,
    error: *mut QuadlandError,
) -> QuadlandStatus {
    if config.is_null() {
        let e = QuadlandError::plain(QuadlandStatus::NullPointer, "config is NULL");
        // SAFETY: the caller's guarantee on `error`.
        return unsafe { report(error, e) };
    }
    // SAFETY: non-NULL and valid by the caller's guarantee; QuadlandConfig is Copy.
    let cfg = LanderConfig::<f32>::from(unsafe { &*config });
    match cfg.validate() {
        Ok(()) => QuadlandStatus::Ok,
        // SAFETY: the caller's guarantee on `error`.
        Err(e) => unsafe { report(error, QuadlandError::from_config(&e)) },
    }
}

/// Validates `config` and writes a new lander (in Hover, no request) into `lander`.
/// On any error the storage is left as it was.
///
/// # Safety
/// `lander` is NULL or points to `QUADLAND_LANDER_SIZE` writable bytes; `config` is NULL
/// or points to a valid `QuadlandConfig`; `error` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn quadland_lander_init(
    lander: *mut QuadlandLander,
    config: *const QuadlandConfig,
    error: *mut QuadlandError,
) -> QuadlandStatus {
    let fail = |e: QuadlandError| {
        // SAFETY: the caller's guarantee on `error`.
        unsafe { report(error, e) }
    };
    if lander.is_null() {
        return fail(QuadlandError::plain(
            QuadlandStatus::NullPointer,
            "lander is NULL",
        ));
    }
    if config.is_null() {
        return fail(QuadlandError::plain(
            QuadlandStatus::NullPointer,
            "config is NULL",
        ));
    }
    if (lander as usize) % QUADLAND_LANDER_ALIGN != 0 {
        return fail(QuadlandError::plain(
            QuadlandStatus::Misaligned,
            "lander storage is not aligned to QUADLAND_LANDER_ALIGN",
        ));
    }
    // SAFETY: non-NULL and valid by the caller's guarantee; QuadlandConfig is Copy.
    let cfg = LanderConfig::<f32>::from(unsafe { &*config });
    let inner = lander.cast::<Inner>();
    // SAFETY: `inner` is non-NULL, aligned (checked) and QUADLAND_LANDER_SIZE writable bytes
    // (the caller's guarantee) hold an `Inner` (size and alignment asserted at compile
    // time); the field pointer is taken without a reference to the (maybe uninitialised)
    // storage, and a `MaybeUninit` may be uninitialised. The Lander is built in place
    // (`Lander::new_in`: no Lander-sized temporary on the caller's stack) and only once
    // the configuration has passed every check, so a failed init changes nothing. `Inner`
    // has no drop glue, so overwriting an earlier lander leaks nothing.
    let slot = unsafe { &mut *(&raw mut (*inner).lander).cast::<MaybeUninit<Lander<f32>>>() };
    match Lander::new_in(slot, cfg) {
        Ok(_) => {
            // SAFETY: as above; the magic is written last.
            unsafe {
                (&raw mut (*inner).last_change).write(None);
                (&raw mut (*inner).magic).write(MAGIC);
            }
            QuadlandStatus::Ok
        }
        Err(e) => fail(QuadlandError::from_lander(&e)),
    }
}

/// One control period: `dt` (s) since the last call, the vertical acceleration `accel`
/// (m/s², up, gravity removed: 0 in hover) and, when `rel_distance_valid`, the relative
/// distance to the platform `rel_distance` (m) that arrived since the last call. Writes
/// the thrust command and the mode to `command`. NaN/Inf, `dt <= 0` or `> 1 s`, and
/// values beyond a sensor's range return `QUADLAND_STATUS_INVALID_INPUT` and change
/// nothing (`rel_distance` is not read unless `rel_distance_valid`).
///
/// # Safety
/// `lander` is NULL or points to a `QuadlandLander` (initialised or not); `command` is
/// NULL or valid for a write; `error` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn quadland_lander_step(
    lander: *mut QuadlandLander,
    dt: f32,
    accel: f32,
    rel_distance: f32,
    rel_distance_valid: bool,
    command: *mut QuadlandCommand,
    error: *mut QuadlandError,
) -> QuadlandStatus {
    let fail = |e: QuadlandError| {
        // SAFETY: the caller's guarantee on `error`.
        unsafe { report(error, e) }
    };
    let inner = match check_lander(lander) {
        Ok(p) => p.cast_mut(),
        Err(r) => return fail(refused(r)),
    };
    if command.is_null() {
        return fail(QuadlandError::plain(
            QuadlandStatus::NullPointer,
            "command is NULL",
        ));
    }
    // SAFETY: checked non-NULL, aligned and initialised (magic); the caller owns the
    // storage and does not alias it during the call.
    let inner = unsafe { &mut *inner };
    let y = rel_distance_valid.then_some(rel_distance);
    match inner.lander.step(dt, accel, y) {
        Ok(cmd) => {
            if cmd.change.is_some() {
                inner.last_change = cmd.change;
            }
            let mode = QuadlandMode::from(cmd.mode);
            let out = QuadlandCommand {
                thrust: cmd.thrust,
                mode,
                changed: cmd.change.is_some(),
                from: cmd.change.map_or(mode, |c| QuadlandMode::from(c.from)),
                reason: cmd
                    .change
                    .map_or(QuadlandReason::None, |c| QuadlandReason::from(c.reason)),
            };
            // SAFETY: non-NULL, valid for a write by the caller's guarantee.
            unsafe { command.write(out) };
            QuadlandStatus::Ok
        }
        Err(e) => fail(QuadlandError::from_lander(&e)),
    }
}

/// Borrows an initialised lander mutably, or returns the status.
///
/// # Safety
/// As for [`quadland_lander_step`]'s `lander`.
unsafe fn lander_mut<'a>(lander: *mut QuadlandLander) -> Result<&'a mut Inner, QuadlandStatus> {
    match check_lander(lander) {
        // SAFETY: checked non-NULL, aligned and initialised; the caller does not alias it.
        Ok(p) => Ok(unsafe { &mut *p.cast_mut() }),
        Err((status, _)) => Err(status),
    }
}

/// Borrows an initialised lander, or returns the status.
///
/// # Safety
/// As for [`quadland_lander_step`]'s `lander`.
unsafe fn lander_ref<'a>(lander: *const QuadlandLander) -> Result<&'a Inner, QuadlandStatus> {
    match check_lander(lander) {
        // SAFETY: checked non-NULL, aligned and initialised.
        Ok(p) => Ok(unsafe { &*p }),
        Err((status, _)) => Err(status),
    }
}

/// Runs `f` on an initialised lander; otherwise the status of the refusal.
///
/// # Safety
/// As for [`quadland_lander_step`]'s `lander`.
unsafe fn with_lander(lander: *mut QuadlandLander, f: impl FnOnce(&mut Inner)) -> QuadlandStatus {
    // SAFETY: the caller's guarantee.
    match unsafe { lander_mut(lander) } {
        Ok(i) => {
            f(i);
            QuadlandStatus::Ok
        }
        Err(s) => s,
    }
}

/// Writes what `f` reads from an initialised lander to `out`: the lander is checked
/// first, then `out` (NULL: `QUADLAND_STATUS_NULL_POINTER`); `f` returning `None` (nothing
/// to report yet) is `QUADLAND_STATUS_NOT_INITIALISED`.
///
/// # Safety
/// As for [`quadland_lander_step`]'s `lander`; `out` is NULL or valid for a write.
unsafe fn read_out<V>(
    lander: *const QuadlandLander,
    out: *mut V,
    f: impl FnOnce(&Inner) -> Option<V>,
) -> QuadlandStatus {
    // SAFETY: the caller's guarantee.
    let i = match unsafe { lander_ref(lander) } {
        Ok(i) => i,
        Err(s) => return s,
    };
    if out.is_null() {
        return QuadlandStatus::NullPointer;
    }
    let Some(v) = f(i) else {
        return QuadlandStatus::NotInitialised;
    };
    // SAFETY: non-NULL, valid for a write by the caller's guarantee.
    unsafe { out.write(v) };
    QuadlandStatus::Ok
}

/// Requests a landing: the lander starts one as soon as the estimate, the look-ahead and
/// the range latency allow (`quadland_waiting_text` says what it waits for).
///
/// # Safety
/// `lander` is NULL or points to a `QuadlandLander`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn quadland_lander_request_landing(
    lander: *mut QuadlandLander,
) -> QuadlandStatus {
    // SAFETY: the caller's guarantee.
    unsafe { with_lander(lander, |i| i.lander.request_landing()) }
}

/// Withdraws a pending landing request (a landing in progress is not affected, as in
/// [`quadland_core::Lander::cancel_landing`]).
///
/// # Safety
/// `lander` is NULL or points to a `QuadlandLander`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn quadland_lander_cancel_landing(
    lander: *mut QuadlandLander,
) -> QuadlandStatus {
    // SAFETY: the caller's guarantee.
    unsafe { with_lander(lander, |i| i.lander.cancel_landing()) }
}

/// Writes the current mode to `mode`.
///
/// # Safety
/// `lander` is NULL or points to a `QuadlandLander`; `mode` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn quadland_lander_mode(
    lander: *const QuadlandLander,
    mode: *mut QuadlandMode,
) -> QuadlandStatus {
    // SAFETY: the caller's guarantee.
    unsafe { read_out(lander, mode, |i| Some(QuadlandMode::from(i.lander.mode()))) }
}

/// Writes the reason of the last mode change to `reason` (`QUADLAND_REASON_NONE` before
/// the first).
///
/// # Safety
/// `lander` is NULL or points to a `QuadlandLander`; `reason` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn quadland_lander_last_reason(
    lander: *const QuadlandLander,
    reason: *mut QuadlandReason,
) -> QuadlandStatus {
    // SAFETY: the caller's guarantee.
    unsafe {
        read_out(lander, reason, |i| {
            Some(
                i.last_change
                    .map_or(QuadlandReason::None, |c| QuadlandReason::from(c.reason)),
            )
        })
    }
}

/// Copies `text` into the caller's `buf` of `len` bytes, NUL-terminated.
///
/// # Safety
/// `buf` is NULL or valid for `len` bytes of writes.
unsafe fn text_out(text: &str, buf: *mut c_char, len: usize) -> QuadlandStatus {
    if buf.is_null() || len == 0 {
        return QuadlandStatus::NullPointer;
    }
    // SAFETY: non-NULL and valid for `len` bytes (the caller's guarantee); u8 and c_char
    // have the same size and alignment.
    let out = unsafe { core::slice::from_raw_parts_mut(buf.cast::<u8>(), len) };
    if copy_text(text, out) {
        QuadlandStatus::Ok
    } else {
        QuadlandStatus::Truncated
    }
}

/// Writes the words of the last mode change's reason into `buf` (`len` bytes,
/// NUL-terminated; empty before the first change). `QUADLAND_STATUS_TRUNCATED` when it
/// did not fit (the buffer then holds a prefix).
///
/// # Safety
/// `lander` is NULL or points to a `QuadlandLander`; `buf` is NULL or valid for `len`
/// bytes of writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn quadland_reason_text(
    lander: *const QuadlandLander,
    buf: *mut c_char,
    len: usize,
) -> QuadlandStatus {
    // SAFETY: the caller's guarantee.
    let i = match unsafe { lander_ref(lander) } {
        Ok(i) => i,
        Err(s) => return s,
    };
    let text = i.last_change.map_or("", |c| c.reason.as_str());
    // SAFETY: the caller's guarantee on `buf`.
    unsafe { text_out(text, buf, len) }
}

/// Writes why a landing request waits into `buf` (`len` bytes, NUL-terminated; empty when
/// nothing waits), e.g. "range latency still being measured (hover dither)".
///
/// # Safety
/// `lander` is NULL or points to a `QuadlandLander`; `buf` is NULL or valid for `len`
/// bytes of writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn quadland_waiting_text(
    lander: *const QuadlandLander,
    buf: *mut c_char,
    len: usize,
) -> QuadlandStatus {
    // SAFETY: the caller's guarantee.
    let i = match unsafe { lander_ref(lander) } {
        Ok(i) => i,
        Err(s) => return s,
    };
    let text = i
        .lander
        .diagnostics()
        .and_then(|d| d.waiting)
        .map_or("", |w| w.as_str());
    // SAFETY: the caller's guarantee on `buf`.
    unsafe { text_out(text, buf, len) }
}

/// Writes the last step's diagnostics to `out`; `QUADLAND_STATUS_NOT_INITIALISED` also
/// before the first step (there is nothing to report yet).
///
/// # Safety
/// `lander` is NULL or points to a `QuadlandLander`; `out` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn quadland_lander_diagnostics(
    lander: *const QuadlandLander,
    out: *mut QuadlandDiagnostics,
) -> QuadlandStatus {
    // SAFETY: the caller's guarantee.
    unsafe {
        read_out(lander, out, |i| {
            i.lander.diagnostics().map(QuadlandDiagnostics::from)
        })
    }
}
