//! The glTF/GLB and OBJ readers on arbitrary bytes: a scene or a typed error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = hypoface_import::Scene::from_bytes("fuzz", data);
});
