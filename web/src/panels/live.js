// The Live panel: one `choreo live` stream run by the studio (/api/live) to a host:port in an
// OSC layout (TouchDesigner, Max, Unity, Blender: docs/live.md). While it runs the panel polls
// its figures (frames/s, drops, the last OSC error) and the σ and temperature sliders act on it.
import * as api from '../api.js';
import { addTab, say } from '../tabs.js';
import { bindModelSelect } from './models.js';

const $ = (id) => document.getElementById(id);

// How often the figures refresh while a stream runs: often enough to watch, cheap for the server.
const kPollMs = 1000;

export function setupLive(ctx) {
  addTab('live', 'Live', `
    <p class="hint">Stream generated dance over OSC to a stage tool (one bundle per frame).</p>
    <label>model <select id="live-model"></select></label>
    <label>to <input id="live-to" type="text" value="127.0.0.1:9000" placeholder="HOST:PORT"></label>
    <label>layout <select id="live-layout">
      <option value="aitoolbox">aitoolbox (TouchDesigner, Max)</option>
      <option value="vmc">vmc (Unity, Unreal, Blender)</option>
      <option value="ram">ram (RAMDanceToolkit)</option></select></label>
    <label>σ <input id="live-sigma" type="range" min="0" max="3" step="0.05" value="0.5"><output id="live-sigma-out">0.50</output></label>
    <label>temperature <input id="live-temp" type="range" min="0" max="2" step="0.05" value="0.1"><output id="live-temp-out">0.10</output></label>
    <button id="live-start">Start</button> <button id="live-stop" disabled>Stop</button>
    <p id="live-figures" class="meta">not streaming</p>
    <p id="live-msg" class="msg"></p>`);
  bindModelSelect(ctx.store, $('live-model'), ['rnn', 'seq-vae']);
  let poll = null;

  function show(s) {
    $('live-start').disabled = false;
    $('live-stop').disabled = !s.running;
    if (!s.running) {
      $('live-figures').textContent = 'not streaming';
      return;
    }
    const error = s.last_error ? ` · last error: ${s.last_error}` : '';
    $('live-figures').textContent = `${s.model} → ${s.to} (${s.layout}) · ${Number(s.fps).toFixed(1)} frames/s · ` +
      `${s.frames_sent} sent · ${s.dropped} dropped · ${s.send_errors} send errors${error}`;
  }

  async function refresh() {
    try { show(await api.liveStatus()); } catch (e) { say($('live-msg'), e.message, true); }
  }
  function polling(on) {
    if (poll) clearInterval(poll);
    poll = on ? setInterval(refresh, kPollMs) : null;
  }

  // A slider moved while streaming: the stream takes it at its next frame.
  async function control(key, input, out) {
    out.value = Number(input.value).toFixed(2);
    if ($('live-stop').disabled) return;
    try { show(await api.liveControls({ [key]: Number(input.value) })); } catch (e) { say($('live-msg'), e.message, true); }
  }
  $('live-sigma').oninput = () => control('sigma', $('live-sigma'), $('live-sigma-out'));
  $('live-temp').oninput = () => control('temperature', $('live-temp'), $('live-temp-out'));

  $('live-start').onclick = async () => {
    try {
      const s = await api.liveStart({
        model_id: Number($('live-model').value) || null,
        to: $('live-to').value.trim(),
        layout: $('live-layout').value,
        sigma: Number($('live-sigma').value),
        temperature: Number($('live-temp').value),
      });
      say($('live-msg'), `streaming to ${s.to}`);
      show(s);
      polling(true);
    } catch (e) { say($('live-msg'), e.message, true); }
  };
  $('live-stop').onclick = async () => {
    try {
      show(await api.liveStop());
      say($('live-msg'), 'stopped');
    } catch (e) { say($('live-msg'), e.message, true); }
    polling(false);
  };
  refresh();
}
