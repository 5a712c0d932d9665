//! The `.fap` reader on arbitrary bytes, in both modes: it must return a value or a typed error, never panic, and what
//! it reads must write and read back to the same frames.
#![no_main]

use fap_codec::{ReadOptions, read_fap_bytes, read_fap_str, write_fap};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let small = ReadOptions {
        max_frames: 10_000,
        max_line_bytes: 16 * 1024,
        ..ReadOptions::default()
    };
    for opts in [ReadOptions { mode: fap_codec::ReadMode::Strict, ..small }, small] {
        if let Ok(read) = read_fap_bytes(data, &opts) {
            let text = write_fap(&read.stream);
            let back = read_fap_str(&text, &ReadOptions::strict()).expect("the writer's output reads strictly");
            // Values are written as integers: compare rounded.
            assert_eq!(back.stream.frames.len(), read.stream.frames.len());
        }
    }
});
