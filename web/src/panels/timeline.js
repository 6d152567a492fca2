// The timeline under the stage: a piece built from takes. Clips are placed from a take's menu
// ("Add to timeline"), from the Sample panel or by dragging a take from the library onto the
// track, trimmed with their in/out frames, moved by dragging or with ◀ ▶, and joined by seams
// whose cross-fade length is set between them. Every edit is saved
// as a new version in the workspace, so Undo / Redo go through the server and survive a reload.
import * as api from '../api.js';
import { say } from '../tabs.js';
import { TAKE_DRAG } from './library.js';

const $ = (id) => document.getElementById(id);
const DEFAULT_SEAM = 15;
const EXPORT_FORMATS = ['bvh', 'npy', 'json', 'c3d', 'csv', 'html'];
const CLIP_DRAG = 'application/x-choreo-clip';  // a clip's index, dragged along the track

export function setupTimeline(ctx) {
  const { store } = ctx;
  const section = document.createElement('section');
  section.id = 'timeline';
  section.setAttribute('aria-label', 'Timeline');
  section.innerHTML = `
    <div class="row timeline-bar">
      <strong>Timeline</strong>
      <select id="piece-select" aria-label="Piece"></select>
      <button id="piece-new" title="Start a new, empty piece">New piece</button>
      <button id="piece-undo" title="Undo the last edit (kept in the workspace)">Undo</button>
      <button id="piece-redo" title="Redo">Redo</button>
      <button id="piece-play" title="Compose the piece and play it on stage">Play piece</button>
      <select id="piece-format" aria-label="Export format">${EXPORT_FORMATS.map((f) => `<option>${f}</option>`).join('')}</select>
      <button id="piece-export">Export</button>
      <button id="piece-take" title="Store the composed piece as a take in the library">Save as take</button>
      <span id="piece-info" class="meta"></span>
    </div>
    <div id="track" class="track" aria-label="Clips"></div>
    <p id="timeline-msg" class="msg"></p>`;
  $('stage').append(section);
  const msg = $('timeline-msg');
  store.set({ piece: null, pieces: [] });

  const takeById = (id) => store.state.takes.find((t) => t.id === id);
  const body = () => JSON.parse(JSON.stringify(store.state.piece?.body || { clips: [], seams: [] }));

  // The server's answer, or null after showing its refusal in words.
  async function run(promise) {
    try { return await promise; } catch (e) { say(msg, e.message, true); return null; }
  }

  // Edits run one after another, each on the piece as the previous one left it: `change`
  // edits a copy of the body, which is saved as a new version unless it changed nothing.
  let queue = Promise.resolve();
  function edit(change) {
    const step = async () => {
      const piece = store.state.piece || await ensurePiece();
      if (!piece) return null;
      const next = body();
      change(next);
      if (JSON.stringify(next) === JSON.stringify(piece.body)) return piece;
      const saved = await run(api.savePiece(piece.id, next));
      if (saved) { say(msg, ''); show(saved); } else render(store.state);  // back to what is saved
      return saved;
    };
    queue = queue.then(step, step);
    return queue;
  }

  async function ensurePiece() {
    const created = await run(api.createPiece({ name: 'piece', clips: [], seams: [] }));
    if (created) { await loadList(); show(created); }
    return created;
  }

  function show(piece) {
    store.set({ piece });
    localStorage.setItem('choreo.piece', String(piece.id));
  }

  async function loadList(selectId) {
    const pieces = await run(api.listPieces());
    if (!pieces) return;
    store.set({ pieces });
    if (selectId) {
      const p = pieces.find((x) => x.id === selectId);
      if (p) show(p);
    }
  }

  // Puts `clip` before clip i (last when i is the count) with a seam to the neighbour it joins,
  // at most half of either clip, so that a clip's two seams never overlap.
  function insertClip(b, i, clip) {
    const n = b.clips.length;
    if (n) {
      const other = b.clips[Math.min(i, n - 1)];
      const room = Math.min(other.out - other.in, clip.out - clip.in);
      b.seams.splice(Math.min(i, n - 1), 0, { frames: Math.max(1, Math.min(DEFAULT_SEAM, Math.floor(room / 2))) });
    }
    b.clips.splice(i, 0, clip);
  }

  // Adds clips for the takes (whole takes) before clip `at`, or at the end of the piece.
  async function addTakes(ids, at = null) {
    const saved = await edit((next) => {
      let i = at ?? next.clips.length;
      for (const id of ids) {
        const t = takeById(id);
        if (t) insertClip(next, i++, { take_id: id, in: 0, out: t.frames });
      }
    });
    if (saved) say(msg, `${saved.body.clips.length} clip(s), ${saved.layout.frames} frames`);
  }

  // Clip `from` dropped before clip `to` (the count: last). Seams stay where they are, as with
  // ◀ and ▶: each joins the clips now beside it.
  function moveClip(from, to) {
    const dest = to > from ? to - 1 : to;
    if (dest !== from) edit((b) => { b.clips.splice(dest, 0, ...b.clips.splice(from, 1)); });
  }
  ctx.addToTimeline = addTakes;
  ctx.takeActions.push({ label: 'Add to timeline', run: (t) => addTakes([t.id]) });

  // --- drawing the track ---
  function render({ piece, pieces }) {
    const select = $('piece-select');
    select.replaceChildren(...(pieces.length ? pieces : piece ? [piece] : []).map((p) => new Option(p.name, String(p.id))));
    if (!select.options.length) select.append(new Option('(no piece yet)', ''));
    if (piece) select.value = String(piece.id);
    $('piece-undo').disabled = !piece || !piece.can_undo;
    $('piece-redo').disabled = !piece || !piece.can_redo;
    const clips = piece ? piece.body.clips : [];
    for (const id of ['piece-play', 'piece-export', 'piece-take']) $(id).disabled = !clips.length;
    $('piece-info').textContent = piece
      ? `v${piece.version}/${piece.latest} · ${clips.length} clip(s) · ${piece.layout.frames} frames${piece.problem ? ` · ${piece.problem}` : ''}`
      : 'Add takes from a take\'s ⋯ menu.';
    const track = $('track');
    track.replaceChildren();
    if (!clips.length) {
      const hint = document.createElement('span');
      hint.className = 'hint';
      hint.textContent = 'Empty: choose "Add to timeline" in a take\'s ⋯ menu, or sample phrases.';
      track.append(hint);
      return;
    }
    const total = Math.max(piece.layout.frames, 1);
    clips.forEach((c, k) => {
      if (k > 0) track.append(seamEditor(k - 1, piece.body.seams[k - 1] || { frames: 1 }));
      track.append(clipBlock(c, k, clips.length, total));
    });
  }

  function numberInput(value, label, onCommit) {
    const input = document.createElement('input');
    input.type = 'number';
    input.value = String(value);
    input.setAttribute('aria-label', label);
    input.onchange = () => onCommit(Number(input.value));
    return input;
  }

  function clipBlock(c, k, n, total) {
    const t = takeById(c.take_id);
    const el = document.createElement('div');
    el.className = 'clip';
    el.dataset.index = String(k);
    // Wide enough to read, and wider for longer clips.
    el.style.flexGrow = String(Math.max(1, Math.round(((c.out - c.in) / total) * 100)));
    const title = document.createElement('div');
    title.className = 'clip-name';
    title.textContent = t ? t.name : `take ${c.take_id} (deleted)`;
    title.title = `frames ${c.in} to ${c.out} (${c.out - c.in} frames); in and out trim the take; drag to move the clip`;
    // The name is the handle: a whole draggable block would take the number inputs' drags.
    title.draggable = true;
    title.addEventListener('dragstart', (ev) => {
      ev.dataTransfer.setData(CLIP_DRAG, String(k));
      ev.dataTransfer.effectAllowed = 'move';
    });
    const controls = document.createElement('div');
    controls.className = 'clip-controls';
    controls.append(numberInput(c.in, `clip ${k + 1} in`, (v) => edit((b) => { b.clips[k].in = v; })),
      '–', numberInput(c.out, `clip ${k + 1} out`, (v) => edit((b) => { b.clips[k].out = v; })));
    const btn = (label, title, disabled, fn) => {
      const b = document.createElement('button');
      b.textContent = label; b.title = title; b.disabled = disabled; b.onclick = fn;
      return b;
    };
    controls.append(
      btn('◀', 'Move earlier', k === 0, () => edit((b) => swap(b.clips, k - 1, k))),
      btn('▶', 'Move later', k === n - 1, () => edit((b) => swap(b.clips, k, k + 1))),
      btn('×', 'Remove from the piece', false, () => edit((b) => {
        b.clips.splice(k, 1);
        // The seam that joined it goes with it (the one before, or after for the first clip).
        if (b.seams.length) b.seams.splice(Math.max(0, k - 1), 1);
      })),
    );
    el.append(title, controls);
    return el;
  }

  // A seam: its length in frames, and how it blends: a cross-fade, a straight walk through a
  // pose autoencoder's latent space between the seam's first and last pose, or a sequence
  // VAE's reading of the phrase around the seam.
  function seamEditor(k, seam) {
    const el = document.createElement('div');
    el.className = 'seam';
    el.title = 'Seam length in frames, and how it blends';
    const how = document.createElement('select');
    how.setAttribute('aria-label', `seam ${k + 1} blend`);
    how.append(new Option('fade', ''));
    for (const m of store.state.models.filter((x) => x.family === 'pose-ae')) how.append(new Option(`latent: ${m.name}`, String(m.id)));
    for (const m of store.state.models.filter((x) => x.family === 'seq-vae')) how.append(new Option(`VAE: ${m.name}`, String(m.id)));
    how.value = seam.model_id ? String(seam.model_id) : '';
    how.onchange = () => edit((b) => {
      b.seams[k] = { frames: b.seams[k].frames };
      if (how.value) b.seams[k].model_id = Number(how.value);
    });
    el.append(numberInput(seam.frames, `seam ${k + 1} frames`, (v) => edit((b) => { b.seams[k] = { ...b.seams[k], frames: v }; })), how);
    return el;
  }

  const swap = (a, i, j) => { [a[i], a[j]] = [a[j], a[i]]; };

  // --- dropping takes and clips on the track ---
  const track = $('track');
  // The clip a drop at clientX goes before: the first whose middle lies right of it.
  function dropIndex(x) {
    const blocks = [...track.querySelectorAll('.clip')];
    const k = blocks.findIndex((b) => { const r = b.getBoundingClientRect(); return x < r.left + r.width / 2; });
    return k < 0 ? blocks.length : k;
  }
  function markDrop(k) {
    const blocks = [...track.querySelectorAll('.clip')];
    blocks.forEach((b, i) => b.classList.toggle('drop-before', i === k));
    track.classList.toggle('drop-end', k !== null && k === blocks.length);
  }
  const ours = (ev) => [...ev.dataTransfer.types].some((t) => t === TAKE_DRAG || t === CLIP_DRAG);
  track.addEventListener('dragover', (ev) => {
    if (!ours(ev)) return;
    ev.preventDefault();
    ev.dataTransfer.dropEffect = [...ev.dataTransfer.types].includes(CLIP_DRAG) ? 'move' : 'copy';
    markDrop(dropIndex(ev.clientX));
  });
  track.addEventListener('dragleave', (ev) => { if (!track.contains(ev.relatedTarget)) markDrop(null); });
  track.addEventListener('drop', (ev) => {
    if (!ours(ev)) return;
    ev.preventDefault();
    const at = dropIndex(ev.clientX);
    markDrop(null);
    const clip = ev.dataTransfer.getData(CLIP_DRAG);
    if (clip !== '') moveClip(Number(clip), at);
    else addTakes([Number(ev.dataTransfer.getData(TAKE_DRAG))], at);
  });

  store.subscribe(['piece', 'pieces', 'takes', 'models'], render);

  // --- the bar ---
  $('piece-new').onclick = async () => {
    const name = prompt('Name of the new piece', 'piece');
    if (name === null) return;
    const created = await run(api.createPiece({ name, clips: [], seams: [] }));
    if (created) { await loadList(); show(created); }
  };
  $('piece-select').onchange = async (ev) => {
    const p = await run(api.getPiece(Number(ev.target.value)));
    if (p) show(p);
  };
  $('piece-undo').onclick = async () => { const p = await run(api.undoPiece(store.state.piece.id)); if (p) show(p); };
  $('piece-redo').onclick = async () => { const p = await run(api.redoPiece(store.state.piece.id)); if (p) show(p); };
  $('piece-play').onclick = async () => {
    const piece = store.state.piece;
    const staged = await run(api.withLoading(ctx.status, 'composing…', api.pieceForStage(piece.id)));
    if (!staged) return;
    staged.meta = { ...staged.meta, id: null, piece_id: piece.id, name: `${piece.name} (v${piece.version})` };
    ctx.stageLoose([staged], false);
    ctx.viewer.seek(0);
    if (!ctx.viewer.playing) ctx.viewer.toggle();
    say(msg, `playing ${piece.name}: ${staged.frames.frames} frames`);
  };
  $('piece-export').onclick = () => {
    const piece = store.state.piece, f = $('piece-format').value;
    run(api.withLoading(ctx.status, 'exporting…', api.downloadPiece(piece.id, f, `${piece.name}.${f}`)));
  };
  $('piece-take').onclick = async () => {
    const take = await run(api.pieceAsTake(store.state.piece.id));
    if (take) { await ctx.refresh(); say(msg, `saved as take ${take.name}`); }
  };

  // The piece last worked on, as it was saved (its current version).
  const last = Number(localStorage.getItem('choreo.piece')) || 0;
  loadList().then(() => {
    const pieces = store.state.pieces;
    const p = pieces.find((x) => x.id === last) || pieces[pieces.length - 1];
    if (p) show(p);
  });
}
