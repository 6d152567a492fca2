// The Latent map panel: the pose AE's training poses on the PCA plane of their codes, the take
// on stage as a trajectory over them; a path drawn with the mouse is decoded into a dance, and
// the sliders perturb the take on stage (the paper's sinusoidal latent perturbation).
import * as api from '../api.js';
import { addTab, say } from '../tabs.js';
import { bindModelSelect } from './models.js';
import { looseTake } from './stage.js';

const $ = (id) => document.getElementById(id);

export function setupLatent(ctx) {
  const section = addTab('latent', 'Latent map', `
    <p class="hint">Training poses in the pose-AE latent space (PCA to 2-D), dark → light in time. Draw a path to dance it.</p>
    <label>model <select id="latent-model"></select></label>
    <canvas id="latent-map" width="280" height="280" aria-label="Latent map"></canvas>
    <label>amplitude <input id="perturb-amp" type="range" min="0" max="2" step="0.05" value="0.5"></label>
    <label>frequency <input id="perturb-freq" type="range" min="0.1" max="5" step="0.1" value="1"></label>
    <button id="perturb-run">Perturb the take on stage</button>
    <p id="latent-msg" class="msg"></p>`);
  bindModelSelect(ctx.store, $('latent-model'), ['pose-ae']);
  const canvas = $('latent-map');
  const g = canvas.getContext('2d');
  const msg = $('latent-msg');
  let map = null;       // {points: [[x, y]], t: [0..1], take_path: [[x, y]]}
  let path = [];        // drawn, in map coordinates
  let drawing = false;

  const toCanvas = ([x, y]) => [(x + 1) / 2 * canvas.width, (1 - (y + 1) / 2) * canvas.height];
  const toMap = (ev) => {
    const r = canvas.getBoundingClientRect();
    return [((ev.clientX - r.left) / r.width) * 2 - 1, 1 - ((ev.clientY - r.top) / r.height) * 2];
  };

  function draw() {
    g.fillStyle = '#15171a';
    g.fillRect(0, 0, canvas.width, canvas.height);
    if (map) {
      map.points.forEach((p, i) => {
        const [x, y] = toCanvas(p);
        g.fillStyle = `hsl(210, 70%, ${25 + 60 * (map.t[i] ?? 0)}%)`;
        g.fillRect(x - 1, y - 1, 2, 2);
      });
    }
    if (map && map.take_path) {
      // The take on stage, dark to light in time.
      const tp = map.take_path;
      for (let i = 1; i < tp.length; i++) {
        const [x0, y0] = toCanvas(tp[i - 1]), [x1, y1] = toCanvas(tp[i]);
        g.strokeStyle = `hsl(30, 90%, ${20 + 60 * (i / tp.length)}%)`;
        g.lineWidth = 1;
        g.beginPath(); g.moveTo(x0, y0); g.lineTo(x1, y1); g.stroke();
      }
    }
    if (path.length > 1) {
      g.strokeStyle = '#f2c14e';
      g.lineWidth = 2;
      g.beginPath();
      path.forEach((p, i) => { const [x, y] = toCanvas(p); i ? g.lineTo(x, y) : g.moveTo(x, y); });
      g.stroke();
    }
  }

  async function loadMap() {
    const id = Number($('latent-model').value);
    if (!id) { map = null; draw(); return say(msg, 'Train a pose autoencoder to see its latent map.'); }
    try {
      const take = ctx.currentTake();
      const takeId = take && take.id !== null && take.offset === undefined ? take.id : null;
      map = await api.withLoading(ctx.status, 'loading latent map…', api.latentMap(id, takeId));
      say(msg, `${map.points.length} training poses`);
    } catch (e) { map = null; say(msg, e.message, true); }
    draw();
  }

  $('latent-model').onchange = loadMap;
  section.addEventListener('shown', loadMap);

  canvas.addEventListener('pointerdown', (ev) => { drawing = true; path = [toMap(ev)]; canvas.setPointerCapture(ev.pointerId); draw(); });
  canvas.addEventListener('pointermove', (ev) => { if (drawing) { path.push(toMap(ev)); draw(); } });
  canvas.addEventListener('pointerup', async () => {
    if (!drawing) return;
    drawing = false;
    if (path.length < 2) return;
    try {
      const out = await api.withLoading(ctx.status, 'decoding path…', api.latentDecode({
        model_id: Number($('latent-model').value) || null, path, frames: 120,
      }));
      ctx.stageLoose(out.map((v) => looseTake(v, ctx.currentTake() || {})), false);
      say(msg, `decoded a ${out[0].frames.frames}-frame dance from the path`);
    } catch (e) { say(msg, e.message, true); }
  });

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
  draw();
}
