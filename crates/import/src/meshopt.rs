//! `EXT_meshopt_compression` and `KHR_meshopt_compression`: the three bitstreams (attributes, in version 0 and, for
//! the KHR extension, version 1; triangles; index sequences) and the filters, decoded as the extensions'
//! specifications (Khronos glTF repository, `extensions/2.0/Vendor/EXT_meshopt_compression` and
//! `extensions/2.0/Khronos/KHR_meshopt_compression`, appendices A and B) define them. Every read is bounds-checked: a
//! damaged stream is an error, never a panic.

/// Decodes mode 0 (attributes): `count` elements of `stride` bytes. `version_1`: the stream may be version 1
/// (`KHR_meshopt_compression`: per-byte control modes, 1-bit deltas, 2-byte and XOR channel deltas) as well as 0.
pub(crate) fn decode_attributes(data: &[u8], count: usize, stride: usize, version_1: bool) -> Result<Vec<u8>, String> {
    if stride == 0 || stride > 256 || !stride.is_multiple_of(4) {
        return Err(format!(
            "byteStride {stride}: attributes need a multiple of 4 up to 256"
        ));
    }
    let v1 = match data.first() {
        Some(0xa0) => false,
        Some(0xa1) if version_1 => true,
        Some(h) => {
            return Err(format!(
                "attribute stream header {h:#04x}; {} was expected",
                if version_1 {
                    "0xa0 or 0xa1 (version 0 or 1)"
                } else {
                    "0xa0 (version 0, the one the extension allows)"
                }
            ));
        }
        None => return Err("empty attribute stream".into()),
    };
    let channels = stride / 4;
    // The tail block: the baseline element, and in version 1 each 4-byte channel's mode; zeros pad it to 32 bytes
    // (version 0) or 24 (version 1).
    let tail_block = if v1 { stride + channels } else { stride };
    let tail = tail_block.max(if v1 { 24 } else { 32 });
    if data.len() < 1 + tail {
        return Err("the attribute stream is shorter than its tail".into());
    }
    let end = data.len() - tail;
    let base = data.len() - tail_block;
    let mut last: Vec<u8> = data[base..base + stride].to_vec();
    let modes: Vec<u8> = if v1 {
        data[base + stride..].to_vec()
    } else {
        vec![0; channels]
    };
    for (c, m) in modes.iter().enumerate() {
        if m & 0x0f > 2 || (m & 0x0f < 2 && m >> 4 != 0) {
            return Err(format!(
                "channel {c}: mode byte {m:#04x} is not one the specification defines"
            ));
        }
    }
    let mut out = vec![0u8; count.checked_mul(stride).ok_or("element count overflows")?];
    let max_block = ((8192 / stride) & !15).min(256);
    let mut pos = 1usize;
    // One block's byte deltas, byte position by byte position (at most 256 elements each).
    let mut deltas = vec![0u8; stride * 256];
    let mut start = 0usize;
    while start < count {
        let n = (count - start).min(max_block);
        let groups = n.div_ceil(16);
        let control: Vec<u8> = if v1 {
            let c = data
                .get(pos..pos + channels)
                .filter(|_| pos + channels <= end)
                .ok_or("the attribute stream ends inside a block's control header")?
                .to_vec();
            pos += channels;
            c
        } else {
            Vec::new()
        };
        for k in 0..stride {
            let d = &mut deltas[k * 256..k * 256 + groups * 16];
            // Version 1's control mode for this byte: 0 and 1 pick the bit widths of the groups' header codes, 2 is
            // all zeros, 3 literal bytes.
            let control = control.get(k / 4).map(|c| (c >> ((k % 4) * 2)) & 3);
            match control {
                Some(2) => d.fill(0),
                Some(3) => {
                    // One byte per element of the block (not rounded up to the group).
                    let raw = data
                        .get(pos..pos + n)
                        .filter(|_| pos + n <= end)
                        .ok_or("the attribute stream ends inside a literal block")?;
                    d[..n].copy_from_slice(raw);
                    d[n..].fill(0);
                    pos += n;
                }
                _ => {
                    let widths: [u8; 4] = match control {
                        Some(0) => [0, 1, 2, 4],
                        Some(_) => [1, 2, 4, 8],
                        None => [0, 2, 4, 8],
                    };
                    let header_len = groups.div_ceil(4);
                    let header = data
                        .get(pos..pos + header_len)
                        .filter(|_| pos + header_len <= end)
                        .ok_or("the attribute stream ends inside a block header")?
                        .to_vec();
                    pos += header_len;
                    for g in 0..groups {
                        let code = (header[g / 4] >> ((g % 4) * 2)) & 3;
                        pos = decode_group(data, pos, end, widths[code as usize], &mut d[g * 16..g * 16 + 16])?;
                    }
                }
            }
        }
        // The deltas to values, channel by channel (4 bytes each): byte deltas, 2-byte deltas or rotated XOR.
        let delta = |k: usize, i: usize| deltas[k * 256 + i];
        for i in 0..n {
            for (c, m) in modes.iter().enumerate() {
                let b = 4 * c;
                match m & 0x0f {
                    0 => {
                        for (k, l) in last.iter_mut().enumerate().skip(b).take(4) {
                            *l = l.wrapping_add(unzigzag8(delta(k, i)));
                        }
                    }
                    1 => {
                        for k in [b, b + 2] {
                            let d = u16::from_le_bytes([delta(k, i), delta(k + 1, i)]);
                            let prev = u16::from_le_bytes([last[k], last[k + 1]]);
                            let v = prev.wrapping_add((d >> 1) ^ (d & 1).wrapping_neg());
                            last[k..k + 2].copy_from_slice(&v.to_le_bytes());
                        }
                    }
                    _ => {
                        let d = u32::from_le_bytes([delta(b, i), delta(b + 1, i), delta(b + 2, i), delta(b + 3, i)]);
                        let prev = u32::from_le_bytes([last[b], last[b + 1], last[b + 2], last[b + 3]]);
                        // The encoder rotated the XOR left by the mode's high 4 bits: rotated back here.
                        let v = prev ^ d.rotate_right(u32::from(m >> 4));
                        last[b..b + 4].copy_from_slice(&v.to_le_bytes());
                    }
                }
            }
            out[(start + i) * stride..(start + i + 1) * stride].copy_from_slice(&last);
        }
        start += n;
    }
    if pos != end {
        return Err(format!(
            "{} bytes left over before the attribute stream's tail",
            end.saturating_sub(pos)
        ));
    }
    Ok(out)
}

/// One group of 16 byte deltas, `bits` each (0: all zeros; 1, 2, 4: sentinel coding, a code of all ones meaning the
/// delta follows as a byte; 8: raw bytes); returns where the next group starts.
fn decode_group(data: &[u8], pos: usize, end: usize, bits: u8, out: &mut [u8]) -> Result<usize, String> {
    let short = || "the attribute stream ends inside a group".to_string();
    match bits {
        0 => {
            out.fill(0);
            Ok(pos)
        }
        8 => {
            let raw = data.get(pos..pos + 16).filter(|_| pos + 16 <= end).ok_or_else(short)?;
            out.copy_from_slice(raw);
            Ok(pos + 16)
        }
        _ => {
            let bits = usize::from(bits);
            let packed = 16 * bits / 8;
            let bytes = data
                .get(pos..pos + packed)
                .filter(|_| pos + packed <= end)
                .ok_or_else(short)?;
            let sentinel = ((1u16 << bits) - 1) as u8;
            let per_byte = 8 / bits;
            let mut extra = pos + packed;
            for (i, o) in out.iter_mut().enumerate() {
                // 1-bit codes are packed from the least significant bit, 2- and 4-bit ones from the most.
                let shift = if bits == 1 {
                    i % 8
                } else {
                    8 - bits * (i % per_byte + 1)
                };
                let v = (bytes[i / per_byte] >> shift) & sentinel;
                *o = if v == sentinel {
                    let b = *data.get(extra).filter(|_| extra < end).ok_or_else(short)?;
                    extra += 1;
                    b
                } else {
                    v
                };
            }
            Ok(extra)
        }
    }
}

fn unzigzag8(v: u8) -> u8 {
    if v & 1 != 0 { !(v >> 1) } else { v >> 1 }
}

/// Reads an unsigned LEB128 value (at most 5 bytes: 32 bits).
fn vbyte(data: &[u8], pos: &mut usize, end: usize) -> Result<u32, String> {
    let mut v = 0u32;
    for k in 0..5 {
        let b = *data
            .get(*pos)
            .filter(|_| *pos < end)
            .ok_or("the index stream ends inside a number")?;
        *pos += 1;
        v |= u32::from(b & 0x7f) << (7 * k);
        if b & 0x80 == 0 {
            return Ok(v);
        }
    }
    Err("a number in the index stream is longer than 32 bits".into())
}

fn unzigzag32(v: u32) -> u32 {
    (v >> 1) ^ (v & 1).wrapping_neg()
}

/// Decodes mode 1 (triangles): `count` indices (a multiple of 3) as u32.
pub(crate) fn decode_triangles(data: &[u8], count: usize) -> Result<Vec<u32>, String> {
    if !count.is_multiple_of(3) {
        return Err(format!("{count} triangle indices (a multiple of 3 was expected)"));
    }
    match data.first() {
        Some(0xe1) => {}
        Some(h) => return Err(format!("triangle stream header {h:#04x}; 0xe1 was expected")),
        None => return Err("empty triangle stream".into()),
    }
    let triangles = count / 3;
    if data.len() < 1 + triangles + 16 {
        return Err("the triangle stream is shorter than its codes and tail".into());
    }
    let codes = &data[1..1 + triangles];
    let end = data.len() - 16;
    let aux = &data[end..];
    let mut pos = 1 + triangles;
    let mut out = Vec::with_capacity(count);
    let (mut next, mut last) = (0u32, 0u32);
    let mut edges = [[0u32; 2]; 16];
    let mut edge_at = 0usize;
    let mut verts = [0u32; 16];
    let mut vert_at = 0usize;
    let push_edge = |edges: &mut [[u32; 2]; 16], at: &mut usize, a: u32, b: u32| {
        edges[*at & 15] = [a, b];
        *at += 1;
    };
    let push_vert = |verts: &mut [u32; 16], at: &mut usize, v: u32, cond: bool| {
        verts[*at & 15] = v;
        *at += usize::from(cond);
    };
    for &code in codes {
        if code < 0xf0 {
            let fe = usize::from(code >> 4);
            let [a, b] = edges[(edge_at.wrapping_sub(1 + fe)) & 15];
            let fec = usize::from(code & 15);
            let c;
            if fec < 0xd {
                if fec == 0 {
                    c = next;
                    next = next.wrapping_add(1);
                    push_vert(&mut verts, &mut vert_at, c, true);
                } else {
                    c = verts[(vert_at.wrapping_sub(1 + fec)) & 15];
                }
            } else {
                c = if fec == 15 {
                    last.wrapping_add(unzigzag32(vbyte(data, &mut pos, end)?))
                } else if fec == 0xd {
                    last.wrapping_sub(1)
                } else {
                    last.wrapping_add(1)
                };
                last = c;
                push_vert(&mut verts, &mut vert_at, c, true);
            }
            out.extend_from_slice(&[a, b, c]);
            push_edge(&mut edges, &mut edge_at, c, b);
            push_edge(&mut edges, &mut edge_at, a, c);
        } else {
            let (a, b, c, push_b, push_c);
            if code < 0xfe {
                let z = aux[usize::from(code & 15)];
                let (feb, fec) = (usize::from(z >> 4), usize::from(z & 15));
                a = next;
                next = next.wrapping_add(1);
                b = if feb == 0 {
                    let v = next;
                    next = next.wrapping_add(1);
                    v
                } else {
                    verts[(vert_at.wrapping_sub(feb)) & 15]
                };
                c = if fec == 0 {
                    let v = next;
                    next = next.wrapping_add(1);
                    v
                } else {
                    verts[(vert_at.wrapping_sub(fec)) & 15]
                };
                (push_b, push_c) = (feb == 0, fec == 0);
            } else {
                let z = *data
                    .get(pos)
                    .filter(|_| pos < end)
                    .ok_or("the triangle stream ends inside a triangle")?;
                pos += 1;
                if z == 0 {
                    next = 0;
                }
                let (feb, fec) = (usize::from(z >> 4), usize::from(z & 15));
                let explicit_a = code == 0xff;
                let mut aa = 0;
                if !explicit_a {
                    aa = next;
                    next = next.wrapping_add(1);
                }
                let mut bb = if feb == 0 {
                    let v = next;
                    next = next.wrapping_add(1);
                    v
                } else {
                    verts[(vert_at.wrapping_sub(feb)) & 15]
                };
                let mut cc = if fec == 0 {
                    let v = next;
                    next = next.wrapping_add(1);
                    v
                } else {
                    verts[(vert_at.wrapping_sub(fec)) & 15]
                };
                if explicit_a {
                    last = last.wrapping_add(unzigzag32(vbyte(data, &mut pos, end)?));
                    aa = last;
                }
                if feb == 15 {
                    last = last.wrapping_add(unzigzag32(vbyte(data, &mut pos, end)?));
                    bb = last;
                }
                if fec == 15 {
                    last = last.wrapping_add(unzigzag32(vbyte(data, &mut pos, end)?));
                    cc = last;
                }
                (a, b, c) = (aa, bb, cc);
                (push_b, push_c) = (feb == 0 || feb == 15, fec == 0 || fec == 15);
            }
            out.extend_from_slice(&[a, b, c]);
            push_vert(&mut verts, &mut vert_at, a, true);
            push_vert(&mut verts, &mut vert_at, b, push_b);
            push_vert(&mut verts, &mut vert_at, c, push_c);
            push_edge(&mut edges, &mut edge_at, b, a);
            push_edge(&mut edges, &mut edge_at, c, b);
            push_edge(&mut edges, &mut edge_at, a, c);
        }
    }
    if pos != end {
        return Err(format!(
            "{} bytes left over in the triangle stream's data",
            end.saturating_sub(pos)
        ));
    }
    Ok(out)
}

/// Decodes mode 2 (index sequence): `count` indices as u32.
pub(crate) fn decode_indices(data: &[u8], count: usize) -> Result<Vec<u32>, String> {
    match data.first() {
        Some(0xd1) => {}
        Some(h) => return Err(format!("index stream header {h:#04x}; 0xd1 was expected")),
        None => return Err("empty index stream".into()),
    }
    if data.len() < 1 + 4 {
        return Err("the index stream is shorter than its tail".into());
    }
    let end = data.len() - 4;
    let mut pos = 1;
    let mut last = [0u32; 2];
    let mut out = Vec::with_capacity(count.min(data.len()));
    for _ in 0..count {
        let v = vbyte(data, &mut pos, end)?;
        let base = (v & 1) as usize;
        let d = v >> 1;
        last[base] = last[base].wrapping_add((d >> 1) ^ (d & 1).wrapping_neg());
        out.push(last[base]);
    }
    if pos != end {
        return Err(format!("{} bytes left over in the index stream", end - pos));
    }
    Ok(out)
}

/// Applies a filter (appendix B) to decoded attribute data in place.
pub(crate) fn unfilter(filter: &str, data: &mut [u8], stride: usize) -> Result<(), String> {
    match filter {
        "NONE" => Ok(()),
        "EXPONENTIAL" => {
            if !stride.is_multiple_of(4) {
                return Err(format!("EXPONENTIAL needs a byteStride divisible by 4, not {stride}"));
            }
            for c in data.chunks_exact_mut(4) {
                let v = i32::from_le_bytes([c[0], c[1], c[2], c[3]]);
                let e = (v >> 24).clamp(-100, 100);
                let m = (v << 8) >> 8;
                c.copy_from_slice(&((m as f32) * 2f32.powi(e)).to_le_bytes());
            }
            Ok(())
        }
        "OCTAHEDRAL" => {
            match stride {
                4 => {
                    for c in data.chunks_exact_mut(4) {
                        let v = [c[0] as i8, c[1] as i8, c[2] as i8].map(f32::from);
                        let n = octahedral(v, 127.0);
                        for k in 0..3 {
                            c[k] = (n[k] as i8) as u8;
                        }
                    }
                }
                8 => {
                    for c in data.chunks_exact_mut(8) {
                        let v = [0, 2, 4].map(|k| f32::from(i16::from_le_bytes([c[k], c[k + 1]])));
                        let n = octahedral(v, 32767.0);
                        for k in 0..3 {
                            c[2 * k..2 * k + 2].copy_from_slice(&(n[k] as i16).to_le_bytes());
                        }
                    }
                }
                _ => return Err(format!("OCTAHEDRAL needs a byteStride of 4 or 8, not {stride}")),
            }
            Ok(())
        }
        "QUATERNION" => {
            if stride != 8 {
                return Err(format!("QUATERNION needs a byteStride of 8, not {stride}"));
            }
            let range = std::f32::consts::FRAC_1_SQRT_2;
            for c in data.chunks_exact_mut(8) {
                let i = |k: usize| i16::from_le_bytes([c[2 * k], c[2 * k + 1]]);
                let one = f32::from(i(3) | 3);
                let (x, y, z) = (
                    f32::from(i(0)) / one * range,
                    f32::from(i(1)) / one * range,
                    f32::from(i(2)) / one * range,
                );
                let w = (1.0 - x * x - y * y - z * z).max(0.0).sqrt();
                let max = (i(3) & 3) as usize;
                let mut q = [0i16; 4];
                q[(max + 1) % 4] = (x * 32767.0).round() as i16;
                q[(max + 2) % 4] = (y * 32767.0).round() as i16;
                q[(max + 3) % 4] = (z * 32767.0).round() as i16;
                q[max] = (w * 32767.0).round() as i16;
                for (k, v) in q.iter().enumerate() {
                    c[2 * k..2 * k + 2].copy_from_slice(&v.to_le_bytes());
                }
            }
            Ok(())
        }
        "COLOR" => {
            // YCoCg, K bits each, K recovered from the alpha component's highest set bit (KHR appendix B, filter 4).
            let (size, max) = match stride {
                4 => (1, 255.0f32),
                8 => (2, 65535.0f32),
                _ => return Err(format!("COLOR needs a byteStride of 4 or 8, not {stride}")),
            };
            for c in data.chunks_exact_mut(stride) {
                let get = |k: usize| -> (i32, i32) {
                    if size == 1 {
                        (i32::from(c[k]), i32::from(c[k] as i8))
                    } else {
                        let b = [c[2 * k], c[2 * k + 1]];
                        (i32::from(u16::from_le_bytes(b)), i32::from(i16::from_le_bytes(b)))
                    }
                };
                let (y, co, cg, alpha) = (get(0).0, get(1).1, get(2).1, get(3).0);
                let msb = 31 - (alpha.max(1) as u32).leading_zeros();
                let scale_bits = (1i64 << (msb + 1)) - 1;
                let (r, g, b) = (y + co - cg, y + cg, y - co - cg);
                let a = alpha & (scale_bits >> 1) as i32;
                let a = (a << 1) | (a & 1);
                let ss = max / scale_bits as f32;
                for (k, v) in [r, g, b, a].into_iter().enumerate() {
                    let v = (v as f32 * ss).round().clamp(0.0, max);
                    if size == 1 {
                        c[k] = v as u8;
                    } else {
                        c[2 * k..2 * k + 2].copy_from_slice(&(v as u16).to_le_bytes());
                    }
                }
            }
            Ok(())
        }
        f => Err(format!(
            "filter {f:?}; NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL or COLOR was expected"
        )),
    }
}

fn octahedral(v: [f32; 3], max: f32) -> [f32; 3] {
    let one = if v[2] == 0.0 { 1.0 } else { v[2] };
    let (mut x, mut y) = (v[0] / one, v[1] / one);
    let z = 1.0 - x.abs() - y.abs();
    let t = z.min(0.0);
    x -= t.copysign(x);
    y -= t.copysign(y);
    let len = (x * x + y * y + z * z).sqrt().max(1e-20);
    [x / len, y / len, z / len].map(|c| (c * max).round())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]
    use super::*;

    #[test]
    fn the_specifications_four_bit_example_decodes() {
        // Appendix A: these ten bytes, in 4-bit sentinel coding, are the 16 deltas listed after them.
        let bytes = [0x17, 0x5f, 0xf0, 0xbc, 0x77, 0xa9, 0x21, 0x00, 0x34, 0xb5];
        let mut out = [0u8; 16];
        let next = decode_group(&bytes, 0, bytes.len(), 4, &mut out).unwrap();
        assert_eq!(next, 10);
        let deltas: Vec<i8> = out.iter().map(|&v| unzigzag8(v) as i8).collect();
        assert_eq!(deltas, [-1, -4, -3, 26, -91, 0, -6, 6, -4, -4, 5, -5, 1, -1, 0, 0]);
    }

    #[test]
    fn leb128_and_zigzag_read_as_the_specification_says() {
        // (The specification's third example, `0xff 0xa0 0x05 => 0x1fd005`, reads its bytes most significant first,
        // against LEB128 and its own second example; meshoptimizer's decoder and this one read 0x1507f.)
        for (bytes, v) in [
            (&[0x7f][..], 0x7f),
            (&[0x81, 0x04], 0x201),
            (&[0xff, 0xa0, 0x05], 0x1507f),
        ] {
            let mut pos = 0;
            assert_eq!(vbyte(bytes, &mut pos, bytes.len()).unwrap(), v);
            assert_eq!(pos, bytes.len());
        }
        assert_eq!(unzigzag32(1), u32::MAX);
        assert_eq!(unzigzag32(2), 1);
        assert!(vbyte(&[0x80, 0x80], &mut 0, 2).is_err());
    }

    #[test]
    fn an_attribute_stream_of_constant_elements_decodes_to_its_baseline() {
        // One block of 3 elements of 4 bytes, every group "all deltas zero": the baseline repeated.
        let mut stream = vec![0xa0];
        stream.extend_from_slice(&[0, 0, 0, 0]); // four data blocks' headers, one group each, mode 0
        let mut tail = vec![0u8; 28];
        tail.extend_from_slice(&[1, 2, 3, 4]);
        stream.extend_from_slice(&tail);
        let out = decode_attributes(&stream, 3, 4, false).unwrap();
        assert_eq!(out, [1, 2, 3, 4, 1, 2, 3, 4, 1, 2, 3, 4]);
        // Truncated, wrong header, wrong stride: errors.
        assert!(decode_attributes(&stream[..20], 3, 4, false).is_err());
        assert!(decode_attributes(&[0xa1; 40], 3, 4, false).is_err());
        assert!(decode_attributes(&stream, 3, 6, false).is_err());
    }

    #[test]
    fn index_sequences_and_triangles_decode() {
        // Index sequence 5, 6, 7 on baseline 0: deltas +5, +1, +1 → ((zigzag(d) << 1) | 0).
        let seq = [0xd1, 20, 4, 4, 0, 0, 0, 0];
        assert_eq!(decode_indices(&seq, 3).unwrap(), [5, 6, 7]);
        // Code 0xf0 with codeaux 0x00: three new vertices (0, 1, 2); its last edge pushed is (a, c) = (0, 2). Code
        // 0x00: that edge and the next new vertex, (0, 2, 3).
        let mut tri = vec![0xe1, 0xf0, 0x00];
        tri.extend_from_slice(&[0u8; 16]);
        assert_eq!(decode_triangles(&tri, 6).unwrap(), [0, 1, 2, 0, 2, 3]);
        assert!(decode_triangles(&tri, 5).is_err());
        assert!(decode_triangles(&tri[..10], 6).is_err());
    }

    #[test]
    fn a_version_1_stream_with_literal_bytes_and_rotated_xor_deltas_decodes() {
        // KHR appendix A, version 1: one block of two 4-byte elements, every byte literal (control 0xff), the
        // channel's deltas XORs rotated by 4 (mode byte 0x42; the encoder rotates left, as meshoptimizer's does).
        let (e0, e1) = (0x1234_5678u32, 0x1234_5679u32);
        let (d0, d1) = (e0.rotate_left(4), (e1 ^ e0).rotate_left(4));
        let mut stream = vec![0xa1, 0xff];
        for k in 0..4 {
            stream.push(d0.to_le_bytes()[k]);
            stream.push(d1.to_le_bytes()[k]);
        }
        stream.extend([0u8; 19]); // the tail padded to 24 bytes
        stream.extend([0, 0, 0, 0, 0x42]); // the baseline element and the channel's mode
        let out = decode_attributes(&stream, 2, 4, true).unwrap();
        assert_eq!(out, [e0.to_le_bytes(), e1.to_le_bytes()].concat());
        // The same stream where only version 0 is allowed (EXT) is refused; a channel mode of 3 is invalid.
        assert!(decode_attributes(&stream, 2, 4, false).is_err());
        let mut bad = stream.clone();
        *bad.last_mut().unwrap() = 0x03;
        assert!(decode_attributes(&bad, 2, 4, true).is_err());
    }

    #[test]
    fn the_color_filter_decodes_ycocg_as_appendix_b_says() {
        // K = 8: Y 100, Co 10, Cg −5 → R 115, G 95, B 95; alpha 127 with bit 7 set → 255.
        let mut c = vec![100u8, 10, (-5i8) as u8, 0xff];
        unfilter("COLOR", &mut c, 4).unwrap();
        assert_eq!(c, [115, 95, 95, 255]);
        // K = 6: Y 40, Co 5, Cg −3 → 48, 37, 38 of 63, scaled to 255; alpha 31 (bit 5 set) → 63 → 255.
        let mut c = vec![40u8, 5, (-3i8) as u8, 0b11_1111];
        unfilter("COLOR", &mut c, 4).unwrap();
        assert_eq!(c, [194, 150, 154, 255]);
    }

    #[test]
    fn filters_decode_as_appendix_b_says() {
        // Exponential: e = -2, m = 6 → 1.5.
        let v: i32 = (-2i32 << 24) | 6;
        let mut data = v.to_le_bytes().to_vec();
        unfilter("EXPONENTIAL", &mut data, 4).unwrap();
        assert_eq!(f32::from_le_bytes([data[0], data[1], data[2], data[3]]), 1.5);
        // Octahedral, 8-bit: (0, 0) with one = 127 is +z.
        let mut n = vec![0u8, 0, 127, 9];
        unfilter("OCTAHEDRAL", &mut n, 4).unwrap();
        assert_eq!(n, [0, 0, 127, 9]);
        // Quaternion: all three stored components 0, max component index 3 (w): the identity.
        let mut q = vec![0u8, 0, 0, 0, 0, 0];
        q.extend_from_slice(&((0x7ffc_i16) | 3).to_le_bytes());
        unfilter("QUATERNION", &mut q, 8).unwrap();
        assert_eq!(&q[6..8], &32767i16.to_le_bytes());
        assert!(unfilter("SPLINE", &mut q, 8).is_err());
    }
}
