// Record: a WebM video of the stage, made in the browser from the canvas (captureStream and
// MediaRecorder, nothing native), downloaded and kept in the workspace's recordings/ folder.
// The stage plays while it records: the canvas only changes, and so only gives frames, when
// something moves.
import * as api from '../api.js';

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
    } catch (e) { ctx.showError(e); }
  }

  button.onclick = () => (recorder ? recorder.stop() : start());
}
