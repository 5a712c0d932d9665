// render_face: draws the deformed head straight from the deformer's vertex buffer (position + normal, written by
// vertex_normals) with a per-vertex colour buffer: linear RGB and, in alpha, the material's gloss (0 matte skin … 1 wet
// eye). Soft three-point lighting: a hemisphere ambient, wrapped Lambert key, fill and rim lights, and a Blinn–Phong
// highlight of the key light whose strength and sharpness follow the gloss. Two-sided; the colour target is sRGB, so
// the shader works in linear light.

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
    @location(2) color: vec4<f32>,
}

@vertex
fn render_face_vs(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = camera.clip_from_model * vec4<f32>(v.position, 1.0);
    out.position = v.position;
    out.normal = v.normal;
    out.color = v.color;
    return out;
}

@fragment
fn render_face_fs(v: VertexOut) -> @location(0) vec4<f32> {
    var n = normalize(v.normal);
    let to_eye = normalize(camera.eye_in_model.xyz - v.position);
    if (dot(n, to_eye) < 0.0) {
        n = -n;
    }
    // Hemisphere ambient: a little more from above than from below.
    var shade = 0.12 + 0.08 * (0.5 + 0.5 * n.y);
    // Wrapped diffuse: light reaches a little past the terminator, as in skin.
    let wrap = 0.25;
    shade += camera.key_dir.w * max((dot(n, camera.key_dir.xyz) + wrap) / (1.0 + wrap), 0.0);
    shade += camera.fill_dir.w * max((dot(n, camera.fill_dir.xyz) + wrap) / (1.0 + wrap), 0.0);
    shade += camera.rim_dir.w * max(dot(n, camera.rim_dir.xyz), 0.0);
    let gloss = clamp(v.color.a, 0.0, 1.0);
    let half_dir = normalize(camera.key_dir.xyz + to_eye);
    let shininess = mix(12.0, 120.0, gloss);
    let highlight = camera.key_dir.w * (0.04 + 0.6 * gloss) * pow(max(dot(n, half_dir), 0.0), shininess);
    let lit = v.color.rgb * shade + vec3<f32>(highlight);
    return vec4<f32>(clamp(lit, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
