//! Library version.

use std::ffi::c_char;

/// ABI major version: the `N` of the SONAME `libtpj.so.N`. Bumped on any incompatible
/// change of `tpj.h`.
pub const TPJ_VERSION_MAJOR: u32 = 0;
/// Minor version: additions that keep the ABI.
pub const TPJ_VERSION_MINOR: u32 = 2;
/// Patch version.
pub const TPJ_VERSION_PATCH: u32 = 0;

const VERSION_STRING: &std::ffi::CStr = c"0.2.0";

// The constants above are what the header exports; they must equal Cargo's version.
const _: () = {
    let v = env!("CARGO_PKG_VERSION").as_bytes();
    let s = VERSION_STRING.to_bytes();
    assert!(v.len() == s.len());
    let mut i = 0;
    while i < v.len() {
        assert!(v[i] == s[i]);
        i += 1;
    }
};

/// The library version as `major << 16 | minor << 8 | patch`; compare with
/// `TPJ_VERSION_MAJOR` etc. of the header the program was compiled with.
#[unsafe(no_mangle)]
pub extern "C" fn tpj_version() -> u32 {
    (TPJ_VERSION_MAJOR << 16) | (TPJ_VERSION_MINOR << 8) | TPJ_VERSION_PATCH
}

/// The library version as a static string, e.g. `"0.1.0"`. Never free it.
#[unsafe(no_mangle)]
pub extern "C" fn tpj_version_string() -> *const c_char {
    VERSION_STRING.as_ptr()
}

#[cfg(test)]
mod tests {
    #[test]
    fn version_number_matches_cargo() {
        let v = super::tpj_version();
        let text = format!("{}.{}.{}", v >> 16, (v >> 8) & 0xff, v & 0xff);
        assert_eq!(text, env!("CARGO_PKG_VERSION"));
    }
}
