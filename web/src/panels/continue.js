// The Continue panel: an RNN continues the take on stage; the continuation is a new take.
import * as api from '../api.js';
import { addTab, say } from '../tabs.js';
import { bindModelSelect } from './models.js';

const $ = (id) => document.getElementById(id);

export function setupContinue(ctx) {
  addTab('continue', 'Continue', `
    <p class="hint">The RNN continues the take on stage.</p>
    <label>model <select id="continue-model"></select></label>
    <label>seed frames <input id="continue-seed" type="number" min="1" value="30"></label>
    <label>length <input id="continue-length" type="number" min="1" value="120"></label>
    <label>temperature <input id="continue-temp" type="range" min="0" max="2" step="0.05" value="0.1"><output id="continue-temp-out">0.10</output></label>
    <button id="continue-run">Continue</button>
    <p id="continue-msg" class="msg"></p>`);
  bindModelSelect(ctx.store, $('continue-model'), ['rnn']);
  $('continue-temp').oninput = (ev) => { $('continue-temp-out').value = Number(ev.target.value).toFixed(2); };
  $('continue-run').onclick = async () => {
    const take = ctx.currentTake();
    if (!take || take.id === null) return say($('continue-msg'), 'Put a catalogued take on stage first.', true);
    try {
      const takes = await api.withLoading(ctx.status, 'continuing…', api.generate({
        model_id: Number($('continue-model').value) || null,
        take_id: take.id,
        seed_frames: Number($('continue-seed').value),
        frames: Number($('continue-length').value),
        temperature: Number($('continue-temp').value),
      }));
      say($('continue-msg'), `new take ${takes[0].name}`);
      await ctx.refresh();
      await ctx.stageTake(takes[0].id, 'add');
    } catch (e) { say($('continue-msg'), e.message, true); }
  };
}
