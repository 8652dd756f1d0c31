//! The C ABI from Rust: the configuration round-trips, refused calls change nothing, and a
//! step through the ABI is the Rust API's step (the C side of these checks is
//! `c/host_test.c`, run by `scripts/c-host.sh`).

// Every unsafe call here passes pointers to values this test owns.
#![allow(clippy::undocumented_unsafe_blocks)]

use quadland_core::{Lander, LanderConfig};
use quadland_ffi::*;

fn lander() -> Box<QuadlandLander> {
    Box::new(QuadlandLander {
        storage: [0; QUADLAND_LANDER_WORDS],
    })
}

fn bytes(l: &QuadlandLander) -> Vec<u64> {
    l.storage.to_vec()
}

fn text(b: &[std::ffi::c_char]) -> String {
    let u: Vec<u8> = b
        .iter()
        .take_while(|&&c| c != 0)
        .map(|&c| c as u8)
        .collect();
    String::from_utf8(u).expect("UTF-8")
}

#[test]
fn the_default_configuration_round_trips() {
    let c = quadland_config_default();
    assert_eq!(
        LanderConfig::<f32>::from(&c),
        LanderConfig::<f32>::default()
    );
    // An optional field set on the C side arrives set.
    let mut c2 = c;
    c2.arc.theta_hat_init_set = true;
    c2.arc.theta_hat_init = 0.4;
    c2.estimator.gate_enabled = false;
    c2.estimator.gate = 0.0; // a disabled option's value comes back as 0
    let r = LanderConfig::<f32>::from(&c2);
    assert_eq!(r.arc.theta_hat_init, Some(0.4));
    assert_eq!(r.estimator.gate, None);
    assert_eq!(QuadlandConfig::from(&r), c2);
}

#[test]
fn an_invalid_configuration_names_the_core_field_and_initialises_nothing() {
    let mut c = quadland_config_default();
    c.window.quiescent_speed = 0.0;
    let mut l = lander();
    let mut e = std::mem::MaybeUninit::<QuadlandError>::uninit();
    let s = unsafe { quadland_lander_init(&mut *l, &c, e.as_mut_ptr()) };
    assert_eq!(s, QuadlandStatus::InvalidConfig);
    let e = unsafe { e.assume_init() };
    assert_eq!(text(&e.field), "quiescent_speed");
    assert!(
        text(&e.message).contains("quiescent_speed"),
        "{}",
        text(&e.message)
    );
    assert!(
        l.storage.iter().all(|&w| w == 0),
        "a refused init wrote the storage"
    );
    let core_err = LanderConfig::<f32>::from(&c).validate().unwrap_err();
    assert_eq!(text(&e.bound), core_err.bound);
}

#[test]
fn a_step_through_the_abi_is_the_rust_step_and_a_refused_one_changes_nothing() {
    let c = quadland_config_default();
    let mut l = lander();
    let mut rust = Lander::<f32>::new(LanderConfig::default()).unwrap();
    // A NULL error record is allowed.
    assert_eq!(
        unsafe { quadland_lander_init(&mut *l, &c, std::ptr::null_mut()) },
        QuadlandStatus::Ok
    );
    let mut cmd = QuadlandCommand {
        thrust: 0.0,
        mode: QuadlandMode::Off,
        changed: false,
        from: QuadlandMode::Off,
        reason: QuadlandReason::None,
    };
    for k in 0..300u32 {
        let a = 0.01 * (k % 7) as f32 - 0.03;
        let y = 3.0 + 0.001 * (k % 5) as f32;
        let before = bytes(&l);
        let mut e = std::mem::MaybeUninit::<QuadlandError>::uninit();
        let s = unsafe {
            quadland_lander_step(&mut *l, 0.01, f32::NAN, y, true, &mut cmd, e.as_mut_ptr())
        };
        assert_eq!(s, QuadlandStatus::InvalidInput);
        assert_eq!(bytes(&l), before, "a refused step changed the lander");
        let s = unsafe {
            quadland_lander_step(
                &mut *l,
                0.01,
                a,
                y,
                k % 2 == 0,
                &mut cmd,
                std::ptr::null_mut(),
            )
        };
        assert_eq!(s, QuadlandStatus::Ok);
        let r = rust.step(0.01, a, (k % 2 == 0).then_some(y)).unwrap();
        assert_eq!(cmd.thrust.to_bits(), r.thrust.to_bits(), "step {k}");
        assert_eq!(cmd.mode, QuadlandMode::from(r.mode));
    }
    let mut d = std::mem::MaybeUninit::<QuadlandDiagnostics>::uninit();
    assert_eq!(
        unsafe { quadland_lander_diagnostics(&*l, d.as_mut_ptr()) },
        QuadlandStatus::Ok
    );
    let d = unsafe { d.assume_init() };
    assert_eq!(
        d.z.to_bits(),
        rust.diagnostics().unwrap().estimate.z.to_bits()
    );
}
