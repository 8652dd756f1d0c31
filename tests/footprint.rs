//! Memory footprint of the supervisor (issue: "report size_of::<Lander<f32>>()"). A size is
//! not a timing, so it is asserted: the whole loop state must fit comfortably in the RAM
//! of a small Cortex-M4 (64 KiB parts are common; we allow 16 KiB for the Lander).

use quadland::core::Lander;

#[test]
fn lander_fits_a_small_microcontroller() {
    let f32_size = core::mem::size_of::<Lander<f32>>();
    let f64_size = core::mem::size_of::<Lander<f64>>();
    println!("size_of::<Lander<f32>>() = {f32_size} B, size_of::<Lander<f64>>() = {f64_size} B");
    assert!(f32_size <= 16 * 1024, "Lander<f32> is {f32_size} B");
}
