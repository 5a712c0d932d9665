//! The hypothetical-face net loader on arbitrary text: a net or a typed error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = hypoface_core::FaceNet::from_json_str(text);
    }
});
