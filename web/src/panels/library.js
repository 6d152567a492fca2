// The Library: importing files, and the takes as a list that stays usable at a few hundred:
// search by name or notes, filter by kind, model and star, and one menu of actions per take
// (other panels add theirs to ctx.takeActions). Rows are built once per catalogue change and
// filtering only hides rows, so typing in the search box does not rebuild the list.
import * as api from '../api.js';

// The drag data type of a take dragged from the library.
export const TAKE_DRAG = 'application/x-choreo-take';
const $ = (id) => document.getElementById(id);
// A GLB for a character rigged in another tool: joint names and T-pose of that rig.
export const EXPORT_RIGS = [['mixamo', 'Mixamo'], ['vrm', 'VRM'], ['ue5', 'UE5 Manny']];
const KEPT_KINDS = new Set(['vary', 'sample', 'latent-path', 'perturb', 'fill']);  // variations kept by hand

// imported | generated | kept: what the choreographer filters by.
export function libraryKind(t) {
  if (t.kind === 'imported') return 'imported';
  return KEPT_KINDS.has(t.settings && t.settings.kind) ? 'kept' : 'generated';
}

export function setupLibrary(ctx) {
  const { store, status } = ctx;
  const ul = $('takes');
  const rows = new Map();  // take id -> {li, take, key}
  const filters = { text: '', kind: '', model: '', starred: false };

  // --- the filter bar ---
  const bar = document.createElement('div');
  bar.id = 'library-filter';
  bar.innerHTML = `
    <input id="take-search" type="search" placeholder="search names and notes" aria-label="Search takes">
    <div class="row">
      <select id="take-kind" aria-label="Kind"><option value="">any kind</option><option>imported</option><option>generated</option><option>kept</option></select>
      <select id="take-model" aria-label="Model"><option value="">any model</option></select>
      <label class="inline"><input id="take-starred" type="checkbox"> ★ only</label>
    </div>
    <p id="take-count" class="meta"></p>`;
  ul.before(bar);
  $('take-search').oninput = (ev) => { filters.text = ev.target.value.trim().toLowerCase(); applyFilter(); };
  $('take-kind').onchange = (ev) => { filters.kind = ev.target.value; applyFilter(); };
  $('take-model').onchange = (ev) => { filters.model = ev.target.value; applyFilter(); };
  $('take-starred').onchange = (ev) => { filters.starred = ev.target.checked; applyFilter(); };

  function matches(t) {
    if (filters.starred && !t.favourite) return false;
    if (filters.kind && libraryKind(t) !== filters.kind) return false;
    if (filters.model && String(t.model_id ?? '') !== filters.model) return false;
    if (filters.text && !`${t.name}\n${t.notes || ''}`.toLowerCase().includes(filters.text)) return false;
    return true;
  }

  function applyFilter() {
    const started = performance.now();
    let shown = 0;
    for (const { li, take } of rows.values()) {
      const ok = matches(take);
      if (li.hidden === ok) li.hidden = !ok;
      shown += ok;
    }
    $('take-count').textContent = shown === rows.size ? `${rows.size} takes` : `${shown} of ${rows.size} takes`;
    window.dispatchEvent(new CustomEvent('choreo:filtered', { detail: { ms: performance.now() - started, shown } }));
  }

  // --- one take's row ---
  function buildRow(t) {
    const li = document.createElement('li');
    li.dataset.id = t.id;
    // Dragged onto the timeline's track (panels/timeline.js) to place the take there.
    li.draggable = true;
    li.addEventListener('dragstart', (ev) => {
      ev.dataTransfer.setData(TAKE_DRAG, String(t.id));
      ev.dataTransfer.effectAllowed = 'copy';
    });
    const tick = document.createElement('input');
    tick.type = 'checkbox';
    tick.title = 'Use for training';
    tick.checked = store.state.ticked.has(t.id);
    tick.onchange = () => {
      const ticked = new Set(store.state.ticked);
      tick.checked ? ticked.add(t.id) : ticked.delete(t.id);
      store.set({ ticked });
    };
    const star = document.createElement('button');
    star.className = 'star';
    star.textContent = t.favourite ? '★' : '☆';
    star.title = t.favourite ? 'Unstar' : 'Star';
    star.onclick = () => patch(t.id, { favourite: !t.favourite });
    const name = document.createElement('span');
    name.className = 'take-name';
    name.textContent = t.name;
    name.title = 'Show on stage';
    name.onclick = () => ctx.stageTake(t.id).catch(ctx.showError);
    const more = document.createElement('button');
    more.className = 'more';
    more.textContent = '⋯';
    more.title = 'Actions';
    more.setAttribute('aria-label', `Actions for ${t.name}`);
    more.onclick = (ev) => { ev.stopPropagation(); openMenu(t, more); };
    const meta = document.createElement('div');
    meta.className = 'meta';
    const model = t.model_id ? store.state.models.find((m) => m.id === t.model_id) : null;
    meta.textContent = `${libraryKind(t)} · ${t.format} · ${t.frames} frames · ${t.points} points · ${t.fps} fps · ${(t.duration || 0).toFixed(1)} s`
      + (model ? ` · ${model.name}` : '') + (t.notes ? ` · ${t.notes}` : '');
    const head = document.createElement('div');
    head.className = 'take-head';
    head.append(tick, star, name, more);
    li.append(head, meta);
    return li;
  }

  // --- the actions menu, one element shared by every row ---
  const menu = document.createElement('div');
  menu.id = 'take-menu';
  menu.className = 'menu';
  menu.hidden = true;
  menu.setAttribute('role', 'menu');
  document.body.append(menu);
  document.addEventListener('click', () => { menu.hidden = true; });
  document.addEventListener('keydown', (ev) => { if (ev.key === 'Escape') menu.hidden = true; });

  function openMenu(t, anchor) {
    const onStage = store.state.stage.some((s) => s.meta.id === t.id);
    const items = [
      ['View', () => ctx.stageTake(t.id)],
      [onStage ? 'On stage' : 'Compare', () => ctx.stageTake(t.id, 'add')],
      ...ctx.takeActions.map((a) => [a.label, () => a.run(t)]),
      [t.favourite ? 'Unstar' : 'Star', () => patch(t.id, { favourite: !t.favourite })],
      ['Rename…', () => { const n = prompt('New name', t.name); if (n && n !== t.name) return patch(t.id, { name: n }); }],
      ['Notes…', () => { const n = prompt('Notes', t.notes); if (n !== null) return patch(t.id, { notes: n }); }],
      ...store.state.formats.filter((f) => f.write).map((f) => [`Export ${f.name.toUpperCase()}`,
        () => api.withLoading(status, 'exporting…', api.download(t.id, f.name, `${t.name}${f.extension}`))]),
      ...EXPORT_RIGS.map(([rig, label]) => [`Export GLB for ${label}`,
        () => api.withLoading(status, 'exporting…', api.download(t.id, 'glb', `${t.name}-${rig}.glb`, rig))]),
      ['Delete…', async () => {
        if (!confirm(`Delete take "${t.name}"? Its file is removed from the workspace.`)) return;
        await api.deleteTake(t.id);
        store.set({ stage: store.state.stage.filter((s) => s.meta.id !== t.id) });
        await ctx.refresh();
      }],
    ];
    menu.replaceChildren();
    for (const [label, run] of items) {
      const b = document.createElement('button');
      b.textContent = label;
      b.setAttribute('role', 'menuitem');
      b.onclick = (ev) => {
        ev.stopPropagation();
        menu.hidden = true;
        Promise.resolve().then(run).catch(ctx.showError);
      };
      menu.append(b);
    }
    const r = anchor.getBoundingClientRect();
    menu.style.left = `${Math.round(r.left)}px`;
    menu.style.top = `${Math.round(r.bottom + 2)}px`;
    menu.hidden = false;
  }

  async function patch(id, body) {
    try {
      await api.patchTake(id, body);
      await ctx.refresh();
    } catch (e) { ctx.showError(e); }
  }

  // --- keeping the rows in step with the catalogue ---
  // A row is rebuilt only when its take changed (the key is the fields it shows).
  const rowKey = (t) => JSON.stringify([t.name, t.favourite, t.notes, t.frames, t.model_id, store.state.models.length]);
  store.subscribe(['takes', 'models'], ({ takes, models }) => {
    const seen = new Set();
    const fragment = document.createDocumentFragment();
    for (const t of takes) {
      seen.add(t.id);
      const key = rowKey(t);
      let row = rows.get(t.id);
      if (!row || row.key !== key) {
        const li = buildRow(t);
        if (row) row.li.replaceWith(li);
        row = { li, take: t, key };
        rows.set(t.id, row);
      }
      row.take = t;
      fragment.append(row.li);  // keeps the catalogue's order
    }
    for (const [id, row] of rows) if (!seen.has(id)) { row.li.remove(); rows.delete(id); }
    ul.replaceChildren(fragment);
    const keep = $('take-model').value;
    const select = $('take-model');
    select.replaceChildren(new Option('any model', ''), ...models.map((m) => new Option(m.name, String(m.id))));
    if ([...select.options].some((o) => o.value === keep)) select.value = keep;
    markCurrent(store.state);
    applyFilter();
  });

  function markCurrent({ stage }) {
    const current = stage[0] ? stage[0].meta.id : null;
    for (const [id, { li }] of rows) li.classList.toggle('current', id === current);
  }
  store.subscribe(['stage'], markCurrent);
  store.subscribe(['ticked'], ({ ticked }) => {
    for (const [id, { li }] of rows) li.querySelector('input[type=checkbox]').checked = ticked.has(id);
  });

  // --- importing ---
  async function importFiles(files) {
    const errors = [];
    for (const file of files) {
      try {
        const take = await api.withLoading(status, `importing ${file.name}…`, api.importFile(file));
        await ctx.refresh();
        await ctx.stageTake(take.id);
        ctx.setStatus(`imported ${take.name}`);
      } catch (e) {
        // Reader messages already start with the file name.
        errors.push(e.message.startsWith(file.name) ? e.message : `${file.name}: ${e.message}`);
      }
    }
    $('import-error').textContent = errors.join('\n');
  }
  const drop = $('drop');
  store.subscribe(['formats'], ({ formats }) => {
    const readable = formats.filter((f) => f.read);
    $('drop-formats').textContent = readable.map((f) => f.name.toUpperCase()).join(' / ');
    $('file-input').accept = readable.map((f) => f.extension).join(',');
  });
  $('file-input').onchange = (ev) => { importFiles([...ev.target.files]); ev.target.value = ''; };
  drop.addEventListener('dragover', (ev) => { ev.preventDefault(); drop.classList.add('over'); });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (ev) => {
    ev.preventDefault();
    drop.classList.remove('over');
    importFiles([...ev.dataTransfer.files]);
  });
  drop.addEventListener('keydown', (ev) => { if (ev.key === 'Enter') $('file-input').click(); });
}
