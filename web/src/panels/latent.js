// The Latent map panel: the pose AE's training poses projected three ways, as the paper's
// Figure 3 compares them: PCA (the server's plane), t-SNE and UMAP (computed here, in a Web
// Worker, from the codes the server sends). The take on stage is drawn over each as a
// trajectory; a path drawn on any map is decoded into a dance (on PCA through the plane, on
// t-SNE / UMAP through the codes of the nearest mapped poses). The sliders perturb the take on
// stage (the paper's sinusoidal latent perturbation).
import * as api from '../api.js';
import { addTab, say } from '../tabs.js';
import { bindModelSelect } from './models.js';
import { looseTake } from './stage.js';

const $ = (id) => document.getElementById(id);
// Poses embedded: tsne-js is exact t-SNE, O(n²) a step (78 s for 600 poses on a 2-core
// machine); UMAP (fast_umap.js) is about linear in the poses and does 20,000 in under 10 s.
const LIMITS = { tsne: 300, umap: 20000 };
const TAKE_ROWS = { tsne: 100, umap: 200 };  // frames of the take on stage embedded with them

// The indices of min(n, rows) rows spread evenly over them.
function every(rows, n) {
  const kept = Math.min(n, rows.length);
  return Array.from({ length: kept }, (_, i) => Math.floor(i * rows.length / kept));
}

export function setupLatent(ctx) {
  const section = addTab('latent', 'Latent map', `
    <p class="hint">Training poses in the pose-AE latent space, dark → light in time; the take on stage in orange. Draw a path on a map to dance it.</p>
    <label>model <select id="latent-model"></select></label>
    <div class="map-title">PCA</div>
    <canvas id="latent-map" class="latent-canvas" data-map="pca" width="280" height="280" aria-label="Latent map (PCA)"></canvas>
    <button id="latent-embed" title="Project the same poses with t-SNE and UMAP (in the background)">Also t-SNE and UMAP</button>
    <div class="map-title">t-SNE <span id="latent-tsne-info" class="meta"></span></div>
    <canvas id="latent-map-tsne" class="latent-canvas" data-map="tsne" width="280" height="200" aria-label="Latent map (t-SNE)"></canvas>
    <div class="map-title">UMAP <span id="latent-umap-info" class="meta"></span></div>
    <canvas id="latent-map-umap" class="latent-canvas" data-map="umap" width="280" height="200" aria-label="Latent map (UMAP)"></canvas>
    <label>amplitude <input id="perturb-amp" type="range" min="0" max="2" step="0.05" value="0.5"></label>
    <label>frequency <input id="perturb-freq" type="range" min="0.1" max="5" step="0.1" value="1"></label>
    <button id="perturb-run">Perturb the take on stage</button>
    <p id="latent-msg" class="msg"></p>`);
  bindModelSelect(ctx.store, $('latent-model'), ['pose-ae']);
  const msg = $('latent-msg');
  let map = null;  // the server's reply: points, t, codes, take_path, take_codes
  // One view per canvas: what it shows (points, their times and codes, the take's path).
  const views = {
    pca: { canvas: $('latent-map'), points: [], t: [], codes: [], takePath: null, path: [] },
    tsne: { canvas: $('latent-map-tsne'), points: [], t: [], codes: [], takePath: null, path: [] },
    umap: { canvas: $('latent-map-umap'), points: [], t: [], codes: [], takePath: null, path: [] },
  };

  const toCanvas = (c, [x, y]) => [(x + 1) / 2 * c.width, (1 - (y + 1) / 2) * c.height];
  const toMap = (c, ev) => {
    const r = c.getBoundingClientRect();
    return [((ev.clientX - r.left) / r.width) * 2 - 1, 1 - ((ev.clientY - r.top) / r.height) * 2];
  };

  function draw(view) {
    const c = view.canvas, g = c.getContext('2d');
    g.fillStyle = '#15171a';
    g.fillRect(0, 0, c.width, c.height);
    view.points.forEach((p, i) => {
      const [x, y] = toCanvas(c, p);
      g.fillStyle = `hsl(210, 70%, ${25 + 60 * (view.t[i] ?? 0)}%)`;
      g.fillRect(x - 1, y - 1, 2, 2);
    });
    const tp = view.takePath;
    if (tp) {
      for (let i = 1; i < tp.length; i++) {
        const [x0, y0] = toCanvas(c, tp[i - 1]), [x1, y1] = toCanvas(c, tp[i]);
        g.strokeStyle = `hsl(30, 90%, ${20 + 60 * (i / tp.length)}%)`;
        g.lineWidth = 1;
        g.beginPath(); g.moveTo(x0, y0); g.lineTo(x1, y1); g.stroke();
      }
    }
    if (view.path.length > 1) {
      g.strokeStyle = '#f2c14e';
      g.lineWidth = 2;
      g.beginPath();
      view.path.forEach((p, i) => { const [x, y] = toCanvas(c, p); i ? g.lineTo(x, y) : g.moveTo(x, y); });
      g.stroke();
    }
  }

  // The catalogued take on stage (not a slice or a loose variation), whose path is drawn.
  function stagedTakeId() {
    const take = ctx.currentTake();
    return take && take.id !== null && take.offset === undefined ? take.id : null;
  }

  async function loadMap() {
    const id = Number($('latent-model').value);
    for (const v of Object.values(views)) Object.assign(v, { points: [], t: [], codes: [], takePath: null, path: [], liftPoints: null });
    for (const m of ['tsne', 'umap']) $(`latent-${m}-info`).textContent = '';
    if (!id) { map = null; Object.values(views).forEach(draw); return say(msg, 'Train a pose autoencoder to see its latent map.'); }
    try {
      map = await api.withLoading(ctx.status, 'loading latent map…', api.latentMap(id, stagedTakeId(), { codes: true }));
      Object.assign(views.pca, { points: map.points, t: map.t, codes: map.codes, takePath: map.take_path || null });
      say(msg, `${map.points.length} training poses`);
    } catch (e) { map = null; say(msg, e.message, true); }
    Object.values(views).forEach(draw);
  }

  // t-SNE / UMAP of a subset of the mapped poses plus the take's frames, in a worker. `src` is
  // the server's reply with up to LIMITS.umap poses' codes (the PCA view keeps its 4000).
  function embed(method, src) {
    const picked = every(src.codes, LIMITS[method]);
    const takeCodes = src.take_codes || [];
    const takePicked = every(takeCodes, TAKE_ROWS[method]);
    const rows = [...picked.map((i) => src.codes[i]), ...takePicked.map((i) => takeCodes[i])];
    const init = [...picked.map((i) => src.points[i]), ...takePicked.map((i) => src.take_path[i])];
    const dims = rows[0].length;
    const flat = new Float32Array(rows.length * dims);
    rows.forEach((r, i) => flat.set(r, i * dims));
    const info = $(`latent-${method}-info`);
    info.textContent = `computing ${rows.length} poses…`;
    return new Promise((resolve) => {
      const worker = new Worker(new URL('../workers/embed.js', import.meta.url), { type: 'module' });
      worker.onmessage = (ev) => {
        if (ev.data.progress !== undefined) {
          info.textContent = `computing ${rows.length} poses… ${Math.round(100 * ev.data.progress)} % of ${ev.data.epochs} epochs`;
          return;
        }
        worker.terminate();
        if (ev.data.error) { info.textContent = ev.data.error; return resolve(null); }
        const pts = ev.data.points;
        Object.assign(views[method], {
          points: pts.slice(0, picked.length),
          t: picked.map((i) => src.t[i]),
          codes: picked.map((i) => src.codes[i]),
          takePath: takePicked.length ? pts.slice(picked.length) : null,
          path: [],
        });
        // The take's frames count as mapped poses too when lifting a drawn path.
        views[method].liftPoints = pts;
        views[method].liftCodes = rows;
        info.textContent = `${rows.length} poses in ${(ev.data.ms / 1000).toFixed(1)} s`;
        draw(views[method]);
        resolve(ev.data);
      };
      worker.postMessage({ method, flat, dims, init: method === 'umap' ? init : null, seed: 1 }, [flat.buffer]);
    });
  }

  $('latent-embed').onclick = async () => {
    if (!map || !map.codes) return say(msg, 'Load a pose autoencoder\'s map first.', true);
    let src = map;
    if (map.poses > map.codes.length) {
      try {
        src = await api.withLoading(ctx.status, 'loading poses…', api.latentMap(map.model_id, stagedTakeId(), { codes: true, points: LIMITS.umap }));
      } catch (e) { return say(msg, e.message, true); }
    }
    // UMAP first: it is the quick one, and exact t-SNE beside it would take half the cores.
    await embed('umap', src);
    await embed('tsne', src);
    say(msg, 'projected with t-SNE and UMAP');
  };

  // The latent code under a point of a t-SNE / UMAP map: the codes of the 4 nearest mapped
  // poses, weighted by inverse distance (these maps have no inverse of their own).
  function liftPoint(view, [x, y]) {
    const pts = view.liftPoints, codes = view.liftCodes;
    const near = pts.map((p, i) => [(p[0] - x) ** 2 + (p[1] - y) ** 2, i]).sort((a, b) => a[0] - b[0]).slice(0, 4);
    const out = new Array(codes[0].length).fill(0);
    let total = 0;
    for (const [d2, i] of near) {
      const w = 1 / (Math.sqrt(d2) + 1e-3);
      total += w;
      codes[i].forEach((v, k) => { out[k] += w * v; });
    }
    return out.map((v) => v / total);
  }

  async function decodeDrawn(name, view) {
    const body = { model_id: Number($('latent-model').value) || null, frames: 120, projection: name };
    if (name === 'pca') body.path = view.path;
    else body.codes = view.path.map((p) => liftPoint(view, p));
    try {
      const out = await api.withLoading(ctx.status, 'decoding path…', api.latentDecode(body));
      ctx.stageLoose(out.map((v) => looseTake(v, ctx.currentTake() || {})), false);
      say(msg, `decoded a ${out[0].frames.frames}-frame dance from the path on the ${name === 'pca' ? 'PCA' : name === 'tsne' ? 't-SNE' : 'UMAP'} map`);
    } catch (e) { say(msg, e.message, true); }
  }

  for (const [name, view] of Object.entries(views)) {
    const c = view.canvas;
    let drawing = false;
    c.addEventListener('pointerdown', (ev) => {
      if (name !== 'pca' && !view.liftPoints) return say(msg, 'Project the poses first ("Also t-SNE and UMAP").', true);
      drawing = true; view.path = [toMap(c, ev)]; c.setPointerCapture(ev.pointerId); draw(view);
    });
    c.addEventListener('pointermove', (ev) => { if (drawing) { view.path.push(toMap(c, ev)); draw(view); } });
    c.addEventListener('pointerup', () => {
      if (!drawing) return;
      drawing = false;
      if (view.path.length >= 2) decodeDrawn(name, view);
    });
  }

  $('latent-model').onchange = loadMap;
  section.addEventListener('shown', loadMap);

  $('perturb-run').onclick = async () => {
    const take = ctx.currentTake();
    if (!take || take.id === null) return say(msg, 'Put a catalogued take on stage first.', true);
    try {
      const out = await api.withLoading(ctx.status, 'perturbing…', api.latentPerturb({
        model_id: Number($('latent-model').value) || null,
        take_id: take.id,
        amplitude: Number($('perturb-amp').value),
        frequency: Number($('perturb-freq').value),
      }));
      ctx.stageLoose(out.map((v) => looseTake(v, take)));
      say(msg, 'perturbed take on stage (ghost)');
    } catch (e) { say(msg, e.message, true); }
  };
  Object.values(views).forEach(draw);
}
