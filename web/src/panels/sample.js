// The Sample panel: new material without a take to start from. "Sample K phrases" draws K
// phrases from a sequence VAE's prior (within σ, as the paper suggests for natural-looking
// phrases); "Generate from scratch" lets an RNN dance from its own seed frames. Results go into
// the library at once, stand side by side on stage, and go onto the timeline with one click.
import * as api from '../api.js';
import { addTab, say } from '../tabs.js';
import { bindModelSelect } from './models.js';

const $ = (id) => document.getElementById(id);

export function setupSample(ctx) {
  addTab('sample', 'Sample', `
    <p class="hint">Phrases from a sequence VAE's latent space, no take needed.</p>
    <label>model <select id="sample-model"></select></label>
    <label>K <input id="sample-count" type="number" min="1" max="16" value="4"></label>
    <label>σ <input id="sample-sigma" type="number" min="0" max="10" step="0.1" value="1"></label>
    <label>seconds <input id="sample-seconds" type="number" min="0.1" max="300" step="0.5" value="4"></label>
    <button id="sample-run">Sample K phrases</button>
    <p class="hint">Longer than the model's phrase, phrases are chained with seams the model makes.</p>
    <p class="hint">A dance from an LSTM + MDN, started from its own seed frames.</p>
    <label>model <select id="scratch-model"></select></label>
    <label>length <input id="scratch-length" type="number" min="1" max="10000" value="300"></label>
    <label>takes <input id="scratch-count" type="number" min="1" max="16" value="1"></label>
    <button id="scratch-run">Generate from scratch</button>
    <div class="row"><button id="sample-to-timeline" disabled>Add results to timeline</button></div>
    <p id="sample-msg" class="msg"></p>`);
  bindModelSelect(ctx.store, $('sample-model'), ['seq-vae']);
  bindModelSelect(ctx.store, $('scratch-model'), ['rnn']);
  const msg = $('sample-msg');
  let results = [];  // take ids of the last sample or generation

  async function show(takes, what) {
    results = takes.map((t) => t.id);
    await ctx.refresh();
    $('layout').value = 'side';
    ctx.viewer.layout = 'side';
    await ctx.stageTake(results[0]);
    for (const id of results.slice(1)) await ctx.stageTake(id, 'add');
    $('sample-to-timeline').disabled = false;
    say(msg, `${what}: ${takes.map((t) => t.name).join(', ')} (in the library)`);
  }

  $('sample-run').onclick = async () => {
    try {
      const count = Math.max(1, Math.min(16, Number($('sample-count').value) || 1));
      const phrases = await api.withLoading(ctx.status, 'sampling…', api.sample({
        model_id: Number($('sample-model').value) || null,
        count,
        sigma: Number($('sample-sigma').value),
        seconds: Number($('sample-seconds').value) || 4,
      }));
      const kept = [];
      for (const p of phrases) kept.push(await api.keepVariation(p.vid));
      await show(kept, `sampled ${kept.length} phrase(s)`);
    } catch (e) { say(msg, e.message, true); }
  };

  $('scratch-run').onclick = async () => {
    try {
      const takes = await api.withLoading(ctx.status, 'generating…', api.generate({
        model_id: Number($('scratch-model').value) || null,
        take_id: null,
        frames: Number($('scratch-length').value),
        count: Math.max(1, Math.min(16, Number($('scratch-count').value) || 1)),
      }));
      await show(takes, `generated ${takes.length} take(s) from scratch`);
    } catch (e) { say(msg, e.message, true); }
  };

  $('sample-to-timeline').onclick = async () => {
    if (!ctx.addToTimeline) return say(msg, 'no timeline on this page', true);
    await ctx.addToTimeline(results);
    say(msg, `added ${results.length} take(s) to the timeline`);
  };
}
