//! The firmware (target `thumbv7em-none-eabihf`, QEMU `mps2-an386`) and its host twin
//! (any std target): both build the Lander with [`quadland_firmware::scenario::make_lander`], run [`quadland_firmware::scenario::run`] and print the same
//! report. The firmware adds the stack high-water mark and exits through semihosting with
//! 0 when the landing succeeded.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

#[cfg(target_os = "none")]
mod firmware {
    use core::mem::MaybeUninit;
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, nr, syscall};
    use quadland_core::Lander;
    use quadland_firmware::{report, scenario};

    // The "no reachable panic" proof: this symbol is defined nowhere, so the link fails
    // unless the optimiser removed every call of the panic handler (README.md).
    #[cfg(not(feature = "panic-loop"))]
    unsafe extern "C" {
        fn quadland_panic_path_reachable() -> !;
    }

    #[cfg(not(feature = "panic-loop"))]
    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        // SAFETY: never executed — the program only links when this is unreachable.
        unsafe { quadland_panic_path_reachable() }
    }

    #[cfg(feature = "panic-loop")]
    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    }

    unsafe extern "C" {
        // cortex-m-rt's linker script: end of .bss/.uninit (bottom of the free RAM) and
        // the initial stack pointer (top of RAM).
        static mut __sheap: u32;
        static mut _stack_start: u32;
    }

    const PAINT: u32 = 0x5AFE_C0DE;

    /// The board's external interrupts: 32 on the AN386 (QEMU's `hw/arm/mps2.c` gives the
    /// AN385/AN386 NVIC `num-irq` 32).
    const IRQS: usize = 32;

    unsafe extern "C" {
        // cortex-m-rt's default handler (link.x: DefaultHandler = DefaultHandler_).
        fn DefaultHandler();
    }

    /// The interrupt part of the vector table (cortex-m-rt's "device" feature: the
    /// application provides it), every vector the default handler: none is enabled. Sized
    /// to the board, not cortex-m-rt's generic 240 vectors (832 B of text less).
    #[unsafe(link_section = ".vector_table.interrupts")]
    #[unsafe(no_mangle)]
    static __INTERRUPTS: [unsafe extern "C" fn(); IRQS] = [DefaultHandler; IRQS];

    /// The Lander's home: a static (in .bss, 8-aligned), built in place by
    /// [`scenario::make_lander`], so that the control loop's stack holds none of it.
    static mut LANDER: MaybeUninit<Lander<f32>> = MaybeUninit::uninit();

    /// Opens the host's stdout (":tt" in write mode), or `None`.
    fn host_stdout() -> Option<usize> {
        let name = b":tt\0";
        // SAFETY: SYS_OPEN with a NUL-terminated name and its length without the NUL.
        let fd = unsafe { syscall!(OPEN, name.as_ptr(), nr::open::W_TRUNC, 3) } as isize;
        if fd < 0 { None } else { Some(fd as usize) }
    }

    /// SYS_WRITE until everything is written or the host reports an error. (Written here
    /// rather than `hio::HostStream::write_all`, whose slice arithmetic keeps a panic path
    /// the optimiser cannot remove.) Out of line: every report line calls it.
    #[inline(never)]
    fn host_write(fd: usize, mut buf: &[u8]) {
        while !buf.is_empty() {
            // SAFETY: SYS_WRITE reads `buf.len()` bytes from `buf`; returns bytes NOT written.
            let left = unsafe { syscall!(WRITE, fd, buf.as_ptr(), buf.len()) };
            if left == 0 || left >= buf.len() {
                return; // done, or nothing written (error)
            }
            buf = buf.get(buf.len() - left..).unwrap_or(&[]);
        }
    }

    /// Fills the free RAM from the end of .bss up to 64 bytes below the current SP.
    #[inline(never)]
    fn paint_stack() {
        let sp = cortex_m::register::msp::read() as usize;
        let mut p = (&raw mut __sheap) as usize;
        let end = sp.saturating_sub(64);
        while p + 4 <= end {
            // SAFETY: [__sheap, sp − 64) is RAM that nothing uses yet (no heap, no
            // interrupts; the stack is above sp).
            unsafe { core::ptr::write_volatile(p as *mut u32, PAINT) };
            p += 4;
        }
    }

    /// Bytes of stack ever used: top of RAM minus the lowest word no longer painted.
    fn stack_high_water() -> usize {
        let top = (&raw mut _stack_start) as usize;
        let mut p = (&raw mut __sheap) as usize;
        // SAFETY: reads within RAM below the top of the stack.
        while p < top && unsafe { core::ptr::read_volatile(p as *const u32) } == PAINT {
            p += 4;
        }
        top - p
    }

    #[entry]
    fn main() -> ! {
        paint_stack();
        // SAFETY: `main` runs once and no interrupt touches LANDER: this is the only
        // reference ever made to it.
        let slot = unsafe { (&raw mut LANDER).as_mut() };
        let lander = slot.and_then(scenario::make_lander);
        let hwm_build = stack_high_water();
        paint_stack();
        let outcome = match lander {
            Some(lander) => scenario::run(lander),
            None => scenario::Outcome::not_built(),
        };
        let hwm_loop = stack_high_water();
        let hwm = hwm_build.max(hwm_loop);
        let ram_free = (&raw mut _stack_start) as usize - (&raw mut __sheap) as usize;
        if let Some(fd) = host_stdout() {
            let mut sink = |b: &[u8]| host_write(fd, b);
            report::write_report(&outcome, &mut sink);
            // The two stack lines in one buffer (≈ 90 of its 160 bytes).
            let mut l = report::Line::new();
            l.str("stack_high_water_bytes=").u32(hwm as u32);
            l.str(" (of ").u32(ram_free as u32).str(" free)\n");
            l.str("stack_build_bytes=").u32(hwm_build as u32);
            l.str(" stack_loop_bytes=").u32(hwm_loop as u32).str("\n");
            sink(l.as_bytes());
            sink(if outcome.landed {
                b"RESULT: PASS\n"
            } else {
                b"RESULT: FAIL\n"
            });
        }
        debug::exit(if outcome.landed {
            debug::EXIT_SUCCESS
        } else {
            debug::EXIT_FAILURE
        });
        loop {
            cortex_m::asm::wfi();
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    use std::io::Write;
    let mut slot = Box::new(std::mem::MaybeUninit::uninit());
    let outcome = match quadland_firmware::scenario::make_lander(&mut slot) {
        Some(lander) => quadland_firmware::scenario::run(lander),
        None => quadland_firmware::scenario::Outcome::not_built(),
    };
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    let mut sink = |b: &[u8]| {
        let _ = lock.write_all(b);
    };
    quadland_firmware::report::write_report(&outcome, &mut sink);
    sink(if outcome.landed {
        b"RESULT: PASS\n"
    } else {
        b"RESULT: FAIL\n"
    });
    let _ = lock.flush();
    std::process::exit(if outcome.landed { 0 } else { 1 });
}
