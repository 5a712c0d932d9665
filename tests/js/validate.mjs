// Validates .glb files with the Khronos glTF validator; prints one JSON line per file and exits 1 on any error or
// warning. Usage: node validate.mjs FILE.glb...
import { readFile } from 'node:fs/promises';
import validator from 'gltf-validator';

let failed = false;
for (const path of process.argv.slice(2)) {
  const bytes = new Uint8Array(await readFile(path));
  const report = await validator.validateBytes(bytes, { maxIssues: 50 });
  const { numErrors, numWarnings, numInfos, messages } = report.issues;
  console.log(JSON.stringify({
    file: path,
    errors: numErrors,
    warnings: numWarnings,
    infos: numInfos,
    messages: messages.map((m) => `${m.severity === 0 ? 'error' : m.severity === 1 ? 'warning' : 'info'} ${m.code} ${m.pointer ?? ''}: ${m.message}`),
    morph_targets: report.info?.totalMorphTargets ?? null,
    animations: report.info?.animationCount ?? null,
  }));
  if (numErrors > 0 || numWarnings > 0) failed = true;
}
process.exit(failed ? 1 : 0);
