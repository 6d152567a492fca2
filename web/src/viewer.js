// The stage: a three.js scene with a floor grid, an orbit camera and one stick figure per take.
// A figure's lines join the *average* positions of each edge's two point groups (a group of one
// is a plain bone), as the paper's figures draw them. The first take is solid; the others are
// translucent ghosts laid over it, or stand beside it. The scene is drawn only when something
// changed (a new frame, new figures, the camera moved, a resize): a page that redraws an idle
// scene sixty times a second keeps the main thread busy in software WebGL, and every reply from
// the server then waits for the draw in progress.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const COLOURS = [0xf2c14e, 0x5fb3f9, 0xf78154, 0x4d9078, 0xb4a0e5, 0xe56399];
const FIGURE_HEIGHT = 1.7;  // every take is scaled to about this tall, in scene units
const SIDE_SPACING = 1.6;

// Materials are shared and never disposed: disposing the last material of a kind makes three.js
// delete its shader program, and the next figure then compiles it again, which in software
// WebGL (headless Chromium) costs more than a hundred milliseconds on every σ release.
const materials = new Map();
function material(kind, colour, ghost) {
  const key = `${kind}:${colour}:${ghost}`;
  if (!materials.has(key)) {
    const options = { color: colour, transparent: ghost, opacity: ghost ? 0.35 : 1.0, depthWrite: !ghost };
    materials.set(key, kind === 'line' ? new THREE.LineBasicMaterial(options) : new THREE.PointsMaterial({ ...options, size: 0.035 }));
  }
  return materials.get(key);
}

class Figure {
  constructor(take, frames, index, ghost) {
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

  dispose() {
    this.lines.geometry.dispose();
    this.dots.geometry.dispose();
  }
}

export class Viewer {
  constructor(canvas, onFrame) {
    this.canvas = canvas;
    this.onFrame = onFrame;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x1b1d21);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 200);
    this.camera.position.set(2.2, 1.8, 4.2);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0, 0.9, 0);
    this.controls.update();
    const grid = new THREE.GridHelper(10, 20, 0x555555, 0x333333);
    this.scene.add(grid);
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
    this.figures = takes.map((t, i) => new Figure(t.meta, t.frames, i, i > 0 && this.layout === 'ghost'));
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
