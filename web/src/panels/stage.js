// The stage panel: what is on stage (the `stage` slice: [{meta, frames}], first = reference),
// the transport under it and the chips naming each figure. Other panels put takes on stage
// through the functions returned here and never touch the viewer's figures themselves.
import * as api from '../api.js';

const $ = (id) => document.getElementById(id);

export function setupStage({ store, viewer, status }) {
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
  viewer.onFrame = updateTransport;

  function renderChips(stage) {
    const el = $('shown');
    el.replaceChildren();
    stage.forEach((t, i) => {
      const chip = document.createElement('span');
      chip.className = 'chip';
      chip.textContent = `${i === 0 ? '●' : '○'} ${t.meta.name}`;
      if (i > 0) {
        const x = document.createElement('button');
        x.textContent = '×';
        x.title = 'Take off stage';
        x.onclick = () => store.set({ stage: store.state.stage.filter((_, k) => k !== i) });
        chip.append(x);
      }
      el.append(chip);
    });
  }

  store.subscribe(['stage'], ({ stage }) => {
    viewer.show(stage);
    renderChips(stage);
  });

  async function loadTake(id) {
    const [meta, frames] = await Promise.all([api.takeMeta(id), api.takeFrames(id)]);
    return { meta, frames };
  }

  // Puts a catalogued take on stage: 'replace' makes it the reference, 'add' adds it as a ghost.
  async function stageTake(id, mode = 'replace') {
    const take = await api.withLoading(status, 'loading take…', loadTake(id));
    const stage = store.state.stage;
    if (mode === 'replace') store.set({ stage: [take] });
    else if (!stage.some((t) => t.meta.id === id)) store.set({ stage: [...stage, take] });
  }

  // Shows takes that live only in the browser (variations not yet kept): [{meta, frames}].
  function stageLoose(takes, keepReference = true) {
    const stage = store.state.stage;
    store.set({ stage: keepReference && stage.length ? [stage[0], ...takes] : takes });
  }

  const currentTake = () => (store.state.stage.length ? store.state.stage[0].meta : null);

  $('play').onclick = () => viewer.toggle();
  $('step-back').onclick = () => viewer.step(-1);
  $('step-fwd').onclick = () => viewer.step(1);
  $('scrub').oninput = (ev) => { viewer.playing = false; viewer.seek(Number(ev.target.value)); };
  $('speed').onchange = (ev) => { viewer.speed = Number(ev.target.value); };
  $('loop').onchange = (ev) => { viewer.loop = ev.target.checked; };
  $('layout').onchange = (ev) => viewer.setLayout(ev.target.value);

  // Bodies (capsules, shaded, with a shadow) or the stick figures of lines and points; takes
  // without a skeleton are lines either way.
  const lines = document.createElement('label');
  lines.title = 'Draw stick figures (lines and points) instead of bodies';
  lines.innerHTML = '<input id="draw-lines" type="checkbox"> lines';
  $('layout').closest('label').after(lines);
  $('draw-lines').checked = viewer.mode === 'lines';
  $('draw-lines').onchange = (ev) => viewer.setMode(ev.target.checked ? 'lines' : 'body');

  document.addEventListener('keydown', (ev) => {
    const t = ev.target;
    if (t instanceof HTMLInputElement && t.type !== 'range' && t.type !== 'checkbox') return;
    if (t instanceof HTMLSelectElement || t instanceof HTMLTextAreaElement) return;
    if (ev.code === 'Space') { ev.preventDefault(); viewer.toggle(); }
    else if (ev.key === 'ArrowRight') { ev.preventDefault(); viewer.step(ev.shiftKey ? 10 : 1); }
    else if (ev.key === 'ArrowLeft') { ev.preventDefault(); viewer.step(ev.shiftKey ? -10 : -1); }
  });

  updateTransport();
  return { stageTake, stageLoose, currentTake, updateTransport };
}

// A take that lives only in the browser (an api.vary/sample/latent result) as the stage shows
// it: the server's metadata over that of the take it came from (`like`), with no id.
export function looseTake(v, like = {}) {
  const meta = { ...like, ...v.meta, id: null, name: v.name, frames: v.frames.frames, points: v.frames.points };
  return { meta, frames: v.frames, vid: v.vid };
}
