// three.js in node (no browser): loads a hypoface .glb with GLTFLoader, lists each mesh's morph targets and the
// clip, and plays the clip with an AnimationMixer, reading where three.js puts two vertices at given times (the
// morph targets and node rotations applied as a viewer applies them). Prints one JSON object.
// Usage: node three_node.mjs FILE.glb [--points x,y,z;x,y,z] [--times t1,t2,...]   (points in metres, scene space)
import { readFile } from 'node:fs/promises';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const args = process.argv.slice(2);
const file = args[0];
const opt = (name) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : undefined;
};
const points = (opt('--points') ?? '').split(';').filter(Boolean).map((p) => new THREE.Vector3(...p.split(',').map(Number)));
const times = (opt('--times') ?? '').split(',').filter(Boolean).map(Number);

const bytes = await readFile(file);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));
const scene = gltf.scene;
scene.updateMatrixWorld(true);

const meshes = [];
scene.traverse((o) => {
  if (o.isMesh) {
    meshes.push({
      name: o.name,
      vertices: o.geometry.attributes.position.count,
      morph_targets: o.morphTargetInfluences ? o.morphTargetInfluences.length : 0,
      names: o.morphTargetDictionary ? Object.keys(o.morphTargetDictionary) : [],
    });
  }
});
const box = new THREE.Box3().setFromObject(scene);
const size = new THREE.Vector3();
box.getSize(size);

// Each point's nearest vertex of the mesh named "head", in world space at rest.
const head = scene.getObjectByName('head');
const nearest = points.map((p) => {
  const pos = head.geometry.attributes.position;
  const v = new THREE.Vector3();
  let best = -1;
  let bestD = Infinity;
  for (let i = 0; i < pos.count; i++) {
    v.fromBufferAttribute(pos, i).applyMatrix4(head.matrixWorld);
    const d = v.distanceTo(p);
    if (d < bestD) {
      bestD = d;
      best = i;
    }
  }
  return { index: best, distance_m: bestD };
});
const worldOf = (i) => {
  const pos = head.geometry.attributes.position;
  const v = new THREE.Vector3().fromBufferAttribute(pos, i);
  const morphs = head.geometry.morphAttributes.position ?? [];
  head.morphTargetInfluences?.forEach((w, k) => {
    if (w !== 0) v.addScaledVector(new THREE.Vector3().fromBufferAttribute(morphs[k], i), w);
  });
  return v.applyMatrix4(head.matrixWorld);
};

const clips = gltf.animations.map((c) => ({ name: c.name, duration_s: c.duration, tracks: c.tracks.map((t) => t.name) }));
const samples = [];
if (gltf.animations.length > 0 && times.length > 0) {
  const mixer = new THREE.AnimationMixer(scene);
  mixer.clipAction(gltf.animations[0]).play();
  for (const t of times) {
    mixer.setTime(t);
    scene.updateMatrixWorld(true);
    const at = nearest.map((n) => worldOf(n.index).toArray());
    const dict = head.morphTargetDictionary ?? {};
    const w = (name) => head.morphTargetInfluences[dict[name]] ?? 0;
    samples.push({
      t,
      points: at,
      gap_m: at.length >= 2 ? new THREE.Vector3(...at[0]).distanceTo(new THREE.Vector3(...at[1])) : null,
      jawOpen: w('jawOpen'),
      mouthClose: w('mouthClose'),
    });
  }
}
console.log(JSON.stringify({ file, meshes, size_m: size.toArray(), clips, nearest, samples }));
