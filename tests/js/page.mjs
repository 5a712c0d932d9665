// The page's script: see page.html.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const q = new URLSearchParams(location.search);
const result = document.getElementById('result');
const TILE = 320;

async function main() {
  const times = (q.get('times') ?? '').split(',').filter(Boolean).map(Number);
  const mouth = new THREE.Vector3(...(q.get('mouth') ?? '0,0,0').split(',').map(Number));
  const gltf = await new GLTFLoader().loadAsync(q.get('glb'));
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x202020);
  scene.add(gltf.scene);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 2.0);
  sun.position.set(0.3, 0.5, 1.0);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(30, 1, 0.01, 10);
  camera.position.copy(mouth).add(new THREE.Vector3(0, 0.01, 0.22));
  camera.lookAt(mouth);
  camera.updateMatrixWorld();

  const tiles = 1 + times.length;
  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(TILE * tiles, TILE);
  document.body.appendChild(renderer.domElement);
  const target = new THREE.WebGLRenderTarget(TILE, TILE);

  // The mouth region: the box 3.5 cm either side of the mouth and 2 cm above and below it, on screen.
  const corners = [[-0.035, -0.02], [0.035, -0.02], [-0.035, 0.02], [0.035, 0.02]].map(([x, y]) =>
    mouth.clone().add(new THREE.Vector3(x, y, 0)).project(camera));
  const px = (v) => [((v.x + 1) / 2) * TILE, ((1 - v.y) / 2) * TILE];
  const xs = corners.map((c) => px(c)[0]);
  const ys = corners.map((c) => px(c)[1]);
  const box = [Math.floor(Math.min(...xs)), Math.floor(Math.min(...ys)), Math.ceil(Math.max(...xs)), Math.ceil(Math.max(...ys))];

  const mixer = new THREE.AnimationMixer(gltf.scene);
  const clip = gltf.animations[0];
  const head = gltf.scene.getObjectByName('head');
  const restRotation = head.quaternion.clone();
  const read = () => {
    const buf = new Uint8Array(TILE * TILE * 4);
    renderer.setRenderTarget(target);
    renderer.render(scene, camera);
    renderer.readRenderTargetPixels(target, 0, 0, TILE, TILE, buf);
    renderer.setRenderTarget(null);
    return buf; // bottom row first
  };
  const frames = [];
  const poses = [null, ...times];
  for (const t of poses) {
    if (t === null) {
      mixer.stopAllAction();
      mixer.setTime(0);
    } else {
      mixer.clipAction(clip).play();
      mixer.setTime(t);
    }
    head.quaternion.copy(restRotation);
    gltf.scene.updateMatrixWorld(true);
    frames.push(read());
    if (t === null) {
      // The rest pose after stopAllAction keeps the last applied values: reset the morph weights explicitly.
      gltf.scene.traverse((o) => o.morphTargetInfluences?.fill(0));
      gltf.scene.updateMatrixWorld(true);
      frames[0] = read();
    }
  }
  const stats = frames.map((f) => {
    let diff = 0;
    let dark = 0;
    let n = 0;
    for (let y = box[1]; y < box[3]; y++) {
      for (let x = box[0]; x < box[2]; x++) {
        const i = ((TILE - 1 - y) * TILE + x) * 4;
        const luma = 0.2126 * f[i] + 0.7152 * f[i + 1] + 0.0722 * f[i + 2];
        if (luma < 45) dark++;
        diff += (Math.abs(f[i] - frames[0][i]) + Math.abs(f[i + 1] - frames[0][i + 1]) + Math.abs(f[i + 2] - frames[0][i + 2])) / 3;
        n++;
      }
    }
    return { mean_abs_diff: diff / n, dark_pixels: dark, pixels: n };
  });
  // The renders side by side on the page, for the screenshot.
  for (let k = 0; k < poses.length; k++) {
    const t = poses[k];
    if (t === null) {
      mixer.stopAllAction();
      gltf.scene.traverse((o) => o.morphTargetInfluences?.fill(0));
    } else {
      mixer.clipAction(clip).play();
      mixer.setTime(t);
    }
    head.quaternion.copy(restRotation);
    gltf.scene.updateMatrixWorld(true);
    renderer.setScissorTest(true);
    renderer.setViewport(k * TILE, 0, TILE, TILE);
    renderer.setScissor(k * TILE, 0, TILE, TILE);
    renderer.render(scene, camera);
  }
  result.textContent = JSON.stringify({
    ok: true,
    renderer: renderer.getContext().getParameter(renderer.getContext().VERSION),
    clip_s: clip?.duration ?? null,
    morph_targets: head.morphTargetInfluences?.length ?? 0,
    box,
    times: poses,
    stats,
  });
  document.title = 'done';
}

main().catch((e) => {
  result.textContent = JSON.stringify({ ok: false, error: String(e && e.stack ? e.stack : e) });
  document.title = 'failed';
});
