//! Gives the shared library an SONAME that carries the ABI major version
//! (`libtpj.so.<major>`), so that a C program linked against one ABI refuses to
//! load an incompatible one.
fn main() {
    let major = std::env::var("CARGO_PKG_VERSION_MAJOR").expect("cargo sets the version");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libtpj.so.{major}");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
