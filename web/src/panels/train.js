// The Train panel: trains a model on the takes ticked in the library (or the one on stage) as
// a background job, with a live progress bar and loss curve from the job's event stream.
import * as api from '../api.js';
import { addTab, say } from '../tabs.js';

const $ = (id) => document.getElementById(id);

export function setupTrain(ctx) {
  addTab('train', 'Train', `
    <p class="hint">Train on the takes ticked in the library.</p>
    <label>family <select id="train-family">
      <option value="pose-ae">pose autoencoder</option>
    </select></label>
    <label>preset <select id="train-preset">
      <option value="quick">quick</option><option value="paper">paper</option>
    </select></label>
    <label>steps <input id="train-steps" type="number" min="1" placeholder="the preset's" title="Empty: the preset's own steps (quick: what trains in minutes on 2 cores)"></label>
    <div class="row"><button id="train-start">Start</button><button id="train-stop" disabled>Stop</button><button id="train-resume" disabled>Resume</button></div>
    <progress id="train-progress" max="1" value="0"></progress>
    <canvas id="loss-curve" width="280" height="120" aria-label="Loss curve"></canvas>
    <p id="train-msg" class="msg"></p>`);
  const { store, status } = ctx;
  let job = null, source = null, losses = [];
  const msg = $('train-msg');
  // The families as the server describes them (GET /api/families); the pose autoencoder stays
  // the first choice, as it trains fastest.
  api.families().then((list) => {
    const select = $('train-family');
    const chosen = select.value;
    select.replaceChildren(...list.map((f) => {
      const o = new Option(f.title, f.name);
      o.title = f.summary;
      return o;
    }));
    select.value = list.some((f) => f.name === chosen) ? chosen : list[0]?.name;
  }).catch((e) => say(msg, e.message, true));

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
    source = api.jobEvents(j.id);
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
    const ids = [...store.state.ticked];
    const current = ctx.currentTake();
    if (!ids.length && current && current.id !== null) ids.push(current.id);
    if (!ids.length) return say(msg, 'Tick takes in the library (or put one on stage) first.', true);
    losses = [];
    try {
      // Empty steps: the preset's own (the quick preset's are what its models were measured at).
      const steps = $('train-steps').value.trim();
      follow(await api.withLoading(status, 'starting training…', api.train({
        take_ids: ids,
        family: $('train-family').value,
        preset: $('train-preset').value,
        ...(steps ? { steps: Number(steps) } : {}),
      })));
    } catch (e) { say(msg, e.message, true); }
  };
  $('train-stop').onclick = async () => {
    if (!job) return;
    try { await api.stopJob(job.id); } catch (e) { say(msg, e.message, true); }
  };
  $('train-resume').onclick = async () => {
    if (!job) return;
    try { follow(await api.resumeJob(job.id)); } catch (e) { say(msg, e.message, true); }
  };
}
