//! Every `.wgsl` in `shaders/` parses and validates with naga, and the `#[repr(C)]` structs match naga's layout of
//! the WGSL structs they mirror. No GPU needed.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use std::mem::offset_of;

use hypoface_core::{BindingRecord, MeshVertex, WeightEntry};
use hypoface_gpu::{CameraUniform, DeformParams, NormalParams, SHADERS};

fn shader_dir() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shaders")
}

fn validate(src: &str) -> (naga::Module, naga::valid::ModuleInfo) {
    let module = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)));
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{e:?}"));
    (module, info)
}

#[test]
fn every_wgsl_file_validates() {
    let mut n = 0;
    for e in std::fs::read_dir(shader_dir()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "wgsl") {
            let src = std::fs::read_to_string(&p).unwrap();
            let (m, _) = validate(&src);
            // Each compute kernel's entry point is named after its file (and its CPU twin); a render shader's vertex
            // and fragment stages are `<file>_vs` and `<file>_fs`.
            let stem = p.file_stem().unwrap().to_str().unwrap();
            let names: Vec<&str> = m.entry_points.iter().map(|ep| ep.name.as_str()).collect();
            let kernel = names.contains(&stem);
            let render =
                names.contains(&format!("{stem}_vs").as_str()) && names.contains(&format!("{stem}_fs").as_str());
            assert!(kernel || render, "{}: entry points {names:?}", p.display());
            // The crate embeds exactly these files.
            assert!(
                SHADERS
                    .iter()
                    .any(|(name, s)| *name == p.file_name().unwrap().to_str().unwrap() && *s == src)
            );
            n += 1;
        }
    }
    assert_eq!(n, SHADERS.len());
}

fn layout(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    for (_, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name)
            && let naga::TypeInner::Struct { members, span } = &ty.inner
        {
            return (
                *span,
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect(),
            );
        }
    }
    panic!("struct {name} not found");
}

#[test]
fn rust_structs_match_the_wgsl_structs() {
    let deform = validate(hypoface_gpu::DEFORM_VERTICES_WGSL).0;
    let normals = validate(hypoface_gpu::VERTEX_NORMALS_WGSL).0;
    let check = |m: &naga::Module, name: &str, size: usize, offsets: &[(&str, usize)]| {
        let (span, members) = layout(m, name);
        assert_eq!(span as usize, size, "{name} size");
        assert_eq!(members.len(), offsets.len(), "{name} members");
        for ((wn, wo), (rn, ro)) in members.iter().zip(offsets) {
            assert_eq!(wn, rn, "{name}");
            assert_eq!(*wo as usize, *ro, "{name}.{wn} offset");
        }
    };
    check(
        &deform,
        "BindingRecord",
        size_of::<BindingRecord>(),
        &[
            ("residual", offset_of!(BindingRecord, residual)),
            ("patch_id", offset_of!(BindingRecord, patch)), // `patch` is reserved in WGSL
            ("u", offset_of!(BindingRecord, u)),
            ("v", offset_of!(BindingRecord, v)),
            ("first_weight", offset_of!(BindingRecord, first_weight)),
            ("weight_count", offset_of!(BindingRecord, weight_count)),
        ],
    );
    check(
        &deform,
        "WeightEntry",
        size_of::<WeightEntry>(),
        &[
            ("point", offset_of!(WeightEntry, point)),
            ("weight", offset_of!(WeightEntry, weight)),
        ],
    );
    check(
        &deform,
        "DeformParams",
        size_of::<DeformParams>(),
        &[
            ("vertex_start", offset_of!(DeformParams, vertex_start)),
            ("vertex_count", offset_of!(DeformParams, vertex_count)),
            ("weight_base", offset_of!(DeformParams, weight_base)),
            ("rigid_count", offset_of!(DeformParams, rigid_count)),
        ],
    );
    check(
        &normals,
        "NormalParams",
        size_of::<NormalParams>(),
        &[
            ("vertex_start", offset_of!(NormalParams, vertex_start)),
            ("vertex_count", offset_of!(NormalParams, vertex_count)),
            ("pair_base", offset_of!(NormalParams, pair_base)),
            ("_pad", offset_of!(NormalParams, _pad)),
        ],
    );
    let render = validate(hypoface_gpu::RENDER_FACE_WGSL).0;
    check(
        &render,
        "Camera",
        size_of::<CameraUniform>(),
        &[
            ("clip_from_model", offset_of!(CameraUniform, clip_from_model)),
            ("eye_in_model", offset_of!(CameraUniform, eye_in_model)),
            ("key_dir", offset_of!(CameraUniform, key_dir)),
            ("fill_dir", offset_of!(CameraUniform, fill_dir)),
            ("rim_dir", offset_of!(CameraUniform, rim_dir)),
        ],
    );
    check(
        &normals,
        "MeshVertex",
        size_of::<MeshVertex>(),
        &[
            ("position", offset_of!(MeshVertex, position)),
            ("normal", offset_of!(MeshVertex, normal)),
        ],
    );
}
