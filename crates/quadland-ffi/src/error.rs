//! Status codes and the error record a call fills in: which field or input, which bound,
//! the value, and the whole message, in fixed-size, NUL-terminated buffers (no heap).

use core::ffi::c_char;
use core::fmt::{self, Write};
use quadland_core::{ConfigError, InputError, LanderError};

/// Bytes of [`QuadlandError::field`], NUL included.
pub const QUADLAND_ERROR_FIELD_LEN: usize = 48;
/// Bytes of [`QuadlandError::bound`], NUL included.
pub const QUADLAND_ERROR_BOUND_LEN: usize = 96;
/// Bytes of [`QuadlandError::message`], NUL included.
pub const QUADLAND_ERROR_MESSAGE_LEN: usize = 192;

/// What a call returns. `QUADLAND_STATUS_OK` (0) is success; every other value left the
/// lander (and every output) as it was.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuadlandStatus {
    /// Success.
    Ok = 0,
    /// A required pointer was NULL.
    NullPointer = 1,
    /// The lander storage is not aligned to `QUADLAND_LANDER_ALIGN`.
    Misaligned = 2,
    /// The lander storage was never initialised by `quadland_lander_init` (or was
    /// overwritten).
    NotInitialised = 3,
    /// The configuration broke a bound: `QuadlandError::field` and `::bound` say which.
    InvalidConfig = 4,
    /// A step input was NaN/Inf, `dt` <= 0 or too large, or a sensor value beyond its
    /// range: `QuadlandError::field` names it.
    InvalidInput = 5,
    /// A text buffer was too small for the whole text (it holds a truncated,
    /// NUL-terminated prefix).
    Truncated = 6,
}

/// The error record a call fills in when it fails (pass NULL when not wanted). All three
/// texts are NUL-terminated ASCII/UTF-8, truncated to their buffers.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct QuadlandError {
    /// The status the call returned.
    pub status: QuadlandStatus,
    /// The offending value (NaN when there is none, e.g. for a NULL pointer).
    pub value: f64,
    /// The configuration field or input, e.g. `flare_speed` or `accel` (empty if none).
    pub field: [c_char; QUADLAND_ERROR_FIELD_LEN],
    /// The bound it broke, in words, e.g. `finite and > 0` (empty if none).
    pub bound: [c_char; QUADLAND_ERROR_BOUND_LEN],
    /// The whole message, e.g. "invalid lander configuration: invalid `flare_speed` = -1:
    /// must be finite and > 0".
    pub message: [c_char; QUADLAND_ERROR_MESSAGE_LEN],
}

/// The record while it is written, in bytes.
pub(crate) struct Draft {
    status: QuadlandStatus,
    value: f64,
    field: [u8; QUADLAND_ERROR_FIELD_LEN],
    bound: [u8; QUADLAND_ERROR_BOUND_LEN],
    message: [u8; QUADLAND_ERROR_MESSAGE_LEN],
}

/// Bytes to C chars (the same size; a byte's value is kept).
fn chars<const N: usize>(b: &[u8; N]) -> [c_char; N] {
    b.map(|x| x as c_char)
}

impl From<Draft> for QuadlandError {
    fn from(d: Draft) -> Self {
        Self {
            status: d.status,
            value: d.value,
            field: chars(&d.field),
            bound: chars(&d.bound),
            message: chars(&d.message),
        }
    }
}

impl Draft {
    fn new(status: QuadlandStatus) -> Self {
        Self {
            status,
            value: f64::NAN,
            field: [0; QUADLAND_ERROR_FIELD_LEN],
            bound: [0; QUADLAND_ERROR_BOUND_LEN],
            message: [0; QUADLAND_ERROR_MESSAGE_LEN],
        }
    }
}

impl QuadlandError {
    /// The record of a status that carries no field (NULL, misaligned, uninitialised).
    pub(crate) fn plain(status: QuadlandStatus, what: &str) -> Self {
        let mut e = Draft::new(status);
        let _ = copy_text(what, &mut e.message);
        e.into()
    }

    /// The record of a core error.
    pub(crate) fn from_lander(e: &LanderError) -> Self {
        match e {
            LanderError::Config(c) => Self::from_config(c),
            LanderError::Input(i) => Self::from_input(i),
            _ => {
                let mut r = Draft::new(QuadlandStatus::InvalidInput);
                write_text(&mut r.message, format_args!("{e}"));
                r.into()
            }
        }
    }

    /// The record of a configuration error: field, bound, value and message.
    pub(crate) fn from_config(c: &ConfigError) -> Self {
        let mut r = Draft::new(QuadlandStatus::InvalidConfig);
        r.value = c.value;
        let _ = copy_text(c.field, &mut r.field);
        let _ = copy_text(c.bound, &mut r.bound);
        write_text(
            &mut r.message,
            format_args!("invalid lander configuration: {c}"),
        );
        r.into()
    }

    /// The record of a step-input error: the input's name and the message.
    pub(crate) fn from_input(i: &InputError) -> Self {
        let mut r = Draft::new(QuadlandStatus::InvalidInput);
        let name = match i {
            InputError::NonPositiveDt => "dt",
            InputError::NonFinite { name } | InputError::OutOfRange { name, .. } => name,
        };
        let _ = copy_text(name, &mut r.field);
        match i {
            InputError::NonPositiveDt => {
                let _ = copy_text("finite and > 0", &mut r.bound);
            }
            InputError::NonFinite { .. } => {
                let _ = copy_text("finite", &mut r.bound);
            }
            InputError::OutOfRange { limit, .. } => {
                write_text(&mut r.bound, format_args!("|value| <= {limit}"));
                r.value = f64::from(*limit);
            }
        }
        write_text(&mut r.message, format_args!("invalid lander input: {i}"));
        r.into()
    }
}

/// Copies `text` into `buf` NUL-terminated, cut at a character boundary if it does not
/// fit; `false` when it was cut. An empty `buf` receives nothing.
pub(crate) fn copy_text(text: &str, buf: &mut [u8]) -> bool {
    let Some(room) = buf.len().checked_sub(1) else {
        return false;
    };
    let mut n = text.len().min(room);
    while !text.is_char_boundary(n) {
        n -= 1;
    }
    buf[..n].copy_from_slice(&text.as_bytes()[..n]);
    buf[n] = 0;
    n == text.len()
}

/// Formats into `buf` NUL-terminated, truncated at a character boundary.
pub(crate) fn write_text(buf: &mut [u8], args: fmt::Arguments<'_>) {
    struct Cursor<'a> {
        buf: &'a mut [u8],
        len: usize,
    }
    impl Write for Cursor<'_> {
        fn write_str(&mut self, s: &str) -> fmt::Result {
            let room = self.buf.len().saturating_sub(1) - self.len;
            let mut n = s.len().min(room);
            while !s.is_char_boundary(n) {
                n -= 1;
            }
            self.buf[self.len..self.len + n].copy_from_slice(&s.as_bytes()[..n]);
            self.len += n;
            if n < s.len() { Err(fmt::Error) } else { Ok(()) }
        }
    }
    if buf.is_empty() {
        return;
    }
    let mut c = Cursor { buf, len: 0 };
    let _ = c.write_fmt(args);
    let end = c.len;
    c.buf[end] = 0;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_cut_at_a_character_boundary_and_terminated() {
        let mut b = [0xffu8; 4];
        assert!(!copy_text("a≥b", &mut b)); // '≥' is 3 bytes: only "a" fits before it
        assert_eq!(&b[..2], b"a\0");
        let mut b = [0xffu8; 8];
        assert!(copy_text("abc", &mut b));
        assert_eq!(&b[..4], b"abc\0");
        assert!(!copy_text("x", &mut []));
        let mut b = [0xffu8; 6];
        write_text(&mut b, format_args!("{}-{}", 12, 345));
        assert_eq!(&b, b"12-34\0");
    }
}
