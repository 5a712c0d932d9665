// render_face: draws the deformed head straight from the deformer's vertex buffer (position + normal, written by
// vertex_normals) with a per-vertex colour buffer. Two-sided Lambert shading with a key, a fill and a rim light;
// the colour target is sRGB, so the shader works in linear light.

struct Camera {
    clip_from_model: mat4x4<f32>,
    eye_in_model: vec4<f32>,
    key_dir: vec4<f32>,
    fill_dir: vec4<f32>,
    rim_dir: vec4<f32>,
}

@group(0) @binding(0) var<uniform> camera: Camera;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
}

@vertex
fn render_face_vs(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = camera.clip_from_model * vec4<f32>(v.position, 1.0);
    out.position = v.position;
    out.normal = v.normal;
    out.color = v.color.rgb;
    return out;
}

@fragment
fn render_face_fs(v: VertexOut) -> @location(0) vec4<f32> {
    var n = normalize(v.normal);
    let to_eye = normalize(camera.eye_in_model.xyz - v.position);
    if (dot(n, to_eye) < 0.0) {
        n = -n;
    }
    var shade = 0.18;
    shade += camera.key_dir.w * max(dot(n, camera.key_dir.xyz), 0.0);
    shade += camera.fill_dir.w * max(dot(n, camera.fill_dir.xyz), 0.0);
    shade += camera.rim_dir.w * max(dot(n, camera.rim_dir.xyz), 0.0);
    return vec4<f32>(clamp(v.color * shade, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
