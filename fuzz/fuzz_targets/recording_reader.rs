//! The recording reader (WAV, FLAC, Ogg Vorbis by their first bytes) on arbitrary bytes: an error or a recording,
//! never a panic; a recording it returns holds finite samples.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(r) = hypoface_lipsync::read_recording_bytes(data, std::path::Path::new("fuzz.wav")) {
        assert!(r.samples.iter().all(|x| x.is_finite()));
        assert!(r.sample_rate > 0);
    }
});
