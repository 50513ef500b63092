//! Links `waymark-core` into a `#![no_std]` static library with its own panic handler.
//! If anything in core's dependency tree pulled in `std`, this would fail to build with a
//! duplicate `panic_impl` lang item, so a successful build proves core is `no_std`.
#![no_std]

use waymark_core::angle::wrap_angle;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// Something for the linker to keep: one angle wrap through core.
#[no_mangle]
pub extern "C" fn waymark_nostd_wrap(angle_rad: f64) -> f64 {
    wrap_angle(angle_rad)
}
