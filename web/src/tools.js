// The tool panels that need a trained model: Train, Continue, Vary and the Latent map. Each
// calls the studio API and shows the server's own words when it refuses (e.g. 501 while this
// build has no generation library).
import * as api from './api.js';

const $ = (id) => document.getElementById(id);

function say(el, text, isError = false) {
  el.textContent = text;
  el.classList.toggle('error', isError);
}

// A take that lives only in the browser: the server's variation reply → {meta, frames}.
function looseTake(v, like) {
  const data = new Float32Array(v.data);
  const meta = { ...like, ...v.meta, id: null, name: v.name, frames: v.frames, points: v.points };
  return { meta, frames: { frames: v.frames, points: v.points, data }, vid: v.vid };
}

export function setupTools(ctx) {
  const { state, status } = ctx;
  setupTrain(ctx);

  // --- Continue ---
  $('continue-temp').oninput = (ev) => { $('continue-temp-out').value = Number(ev.target.value).toFixed(2); };
  $('continue-run').onclick = async () => {
    const take = ctx.currentTake();
    if (!take) return say($('continue-msg'), 'Put a take on stage first.', true);
    try {
      const reply = await api.withLoading(status, 'continuing…', api.sendJson('POST', '/api/generate', {
        model_id: Number($('continue-model').value) || null,
        take_id: take.id,
        seed_frames: Number($('continue-seed').value),
        frames: Number($('continue-length').value),
        temperature: Number($('continue-temp').value),
      }));
      say($('continue-msg'), `new take ${reply.take.name}`);
      await ctx.refresh();
      await ctx.stageTake(reply.take.id, 'add');
    } catch (e) { say($('continue-msg'), e.message, true); }
  };

  // --- Vary: a new variation every time the σ slider is let go ---
  let lastVariations = [];
  $('vary-sigma').oninput = (ev) => { $('vary-sigma-out').value = Number(ev.target.value).toFixed(2); };
  async function vary(count) {
    const take = ctx.currentTake();
    if (!take || take.id === null) return say($('vary-msg'), 'Put a catalogued take on stage first.', true);
    const started = performance.now();
    const ref = state.stage[0];
    // The same phrase while the slider moves: a reference slice remembers where it began.
    const start = take.offset !== undefined ? take.offset : ctx.viewer.frame;
    try {
      const reply = await api.sendJson('POST', '/api/vary', {
        model_id: Number($('vary-model').value) || null,
        take_id: take.id,
        sigma: Number($('vary-sigma').value),
        start,
        count,
      });
      lastVariations = reply.variations.map((v) => looseTake(v, take));
      const n = lastVariations[0].frames.frames, P = ref.frames.points;
      const from = take.offset !== undefined ? 0 : reply.start;
      const slice = {
        meta: { ...take, offset: reply.start, name: `${take.name.replace(/ \[.*\]$/, '')} [${reply.start}…${reply.start + n}]` },
        frames: { frames: n, points: P, data: ref.frames.data.slice(from * P * 3, (from + n) * P * 3) },
      };
      ctx.stageLoose([slice, ...lastVariations], false);
      $('vary-keep').disabled = false;
      await new Promise((r) => requestAnimationFrame(() => r()));  // drawn, not just received
      const ms = performance.now() - started;
      say($('vary-msg'), `${lastVariations.length} variation(s) at σ = ${Number($('vary-sigma').value).toFixed(2)} in ${ms.toFixed(0)} ms`);
      window.dispatchEvent(new CustomEvent('choreo:varied', { detail: { ms } }));
    } catch (e) { say($('vary-msg'), e.message, true); }
  }
  $('vary-sigma').onchange = () => vary(1);
  $('vary-grid').onclick = () => {
    $('layout').value = 'side';
    ctx.viewer.layout = 'side';
    vary(Math.max(1, Math.min(16, Number($('vary-count').value) || 4)));
  };
  $('vary-keep').onclick = async () => {
    try {
      const kept = [];
      for (const v of lastVariations) kept.push((await api.sendJson('POST', '/api/vary/keep', { vid: v.vid })).take);
      $('vary-keep').disabled = true;
      await ctx.refresh();  // the library lists the kept takes before we say so
      say($('vary-msg'), `kept ${kept.map((t) => t.name).join(', ')}`);
    } catch (e) { say($('vary-msg'), e.message, true); }
  };

  setupLatent(ctx, looseTake);
}

function setupTrain(ctx) {
  const { state, status } = ctx;
  let job = null, source = null, losses = [];
  const msg = $('train-msg');

  function drawLoss() {
    const c = $('loss-curve'), g = c.getContext('2d');
    g.clearRect(0, 0, c.width, c.height);
    if (losses.length < 2) return;
    const lo = Math.min(...losses), hi = Math.max(...losses);
    g.strokeStyle = '#5fb3f9';
    g.beginPath();
    losses.forEach((l, i) => {
      const x = (i / (losses.length - 1)) * (c.width - 4) + 2;
      const y = c.height - 4 - ((l - lo) / (hi - lo || 1)) * (c.height - 8);
      i ? g.lineTo(x, y) : g.moveTo(x, y);
    });
    g.stroke();
  }

  function follow(j) {
    job = j;
    source?.close();
    source = new EventSource(api.withToken(`/api/jobs/${j.id}/events`));
    $('train-stop').disabled = false;
    $('train-resume').disabled = true;
    source.addEventListener('progress', (ev) => {
      const p = JSON.parse(ev.data);
      if (p.total_steps) $('train-progress').value = p.step / p.total_steps;
      losses.push(p.loss);
      drawLoss();
      say(msg, `step ${p.step} / ${p.total_steps} · loss ${Number(p.loss).toFixed(4)}`);
    });
    source.addEventListener('end', (ev) => {
      const j2 = JSON.parse(ev.data);
      source.close();
      $('train-stop').disabled = true;
      $('train-resume').disabled = j2.status !== 'stopped';
      say(msg, `${j2.status}${j2.message ? ': ' + j2.message : ''}`, j2.status === 'failed');
      ctx.refresh();
    });
    source.onerror = () => { if (source.readyState === EventSource.CLOSED) $('train-stop').disabled = true; };
  }

  $('train-start').onclick = async () => {
    const ids = [...state.ticked];
    if (!ids.length && ctx.currentTake()) ids.push(ctx.currentTake().id);
    if (!ids.length) return say(msg, 'Tick takes in the library (or put one on stage) first.', true);
    losses = [];
    try {
      const reply = await api.withLoading(status, 'starting training…', api.sendJson('POST', '/api/train', {
        take_ids: ids,
        family: $('train-family').value,
        preset: $('train-preset').value,
        steps: Number($('train-steps').value),
      }));
      follow(reply.job);
    } catch (e) { say(msg, e.message, true); }
  };
  $('train-stop').onclick = async () => {
    if (!job) return;
    try { await api.sendJson('POST', `/api/jobs/${job.id}/stop`, {}); } catch (e) { say(msg, e.message, true); }
  };
  $('train-resume').onclick = async () => {
    if (!job) return;
    try { follow((await api.sendJson('POST', `/api/jobs/${job.id}/resume`, {})).job); } catch (e) { say(msg, e.message, true); }
  };
}

function setupLatent(ctx, looseTake) {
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
        const l = 25 + 60 * (map.t[i] ?? 0);
        g.fillStyle = `hsl(210, 70%, ${l}%)`;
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
      const q = take && take.id !== null && take.offset === undefined ? `?take_id=${take.id}` : '';
      map = await api.withLoading(ctx.status, 'loading latent map…', api.getJson(`/api/models/${id}/latent${q}`));
      say(msg, `${map.points.length} training poses`);
    } catch (e) { map = null; say(msg, e.message, true); }
    draw();
  }

  $('latent-model').onchange = loadMap;
  document.querySelector('#tabs button[data-tab="latent"]').addEventListener('click', loadMap);

  canvas.addEventListener('pointerdown', (ev) => { drawing = true; path = [toMap(ev)]; canvas.setPointerCapture(ev.pointerId); draw(); });
  canvas.addEventListener('pointermove', (ev) => { if (drawing) { path.push(toMap(ev)); draw(); } });
  canvas.addEventListener('pointerup', async () => {
    if (!drawing) return;
    drawing = false;
    if (path.length < 2) return;
    try {
      const reply = await api.withLoading(ctx.status, 'decoding path…', api.sendJson('POST', '/api/latent/decode', {
        model_id: Number($('latent-model').value) || null, path, frames: 120,
      }));
      ctx.stageLoose(reply.variations.map((v) => looseTake(v, ctx.currentTake() || {})), false);
      say(msg, `decoded a ${reply.variations[0].frames}-frame dance from the path`);
    } catch (e) { say(msg, e.message, true); }
  });

  $('perturb-run').onclick = async () => {
    const take = ctx.currentTake();
    if (!take || take.id === null) return say(msg, 'Put a catalogued take on stage first.', true);
    try {
      const reply = await api.withLoading(ctx.status, 'perturbing…', api.sendJson('POST', '/api/latent/perturb', {
        model_id: Number($('latent-model').value) || null,
        take_id: take.id,
        amplitude: Number($('perturb-amp').value),
        frequency: Number($('perturb-freq').value),
      }));
      ctx.stageLoose(reply.variations.map((v) => looseTake(v, take)));
      say(msg, 'perturbed take on stage (ghost)');
    } catch (e) { say(msg, e.message, true); }
  };
  draw();
}
