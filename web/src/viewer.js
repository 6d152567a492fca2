// The stage: a three.js scene with a floor, an orbit camera and one figure per take. A take with
// a skeleton (parents) is drawn as a body: a capsule per bone (a cylinder and a sphere at each
// joint, instanced, so a frame only rewrites matrices), a sphere for the head, shaded by a
// hemisphere and a directional light whose shadow falls on the floor. Marker takes, and every
// take when the "lines" mode is on, are stick figures: lines joining the *average* positions of
// each edge's two point groups (a group of one is a plain bone), as the paper's figures draw
// them. The first take is solid; the others are translucent ghosts laid over it, or stand
// beside it. The scene is drawn only when something changed (a new frame, new figures, the
// camera moved, a resize): a page that redraws an idle scene sixty times a second keeps the
// main thread busy in software WebGL, and every reply from the server then waits for the draw
// in progress.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const COLOURS = [0xf2c14e, 0x5fb3f9, 0xf78154, 0x4d9078, 0xb4a0e5, 0xe56399];
const FIGURE_HEIGHT = 1.7;  // every take is scaled to about this tall, in scene units
const SIDE_SPACING = 1.6;

// The body's radii, as fractions of the figure's height. A bone is the segment of its parent
// joint (hips -> thigh is the pelvis, shoulder -> elbow the upper arm), so it is sized by the
// parent's name; the root's own bones count as trunk.
const RADIUS = { trunk: 0.065, pelvis: 0.038, neck: 0.026, thigh: 0.034, limb: 0.024, foot: 0.02, small: 0.011, head: 0.062 };
const TRUNK = /spine|chest|torso|abdomen|thorax|back|waist/i;
const PELVIS = /hip|pelvis|buttock/i;
const NECK = /neck/i;
const THIGH = /thigh|up_?leg|upper_?leg|femur/i;
const FOOT = /foot|ankle/i;
const SMALL = /hand|wrist|finger|thumb|index|mid(dle)?\d|ring|pinky|little|toe|carpal/i;

function boneRadius(parentName, parentIsRoot) {
  if (NECK.test(parentName)) return RADIUS.neck;
  if (PELVIS.test(parentName)) return RADIUS.pelvis;
  if (parentIsRoot || TRUNK.test(parentName)) return RADIUS.trunk;
  if (THIGH.test(parentName)) return RADIUS.thigh;
  if (FOOT.test(parentName)) return RADIUS.foot;
  if (SMALL.test(parentName)) return RADIUS.small;
  return RADIUS.limb;
}

// The joint drawn as the head: one named head (not forehead, not an end site), else the leaf
// that is highest in the first frame with data. `leaf` says which of the two it is.
function findHead(names, parents, heightOf) {
  for (let i = 0; i < names.length; i++) {
    const n = (names[i] || '').toLowerCase();
    if (n.endsWith('head') && !n.includes('fore') && parents[i] >= 0) return { joint: i, leaf: false };
  }
  const hasChild = new Uint8Array(parents.length);
  for (const p of parents) if (p >= 0) hasChild[p] = 1;
  let best = -1, bestY = -Infinity;
  for (let i = 0; i < parents.length; i++) {
    if (hasChild[i] || parents[i] < 0) continue;
    const y = heightOf(i);
    if (y !== null && y > bestY) { bestY = y; best = i; }
  }
  return best >= 0 ? { joint: best, leaf: true } : null;
}

// A duet take (choreo duet join) names every point lead:NAME or follow:NAME: each dancer is
// drawn in a colour of its own, with a head of its own. Per point, 0 (lead, or a solo take) or
// 1 (follow); null for a solo take.
function dancersOf(names) {
  if (!names.length || !names.every((n) => /^(lead|follow):/.test(n || ''))) return null;
  if (!names.some((n) => n.startsWith('follow:')) || !names.some((n) => n.startsWith('lead:'))) return null;
  return names.map((n) => (n.startsWith('follow:') ? 1 : 0));
}

// Shared geometry for every body: unit cylinders along y (open: the joint spheres close them)
// and unit spheres, which each instance scales. Few facets where a part is small on screen: in
// software WebGL (headless Chromium) a frame's cost grows with the triangles drawn. Never
// disposed, like the materials.
const GEOMETRY = {
  big: { tube: new THREE.CylinderGeometry(1, 1, 1, 16, 1, true), ball: new THREE.SphereGeometry(1, 16, 12) },
  limb: { tube: new THREE.CylinderGeometry(1, 1, 1, 10, 1, true), ball: new THREE.SphereGeometry(1, 10, 7) },
  fine: { tube: new THREE.CylinderGeometry(1, 1, 1, 6, 1, true), ball: new THREE.SphereGeometry(1, 6, 4) },
};

// Materials are shared and never disposed: disposing the last material of a kind makes three.js
// delete its shader program, and the next figure then compiles it again, which in software
// WebGL (headless Chromium) costs more than a hundred milliseconds on every σ release.
const materials = new Map();
function material(kind, colour, ghost) {
  const key = `${kind}:${colour}:${ghost}`;
  if (!materials.has(key)) {
    const options = { color: colour, transparent: ghost, opacity: ghost ? 0.35 : 1.0, depthWrite: !ghost };
    let m;
    if (kind === 'line') m = new THREE.LineBasicMaterial(options);
    else if (kind === 'body') m = new THREE.MeshStandardMaterial({ ...options, roughness: 0.55, metalness: 0.0 });
    else m = new THREE.PointsMaterial({ ...options, size: 0.035 });
    materials.set(key, m);
  }
  return materials.get(key);
}

const Y_AXIS = new THREE.Vector3(0, 1, 0);
const HIDDEN = new THREE.Matrix4().makeScale(0, 0, 0);

class Figure {
  constructor(take, frames, index, ghost, mode) {
    this.take = take;
    this.frames = frames.frames;
    this.points = frames.points;
    this.data = frames.data;
    this.fps = take.fps || 30;
    this.edges = take.edges && take.edges.length ? take.edges : [];
    const up = take.up === 'z' ? 2 : 1;
    const [h0, h1] = up === 2 ? [0, 1] : [0, 2];
    const lo = take.bounds.min, hi = take.bounds.max;
    const height = Math.max(hi[up] - lo[up], 1e-6);
    this.scale = FIGURE_HEIGHT / height;
    this.up = up;
    this.h = [h0, h1];
    this.centre = [(lo[h0] + hi[h0]) / 2, (lo[h1] + hi[h1]) / 2];
    this.floor = lo[up];

    const colour = COLOURS[index % COLOURS.length];
    this.dancers = dancersOf(take.names || []);
    this.heads = [];
    // A duet's follower in the next colour along: yellow and blue for the first take.
    this.colours = this.dancers ? [colour, COLOURS[(index + 1) % COLOURS.length]] : [colour];
    this.group = new THREE.Group();
    const lineGeom = new THREE.BufferGeometry();
    this.linePositions = new Float32Array(Math.max(this.edges.length, 1) * 6);
    lineGeom.setAttribute('position', new THREE.BufferAttribute(this.linePositions, 3));
    this.lines = new THREE.LineSegments(lineGeom, material('line', colour, ghost));
    const pointGeom = new THREE.BufferGeometry();
    this.pointPositions = new Float32Array(this.points * 3);
    pointGeom.setAttribute('position', new THREE.BufferAttribute(this.pointPositions, 3));
    this.dots = new THREE.Points(pointGeom, material('points', colour, ghost));
    this.group.add(this.lines, this.dots);

    this.joints = new Float32Array(this.points * 3);  // this frame's points, scene coordinates
    this.valid = new Uint8Array(this.points);
    this.bones = [];
    this.body = null;
    const parents = take.parents;
    if (Array.isArray(parents) && parents.length === this.points && this.frames > 0) this.buildBody(parents, ghost);
    this.setMode(mode);
  }

  // Bones worth drawing: not zero length, and not to a free joint (a root at the origin while
  // the body dances metres away, or one whose distance to its child changes over the take).
  buildBody(parents, ghost) {
    // A duet's names lose their lead:/follow: prefix for sizing and finding the heads.
    const names = (this.take.names || []).map((n) => (this.dancers ? n.replace(/^(lead|follow):/, '') : n));
    const dancer = (j) => (this.dancers ? this.dancers[j] : 0);
    const H = FIGURE_HEIGHT;
    const samples = [];
    const step = Math.max(1, Math.floor(this.frames / 48));
    for (let f = 0; f < this.frames; f += step) samples.push(f);
    const a = [0, 0, 0], b = [0, 0, 0];
    const length = (f, i) => {
      if (!this.point(f, parents[i], a) || !this.point(f, i, b)) return null;
      return Math.hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    };
    const firstWithData = (i) => {
      for (const f of samples) if (this.point(f, i, a)) return a[1];
      return null;
    };
    // One head per dancer: found among that dancer's points alone.
    this.heads = [];
    for (let d = 0; d < this.colours.length; d++) {
      const own = names.map((n, i) => (dancer(i) === d ? n : ''));
      const ownParents = parents.map((p, i) => (dancer(i) === d ? p : -1));
      const head = findHead(own, ownParents, (i) => (dancer(i) === d ? firstWithData(i) : null));
      if (head) this.heads.push({ ...head, dancer: d });
    }
    const isHeadJoint = (p) => this.heads.some((h) => !h.leaf && h.joint === p);
    const isRoot = (j) => parents[j] < 0;
    for (let i = 0; i < parents.length; i++) {
      const p = parents[i];
      if (p < 0) continue;
      if (isHeadJoint(p)) continue;  // eyes, head end: inside the head
      let lo = Infinity, hi = 0, n = 0;
      for (const f of samples) {
        const l = length(f, i);
        if (l === null) continue;
        lo = Math.min(lo, l); hi = Math.max(hi, l); n++;
      }
      if (!n || hi < 0.004 * H) continue;            // zero length (an end site on its joint)
      if (hi > 0.5 * H || hi - lo > 0.25 * H) continue;  // a free joint, not a bone
      this.bones.push({ from: p, to: i, radius: boneRadius(names[p] || '', isRoot(p)) * H, dancer: dancer(i) });
    }
    if (!this.bones.length) return;
    // One sphere per joint a bone touches, as wide as the widest bone there.
    const jointRadius = new Map();
    for (const bone of this.bones)
      for (const j of [bone.from, bone.to]) jointRadius.set(j, Math.max(jointRadius.get(j) || 0, bone.radius));
    this.bodyJoints = [...jointRadius.entries()].map(([joint, radius]) => ({ joint, radius, dancer: dancer(joint) }));
    // Instanced meshes of tubes and spheres in three sizes: the trunk and head smooth, the
    // limbs with fewer facets, the fine bones (fingers, toes: half of a CMU skeleton's bones)
    // with fewest and no shadow.
    const size = (radius) => (radius <= RADIUS.small * H * 1.001 ? 'fine' : radius > RADIUS.thigh * H * 1.001 ? 'big' : 'limb');
    const parts = [];
    for (let d = 0; d < this.colours.length; d++) {
      const mine = (item) => item.dancer === d;
      for (const kind of ['big', 'limb', 'fine']) {
        const shadow = kind !== 'fine' && !ghost;  // a ghost is not there: no shadow
        parts.push({ geometry: GEOMETRY[kind].tube, items: this.bones.filter((b) => mine(b) && size(b.radius) === kind), shadow, d });
        parts.push({ geometry: GEOMETRY[kind].ball, items: this.bodyJoints.filter((j) => mine(j) && size(j.radius) === kind), shadow, d });
      }
      const heads = this.heads.filter(mine);
      if (heads.length) parts.push({ geometry: GEOMETRY.big.ball, items: heads, shadow: !ghost, d });
    }
    this.body = new THREE.Group();
    this.meshes = [];
    for (const part of parts) {
      if (!part.items.length) continue;
      const mesh = new THREE.InstancedMesh(part.geometry, material('body', this.colours[part.d], ghost), part.items.length);
      mesh.castShadow = part.shadow;
      mesh.frustumCulled = false;  // the instances move every frame; the bounds would not
      mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
      part.items.forEach((item, slot) => { item.mesh = mesh; item.slot = slot; });
      this.meshes.push(mesh);
      this.body.add(mesh);
    }
    this.group.add(this.body);
    this.visibleBones = 0;
  }

  get hasBody() { return this.body !== null; }

  setMode(mode) {
    this.mode = this.hasBody && mode === 'body' ? 'body' : 'lines';
    const body = this.mode === 'body';
    if (this.body) this.body.visible = body;
    this.lines.visible = !body;
    this.dots.visible = !body;
  }

  // Scene coordinates (y up) of point p at frame f; null for a gap.
  point(f, p, out) {
    const i = (f * this.points + p) * 3;
    const x = this.data[i], y = this.data[i + 1], z = this.data[i + 2];
    if (Number.isNaN(x) || Number.isNaN(y) || Number.isNaN(z)) return null;
    const v = [x, y, z];
    out[0] = (v[this.h[0]] - this.centre[0]) * this.scale;
    out[1] = (v[this.up] - this.floor) * this.scale;
    // z-up data: (x, y) horizontal becomes (x, -z) so the figure is not mirrored.
    out[2] = (this.up === 2 ? -1 : 1) * (v[this.h[1]] - this.centre[1]) * this.scale;
    return out;
  }

  average(f, group, out) {
    let n = 0, x = 0, y = 0, z = 0;
    const tmp = [0, 0, 0];
    for (const p of group) {
      if (!this.point(f, p, tmp)) continue;
      x += tmp[0]; y += tmp[1]; z += tmp[2]; n++;
    }
    if (!n) return null;
    out[0] = x / n; out[1] = y / n; out[2] = z / n;
    return out;
  }

  setFrame(f) {
    f = Math.min(Math.max(f, 0), this.frames - 1);
    this.frame = f;
    if (this.mode === 'body') { this.poseBody(f); return; }
    const a = [0, 0, 0], b = [0, 0, 0];
    this.edges.forEach((e, k) => {
      const ok = this.average(f, e.from, a) && this.average(f, e.to, b);
      const o = k * 6;
      if (!ok) { this.linePositions.fill(0, o, o + 6); return; }
      this.linePositions.set(a, o);
      this.linePositions.set(b, o + 3);
    });
    const tmp = [0, 0, 0];
    for (let p = 0; p < this.points; p++) {
      if (this.point(f, p, tmp)) this.pointPositions.set(tmp, p * 3);
      else this.pointPositions.set([0, -100, 0], p * 3);  // hidden below the floor
    }
    this.lines.geometry.attributes.position.needsUpdate = true;
    this.dots.geometry.attributes.position.needsUpdate = true;
    this.lines.geometry.computeBoundingSphere();
    this.dots.geometry.computeBoundingSphere();
  }

  // Capsules: each bone's cylinder from its parent joint to its child, a sphere on each joint.
  poseBody(f) {
    const J = this.joints, tmp = [0, 0, 0];
    for (let p = 0; p < this.points; p++) {
      const ok = this.point(f, p, tmp) !== null;
      this.valid[p] = ok ? 1 : 0;
      if (ok) { J[p * 3] = tmp[0]; J[p * 3 + 1] = tmp[1]; J[p * 3 + 2] = tmp[2]; }
    }
    // Where the body is now (its joints, in the figure's coordinates): the sun's shadow
    // camera and the shadow's floor follow it. [minX, minZ, maxX, maxZ, maxY], or null.
    const box = [Infinity, Infinity, -Infinity, -Infinity, 0];
    for (const { joint: j } of this.bodyJoints) {
      if (!this.valid[j]) continue;
      const x = J[j * 3], y = J[j * 3 + 1], z = J[j * 3 + 2];
      box[0] = Math.min(box[0], x); box[1] = Math.min(box[1], z);
      box[2] = Math.max(box[2], x); box[3] = Math.max(box[3], z); box[4] = Math.max(box[4], y);
    }
    this.box = box[0] <= box[2] ? box : null;
    const m = new THREE.Matrix4(), q = new THREE.Quaternion(), s = new THREE.Vector3();
    const pos = new THREE.Vector3(), dir = new THREE.Vector3();
    let shown = 0;
    for (const bone of this.bones) {
      const a = bone.from * 3, b = bone.to * 3;
      dir.set(J[b] - J[a], J[b + 1] - J[a + 1], J[b + 2] - J[a + 2]);
      const len = dir.length();
      if (!this.valid[bone.from] || !this.valid[bone.to] || len < 1e-6) { bone.mesh.setMatrixAt(bone.slot, HIDDEN); continue; }
      pos.set((J[a] + J[b]) / 2, (J[a + 1] + J[b + 1]) / 2, (J[a + 2] + J[b + 2]) / 2);
      q.setFromUnitVectors(Y_AXIS, dir.divideScalar(len));
      s.set(bone.radius, len, bone.radius);
      bone.mesh.setMatrixAt(bone.slot, m.compose(pos, q, s));
      shown++;
    }
    q.identity();
    for (const { joint: j, radius: r, mesh, slot } of this.bodyJoints) {
      if (!this.valid[j]) { mesh.setMatrixAt(slot, HIDDEN); continue; }
      pos.set(J[j * 3], J[j * 3 + 1], J[j * 3 + 2]);
      s.setScalar(r * 1.015);  // a little proud of the tubes, whose ends would z-fight with it
      mesh.setMatrixAt(slot, m.compose(pos, q, s));
    }
    for (const head of this.heads) {
      const { mesh, slot } = head, h = head.joint, p = this.take.parents[h];
      const r = RADIUS.head * FIGURE_HEIGHT;
      if (!this.valid[h] || !this.valid[p]) { mesh.setMatrixAt(slot, HIDDEN); continue; }
      // Up the neck from the head joint (a named head sits at the skull's base), or back down
      // from the top when the head is the highest leaf.
      dir.set(J[h * 3] - J[p * 3], J[h * 3 + 1] - J[p * 3 + 1], J[h * 3 + 2] - J[p * 3 + 2]);
      if (dir.lengthSq() < 1e-12) dir.set(0, 1, 0);
      dir.normalize().multiplyScalar(head.leaf ? -0.85 * r : 0.8 * r);
      pos.set(J[h * 3] + dir.x, J[h * 3 + 1] + dir.y, J[h * 3 + 2] + dir.z);
      s.set(r, r * 1.1, r);
      q.setFromUnitVectors(Y_AXIS, dir.normalize());
      mesh.setMatrixAt(slot, m.compose(pos, q, s));
    }
    this.visibleBones = shown;
    for (const mesh of this.meshes) mesh.instanceMatrix.needsUpdate = true;
  }

  dispose() {
    this.lines.geometry.dispose();
    this.dots.geometry.dispose();
    // The instanced meshes share the geometries above; only their own matrix buffers go.
    if (this.body) for (const mesh of this.meshes) mesh.dispose();
  }
}

export class Viewer {
  constructor(canvas, onFrame) {
    this.canvas = canvas;
    this.onFrame = onFrame;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    this.renderer.shadowMap.autoUpdate = false;  // redrawn when a pose changes, not when the camera moves
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x1b1d21);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 200);
    this.camera.position.set(2.2, 1.8, 4.2);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0, 0.9, 0);
    this.controls.update();
    const grid = new THREE.GridHelper(10, 20, 0x555555, 0x333333);
    // Over the grid, a plane that only darkens where the bodies' shadow falls. It covers only
    // the floor that the shadow can reach in this frame (fitShadow): in software WebGL every
    // pixel it covers costs shadow-map reads.
    this.shadowFloor = new THREE.Mesh(new THREE.PlaneGeometry(1, 1),
      new THREE.ShadowMaterial({ opacity: 0.6, depthWrite: false, polygonOffset: true, polygonOffsetFactor: -1, polygonOffsetUnits: -1 }));
    this.shadowFloor.rotation.x = -Math.PI / 2;
    this.shadowFloor.receiveShadow = true;
    this.scene.add(grid, this.shadowFloor);
    // Light from the sky and the ground, and a sun high up on the left and in front, which
    // casts the shadow; its shadow camera follows the figures (fitShadow).
    this.scene.add(new THREE.HemisphereLight(0xdfe8ff, 0x3a3530, 1.1));
    this.sun = new THREE.DirectionalLight(0xffffff, 2.6);
    this.sunDirection = new THREE.Vector3(-0.5, 1, 0.35).normalize();
    this.sun.castShadow = true;
    this.sun.shadow.mapSize.set(1024, 1024);
    this.sun.shadow.radius = 2;
    this.sun.shadow.bias = -0.0005;
    this.sun.shadow.normalBias = 0.01;
    this.scene.add(this.sun, this.sun.target);
    this.mode = 'body';  // 'body': capsules for skeleton takes; 'lines': stick figures for all
    this.figures = [];
    this.layout = 'ghost';
    this.playing = false;
    this.speed = 1;
    this.loop = true;
    this.time = 0;  // seconds into the primary take
    this.last = performance.now();
    this.dirty = true;      // the scene changed since it was last drawn
    this.drawnWaiters = []; // resolved after the next render (nextFrameDrawn)
    this.controls.addEventListener('change', () => { this.dirty = true; });
    new ResizeObserver(() => this.resize()).observe(canvas.parentElement);
    this.resize();
    this.renderer.setAnimationLoop(() => this.tick());
  }

  resize() {
    const el = this.canvas.parentElement;
    const w = Math.max(el.clientWidth, 1), h = Math.max(el.clientHeight, 1);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  // Resolves once the scene as it is now has been rendered to the canvas.
  nextFrameDrawn() {
    this.dirty = true;
    return new Promise((resolve) => this.drawnWaiters.push(resolve));
  }

  get primary() { return this.figures[0] || null; }
  get frameCount() { return this.primary ? this.primary.frames : 0; }
  get fps() { return this.primary ? this.primary.fps : 30; }
  get frame() { return Math.floor(this.time * this.fps + 1e-6); }

  // takes: [{meta, frames}] — the first is the reference, the rest ghosts / neighbours.
  show(takes) {
    for (const f of this.figures) { this.scene.remove(f.group); f.dispose(); }
    this.figures = takes.map((t, i) => new Figure(t.meta, t.frames, i, i > 0 && this.layout === 'ghost', this.mode));
    this.arrange();
    for (const f of this.figures) this.scene.add(f.group);
    if (this.frame >= this.frameCount) this.time = 0;
    this.draw();
  }

  setLayout(layout) {
    this.layout = layout;
    const takes = this.figures.map((f) => ({ meta: f.take, frames: { frames: f.frames, points: f.points, data: f.data } }));
    this.show(takes);
  }

  // 'body' (the default) or 'lines'; takes without a skeleton are drawn as lines in both.
  setMode(mode) {
    this.mode = mode === 'lines' ? 'lines' : 'body';
    for (const f of this.figures) f.setMode(this.mode);
    this.draw();
  }

  // What is drawn, for the browser test and the console.
  stats() {
    const bodies = this.figures.filter((f) => f.mode === 'body');
    return {
      mode: this.mode,
      figures: this.figures.length,
      bodies: bodies.length,
      lineFigures: this.figures.length - bodies.length,
      capsules: bodies.reduce((n, f) => n + f.visibleBones, 0),
      heads: bodies.reduce((n, f) => n + f.heads.length, 0),
      dancers: this.figures.reduce((n, f) => n + f.colours.length, 0),
      shadows: this.renderer.shadowMap.enabled && this.sun.castShadow && this.shadowFloor.visible,
    };
  }

  // Fits the sun's shadow camera around the bodies as they stand in this frame (a take that
  // travels metres keeps a sharp shadow), and the shadow's floor under where it can fall.
  fitShadow() {
    let box = null;
    for (const f of this.figures) {
      if (f.mode !== 'body' || !f.box) continue;
      const t = f.box, x = f.group.position.x, z = f.group.position.z;
      const b = [t[0] + x, t[1] + z, t[2] + x, t[3] + z, t[4]];
      box = box ? [Math.min(box[0], b[0]), Math.min(box[1], b[1]), Math.max(box[2], b[2]), Math.max(box[3], b[3]), Math.max(box[4], b[4])] : b;
    }
    this.shadowFloor.visible = box !== null;
    if (!box) return;
    const cx = (box[0] + box[2]) / 2, cz = (box[1] + box[3]) / 2;
    // A sphere around the bodies plus a margin, its radius in steps of 25 cm so that the shadow
    // map's texels keep their size while a dancer moves about.
    const r = Math.ceil((Math.hypot(box[2] - box[0], box[3] - box[1], box[4]) / 2 + 0.3) / 0.25) * 0.25;
    const d = this.sunDirection;
    this.sun.target.position.set(cx, box[4] / 2, cz);
    this.sun.position.copy(this.sun.target.position).addScaledVector(d, r + 2);
    this.sun.target.updateMatrixWorld();
    const cam = this.sun.shadow.camera;
    if (cam.right !== r) {
      cam.left = -r; cam.right = r; cam.top = r; cam.bottom = -r;
      cam.near = 0.5; cam.far = 2 * r + 2.5;
      cam.updateProjectionMatrix();
    }
    // The shadow of a point at height y falls y·(d.x, d.z)/d.y away from the sun: the floor
    // under the bodies, stretched that far for the highest point, plus a margin.
    const tx = -d.x / d.y * box[4], tz = -d.z / d.y * box[4];
    this.shadowFloor.position.set(cx + tx / 2, 0, cz + tz / 2);
    this.shadowFloor.scale.set(box[2] - box[0] + Math.abs(tx) + 0.6, box[3] - box[1] + Math.abs(tz) + 0.6, 1);
  }

  arrange() {
    const n = this.figures.length;
    if (this.layout === 'side') {
      // A row for up to 4, otherwise a grid (the paper's dance grid of variations).
      const cols = n <= 4 ? n : Math.ceil(Math.sqrt(n));
      this.figures.forEach((f, i) => {
        const r = Math.floor(i / cols), c = i % cols;
        f.group.position.set((c - (cols - 1) / 2) * SIDE_SPACING, 0, -r * SIDE_SPACING);
      });
    } else {
      this.figures.forEach((f) => f.group.position.set(0, 0, 0));
    }
  }

  seek(frame) {
    this.time = Math.min(Math.max(frame, 0), Math.max(this.frameCount - 1, 0)) / this.fps;
    this.draw();
  }

  step(delta) {
    this.playing = false;
    this.seek(this.frame + delta);
  }

  toggle() {
    if (!this.frameCount) return;
    if (!this.playing && this.frame >= this.frameCount - 1) this.time = 0;
    this.playing = !this.playing;
    this.last = performance.now();
    this.onFrame?.();
  }

  draw() {
    const f = this.frame;
    // Every take plays in its own time at the primary's clock.
    for (const fig of this.figures) fig.setFrame(Math.floor(this.time * fig.fps + 1e-6) % Math.max(fig.frames, 1));
    this.fitShadow();
    if (this.shadowFloor.visible) this.renderer.shadowMap.needsUpdate = true;
    this.dirty = true;
    this.onFrame?.();
    return f;
  }

  tick() {
    const now = performance.now();
    const dt = (now - this.last) / 1000;
    this.last = now;
    if (this.playing && this.frameCount) {
      this.time += dt * this.speed;
      const end = (this.frameCount - 1) / this.fps;
      if (this.time > end) {
        if (this.loop) this.time = this.time % (this.frameCount / this.fps);
        else { this.time = end; this.playing = false; }
      }
      this.draw();
    }
    this.controls.update();
    if (!this.dirty) return;
    this.dirty = false;
    this.renderer.render(this.scene, this.camera);
    const waiters = this.drawnWaiters;
    this.drawnWaiters = [];
    for (const resolve of waiters) resolve();
  }
}
