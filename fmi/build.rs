//! The library goes into every FMU: linked without debug information (a dev build of the
//! solver carries hundreds of megabytes of it).
fn main() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if os == "linux" {
        println!("cargo:rustc-cdylib-link-arg=-Wl,--strip-debug");
    } else if os == "macos" {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-S");
    }
}
