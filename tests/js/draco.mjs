// Google's Draco coder (draco3dgltf, the Emscripten build of draco's C++) through glTF Transform, as production
// pipelines run it: compresses a glTF binary's meshes with KHR_draco_mesh_compression, or decodes such a file back
// to plain accessors. Used by the importer's tests to make Draco files it has never seen and to check its own decoder
// against Google's; nothing of them is committed but this script.
//
//   node draco.mjs IN.glb OUT.glb edgebreaker|sequential [POSITION_BITS]
//   node draco.mjs IN.glb OUT.glb decode
import { NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS, KHRDracoMeshCompression } from '@gltf-transform/extensions';
import draco3d from 'draco3dgltf';

const [input, output, method = 'edgebreaker', bits = '14'] = process.argv.slice(2);
if (!input || !output) {
    console.error('usage: node draco.mjs IN.glb OUT.glb edgebreaker|sequential|decode [POSITION_BITS]');
    process.exit(2);
}
const io = new NodeIO().registerExtensions(ALL_EXTENSIONS).registerDependencies({
    'draco3d.decoder': await draco3d.createDecoderModule(),
    'draco3d.encoder': await draco3d.createEncoderModule(),
});
const doc = await io.read(input);
if (method === 'decode') {
    for (const ext of doc.getRoot().listExtensionsUsed()) {
        if (ext.extensionName === 'KHR_draco_mesh_compression') ext.dispose();
    }
} else {
    doc.createExtension(KHRDracoMeshCompression)
        .setRequired(true)
        .setEncoderOptions({
            method:
                method === 'sequential'
                    ? KHRDracoMeshCompression.EncoderMethod.SEQUENTIAL
                    : KHRDracoMeshCompression.EncoderMethod.EDGEBREAKER,
            encodeSpeed: 5,
            decodeSpeed: 5,
            quantizationBits: { POSITION: Number(bits), NORMAL: 10, COLOR: 8, TEX_COORD: 12, GENERIC: 12 },
        });
}
await io.write(output, doc);
