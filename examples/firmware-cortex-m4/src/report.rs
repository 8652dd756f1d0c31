//! A tiny, panic-free line formatter (no `core::fmt`: it keeps the firmware small and its
//! panic-freedom provable). Floats are written as a rounded decimal *and* their exact bits,
//! so the host/target comparison can be exact.

use crate::scenario::Outcome;

/// One output line (at most 160 bytes; longer input is cut).
pub struct Line {
    buf: [u8; 160],
    len: usize,
}

impl Default for Line {
    fn default() -> Self {
        Self::new()
    }
}

impl Line {
    /// An empty line.
    pub fn new() -> Self {
        Self {
            buf: [0; 160],
            len: 0,
        }
    }

    /// The bytes written so far.
    pub fn as_bytes(&self) -> &[u8] {
        self.buf.get(..self.len).unwrap_or(&[])
    }

    /// Appends one byte (dropped when full). Out of line, as [`Line::str`]: the report calls
    /// them at many places, and each inlined copy costs more text than the call.
    #[inline(never)]
    pub fn byte(&mut self, b: u8) -> &mut Self {
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
        self
    }

    /// Appends a string.
    #[inline(never)]
    pub fn str(&mut self, s: &str) -> &mut Self {
        for &b in s.as_bytes() {
            self.byte(b);
        }
        self
    }

    /// Appends an unsigned integer in decimal. (`u32`: a 64-bit division is a software
    /// routine on the Cortex-M4, and nothing here counts past 2³².)
    pub fn u32(&mut self, mut x: u32) -> &mut Self {
        let mut digits = [0u8; 10];
        let mut n = 0usize;
        for d in digits.iter_mut() {
            *d = b'0' + (x % 10) as u8;
            x /= 10;
            n += 1;
            if x == 0 {
                break;
            }
        }
        for &d in digits.iter().take(n).rev() {
            self.byte(d);
        }
        self
    }

    /// Appends `x` as a decimal with 6 fractional digits, then ` 0x` and its bits.
    pub fn f32(&mut self, x: f32) -> &mut Self {
        if x.is_nan() {
            self.str("nan");
        } else {
            if x.is_sign_negative() {
                self.byte(b'-');
            }
            let a = x.abs();
            if a.is_infinite() {
                self.str("inf");
            } else if a >= 4.0e9 {
                // Beyond u32 (display only; the bits below are exact).
                self.str("big");
            } else {
                // Display only; the bits below are exact.
                let int = a as u32;
                let frac = ((a - int as f32) * 1.0e6 + 0.5) as u32;
                let (int, frac) = if frac >= 1_000_000 {
                    (int + 1, frac - 1_000_000)
                } else {
                    (int, frac)
                };
                self.u32(int).byte(b'.');
                let mut scale = 100_000u32;
                while scale > 0 {
                    self.byte(b'0' + ((frac / scale) % 10) as u8);
                    scale /= 10;
                }
            }
        }
        self.str(" 0x");
        let bits = x.to_bits();
        let mut shift = 32u32;
        while shift > 0 {
            shift -= 4;
            let nib = ((bits >> shift) & 0xf) as u8;
            self.byte(if nib < 10 {
                b'0' + nib
            } else {
                b'a' + nib - 10
            });
        }
        self
    }
}

/// Writes one `key=value` line (out of line: the report is a list of calls).
#[inline(never)]
fn line(out: &mut dyn FnMut(&[u8]), key: &str, value: &dyn Fn(&mut Line)) {
    let mut l = Line::new();
    l.str(key).byte(b'=');
    value(&mut l);
    l.byte(b'\n');
    out(l.as_bytes());
}

/// Writes the scenario's report, one `key=value` line each, to `out`.
pub fn write_report(o: &Outcome, out: &mut dyn FnMut(&[u8])) {
    out(b"quadland: Lander<f32> landing from 3 m on z_d = 0.1 sin(2 pi 0.3 t), 100 Hz control, 50 Hz range\n");
    let count = |out: &mut dyn FnMut(&[u8]), key: &str, n: u32| {
        line(out, key, &|l| {
            l.u32(n);
        })
    };
    let real = |out: &mut dyn FnMut(&[u8]), key: &str, x: f32| {
        line(out, key, &|l| {
            l.f32(x);
        })
    };
    count(out, "landed", u32::from(o.landed));
    line(out, "final_mode", &|l| {
        l.str(o.final_mode.as_str());
    });
    count(out, "attempts", u32::from(o.attempts));
    for (key, x) in [
        ("trigger_time_s", o.trigger_time),
        ("planned_duration_s", o.planned_duration),
        ("landing_duration_s", o.landing_duration),
        ("impact_time_s", o.impact_time),
        ("impact_speed_mps", o.impact_speed),
        ("min_clearance_m", o.min_clearance),
        ("abort_min_clearance_m", o.abort_min_clearance),
    ] {
        real(out, key, x);
    }
    for (key, n) in [
        ("contacts", o.contacts),
        ("go_arounds", o.go_arounds),
        ("step_errors", o.step_errors),
        ("steps", o.steps),
    ] {
        count(out, key, n);
    }
    real(out, "final_time_s", o.final_time);
    real(out, "thrust_checksum", o.thrust_sum);
    count(
        out,
        "lander_state_bytes",
        core::mem::size_of::<quadland_core::Lander<f32>>() as u32,
    );
}
