// The studio page: wires the library, the stage and the tool panels together.
import * as api from './api.js';
import { Viewer } from './viewer.js';
import { setupTools } from './tools.js';

const $ = (id) => document.getElementById(id);
const status = $('status');

const state = {
  takes: [],        // catalogue rows
  models: [],
  stage: [],        // [{meta, frames}] on stage, first = reference
  ticked: new Set(),  // take ids ticked for training
};

const viewer = new Viewer($('canvas'), updateTransport);

function updateTransport() {
  const n = viewer.frameCount;
  const f = Math.min(viewer.frame, Math.max(n - 1, 0));
  $('frame-counter').textContent = `frame ${n ? f + 1 : 0} / ${n}`;
  $('time-counter').textContent = `${(f / viewer.fps).toFixed(2)} s / ${(n / viewer.fps).toFixed(2)} s`;
  $('scrub').max = String(Math.max(n - 1, 0));
  if (document.activeElement !== $('scrub')) $('scrub').value = String(f);
  $('play').textContent = viewer.playing ? 'Pause' : 'Play';
  $('empty-hint').style.display = n ? 'none' : 'flex';
}

function setStatus(text) { status.textContent = text; }

async function loadTake(id) {
  const [meta, frames] = await Promise.all([api.takeMeta(id), api.takeFrames(id)]);
  return { meta, frames };
}

// Puts takes on stage: `mode` 'replace' makes `id` the reference, 'add' adds it as a ghost.
export async function stageTake(id, mode = 'replace') {
  const take = await api.withLoading(status, 'loading take…', loadTake(id));
  if (mode === 'replace') state.stage = [take];
  else if (!state.stage.some((t) => t.meta.id === id)) state.stage.push(take);
  viewer.show(state.stage);
  renderStage();
  renderTakes();
}

// Shows takes that live only in the browser (variations not yet kept): {meta, frames}.
export function stageLoose(takes, keepReference = true) {
  state.stage = keepReference && state.stage.length ? [state.stage[0], ...takes] : takes;
  viewer.show(state.stage);
  renderStage();
}

export function currentTake() { return state.stage.length ? state.stage[0].meta : null; }

function renderStage() {
  const el = $('shown');
  el.replaceChildren();
  state.stage.forEach((t, i) => {
    const chip = document.createElement('span');
    chip.className = 'chip';
    chip.textContent = `${i === 0 ? '●' : '○'} ${t.meta.name}`;
    if (i > 0) {
      const x = document.createElement('button');
      x.textContent = '×';
      x.title = 'Take off stage';
      x.onclick = () => { state.stage.splice(i, 1); viewer.show(state.stage); renderStage(); };
      chip.append(x);
    }
    el.append(chip);
  });
}

function button(label, title, onclick) {
  const b = document.createElement('button');
  b.textContent = label;
  b.title = title;
  b.onclick = onclick;
  return b;
}

function renderTakes() {
  const ul = $('takes');
  ul.replaceChildren();
  const onStage = new Set(state.stage.map((t) => t.meta.id));
  for (const t of state.takes) {
    const li = document.createElement('li');
    li.dataset.id = t.id;
    if (state.stage[0] && state.stage[0].meta.id === t.id) li.classList.add('current');
    const tick = document.createElement('input');
    tick.type = 'checkbox';
    tick.title = 'Use for training';
    tick.checked = state.ticked.has(t.id);
    tick.onchange = () => (tick.checked ? state.ticked.add(t.id) : state.ticked.delete(t.id));
    const name = document.createElement('span');
    name.className = 'take-name';
    name.textContent = `${t.favourite ? '★ ' : ''}${t.name}`;
    name.title = 'Show on stage';
    name.onclick = () => stageTake(t.id).catch(showError);
    const meta = document.createElement('div');
    meta.className = 'meta';
    meta.textContent = `${t.kind} · ${t.format} · ${t.frames} frames · ${t.points} points · ${t.fps} fps · ${(t.duration || 0).toFixed(1)} s`
      + (t.notes ? ` · ${t.notes}` : '');
    const actions = document.createElement('div');
    actions.className = 'actions';
    const fmt = document.createElement('select');
    fmt.setAttribute('aria-label', 'Export format');
    for (const f of ['npy', 'json', 'c3d', 'csv', 'bvh']) fmt.append(new Option(f, f));
    actions.append(
      button('View', 'Show as the reference', () => stageTake(t.id).catch(showError)),
      button(onStage.has(t.id) ? 'On stage' : 'Compare', 'Add beside / over the reference',
        () => stageTake(t.id, 'add').catch(showError)),
      button(t.favourite ? 'Unstar' : 'Star', 'Favourite', () => patch(t.id, { favourite: !t.favourite })),
      button('Rename', 'Rename', () => {
        const n = prompt('New name', t.name);
        if (n && n !== t.name) patch(t.id, { name: n });
      }),
      button('Notes', 'Edit notes', () => {
        const n = prompt('Notes', t.notes);
        if (n !== null) patch(t.id, { notes: n });
      }),
      fmt,
      button('Export', 'Download in the chosen format', () =>
        api.withLoading(status, 'exporting…', api.download(t.id, fmt.value, `${t.name}.${fmt.value}`)).catch(showError)),
      button('Delete', 'Delete this take (asks first)', async () => {
        if (!confirm(`Delete take "${t.name}"? Its file is removed from the workspace.`)) return;
        await api.deleteTake(t.id).catch(showError);
        state.stage = state.stage.filter((s) => s.meta.id !== t.id);
        viewer.show(state.stage);
        renderStage();
        refresh();
      }),
    );
    li.append(tick, ' ', name, meta, actions);
    ul.append(li);
  }
}

function renderModels() {
  const ul = $('models');
  ul.replaceChildren();
  if (!state.models.length) {
    const li = document.createElement('li');
    li.className = 'meta';
    li.textContent = 'No models yet: train one in the Train panel.';
    ul.append(li);
  }
  for (const m of state.models) {
    const li = document.createElement('li');
    li.innerHTML = '';
    const name = document.createElement('span');
    name.className = 'take-name';
    name.textContent = m.name;
    const meta = document.createElement('div');
    meta.className = 'meta';
    const loss = m.metrics && m.metrics.best_val_loss !== undefined ? ` · best val ${Number(m.metrics.best_val_loss).toFixed(4)}` : '';
    meta.textContent = `${m.family} · trained on ${m.trained_from.length} take(s) · ${m.created}${loss}`;
    li.append(name, meta);
    ul.append(li);
  }
  for (const sel of document.querySelectorAll('.model-select')) {
    const families = sel.dataset.family.split(',');
    const keep = sel.value;
    sel.replaceChildren();
    for (const m of state.models.filter((x) => families.includes(x.family))) sel.append(new Option(`${m.name} (${m.family})`, m.id));
    if (!sel.options.length) sel.append(new Option('(no model of this kind)', ''));
    if ([...sel.options].some((o) => o.value === keep)) sel.value = keep;
  }
}

async function patch(id, body) {
  try {
    await api.patchTake(id, body);
    await refresh();
  } catch (e) { showError(e); }
}

function showError(e) {
  setStatus(`error: ${e.message}`);
  console.error(e);
}

export async function refresh() {
  const [takes, models] = await Promise.all([api.listTakes(), api.listModels()]);
  state.takes = takes;
  state.models = models;
  renderTakes();
  renderModels();
}

async function importFiles(files) {
  const errors = [];
  for (const file of files) {
    try {
      const take = await api.withLoading(status, `importing ${file.name}…`, api.importFile(file));
      await refresh();
      await stageTake(take.id);
      setStatus(`imported ${take.name}`);
    } catch (e) {
      // Reader messages already start with the file name.
      errors.push(e.message.startsWith(file.name) ? e.message : `${file.name}: ${e.message}`);
    }
  }
  $('import-error').textContent = errors.join('\n');
}

// --- library: drop / pick ---
const drop = $('drop');
$('file-input').onchange = (ev) => { importFiles([...ev.target.files]); ev.target.value = ''; };
drop.addEventListener('dragover', (ev) => { ev.preventDefault(); drop.classList.add('over'); });
drop.addEventListener('dragleave', () => drop.classList.remove('over'));
drop.addEventListener('drop', (ev) => {
  ev.preventDefault();
  drop.classList.remove('over');
  importFiles([...ev.dataTransfer.files]);
});
drop.addEventListener('keydown', (ev) => { if (ev.key === 'Enter') $('file-input').click(); });

// --- transport ---
$('play').onclick = () => viewer.toggle();
$('step-back').onclick = () => viewer.step(-1);
$('step-fwd').onclick = () => viewer.step(1);
$('scrub').oninput = (ev) => { viewer.playing = false; viewer.seek(Number(ev.target.value)); };
$('speed').onchange = (ev) => { viewer.speed = Number(ev.target.value); };
$('loop').onchange = (ev) => { viewer.loop = ev.target.checked; };
$('layout').onchange = (ev) => viewer.setLayout(ev.target.value);

document.addEventListener('keydown', (ev) => {
  const t = ev.target;
  if (t instanceof HTMLInputElement && t.type !== 'range' && t.type !== 'checkbox') return;
  if (t instanceof HTMLSelectElement || t instanceof HTMLTextAreaElement) return;
  if (ev.code === 'Space') { ev.preventDefault(); viewer.toggle(); }
  else if (ev.key === 'ArrowRight') { ev.preventDefault(); viewer.step(ev.shiftKey ? 10 : 1); }
  else if (ev.key === 'ArrowLeft') { ev.preventDefault(); viewer.step(ev.shiftKey ? -10 : -1); }
});

// --- tabs ---
for (const b of document.querySelectorAll('#tabs button')) {
  b.onclick = () => {
    for (const x of document.querySelectorAll('#tabs button')) x.classList.toggle('active', x === b);
    for (const s of document.querySelectorAll('.tab')) s.classList.toggle('active', s.id === `tab-${b.dataset.tab}`);
  };
}

setupTools({ state, viewer, status, stageTake, stageLoose, currentTake, refresh });

window.choreoStudio = { viewer, state, refresh };  // for the browser tests and the console
refresh().then(() => {
  updateTransport();
  if (state.takes.length) return stageTake(state.takes[state.takes.length - 1].id);
}).catch(showError);
