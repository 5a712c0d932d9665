//! The timing importers (Polly, Azure, Rhubarb TSV and JSON, MBROLA, lip-shape CSV) on arbitrary text: each returns a
//! timeline or a typed error, never panics, and a timeline it returns is contiguous and coarticulates.
#![no_main]

use hypoface_lipsync::{
    CoarticulationParams, LipTable, coarticulate, import_azure, import_lip_csv, import_mbrola, import_polly,
    import_rhubarb_json, import_rhubarb_tsv,
};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    for import in [
        import_polly,
        import_azure,
        import_rhubarb_tsv,
        import_rhubarb_json,
        import_mbrola,
        import_lip_csv,
    ] {
        if let Ok(t) = import(text) {
            for w in t.phonemes.windows(2) {
                assert!(w[0].end_ms <= w[1].start_ms + 1e-6, "spans overlap");
            }
            // Long timelines are fine but slow to fuzz: coarticulate the short ones.
            if t.duration_ms.is_finite() && t.duration_ms < 60_000.0 {
                coarticulate(&t, &LipTable::builtin(), &CoarticulationParams::builtin(), 30.0, None)
                    .expect("an imported timeline coarticulates");
            }
        }
    }
});
