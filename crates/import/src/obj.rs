//! Wavefront OBJ (and its MTL colours and textures): `v`, `vt`, `f` (n-gons fanned), `o`/`g` and `usemtl` split the
//! meshes; an MTL's `Kd` is a mesh's colour, its `map_Kd` image (PNG or JPEG, beside the MTL) is sampled at every face
//! corner's texture coordinate and averaged per vertex into the mesh's vertex colours (a vertex on a UV seam takes the
//! mean of its corners'; `Kd` is not multiplied in, as Blender's importer does not).

use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;

use crate::ImportError;
use crate::scene::{MAX_TRIANGLES, MAX_VERTICES, Scene, SceneMesh, unique_names};

/// Reads OBJ text. `dir` is where `mtllib` files are looked for (none: colours are not read).
pub(crate) fn read_obj(file: &str, bytes: &[u8], dir: Option<&Path>) -> Result<Scene, ImportError> {
    let parse = |line: usize, message: String| ImportError::Parse {
        file: file.to_string(),
        at: format!("line {line}"),
        message,
    };
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        parse(line, "the file is not UTF-8 text (an OBJ file was expected)".into())
    })?;
    let mut positions: Vec<Vec3> = Vec::new();
    let mut uvs: Vec<[f32; 2]> = Vec::new();
    let mut colors: HashMap<String, [f32; 3]> = HashMap::new();
    let mut maps: HashMap<String, String> = HashMap::new();
    // Per mesh, (its vertex, the texture coordinate's index) for every face corner that names one.
    let mut corner_uvs: Vec<Vec<(u32, u32)>> = Vec::new();
    let mut corner_vt: Vec<Option<u32>> = Vec::with_capacity(8);
    // (object/group name, material) → mesh with its own vertex numbering.
    let mut meshes: Vec<SceneMesh> = Vec::new();
    let mut local: Vec<HashMap<u32, u32>> = Vec::new();
    let mut current: Option<usize> = None;
    let mut name = String::from("mesh");
    // The object (`o`) and group (`g`) the faces are under: meshes of two objects never merge.
    let mut object: Option<String> = None;
    let mut group: Option<String> = None;
    let mut material: Option<String> = None;
    type Key = (Option<String>, String, Option<String>);
    let mut keys: HashMap<Key, usize> = HashMap::new();
    let mut triangles = 0usize;
    let mut corners: Vec<u32> = Vec::with_capacity(8);
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut words = line.split_ascii_whitespace();
        let Some(tag) = words.next() else { continue };
        match tag {
            "v" => {
                let xyz: [f32; 3] = numbers(
                    &mut words,
                    "a vertex needs three coordinates (`v x y z`)",
                    "a vertex coordinate",
                )
                .map_err(|m| parse(line_no, m))?;
                let p = Vec3::from_array(xyz);
                if !p.is_finite() {
                    return Err(parse(line_no, "the vertex is not finite (NaN or infinity)".into()));
                }
                if positions.len() >= MAX_VERTICES {
                    return Err(ImportError::Limit {
                        file: file.into(),
                        message: format!("more than {MAX_VERTICES} vertices"),
                    });
                }
                positions.push(p);
            }
            "vt" => {
                let uv: [f32; 2] = numbers(
                    &mut words,
                    "a texture coordinate needs u and v (`vt u v`)",
                    "a texture coordinate",
                )
                .map_err(|m| parse(line_no, m))?;
                if uvs.len() >= MAX_VERTICES {
                    return Err(ImportError::Limit {
                        file: file.into(),
                        message: format!("more than {MAX_VERTICES} texture coordinates"),
                    });
                }
                uvs.push(uv);
            }
            "f" => {
                corners.clear();
                corner_vt.clear();
                for w in words {
                    let mut refs = w.split('/');
                    let first = refs.next().unwrap_or("");
                    let vt = match refs.next() {
                        None | Some("") => None,
                        Some(t) => {
                            let k: i64 = t.parse().map_err(|_| {
                                parse(line_no, format!("`{w}`: `{t}` is not a texture coordinate reference"))
                            })?;
                            let n = uvs.len() as i64;
                            let index = if k > 0 { k - 1 } else { n + k };
                            if k == 0 || index < 0 || index >= n {
                                return Err(parse(
                                    line_no,
                                    format!("texture coordinate {k} does not exist ({n} are defined above this line)"),
                                ));
                            }
                            Some(index as u32)
                        }
                    };
                    corner_vt.push(vt);
                    let k: i64 = first.parse().map_err(|_| {
                        parse(
                            line_no,
                            format!("`{w}` is not a vertex reference (`f 1 2 3` or `f 1/1/1 …`)"),
                        )
                    })?;
                    let n = positions.len() as i64;
                    let index = if k > 0 { k - 1 } else { n + k };
                    if k == 0 || index < 0 || index >= n {
                        return Err(parse(
                            line_no,
                            format!("vertex {k} does not exist ({n} vertices are defined above this line)"),
                        ));
                    }
                    corners.push(index as u32);
                }
                if corners.len() < 3 {
                    return Err(parse(line_no, "a face needs at least three vertices".into()));
                }
                let m = match current {
                    Some(m) => m,
                    None => {
                        let key = (object.clone(), name.clone(), material.clone());
                        let m = *keys.entry(key).or_insert_with(|| {
                            meshes.push(SceneMesh {
                                name: name.clone(),
                                path: object.iter().chain(group.iter()).cloned().collect(),
                                material: material.clone(),
                                ..Default::default()
                            });
                            local.push(HashMap::new());
                            corner_uvs.push(Vec::new());
                            meshes.len() - 1
                        });
                        current = Some(m);
                        m
                    }
                };
                let mesh = &mut meshes[m];
                let map = &mut local[m];
                let ids: Vec<u32> = corners
                    .iter()
                    .map(|&c| {
                        *map.entry(c).or_insert_with(|| {
                            mesh.positions.push(positions[c as usize]);
                            (mesh.positions.len() - 1) as u32
                        })
                    })
                    .collect();
                for j in 1..ids.len() - 1 {
                    mesh.triangles.push([ids[0], ids[j], ids[j + 1]]);
                }
                for (id, vt) in ids.iter().zip(&corner_vt) {
                    if let Some(t) = vt {
                        corner_uvs[m].push((*id, *t));
                    }
                }
                triangles += ids.len() - 2;
                if triangles > MAX_TRIANGLES {
                    return Err(ImportError::Limit {
                        file: file.into(),
                        message: format!("more than {MAX_TRIANGLES} triangles"),
                    });
                }
            }
            "o" | "g" => {
                name = words.collect::<Vec<_>>().join(" ");
                if tag == "o" {
                    object = Some(name.clone());
                    group = None;
                } else {
                    group = Some(name.clone());
                }
                current = None;
            }
            "usemtl" => {
                material = Some(words.collect::<Vec<_>>().join(" "));
                current = None;
            }
            "mtllib" => {
                if let Some(dir) = dir {
                    for lib in words {
                        // A missing MTL leaves the meshes uncoloured; it does not stop the import.
                        if let Ok(mtl) = std::fs::read_to_string(dir.join(lib)) {
                            read_mtl(&mtl, &mut colors, &mut maps);
                        }
                    }
                }
            }
            _ => {}
        }
    }
    let mut decoded: HashMap<String, Result<crate::texture::Texture, String>> = HashMap::new();
    for (m, corners) in meshes.iter_mut().zip(&corner_uvs) {
        m.color = m.material.as_ref().and_then(|k| colors.get(k)).copied();
        let Some(map) = m.material.as_ref().and_then(|k| maps.get(k)) else {
            continue;
        };
        let texture = decoded.entry(map.clone()).or_insert_with(|| {
            let path = dir.map(|d| d.join(map));
            let bytes = path
                .as_ref()
                .ok_or_else(|| "no folder to read it from".to_string())
                .and_then(|p| std::fs::read(p).map_err(|e| e.to_string()))?;
            crate::texture::Image::decode(&bytes).map(|i| crate::texture::Texture::new(std::rc::Rc::new(i)))
        });
        match texture {
            Ok(t) if !corners.is_empty() => {
                let mut sum = vec![([0f32; 3], 0u32); m.positions.len()];
                for &(v, k) in corners {
                    let [u, w] = uvs[k as usize];
                    // OBJ's v runs up from the image's bottom; the texture's rows run down from its top.
                    let c = t.sample(glam::Vec2::new(u, 1.0 - w));
                    let s = &mut sum[v as usize];
                    for (a, b) in s.0.iter_mut().zip(c) {
                        *a += b;
                    }
                    s.1 += 1;
                }
                let fallback = m.color.unwrap_or([1.0; 3]);
                m.vertex_colors = sum
                    .iter()
                    .map(|(c, n)| if *n == 0 { fallback } else { c.map(|x| x / *n as f32) })
                    .collect();
                m.texture = Some(format!(
                    "{}×{} {} map_Kd texture ({map}), baked into the vertex colours",
                    t.image.width, t.image.height, t.image.format
                ));
            }
            Ok(_) => m.texture = Some(format!("map_Kd texture ({map}) not drawn: the faces give no `vt`")),
            Err(why) => m.texture = Some(format!("map_Kd texture ({map}) not drawn: {why}")),
        }
    }
    meshes.retain(|m| !m.triangles.is_empty());
    unique_names(&mut meshes);
    Ok(Scene {
        file: file.into(),
        meshes,
    })
}

/// The next `N` words as numbers; the message says what is missing (`short`) or what a word should have been.
fn numbers<'a, const N: usize>(
    words: &mut impl Iterator<Item = &'a str>,
    short: &str,
    what: &str,
) -> Result<[f32; N], String> {
    let mut out = [0f32; N];
    for c in &mut out {
        let w = words.next().ok_or_else(|| short.to_string())?;
        *c = w.parse().map_err(|_| format!("`{w}` is not a number ({what})"))?;
    }
    Ok(out)
}

/// `newmtl` names and their `Kd` colours (sRGB in the file, linear here) and `map_Kd` image files.
fn read_mtl(text: &str, out: &mut HashMap<String, [f32; 3]>, maps: &mut HashMap<String, String>) {
    let mut current: Option<String> = None;
    for line in text.lines() {
        let mut words = line.split('#').next().unwrap_or("").split_ascii_whitespace();
        match words.next() {
            Some("newmtl") => current = Some(words.collect::<Vec<_>>().join(" ")),
            Some("Kd") => {
                let c: Vec<f32> = words.filter_map(|w| w.parse().ok()).collect();
                if let (Some(name), [r, g, b]) = (&current, c.as_slice())
                    && [r, g, b].iter().all(|v| v.is_finite())
                {
                    let lin = |v: f32| v.clamp(0.0, 1.0).powf(2.2);
                    out.insert(name.clone(), [lin(*r), lin(*g), lin(*b)]);
                }
            }
            Some("map_Kd") => {
                if let (Some(name), Some(image)) = (&current, map_file(words)) {
                    maps.insert(name.clone(), image.replace('\\', "/"));
                }
            }
            _ => {}
        }
    }
}

/// A texture statement's file name: what follows its options (`-s 1 1 1`, `-clamp on`, `-mm 0 1` …; MTL's
/// specification), spaces kept.
fn map_file<'a>(words: impl Iterator<Item = &'a str>) -> Option<String> {
    let words: Vec<&str> = words.collect();
    let mut i = 0;
    while i < words.len() {
        let skip = match words[i] {
            "-o" | "-s" | "-t" => {
                // One to three numbers.
                let mut k = 1;
                while k <= 3 && words.get(i + k).is_some_and(|w| w.parse::<f32>().is_ok()) {
                    k += 1;
                }
                k
            }
            "-mm" => 3,
            "-blendu" | "-blendv" | "-cc" | "-clamp" | "-texres" | "-bm" | "-boost" | "-imfchan" | "-type" => 2,
            _ => break,
        };
        i += skip;
    }
    let name = words.get(i..)?.join(" ");
    (!name.is_empty()).then_some(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_groups_quads_and_negative_indices() {
        let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng a\nf 1 2 3 4\ng b\nusemtl red\nf -1 -2 -3\n";
        let s = read_obj("t.obj", text.as_bytes(), None).unwrap();
        assert_eq!(s.meshes.len(), 2);
        assert_eq!(s.meshes[0].name, "a");
        assert_eq!(s.meshes[0].triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(
            s.meshes[1].positions,
            vec![Vec3::new(0., 1., 0.), Vec3::new(1., 1., 0.), Vec3::new(1., 0., 0.)]
        );
        assert_eq!(s.meshes[1].material.as_deref(), Some("red"));
    }

    #[test]
    fn a_texture_statement_names_its_file_after_the_options() {
        let f = |l: &str| map_file(l.split_ascii_whitespace());
        assert_eq!(f("skin.png").as_deref(), Some("skin.png"));
        assert_eq!(f("-s 1 1 1 -o 0 0 skin tone.png").as_deref(), Some("skin tone.png"));
        assert_eq!(f("-clamp on -mm 0 1 -s 2 a.jpg").as_deref(), Some("a.jpg"));
        assert_eq!(f("-bm 0.5"), None);
    }

    #[test]
    fn bad_input_names_the_line() {
        let e = read_obj("t.obj", b"v 0 0 0\nv 1 0 0\nf 1 2 3\n", None).unwrap_err();
        assert!(e.to_string().contains("t.obj: line 3: vertex 3 does not exist"), "{e}");
        let e = read_obj("t.obj", b"v 0 nan 0\n", None).unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
        let e = read_obj("t.obj", b"v 0 0\n", None).unwrap_err();
        assert!(e.to_string().contains("three coordinates"), "{e}");
    }
}
