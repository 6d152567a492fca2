// The studio's API from the browser, one function per route: panels call these and never build
// URLs themselves. Every call sends the access token when the page was opened with ?token=
// (needed when the studio listens beyond loopback) and turns an error reply into an Error
// carrying the server's words.
const token = new URLSearchParams(location.search).get('token') || '';

function headers(extra = {}) {
  return token ? { ...extra, Authorization: `Bearer ${token}` } : extra;
}

export function withToken(url) {
  if (!token) return url;
  return url + (url.includes('?') ? '&' : '?') + 'token=' + encodeURIComponent(token);
}

async function check(res) {
  if (res.ok) return res;
  let message = `HTTP ${res.status}`;
  try {
    const body = await res.json();
    if (body && body.error) message = body.error;
  } catch { /* not JSON: keep the status */ }
  const err = new Error(message);
  err.status = res.status;
  throw err;
}

export async function getJson(url) {
  return (await check(await fetch(url, { headers: headers() }))).json();
}

export async function sendJson(method, url, body) {
  const res = await fetch(url, {
    method,
    headers: headers({ 'Content-Type': 'application/json' }),
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  return (await check(res)).json();
}

// The format table (src/motion/formats.h): [{name, extension, label, content_type, description,
// read, write, fitted}], in the order menus show them.
export const listFormats = () => getJson('/api/formats').then((j) => j.formats);
export const listTakes = () => getJson('/api/takes').then((j) => j.takes);
export const listModels = () => getJson('/api/models').then((j) => j.models);
export const takeMeta = (id) => getJson(`/api/takes/${id}`);
export const patchTake = (id, patch) => sendJson('PATCH', `/api/takes/${id}`, patch);
export const deleteTake = (id) => sendJson('DELETE', `/api/takes/${id}`);

// Frames from a binary route as a Float32Array (frames × points × 3, NaN for gaps).
async function binaryFrames(url) {
  const res = await check(await fetch(url, { headers: headers() }));
  const buf = await res.arrayBuffer();
  return {
    frames: Number(res.headers.get('X-Frames')),
    points: Number(res.headers.get('X-Points')),
    data: new Float32Array(buf),
  };
}
export const takeFrames = (id) => binaryFrames(`/api/takes/${id}/frames`);

export async function importFile(file) {
  const form = new FormData();
  form.append('file', file, file.name);
  const res = await fetch('/api/import', { method: 'POST', headers: headers(), body: form });
  return (await check(res)).json().then((j) => j.take);
}

export const download = (id, format, filename, rig = 'source') =>
  saveDownload(`/api/takes/${id}/export?format=${format}&rig=${rig}`, filename);

async function saveDownload(url, filename) {
  const res = await check(await fetch(url, { headers: headers() }));
  saveBlob(await res.blob(), filename);
}

// Hands `blob` to the browser as a download named `filename`.
export function saveBlob(blob, filename) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = filename;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

// Shows `label` in the status bar when the promise takes more than 200 ms.
export async function withLoading(statusEl, label, promise) {
  const timer = setTimeout(() => {
    statusEl.textContent = label;
    statusEl.classList.add('busy');
  }, 200);
  try {
    return await promise;
  } finally {
    clearTimeout(timer);
    if (statusEl.textContent === label) statusEl.textContent = '';
    statusEl.classList.remove('busy');
  }
}

// --- training ---
export const families = () => getJson('/api/families');
export const train = (body) => sendJson('POST', '/api/train', body).then((j) => j.job);
export const listJobs = () => getJson('/api/jobs').then((j) => j.jobs);
export const stopJob = (id) => sendJson('POST', `/api/jobs/${id}/stop`, {}).then((j) => j.job);
export const resumeJob = (id) => sendJson('POST', `/api/jobs/${id}/resume`, {}).then((j) => j.job);
// Server-sent events of a job: `progress` while it runs, `end` with the final job row.
export const jobEvents = (id) => new EventSource(withToken(`/api/jobs/${id}/events`));

// --- generation ---
// A variation the server keeps in memory until it is kept: {vid, name, meta, frames} with
// frames as takeFrames() gives them. The reply's `data` is a plain array of numbers.
// A fill choice sends only the frames around its gaps: `start` is the take frame its first
// frame stands for, `total` the length of the take it is a stretch of.
function loose(v) {
  return { vid: v.vid, name: v.name, meta: v.meta, seed: v.seed, settings: v.settings,
    start: v.data_start ?? 0, total: v.frames,
    frames: { frames: v.data_frames ?? v.frames, points: v.points, data: Float32Array.from(v.data) } };
}
// RNN: continue `take_id`, or dance from the model's own seed frames when take_id is null.
export const generate = (body) => sendJson('POST', '/api/generate', body).then((j) => j.takes);
export const vary = (body) => sendJson('POST', '/api/vary', body)
  .then((j) => ({ start: j.start, variations: j.variations.map(loose) }));
export const sample = (body) => sendJson('POST', '/api/sample', body).then((j) => j.variations.map(loose));
// Directed generation: K choices for the gaps of a take (the rest of it exactly the take's),
// each a variation kept with keepVariation, sent as the frames `shown` ([first, last)) around
// the gaps. Body: {model_id, take_id, gaps: [[S, E]], joints?, keys?: [{frame, joint?, at?}],
// path?: [[seconds, x, z]], count?, seed?, context? (frames shown either side)}.
export const fill = (body) => sendJson('POST', '/api/fill', body)
  .then((j) => ({ gaps: j.gaps, shown: j.shown, choices: j.choices.map(loose) }));
export const keepVariation = (vid) => sendJson('POST', '/api/vary/keep', { vid }).then((j) => j.take);

// --- the pose-AE latent map ---
// {codes: true} adds the latent codes of the mapped poses (and of the take), for t-SNE / UMAP.
export function latentMap(modelId, takeId, { codes = false, points = null } = {}) {
  const q = [];
  if (takeId !== undefined && takeId !== null) q.push(`take_id=${takeId}`);
  if (codes) q.push('codes=1');
  if (points) q.push(`points=${points}`);
  return getJson(`/api/models/${modelId}/latent${q.length ? `?${q.join('&')}` : ''}`);
}
export const latentDecode = (body) => sendJson('POST', '/api/latent/decode', body).then((j) => j.variations.map(loose));
export const latentPerturb = (body) => sendJson('POST', '/api/latent/perturb', body).then((j) => j.variations.map(loose));

// --- pieces (the timeline) ---
export const listPieces = () => getJson('/api/pieces').then((j) => j.pieces);
export const getPiece = (id) => getJson(`/api/pieces/${id}`).then((j) => j.piece);
export const createPiece = (body) => sendJson('POST', '/api/pieces', body).then((j) => j.piece);
export const savePiece = (id, body) => sendJson('PUT', `/api/pieces/${id}`, body).then((j) => j.piece);
export const undoPiece = (id) => sendJson('POST', `/api/pieces/${id}/undo`, {}).then((j) => j.piece);
export const redoPiece = (id) => sendJson('POST', `/api/pieces/${id}/redo`, {}).then((j) => j.piece);
export const pieceAsTake = (id) => sendJson('POST', `/api/pieces/${id}/take`, {}).then((j) => j.take);
// The composed piece as the stage draws it: {meta, frames}.
export async function pieceForStage(id) {
  const [meta, frames] = await Promise.all([getJson(`/api/pieces/${id}/meta`), binaryFrames(`/api/pieces/${id}/frames`)]);
  return { meta, frames };
}
export const downloadPiece = (id, format, filename, rig = 'source') =>
  saveDownload(`/api/pieces/${id}/export?format=${format}&rig=${rig}`, filename);

// --- recordings (WebM videos of the stage) ---
export async function saveRecording(blob, name) {
  const res = await fetch(`/api/recordings?name=${encodeURIComponent(name)}`, {
    method: 'POST', headers: headers({ 'Content-Type': 'video/webm' }), body: blob,
  });
  return (await check(res)).json().then((j) => j.recording);
}
export const listRecordings = () => getJson('/api/recordings').then((j) => j.recordings);
export const downloadRecording = (name) => saveDownload(`/api/recordings/${encodeURIComponent(name)}`, name);
export const deleteRecording = (name) => sendJson('DELETE', `/api/recordings/${encodeURIComponent(name)}`);

// Two takes on a pose AE's latent map, aligned in time: paths, the distance per aligned pair
// and the moments where they differ most.
export const compareTakes = (modelId, a, b) => getJson(`/api/models/${modelId}/compare?a=${a}&b=${b}`);

// The Live panel's stream (/api/live): start to HOST:PORT, figures, σ / temperature, stop.
export const liveStart = (body) => sendJson('POST', '/api/live/start', body);
export const liveStatus = () => getJson('/api/live');
export const liveControls = (body) => sendJson('POST', '/api/live/controls', body);
export const liveStop = () => sendJson('POST', '/api/live/stop', {});
