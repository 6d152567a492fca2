// The Vary panel: sequence-VAE variations of the phrase on stage, a new one each time the σ
// slider is let go; "Grid of K" lays K out side by side and Keep stores them as takes. A body
// region varies only those joints; the rest stays the take's own.
import * as api from '../api.js';
import { addTab, say } from '../tabs.js';
import { bindModelSelect } from './models.js';
import { looseTake } from './stage.js';
import { bindRegionSelect } from '../regions.js';

const $ = (id) => document.getElementById(id);

export function setupVary(ctx) {
  addTab('vary', 'Vary', `
    <p class="hint">Variations of the take on stage; a new one each time the slider is let go.</p>
    <label>model <select id="vary-model"></select></label>
    <label>body <select id="vary-joints" aria-label="Body region"></select></label>
    <label>σ <input id="vary-sigma" type="range" min="0" max="4" step="0.05" value="1"><output id="vary-sigma-out">1.00</output></label>
    <label>grid K <input id="vary-count" type="number" min="1" max="16" value="4"></label>
    <div class="row"><button id="vary-grid">Grid of K</button><button id="vary-keep" disabled>Keep</button></div>
    <p id="vary-msg" class="msg"></p>`);
  bindModelSelect(ctx.store, $('vary-model'), ['seq-vae']);
  bindRegionSelect(ctx.store, $('vary-joints'));
  const { store } = ctx;
  let lastVariations = [];

  $('vary-sigma').oninput = (ev) => { $('vary-sigma-out').value = Number(ev.target.value).toFixed(2); };
  async function vary(count) {
    const take = ctx.currentTake();
    if (!take || take.id === null) return say($('vary-msg'), 'Put a catalogued take on stage first.', true);
    const started = performance.now();
    const ref = store.state.stage[0];
    // The same phrase while the slider moves: a reference slice remembers where it began.
    const start = take.offset !== undefined ? take.offset : ctx.viewer.frame;
    try {
      const reply = await api.vary({
        model_id: Number($('vary-model').value) || null,
        take_id: take.id,
        sigma: Number($('vary-sigma').value),
        start,
        count,
        joints: $('vary-joints').value || undefined,
      });
      const received = performance.now();
      lastVariations = reply.variations.map((v) => looseTake(v, take));
      const n = lastVariations[0].frames.frames, P = ref.frames.points;
      const from = take.offset !== undefined ? 0 : reply.start;
      const slice = {
        meta: { ...take, offset: reply.start, name: `${take.name.replace(/ \[.*\]$/, '')} [${reply.start}…${reply.start + n}]` },
        frames: { frames: n, points: P, data: ref.frames.data.slice(from * P * 3, (from + n) * P * 3) },
      };
      ctx.stageLoose([slice, ...lastVariations], false);
      $('vary-keep').disabled = false;
      const staged = performance.now();
      await ctx.viewer.nextFrameDrawn();  // drawn, not just received
      const ms = performance.now() - started;
      const region = $('vary-joints').value;
      say($('vary-msg'), `${lastVariations.length} variation(s) at σ = ${Number($('vary-sigma').value).toFixed(2)}${region ? ` of the ${region}` : ''} in ${ms.toFixed(0)} ms`);
      window.dispatchEvent(new CustomEvent('choreo:varied', {
        detail: { ms, requestMs: received - started, stageMs: staged - received, drawMs: performance.now() - staged },
      }));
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
      for (const v of lastVariations) kept.push(await api.keepVariation(v.vid));
      $('vary-keep').disabled = true;
      await ctx.refresh();  // the library lists the kept takes before we say so
      say($('vary-msg'), `kept ${kept.map((t) => t.name).join(', ')}`);
    } catch (e) { say($('vary-msg'), e.message, true); }
  };
}
