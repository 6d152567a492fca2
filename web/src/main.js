// The studio page: creates the shared store and the stage, then lets each panel set itself up.
// A panel is one module under panels/; it reads and changes the store's slices and subscribes
// to the ones it draws, so adding one touches no other panel.
import * as api from './api.js';
import { createStore } from './store.js';
import { Viewer } from './viewer.js';
import { setupStage } from './panels/stage.js';
import { setupLibrary } from './panels/library.js';
import { setupModels } from './panels/models.js';
import { setupTrain } from './panels/train.js';
import { setupContinue } from './panels/continue.js';
import { setupVary } from './panels/vary.js';
import { setupDirect } from './panels/direct.js';
import { setupLatent } from './panels/latent.js';
import { setupSample } from './panels/sample.js';
import { setupTimeline } from './panels/timeline.js';
import { setupRecord } from './panels/record.js';
import { setupCompare } from './panels/compare.js';
import { setupLive } from './panels/live.js';

const status = document.getElementById('status');

const store = createStore({
  takes: [],          // catalogue rows (GET /api/takes)
  models: [],         // catalogue rows (GET /api/models)
  stage: [],          // [{meta, frames}] on stage, first = reference
  ticked: new Set(),  // take ids ticked for training
  formats: [],        // the format table (GET /api/formats): import and export menus
});

function setStatus(text) { status.textContent = text; }
function showError(e) {
  setStatus(`error: ${e.message}`);
  console.error(e);
}

async function refresh() {
  const [takes, models] = await Promise.all([api.listTakes(), api.listModels()]);
  store.set({ takes, models });
}

const viewer = new Viewer(document.getElementById('canvas'));
const ctx = {
  store, viewer, status, setStatus, showError, refresh,
  takeActions: [],  // extra entries of a take's menu: {label, run(take)}
  ...setupStage({ store, viewer, status }),
};
setupLibrary(ctx);
setupModels(ctx);
setupTrain(ctx);
setupContinue(ctx);
setupVary(ctx);
setupDirect(ctx);
setupLatent(ctx);
setupSample(ctx);
setupCompare(ctx);
setupTimeline(ctx);
setupRecord(ctx);
setupLive(ctx);

api.listFormats().then((formats) => store.set({ formats })).catch(showError);

window.choreoStudio = { viewer, state: store.state, store, refresh };  // for the browser tests and the console
refresh().then(() => {
  const takes = store.state.takes;
  if (takes.length) return ctx.stageTake(takes[takes.length - 1].id);
}).catch(showError);
