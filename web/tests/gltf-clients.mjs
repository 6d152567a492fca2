// GLB export checked by the clients that will open it, not by choreo's own reader: the Khronos
// glTF validator (npm gltf-validator) must report 0 errors, and three.js's GLTFLoader, playing
// the file's animation with an AnimationMixer, must put every joint where choreo's positions
// say (`choreo export TAKE ref.json --rig R`: the take on the rig's points), within 1 mm, on a
// Bandai-Namco take and a CMU salsa take, for the capture's own rig and for Mixamo, VRM and UE5;
// then the same in Debian's headless Chromium (playwright-core), which also renders the skinned
// figure to build/test-artifacts/gltf-*.png.
//
//   node web/tests/gltf-clients.mjs [path/to/choreo]     (CTest: gltf_clients, label export)
import validator from 'gltf-validator';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { chromium } from 'playwright-core';
import { execFileSync } from 'node:child_process';
import http from 'node:http';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '..', '..');
const exe = process.argv[2] || process.env.CHOREO_EXE || path.join(repo, 'build', 'choreo');
const shared = process.env.CHOREO_SHARED_DIR || path.join(repo, '..', 'shared');
const data = path.join(shared, 'data');
const artifacts = process.env.CHOREO_ARTIFACTS || path.join(repo, 'build', 'test-artifacts');
const work = fs.mkdtempSync(path.join(os.tmpdir(), 'choreo-gltf-'));
const TOLERANCE_MM = 1.0;

let failures = 0;
function check(ok, message) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${message}`);
  if (!ok) failures++;
}
function choreo(...args) {
  return execFileSync(exe, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
}

const mmPerUnit = { mm: 1, cm: 10, m: 1000 };
// choreo's JSON positions of frame f, point p, as glTF has them: metres, Y up.
function refPosition(ref, f, p) {
  const s = (mmPerUnit[ref.unit] || 1000) / 1000;
  const v = ref.frames[f].slice(p * 3, p * 3 + 3).map((x) => x * s);
  return ref.up === 'z' ? new THREE.Vector3(v[0], v[2], -v[1]) : new THREE.Vector3(v[0], v[1], v[2]);
}

async function load(bytes) {
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));
}

async function checkCase({ label, input, rig, mesh = true }) {
  if (!fs.existsSync(input)) {
    console.log(`skip ${label}: ${input} is absent`);
    return;
  }
  const glbPath = path.join(work, `${label}.glb`.replace(/ /g, '_'));
  const refPath = path.join(work, `${label}-ref.json`.replace(/ /g, '_'));
  const args = ['export', input, glbPath, '--rig', rig];
  if (!mesh) args.push('--no-mesh');
  choreo(...args);
  choreo('export', input, refPath, '--rig', rig);
  const bytes = new Uint8Array(fs.readFileSync(glbPath));
  const ref = JSON.parse(fs.readFileSync(refPath, 'utf8'));

  const report = await validator.validateBytes(bytes, { maxIssues: 50 });
  const issues = report.issues;
  check(issues.numErrors === 0,
        `${label}: the Khronos validator reports ${issues.numErrors} errors, ${issues.numWarnings} warnings`);
  for (const m of issues.messages.filter((m) => m.severity <= 1).slice(0, 8))
    console.log(`       ${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer || ''}: ${m.message}`);

  const gltf = await load(bytes);
  const clip = gltf.animations[0];
  check(clip && Math.abs(clip.duration - (ref.frames.length - 1) / ref.fps) < 1e-3,
        `${label}: GLTFLoader reads one animation of ${clip ? clip.duration.toFixed(3) : '?'} s`);
  const skinned = [];
  gltf.scene.traverse((o) => { if (o.isSkinnedMesh) skinned.push(o); });
  check(mesh ? skinned.length === 1 : skinned.length === 0,
        `${label}: ${skinned.length} skinned mesh${mesh ? '' : ' (--no-mesh)'}`);

  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce);  // at its last frame a looping clip would be back at its first
  action.clampWhenFinished = true;
  action.play();
  // Joints, not End Sites: a BVH-style joint holds one End Site, where the take may have several
  // below a leaf (CMU's two eyes, five fingers), so those points are the fit's targets only.
  const joints = ref.names.map((n, p) => [n, p]).filter(([n]) => !/_end\d*$/.test(n));
  const nodes = joints.map(([n]) => gltf.scene.getObjectByName(THREE.PropertyBinding.sanitizeNodeName(n)));
  const missing = joints.filter((j, i) => !nodes[i]).map(([n]) => n);
  check(missing.length === 0, `${label}: every joint of the take is a node (${joints.length})` +
        (missing.length ? `; missing ${missing.slice(0, 5).join(', ')}` : ''));
  let worst = 0, worstAt = '';
  const v = new THREE.Vector3();
  const step = Math.max(1, Math.floor(ref.frames.length / 150));
  const sampled = [];
  for (let f = 0; f < ref.frames.length; f += step) sampled.push(f);
  if (sampled[sampled.length - 1] !== ref.frames.length - 1) sampled.push(ref.frames.length - 1);
  for (const f of sampled) {
    mixer.setTime(Math.min(f / ref.fps, clip.duration));
    gltf.scene.updateMatrixWorld(true);
    nodes.forEach((node, i) => {
      if (!node) return;
      const p = joints[i][1];
      node.getWorldPosition(v);
      const e = v.distanceTo(refPosition(ref, f, p)) * 1000;
      if (e > worst) worst = e, worstAt = `${ref.names[p]} at frame ${f}`;
    });
  }
  check(worst <= TOLERANCE_MM,
        `${label}: three.js plays every joint within ${worst.toFixed(4)} mm of choreo's positions (max: ${worstAt})`);
}

const bandai = path.join(data, 'bandai-namco-1', 'dataset-1_bow_active_001.bvh');
const salsa = path.join(data, 'cmu-salsa', '60_02_scaled.bvh');
const CASES = [
  { label: 'bandai source', input: bandai, rig: 'source' },
  { label: 'bandai mixamo', input: bandai, rig: 'mixamo' },
  { label: 'bandai bare', input: bandai, rig: 'vrm', mesh: false },
  { label: 'salsa source', input: salsa, rig: 'source' },
  { label: 'salsa vrm', input: salsa, rig: 'vrm' },
  { label: 'salsa ue5', input: salsa, rig: 'ue5' },
];
for (const c of CASES) {
  try {
    await checkCase(c);
  } catch (e) {
    check(false, `${c.label}: ${e.stderr || e.stack || e}`);
  }
}
// The page: three.js from web/node_modules, the GLB and choreo's positions from `work`.
const PAGE = `<!doctype html><html><body style="margin:0;background:#20242b">
<script type="importmap">{"imports": {"three": "/three/build/three.module.js",
  "three/addons/": "/three/examples/jsm/"}}</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
window.check = async (glb, refUrl) => {
  const ref = await (await fetch(refUrl)).json();
  const gltf = await new GLTFLoader().loadAsync(glb);
  const scene = new THREE.Scene();
  scene.add(gltf.scene, new THREE.HemisphereLight(0xffffff, 0x404040, 2.5));
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const clip = gltf.animations[0];
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce);
  action.clampWhenFinished = true;
  action.play();
  const mm = { mm: 1, cm: 10, m: 1000 }[ref.unit] || 1000;
  const joints = ref.names.map((n, p) => [n, p]).filter(([n]) => !/_end\\d*$/.test(n));
  const nodes = joints.map(([n]) => gltf.scene.getObjectByName(THREE.PropertyBinding.sanitizeNodeName(n)));
  let worst = 0;
  const v = new THREE.Vector3();
  const step = Math.max(1, Math.floor(ref.frames.length / 60));
  for (let f = 0; f < ref.frames.length; f += step) {
    mixer.setTime(Math.min(f / ref.fps, clip.duration));
    gltf.scene.updateMatrixWorld(true);
    nodes.forEach((node, i) => {
      if (!node) { worst = Infinity; return; }
      const p = joints[i][1], r = ref.frames[f].slice(p * 3, p * 3 + 3).map((x) => x * mm / 1000);
      const w = ref.up === 'z' ? new THREE.Vector3(r[0], r[2], -r[1]) : new THREE.Vector3(...r);
      worst = Math.max(worst, node.getWorldPosition(v).distanceTo(w) * 1000);
    });
  }
  // A picture of the figure half-way through, for a person to look at.
  mixer.setTime(clip.duration / 2);
  gltf.scene.updateMatrixWorld(true);
  const box = new THREE.Box3().setFromObject(gltf.scene);
  const centre = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3());
  const camera = new THREE.PerspectiveCamera(35, 640 / 480, 0.01, 100);
  camera.position.set(centre.x + size.y * 1.2, centre.y + size.y * 0.3, centre.z + size.y * 2.2);
  camera.lookAt(centre);
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setSize(640, 480);
  document.body.appendChild(renderer.domElement);
  renderer.render(scene, camera);
  let skinned = 0;
  gltf.scene.traverse((o) => { if (o.isSkinnedMesh) skinned++; });
  return { worst, skinned, duration: clip.duration };
};
window.ready = true;
</script></body></html>`;

async function browserChecks(cases) {
  if (!fs.existsSync('/usr/bin/chromium')) {
    console.log('skip the Chromium checks: /usr/bin/chromium is absent');
    return;
  }
  const threeDir = path.join(repo, 'web', 'node_modules', 'three');
  const server = http.createServer((req, res) => {
    const url = decodeURIComponent(req.url.split('?')[0]);
    let file = null;
    if (url === '/') return res.writeHead(200, { 'Content-Type': 'text/html' }).end(PAGE);
    if (url.startsWith('/three/')) file = path.join(threeDir, path.normalize(url.slice(7)));
    if (url.startsWith('/work/')) file = path.join(work, path.basename(url));
    if (!file || !fs.existsSync(file)) return res.writeHead(404).end();
    const type = file.endsWith('.js') ? 'text/javascript' : 'application/octet-stream';
    res.writeHead(200, { 'Content-Type': type }).end(fs.readFileSync(file));
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 640, height: 480 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto(`http://127.0.0.1:${server.address().port}/`);
    await page.waitForFunction(() => window.ready === true);
    fs.mkdirSync(artifacts, { recursive: true });
    for (const c of cases) {
      const base = c.label.replace(/ /g, '_');
      if (!fs.existsSync(path.join(work, `${base}.glb`))) continue;
      const r = await page.evaluate(([g, j]) => window.check(g, j), [`/work/${base}.glb`, `/work/${base}-ref.json`]);
      check(r.worst <= TOLERANCE_MM && r.skinned === (c.mesh === false ? 0 : 1),
            `${c.label}: Chromium's three.js plays every joint within ${r.worst.toFixed(4)} mm (${r.skinned} skinned mesh)`);
      await page.screenshot({ path: path.join(artifacts, `gltf-${base}.png`) });
      await page.evaluate(() => document.querySelectorAll('canvas').forEach((c) => c.remove()));
    }
    check(errors.length === 0, `Chromium page errors: ${errors.length ? errors.join('; ') : 'none'}`);
  } finally {
    await browser.close();
    server.close();
  }
}

try {
  await browserChecks(CASES);
} catch (e) {
  check(false, `Chromium: ${e.stack || e}`);
}
fs.rmSync(work, { recursive: true, force: true });
console.log(failures ? `${failures} check(s) failed` : 'all glTF client checks passed');
process.exit(failures ? 1 : 0);
