// The Compare panel: two dancers (two takes) in one pose-AE latent map, their per-frame
// distance after time warping, and the three moments they differ most, marked on both paths;
// a moment's button shows both takes on stage at that point of the first.
import * as api from '../api.js';
import { addTab, say } from '../tabs.js';
import { bindModelSelect } from './models.js';

const $ = (id) => document.getElementById(id);
const COLOUR_A = '#f2c14e', COLOUR_B = '#5fb3f9';

export function setupCompare(ctx) {
  addTab('compare', 'Compare', `
    <p class="hint">Two takes on one pose-AE latent map; the curve is their distance after time warping (DTW).</p>
    <label>model <select id="compare-model"></select></label>
    <label>take A <select id="compare-a"></select></label>
    <label>take B <select id="compare-b"></select></label>
    <button id="compare-run">Compare</button>
    <canvas id="compare-map" width="280" height="220" aria-label="Both trajectories"></canvas>
    <canvas id="compare-curve" width="280" height="90" aria-label="Distance after alignment"></canvas>
    <div id="compare-moments" class="moments"></div>
    <p id="compare-msg" class="msg"></p>`);
  bindModelSelect(ctx.store, $('compare-model'), ['pose-ae']);
  const msg = $('compare-msg');
  let background = null;  // the model's training poses, drawn faintly

  ctx.store.subscribe(['takes'], ({ takes }) => {
    for (const [id, fallback] of [['compare-a', 0], ['compare-b', 1]]) {
      const sel = $(id), keep = sel.value;
      sel.replaceChildren(...takes.map((t) => new Option(t.name, String(t.id))));
      if ([...sel.options].some((o) => o.value === keep)) sel.value = keep;
      else if (takes[fallback]) sel.value = String(takes[fallback].id);
    }
  });

  const toCanvas = (c, [x, y]) => [(x + 1) / 2 * c.width, (1 - (y + 1) / 2) * c.height];

  function drawMap(result) {
    const c = $('compare-map'), g = c.getContext('2d');
    g.fillStyle = '#15171a';
    g.fillRect(0, 0, c.width, c.height);
    g.fillStyle = '#2c3a4a';
    for (const p of background?.points || []) { const [x, y] = toCanvas(c, p); g.fillRect(x, y, 1.5, 1.5); }
    for (const [side, colour] of [['a', COLOUR_A], ['b', COLOUR_B]]) {
      g.strokeStyle = colour;
      g.lineWidth = 1.5;
      g.beginPath();
      result[side].path.forEach((p, i) => { const [x, y] = toCanvas(c, p); i ? g.lineTo(x, y) : g.moveTo(x, y); });
      g.stroke();
    }
    // Each moment: a ring on both paths, joined, so the two poses that differ are seen together.
    g.strokeStyle = '#f78154';
    g.fillStyle = '#f78154';
    result.moments.forEach((m, k) => {
      const pa = toCanvas(c, result.a.path[m.a_frame]), pb = toCanvas(c, result.b.path[m.b_frame]);
      g.beginPath(); g.moveTo(...pa); g.lineTo(...pb); g.stroke();
      for (const p of [pa, pb]) { g.beginPath(); g.arc(p[0], p[1], 4, 0, 2 * Math.PI); g.stroke(); }
      g.fillText(String(k + 1), pa[0] + 5, pa[1] - 5);
    });
  }

  function drawCurve(result) {
    const c = $('compare-curve'), g = c.getContext('2d');
    g.fillStyle = '#15171a';
    g.fillRect(0, 0, c.width, c.height);
    const d = result.distance, hi = Math.max(...d, 1e-6);
    const x = (k) => (k / Math.max(d.length - 1, 1)) * (c.width - 4) + 2;
    const y = (v) => c.height - 4 - (v / hi) * (c.height - 12);
    g.strokeStyle = '#bbb';
    g.beginPath();
    d.forEach((v, k) => (k ? g.lineTo(x(k), y(v)) : g.moveTo(x(k), y(v))));
    g.stroke();
    g.fillStyle = '#f78154';
    result.moments.forEach((m, k) => {
      g.beginPath(); g.arc(x(m.step), y(m.distance), 3, 0, 2 * Math.PI); g.fill();
      g.fillText(String(k + 1), x(m.step) + 4, y(m.distance) + 3);
    });
  }

  function listMoments(result) {
    const el = $('compare-moments');
    el.replaceChildren();
    result.moments.forEach((m, k) => {
      const b = document.createElement('button');
      b.textContent = `${k + 1}: A frame ${m.a_frame} ↔ B frame ${m.b_frame} (${m.distance.toFixed(2)})`;
      b.title = 'Show both takes on stage at this frame of A';
      b.onclick = async () => {
        await ctx.stageTake(result.a.take_id);
        await ctx.stageTake(result.b.take_id, 'add');
        ctx.viewer.playing = false;
        ctx.viewer.seek(m.a_frame);
      };
      el.append(b);
    });
  }

  $('compare-run').onclick = async () => {
    const model = Number($('compare-model').value);
    if (!model) return say(msg, 'Train a pose autoencoder to compare takes on its latent map.', true);
    try {
      const [map, result] = await api.withLoading(ctx.status, 'comparing…', Promise.all([
        api.latentMap(model), api.compareTakes(model, $('compare-a').value, $('compare-b').value)]));
      background = map;
      drawMap(result);
      drawCurve(result);
      listMoments(result);
      say(msg, `${result.a.name} and ${result.b.name}: ${result.pairs.length} aligned frame pairs, mean distance ${result.mean_distance.toFixed(3)}`);
    } catch (e) { say(msg, e.message, true); }
  };
}
