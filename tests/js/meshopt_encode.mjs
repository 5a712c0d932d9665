// meshoptimizer's own vertex codec (npm `meshoptimizer`, the Emscripten build of its C++ encoder): encodes a raw
// vertex buffer as an attribute stream of KHR_meshopt_compression (version 1, at the highest level, which picks each
// 4-byte channel's delta mode: byte deltas, 2-byte deltas or rotated XOR). Used by the importer's tests to check its
// decoder against the reference encoder; nothing of it is committed but this script.
//
//   node meshopt_encode.mjs RAW.bin STRIDE OUT.bin
import fs from 'node:fs';
import { MeshoptEncoder } from 'meshoptimizer';

const [input, strideText, output] = process.argv.slice(2);
const stride = Number(strideText);
if (!input || !output || !(stride > 0 && stride % 4 === 0)) {
    console.error('usage: node meshopt_encode.mjs RAW.bin STRIDE OUT.bin');
    process.exit(2);
}
await MeshoptEncoder.ready;
const raw = new Uint8Array(fs.readFileSync(input));
if (raw.length % stride !== 0) {
    console.error(`${input}: ${raw.length} bytes is not a whole number of ${stride}-byte vertices`);
    process.exit(1);
}
const count = raw.length / stride;
fs.writeFileSync(output, MeshoptEncoder.encodeVertexBufferLevel(raw, count, stride, 3, 1));
console.log(`${count} vertices of ${stride} bytes encoded`);
