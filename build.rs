//! Links the `mbdc` executable as a position-dependent (non-PIE) program.
//!
//! A PIE executable is relocated by the dynamic loader at every start: for `mbdc` that is
//! about 24 000 relocations written into `.data.rel.ro`, most of the page faults of a short
//! command such as `mbdc --version` (docs/performance.md §15). Linked without PIE the static
//! linker resolves them (about 150 remain), which halves those page faults. What is given up
//! is address-space randomisation of the executable's own image (shared libraries, stack and
//! heap stay randomised); for a compiler and solver run on the user's own models that is the
//! usual trade (GCC and Clang executables are often built the same way). Only the binaries are
//! linked so: the library, the tests, the Python module and the FMU are unchanged.
fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
