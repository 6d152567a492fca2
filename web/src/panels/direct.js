// The Direct panel: a stretch of the take on stage made anew by a model (/api/fill), the rest
// kept exactly. Mark the stretch's in and out at the frame on stage, pick an rnn or seq-vae model
// and optionally a body region, pin poses as keys, draw the floor path the body travels; then
// Regenerate shows K choices beside the source, Keep stores one as a new take (the source is
// never changed), Undo keep deletes that take again and Back returns to the source.
import * as api from '../api.js';
import { addTab, say } from '../tabs.js';
import { bindModelSelect } from './models.js';
import { looseTake } from './stage.js';
import { bindRegionSelect } from '../regions.js';

const $ = (id) => document.getElementById(id);
const CONTEXT_SECONDS = 0.5;  // shown on stage either side of the stretch

export function setupDirect(ctx) {
  addTab('direct', 'Direct', `
    <p class="hint">Make a stretch of the take on stage anew; everything outside it stays the take's.</p>
    <div class="row"><label class="inline">in <input id="direct-in" type="number" min="0" value="0" aria-label="In frame"></label>
      <button id="direct-mark-in" title="The frame on stage becomes the first frame made anew">mark in</button></div>
    <div class="row"><label class="inline">out <input id="direct-out" type="number" min="1" value="60" aria-label="Out frame"></label>
      <button id="direct-mark-out" title="The frame on stage becomes the first frame kept after the stretch">mark out</button></div>
    <label>model <select id="direct-model"></select></label>
    <label>body <select id="direct-joints" aria-label="Body region"></select></label>
    <label>choices K <input id="direct-count" type="number" min="1" max="16" value="3"></label>
    <div class="row"><button id="direct-pin" title="Keep the whole pose of the frame on stage (a key inside the stretch)">pin pose</button></div>
    <ul id="direct-keys" class="list"></ul>
    <p class="map-title">floor path (top view, the take's floor): drag to draw, over the stretch</p>
    <canvas id="direct-path" class="latent-canvas" width="270" height="200" aria-label="Floor path"></canvas>
    <div class="row"><button id="direct-clear-path">clear path</button></div>
    <div class="row"><button id="direct-run">Regenerate</button><button id="direct-back" disabled>Back to source</button><button id="direct-undo" disabled>Undo keep</button></div>
    <div id="direct-choices" class="row choices"></div>
    <p id="direct-msg" class="msg"></p>`);
  const { store, viewer } = ctx;
  bindModelSelect(store, $('direct-model'), ['rnn', 'seq-vae']);
  bindRegionSelect(store, $('direct-joints'));
  const msg = $('direct-msg');
  let source = null;   // {meta, frames} of the whole catalogued take being directed
  let keys = [];       // [{frame}] whole-body keys
  let drawn = [];      // the floor path as drawn: [[x, y] canvas pixels]
  let choices = [];    // the last Regenerate's loose variations
  let kept = null;     // the take the last Keep made (for Undo keep)

  // The take on stage as the catalogue has it, and the frame on stage in that take's frames
  // (a slice on stage, as Regenerate and Vary show, remembers where it began).
  const onStage = () => store.state.stage[0] || null;
  const absoluteFrame = () => (onStage()?.meta.offset ?? 0) + viewer.frame;

  async function sourceFor(id) {
    const ref = onStage();
    if (ref && ref.meta.id === id && ref.meta.offset === undefined) return ref;
    if (source && source.meta.id === id) return source;
    const [meta, frames] = await Promise.all([api.takeMeta(id), api.takeFrames(id)]);
    return { meta, frames };
  }

  const stretch = () => [Number($('direct-in').value), Number($('direct-out').value)];

  $('direct-mark-in').onclick = () => { $('direct-in').value = String(absoluteFrame()); drawPath(); };
  $('direct-mark-out').onclick = () => { $('direct-out').value = String(absoluteFrame()); drawPath(); };
  $('direct-in').onchange = $('direct-out').onchange = () => drawPath();

  // --- keys ---
  function renderKeys() {
    const ul = $('direct-keys');
    ul.replaceChildren();
    keys.forEach((k, i) => {
      const li = document.createElement('li');
      li.textContent = `frame ${k.frame} · whole pose `;
      const x = document.createElement('button');
      x.textContent = '×';
      x.title = 'Remove this key';
      x.onclick = () => { keys.splice(i, 1); renderKeys(); };
      li.append(x);
      ul.append(li);
    });
  }
  $('direct-pin').onclick = () => {
    const ref = onStage();
    if (!ref || ref.meta.id === null) return say(msg, 'Put a catalogued take on stage first.', true);
    const frame = absoluteFrame();
    if (!keys.some((k) => k.frame === frame)) keys.push({ frame });
    keys.sort((a, b) => a.frame - b.frame);
    renderKeys();
    say(msg, `pinned the pose of frame ${frame}`);
  };

  // --- the floor path: a top view of the take's floor (its bounds), the centre's track over
  // the stretch as a guide, and what is drawn, mapped back to the take's horizontal coordinates.
  const canvas = $('direct-path');
  function floorView(take) {
    const up = take.meta.up === 'z' ? 2 : 1;
    const h = up === 2 ? [0, 1] : [0, 2];
    const lo = take.meta.bounds.min, hi = take.meta.bounds.max;
    const span = Math.max(hi[h[0]] - lo[h[0]], hi[h[1]] - lo[h[1]], 1e-6) * 1.2;
    const mid = [(lo[h[0]] + hi[h[0]]) / 2, (lo[h[1]] + hi[h[1]]) / 2];
    const px = Math.min(canvas.width, canvas.height) / span;
    return {
      h,
      toCanvas: (a, b) => [canvas.width / 2 + (a - mid[0]) * px, canvas.height / 2 + (b - mid[1]) * px],
      toFloor: (x, y) => [mid[0] + (x - canvas.width / 2) / px, mid[1] + (y - canvas.height / 2) / px],
    };
  }
  function centre(take, f, h) {
    const P = take.frames.points, d = take.frames.data;
    let a = 0, b = 0, n = 0;
    for (let p = 0; p < P; p++) {
      const i = (f * P + p) * 3;
      if (Number.isNaN(d[i + h[0]]) || Number.isNaN(d[i + h[1]])) continue;
      a += d[i + h[0]]; b += d[i + h[1]]; n++;
    }
    return n ? [a / n, b / n] : null;
  }
  function drawPath() {
    const g = canvas.getContext('2d');
    g.clearRect(0, 0, canvas.width, canvas.height);
    const take = onStage()?.meta.offset === undefined && onStage()?.meta.id !== null ? onStage() : source;
    if (!take || !take.meta.bounds) return;
    const view = floorView(take);
    const [s, e] = stretch();
    const trace = (from, to, colour) => {
      g.strokeStyle = colour;
      g.beginPath();
      let started = false;
      for (let f = Math.max(0, from); f < Math.min(to, take.frames.frames); f++) {
        const c = centre(take, f, view.h);
        if (!c) continue;
        const [x, y] = view.toCanvas(c[0], c[1]);
        if (started) g.lineTo(x, y); else g.moveTo(x, y);
        started = true;
      }
      g.stroke();
    };
    trace(0, take.frames.frames, '#444');
    trace(s, e, '#5fb3f9');
    if (drawn.length > 1) {
      g.strokeStyle = '#f78154';
      g.lineWidth = 2;
      g.beginPath();
      drawn.forEach(([x, y], i) => (i ? g.lineTo(x, y) : g.moveTo(x, y)));
      g.stroke();
      g.lineWidth = 1;
    }
  }
  let drawing = false;
  const at = (ev) => { const r = canvas.getBoundingClientRect(); return [(ev.clientX - r.left) * canvas.width / r.width, (ev.clientY - r.top) * canvas.height / r.height]; };
  canvas.addEventListener('pointerdown', (ev) => { drawing = true; drawn = [at(ev)]; canvas.setPointerCapture(ev.pointerId); drawPath(); });
  canvas.addEventListener('pointermove', (ev) => { if (drawing) { drawn.push(at(ev)); drawPath(); } });
  canvas.addEventListener('pointerup', () => { drawing = false; });
  $('direct-clear-path').onclick = () => { drawn = []; drawPath(); };
  store.subscribe(['stage'], drawPath);
  canvas.closest('section').addEventListener('shown', drawPath);

  // The drawn line as path rows: its points spread evenly in time over the stretch.
  function pathRows(take, s, e) {
    if (drawn.length < 2) return undefined;
    const view = floorView(take), fps = take.meta.fps || 30;
    return drawn.map(([x, y], i) => {
      const [a, b] = view.toFloor(x, y);
      return [(s + (e - 1 - s) * (i / (drawn.length - 1))) / fps, a, b];
    });
  }

  // --- regenerate, keep, back ---
  const sliceOf = (frames, lo, hi) => ({ frames: hi - lo, points: frames.points, data: frames.data.slice(lo * frames.points * 3, hi * frames.points * 3) });

  // The source's frames [lo, hi) beside the choices, which the server sent as those frames.
  function showChoices(lo, hi, s) {
    const ref = { meta: { ...source.meta, offset: lo, name: `${source.meta.name} [${lo}…${hi}]` }, frames: sliceOf(source.frames, lo, hi) };
    const shown = choices.map((c, k) => {
      const t = looseTake({ ...c, name: `choice ${k + 1}` }, source.meta);
      return { ...t, meta: { ...t.meta, offset: c.start } };
    });
    $('layout').value = 'side';
    viewer.layout = 'side';
    ctx.stageLoose([ref, ...shown], false);
    viewer.seek(s - lo);
    const box = $('direct-choices');
    box.replaceChildren();
    choices.forEach((c, k) => {
      const b = document.createElement('button');
      b.textContent = `Keep ${k + 1}`;
      b.title = `Store choice ${k + 1} as a new take (its parent is ${source.meta.name})`;
      b.onclick = () => keep(k);
      box.append(b);
    });
  }

  $('direct-run').onclick = async () => {
    const ref = onStage();
    if (!ref || ref.meta.id === null || ref.meta.id === undefined) return say(msg, 'Put a catalogued take on stage first.', true);
    try {
      source = await sourceFor(ref.meta.id);
      const [s, e] = stretch();
      const joints = $('direct-joints').value;
      const reply = await api.withLoading(ctx.status, 'regenerating…', api.fill({
        model_id: Number($('direct-model').value) || null,
        take_id: source.meta.id,
        gaps: [[s, e]],
        joints: joints || undefined,
        keys: keys.length ? keys : undefined,
        path: pathRows(source, s, e),
        count: Math.max(1, Math.min(16, Number($('direct-count').value) || 1)),
        context: Math.round((source.meta.fps || 30) * CONTEXT_SECONDS),
      }));
      choices = reply.choices;
      showChoices(reply.shown[0], reply.shown[1], s);
      $('direct-back').disabled = false;
      say(msg, `${choices.length} choice(s) for frames ${s}–${e}${joints ? ` (${joints})` : ''}: pick one to keep, or Back`);
      window.dispatchEvent(new CustomEvent('choreo:directed', { detail: { choices: choices.length } }));
    } catch (e) { say(msg, e.message, true); }
  };

  async function keep(k) {
    try {
      kept = await api.keepVariation(choices[k].vid);
      await ctx.refresh();
      await ctx.stageTake(kept.id);
      $('direct-undo').disabled = false;
      $('direct-choices').replaceChildren();
      say(msg, `kept choice ${k + 1} as ${kept.name} (a new take; ${source.meta.name} is unchanged)`);
    } catch (e) { say(msg, e.message, true); }
  }

  $('direct-back').onclick = async () => {
    if (!source) return;
    try {
      await ctx.stageTake(source.meta.id);
      $('layout').value = 'ghost';
      viewer.setLayout('ghost');
      viewer.seek(stretch()[0]);
      $('direct-choices').replaceChildren();
      say(msg, `back to ${source.meta.name}`);
    } catch (e) { say(msg, e.message, true); }
  };

  $('direct-undo').onclick = async () => {
    if (!kept) return;
    try {
      await api.deleteTake(kept.id);
      const name = kept.name;
      kept = null;
      $('direct-undo').disabled = true;
      await ctx.refresh();
      if (source) await ctx.stageTake(source.meta.id);
      say(msg, `undone: ${name} deleted, back to ${source ? source.meta.name : 'the source'}`);
    } catch (e) { say(msg, e.message, true); }
  };

  // A new take on stage starts a new direction: its own keys and path.
  let directed = null;
  store.subscribe(['stage'], ({ stage }) => {
    const id = stage[0]?.meta.id ?? null;
    if (id === null || id === directed) return;
    directed = id;
    if (!source || source.meta.id !== id) { keys = []; drawn = []; renderKeys(); drawPath(); }
  });
}
