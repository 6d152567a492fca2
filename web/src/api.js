// The studio's JSON API from the browser. Every call sends the access token when the page was
// opened with ?token= (needed when the studio listens beyond loopback) and turns an error reply
// into an Error carrying the server's words.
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

export const listTakes = () => getJson('/api/takes').then((j) => j.takes);
export const listModels = () => getJson('/api/models').then((j) => j.models);
export const takeMeta = (id) => getJson(`/api/takes/${id}`);
export const patchTake = (id, patch) => sendJson('PATCH', `/api/takes/${id}`, patch);
export const deleteTake = (id) => sendJson('DELETE', `/api/takes/${id}`);

// Frames as a Float32Array (frames × points × 3, NaN for gaps).
export async function takeFrames(id) {
  const res = await check(await fetch(`/api/takes/${id}/frames`, { headers: headers() }));
  const buf = await res.arrayBuffer();
  return {
    frames: Number(res.headers.get('X-Frames')),
    points: Number(res.headers.get('X-Points')),
    data: new Float32Array(buf),
  };
}

export async function importFile(file) {
  const form = new FormData();
  form.append('file', file, file.name);
  const res = await fetch('/api/import', { method: 'POST', headers: headers(), body: form });
  return (await check(res)).json().then((j) => j.take);
}

export async function download(id, format, filename) {
  const res = await check(await fetch(`/api/takes/${id}/export?format=${format}`, { headers: headers() }));
  const blob = await res.blob();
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
