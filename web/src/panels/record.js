// Record: a WebM video of the stage, made in the browser from the canvas (captureStream and
// MediaRecorder, nothing native), downloaded and kept in the workspace's recordings/ folder;
// the Recordings tab lists what is kept there, to download again or delete.
// The stage plays while it records: the canvas only changes, and so only gives frames, when
// something moves.
import * as api from '../api.js';
import { addTab, say } from '../tabs.js';

const $ = (id) => document.getElementById(id);

export function setupRecord(ctx) {
  const button = document.createElement('button');
  button.id = 'record';
  button.textContent = '● Record';
  button.title = 'Record the stage as a WebM video (kept in the workspace and downloaded)';
  $('transport').append(button);
  let recorder = null;

  function start() {
    if (!window.MediaRecorder || !HTMLCanvasElement.prototype.captureStream)
      return ctx.showError(new Error('this browser cannot record a canvas (no MediaRecorder)'));
    const type = ['video/webm;codecs=vp9', 'video/webm;codecs=vp8', 'video/webm'].find((t) => MediaRecorder.isTypeSupported(t));
    if (!type) return ctx.showError(new Error('this browser cannot record WebM video'));
    const chunks = [];
    recorder = new MediaRecorder($('canvas').captureStream(30), { mimeType: type });
    recorder.ondataavailable = (ev) => { if (ev.data.size) chunks.push(ev.data); };
    recorder.onstop = () => finish(new Blob(chunks, { type: 'video/webm' }));
    recorder.start(250);  // a chunk every 250 ms, so a short recording is not empty
    if (!ctx.viewer.playing) ctx.viewer.toggle();
    button.textContent = '■ Stop';
    button.classList.add('recording');
    ctx.setStatus('recording the stage…');
  }

  async function finish(blob) {
    recorder = null;
    button.textContent = '● Record';
    button.classList.remove('recording');
    const take = ctx.currentTake();
    const name = take ? take.name.replace(/ \[.*\]$/, '') : 'stage';
    try {
      const rec = await api.withLoading(ctx.status, 'saving the recording…', api.saveRecording(blob, name));
      api.saveBlob(blob, rec.name);
      ctx.setStatus(`recorded ${rec.name} (${(rec.bytes / 1024).toFixed(0)} kB, in the workspace's recordings/)`);
      listKept();
    } catch (e) { ctx.showError(e); }
  }

  // --- the recordings kept in the workspace ---
  const section = addTab('recordings', 'Recordings', `
    <p class="hint">WebM videos of the stage kept in the workspace's recordings/ folder.</p>
    <ul id="recordings" class="recordings"></ul>
    <p id="recordings-msg" class="msg"></p>`);
  const msg = $('recordings-msg');
  async function listKept() {
    let list;
    try { list = await api.listRecordings(); } catch (e) { return say(msg, e.message, true); }
    const rows = list.map((r) => {
      const li = document.createElement('li');
      li.dataset.name = r.name;
      const name = document.createElement('span');
      name.textContent = `${r.name} · ${(r.bytes / 1024).toFixed(0)} kB`;
      const get = document.createElement('button');
      get.textContent = 'Download';
      get.onclick = () => api.downloadRecording(r.name).catch((e) => say(msg, e.message, true));
      const del = document.createElement('button');
      del.textContent = 'Delete';
      del.onclick = async () => {
        if (!confirm(`Delete the recording ${r.name}?`)) return;
        // The list is refreshed first: an empty list says "No recordings yet", which would
        // otherwise replace the confirmation at once.
        try { await api.deleteRecording(r.name); await listKept(); say(msg, `deleted ${r.name}`); } catch (e) { say(msg, e.message, true); }
      };
      li.append(name, ' ', get, ' ', del);
      return li;
    });
    $('recordings').replaceChildren(...rows);
    if (!rows.length) say(msg, 'No recordings yet: press ● Record under the stage.');
  }
  section.addEventListener('shown', listKept);

  button.onclick = () => (recorder ? recorder.stop() : start());
}
