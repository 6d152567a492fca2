// Browser test of the studio: starts the real `choreo studio` on a free port with a temporary
// workspace, drives Debian's Chromium through playwright-core, and checks what a person would
// see. Screenshots go to build/test-artifacts/ (or $CHOREO_ARTIFACTS).
//
//   node web/tests/e2e.mjs [path/to/choreo]      (default: $CHOREO_EXE, then build/choreo)
import { chromium } from 'playwright-core';
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '..', '..');
const exe = process.argv[2] || process.env.CHOREO_EXE || path.join(repo, 'build', 'choreo');
const shared = process.env.CHOREO_SHARED_DIR || path.join(repo, '..', 'shared');
const artifacts = process.env.CHOREO_ARTIFACTS || path.join(repo, 'build', 'test-artifacts');
const webDist = process.env.CHOREO_WEB_DIST || path.join(repo, 'web', 'dist');
const BENCH_MOVES = Number(process.env.CHOREO_BENCH_MOVES || 0);  // > 0: also time σ moves

const results = [];
async function test(name, fn) {
  try {
    await fn();
    results.push([name, true]);
    console.log(`ok   ${name}`);
  } catch (e) {
    results.push([name, false]);
    console.log(`FAIL ${name}: ${e.stack || e}`);
  }
}
function expect(cond, message) { if (!cond) throw new Error(message); }

// The library's rows: the name shows a take; everything else is in the row's ⋯ menu.
async function viewTake(page, n, name) {
  await page.click(`#takes li:nth-child(${n}) .take-name`);
  if (name) await page.waitForFunction((want) => window.choreoStudio.state.stage[0]?.meta.name === want, name);
}
async function takeMenu(page, n, label) {
  await page.click(`#takes li:nth-child(${n}) button.more`);
  await page.click(`#take-menu button:text-is("${label}")`);
}
// What the stage's canvas shows, read back from its pixels (the renderer keeps its drawing
// buffer): pixels of the first figure's colour (hue of #f2c14e) and their darkest and lightest
// brightness, which differ when the figure is shaded, and pixels darker than the background
// (#1b1d21) by a margin, which only a shadow makes.
async function canvasPixels(page) {
  await page.evaluate(() => window.choreoStudio.viewer.nextFrameDrawn());
  return page.evaluate(() => {
    const src = document.getElementById('canvas');
    const c = document.createElement('canvas');
    c.width = src.width; c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    const px = g.getImageData(0, 0, c.width, c.height).data;
    let figure = 0, blue = 0, shadow = 0, lo = 255, hi = 0;  // yellow: the first figure; blue: a duet's follower
    for (let i = 0; i < px.length; i += 4) {
      const r = px[i], gr = px[i + 1], b = px[i + 2];
      if (r > 40 && r >= gr && gr > b && r - b > 0.45 * r) {
        figure++;
        const l = 0.3 * r + 0.59 * gr + 0.11 * b;
        lo = Math.min(lo, l); hi = Math.max(hi, l);
      } else if (b > 60 && b > gr && gr > r && b - r > 0.45 * b) blue++;
      else if (r + gr + b < 27 + 29 + 33 - 24) shadow++;
    }
    return { figure, blue, shadow, range: hi - lo };
  });
}
const quantile = (sorted, p) => sorted[Math.min(sorted.length - 1, Math.floor(p * sorted.length))];

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => resolve(port)); });
    s.on('error', reject);
  });
}

async function waitForHealth(url, child, ms = 20000) {
  const end = Date.now() + ms;
  while (Date.now() < end) {
    if (child.exitCode !== null) throw new Error(`choreo studio exited with ${child.exitCode}`);
    try { if ((await fetch(url + 'health')).ok) return; } catch { /* not up yet */ }
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error('choreo studio did not answer /health in time');
}

async function main() {
  if (!fs.existsSync(exe)) { console.log(`choreo executable not found at ${exe}`); process.exit(1); }
  if (!fs.existsSync(path.join(webDist, 'index.html'))) {
    console.log(`${webDist}/index.html is missing: run npm ci --prefix web && npm run build --prefix web`);
    process.exit(1);
  }
  const bvh = path.join(shared, 'data', 'cmu', '60_10_scaled.bvh');
  if (!fs.existsSync(bvh)) { console.log(`skipped: ${bvh} is absent`); console.log('0 passed, 0 failed, 1 skipped'); return; }
  fs.mkdirSync(artifacts, { recursive: true });
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'choreo-e2e-'));
  const port = await freePort();
  const url = `http://127.0.0.1:${port}/`;
  const child = spawn(exe, ['studio', '--workspace', path.join(tmp, 'ws'), '--port', String(port), '--open-browser', 'no'],
    { env: { ...process.env, CHOREO_WEB_DIST: webDist }, stdio: ['ignore', 'pipe', 'pipe'] });
  let serverLog = '';
  child.stdout.on('data', (d) => { serverLog += d; });
  child.stderr.on('data', (d) => { serverLog += d; });

  let context;
  try {
    await waitForHealth(url, child);
    context = await chromium.launchPersistentContext(path.join(tmp, 'profile'), {
      executablePath: '/usr/bin/chromium',
      headless: true,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
        '--disable-component-update', '--disable-sync', '--no-first-run'],
      viewport: { width: 1280, height: 800 },
      acceptDownloads: true,
    });
    const page = context.pages()[0] || await context.newPage();
    const consoleErrors = [];
    page.on('pageerror', (e) => consoleErrors.push(String(e)));
    await page.goto(url);

    await test('page loads with the library, stage and tools', async () => {
      await page.waitForSelector('#drop');
      expect(await page.isVisible('#canvas'), 'canvas not visible');
      expect((await page.textContent('#frame-counter')).trim() === 'frame 0 / 0', 'counter not at 0 / 0');
      await page.screenshot({ path: path.join(artifacts, 'studio-empty.png') });
    });

    await test('importing a BVH shows it on stage', async () => {
      await page.setInputFiles('#file-input', bvh);
      await page.waitForFunction(() => document.querySelector('#frame-counter').textContent.includes('/ 1197'), null, { timeout: 30000 });
      expect((await page.textContent('#takes')).includes('60_10_scaled'), 'take not listed');
      await page.screenshot({ path: path.join(artifacts, 'studio-imported.png') });
    });

    await test('a skeleton take is a shaded body of capsules with a shadow; "lines" gives the stick figure', async () => {
      const viewer = () => page.evaluate(() => window.choreoStudio.viewer.stats());
      let s = await viewer();
      expect(s.mode === 'body' && s.bodies === 1 && s.lineFigures === 0, `stage stats: ${JSON.stringify(s)}`);
      expect(s.capsules >= 20 && s.heads === 1 && s.shadows, `no body drawn: ${JSON.stringify(s)}`);
      expect(!(await page.isChecked('#draw-lines')), 'the lines box starts ticked');
      const body = await canvasPixels(page);
      await page.locator('#viewport').screenshot({ path: path.join(artifacts, 'studio-body.png') });
      expect(body.figure > 400 && body.range > 60, `the body is not shaded: ${JSON.stringify(body)}`);
      expect(body.shadow > 200, `no shadow on the floor: ${JSON.stringify(body)}`);
      await page.click('#draw-lines');
      s = await viewer();
      expect(s.mode === 'lines' && s.capsules === 0 && s.lineFigures === 1 && !s.shadows, `after lines: ${JSON.stringify(s)}`);
      const lines = await canvasPixels(page);
      await page.locator('#viewport').screenshot({ path: path.join(artifacts, 'studio-lines.png') });
      expect(lines.figure < body.figure / 3 && lines.shadow < body.shadow / 5, `lines look like the body: ${JSON.stringify(lines)} vs ${JSON.stringify(body)}`);
      await page.click('#draw-lines');
      s = await viewer();
      expect(s.mode === 'body' && s.capsules >= 20, `back to the body: ${JSON.stringify(s)}`);
    });

    await test('a broken file shows the reader\'s error in words', async () => {
      await page.setInputFiles('#file-input', { name: 'broken.bvh', mimeType: 'application/octet-stream', buffer: Buffer.from('HIERARCHY\nROOT Hips\n{\n') });
      await page.waitForFunction(() => document.querySelector('#import-error').textContent.length > 0, null, { timeout: 10000 });
      const text = await page.textContent('#import-error');
      expect(text.startsWith('broken.bvh:') && text.includes('expected'), `unexpected error text: ${text}`);
    });

    await test('play advances the frame counter and the figure moves', async () => {
      await page.click('#canvas', { position: { x: 5, y: 5 } });  // focus the page, not an input
      const before = await page.locator('#canvas').screenshot();
      const f0 = await page.evaluate(() => window.choreoStudio.viewer.frame);
      await page.keyboard.press('Space');
      await page.waitForTimeout(1500);
      const f1 = await page.evaluate(() => window.choreoStudio.viewer.frame);
      const counter = await page.textContent('#frame-counter');
      const after = await page.locator('#canvas').screenshot();
      await page.screenshot({ path: path.join(artifacts, 'studio-playing.png') });
      expect(f1 > f0 + 10, `frame did not advance: ${f0} -> ${f1}`);
      expect(counter !== 'frame 1 / 1197', `counter did not move: ${counter}`);
      expect(!before.equals(after), 'canvas pixels did not change while playing');
      await page.keyboard.press('Space');
      const paused = await page.evaluate(() => window.choreoStudio.viewer.playing);
      expect(!paused, 'space did not pause');
      const f2 = await page.evaluate(() => window.choreoStudio.viewer.frame);
      await page.keyboard.press('ArrowRight');
      const f3 = await page.evaluate(() => window.choreoStudio.viewer.frame);
      expect(f3 === f2 + 1, `arrow did not step one frame: ${f2} -> ${f3}`);
    });

    await test('a second take overlays as a ghost and side by side', async () => {
      await page.setInputFiles('#file-input', path.join(shared, 'data', 'c3d-org', 'pc_real.c3d'));
      await page.waitForFunction(() => document.querySelectorAll('#takes li').length === 2, null, { timeout: 20000 });
      // Put the BVH back as the reference and the C3D over it.
      await viewTake(page, 1, '60_10_scaled');
      await takeMenu(page, 2, 'Compare');
      await page.waitForFunction(() => window.choreoStudio.state.stage.length === 2);
      await page.screenshot({ path: path.join(artifacts, 'studio-ghost.png') });
      await page.selectOption('#layout', 'side');
      await page.waitForTimeout(200);
      await page.screenshot({ path: path.join(artifacts, 'studio-side-by-side.png') });
      expect(await page.evaluate(() => window.choreoStudio.viewer.figures.length) === 2, 'two figures expected');
      // The BVH is a body, the C3D's markers (no skeleton) stay lines and points.
      const s = await page.evaluate(() => window.choreoStudio.viewer.stats());
      expect(s.bodies === 1 && s.lineFigures === 1, `BVH body + C3D lines expected: ${JSON.stringify(s)}`);
    });

    await test('export downloads an NPY file', async () => {
      const [download] = await Promise.all([
        page.waitForEvent('download'),
        takeMenu(page, 1, 'Export NPY'),
      ]);
      const out = path.join(artifacts, 'exported.npy');
      await download.saveAs(out);
      const bytes = fs.readFileSync(out);
      expect(bytes.subarray(0, 6).toString('latin1') === '\x93NUMPY', 'not an NPY file');
      expect(bytes.length > 1197 * 43 * 12, `NPY too small: ${bytes.length}`);
    });

    // Tiny models trained through the API (the Train panel calls the same route), so that the
    // Vary and Latent panels have something to run; a build without the ML layer says 501.
    const takes = (await (await fetch(url + 'api/takes')).json()).takes;
    const bvhTake = takes.find((t) => t.name === '60_10_scaled');
    async function trainTiny(family, settings, preset = 'quick') {
      const res = await fetch(url + 'api/train', {
        method: 'POST', headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ take_ids: [bvhTake.id], family, preset, name: `e2e-${family}`, settings }),
      });
      if (res.status === 501) return null;
      const job = (await res.json()).job;
      expect(job, `train ${family}: ${res.status}`);
      for (let i = 0; i < 1200; i++) {
        const jobs = (await (await fetch(url + 'api/jobs')).json()).jobs;
        const j = jobs.find((x) => x.id === job.id);
        if (j && j.status !== 'running') { expect(j.status === 'finished', `${family} training ${j.status}: ${j.message}`); return j.model_id; }
        await new Promise((r) => setTimeout(r, 250));
      }
      throw new Error(`${family} training did not finish`);
    }
    let vae = null, ae = null, rnn = null;
    await test('tiny models train in the background', async () => {
      // CHOREO_BENCH_PAPER_VAE=1: the paper preset's network (a few steps: the bench times its
      // inference, not what it learned) instead of the tiny one.
      vae = process.env.CHOREO_BENCH_PAPER_VAE === '1'
        ? await trainTiny('seq-vae', { steps: 2, stride: 64, 'checkpoint-every': 2 }, 'paper')
        : await trainTiny('seq-vae', { steps: 10, 'seq-len': 32, layers: 1, hidden: 16, dense: 16, latent: 8, batch: 8, stride: 64, 'checkpoint-every': 5 });
      ae = await trainTiny('pose-ae', { steps: 40, hidden: 32, latent: 8, lr: 0.003, 'checkpoint-every': 20 });
      rnn = await trainTiny('rnn', { steps: 12, lookback: 4, layers: 1, hidden: 16, batch: 8, 'checkpoint-every': 6 });
      if (vae !== null) await page.evaluate(() => window.choreoStudio.refresh());
    });

    await test('releasing the σ slider shows a new variation (or the server\'s reason)', async () => {
      await viewTake(page, 1, '60_10_scaled');
      await page.click('#tabs button[data-tab="vary"]');
      if (vae !== null) await page.selectOption('#vary-model', String(vae));
      await page.locator('#vary-sigma').fill('2');
      await page.locator('#vary-sigma').dispatchEvent('change');
      await page.waitForFunction(() => document.querySelector('#vary-msg').textContent.length > 0, null, { timeout: 30000 });
      const text = await page.textContent('#vary-msg');
      await page.screenshot({ path: path.join(artifacts, 'studio-vary.png') });
      if (vae === null) { expect(/not available/.test(text), `unexpected vary message: ${text}`); return; }
      expect(/1 variation\(s\) at σ = 2.00/.test(text), `unexpected vary message: ${text}`);
      expect(await page.evaluate(() => window.choreoStudio.state.stage.length) === 2, 'reference slice + variation expected');
      // A second release gives a different variation.
      const first = await page.evaluate(() => Array.from(window.choreoStudio.state.stage[1].frames.data.slice(0, 30)));
      await page.locator('#vary-sigma').fill('3');
      await page.locator('#vary-sigma').dispatchEvent('change');
      await page.waitForFunction(() => /σ = 3.00/.test(document.querySelector('#vary-msg').textContent), null, { timeout: 30000 });
      const second = await page.evaluate(() => Array.from(window.choreoStudio.state.stage[1].frames.data.slice(0, 30)));
      expect(JSON.stringify(first) !== JSON.stringify(second), 'the new variation equals the last one');
      await page.click('#vary-grid');
      await page.waitForFunction(() => window.choreoStudio.state.stage.length === 5, null, { timeout: 30000 });
      await page.screenshot({ path: path.join(artifacts, 'studio-vary-grid.png') });
      await page.click('#vary-keep');
      await page.waitForFunction(() => /kept/.test(document.querySelector('#vary-msg').textContent), null, { timeout: 30000 });
      const n = await page.evaluate(() => window.choreoStudio.state.takes.length);
      expect(n === 6, `expected 2 imported + 4 kept takes, got ${n}`);
      // The body picker: a variation of the left arm only; every other point is the phrase's own.
      await page.selectOption('#vary-joints', 'left-arm');
      await page.locator('#vary-sigma').fill('2.5');
      await page.locator('#vary-sigma').dispatchEvent('change');
      await page.waitForFunction(() => /of the left-arm/.test(document.querySelector('#vary-msg').textContent), null, { timeout: 30000 });
      const moved = await page.evaluate(() => {
        const [ref, v] = window.choreoStudio.state.stage;
        const P = ref.frames.points, n = Math.min(ref.frames.frames, v.frames.frames);
        let changed = 0;
        for (let p = 0; p < P; p++) {
          let same = true;
          for (let f = 0; f < n && same; f++) for (let c = 0; c < 3; c++) same = same && ref.frames.data[(f * P + p) * 3 + c] === v.frames.data[(f * P + p) * 3 + c];
          if (!same) changed++;
        }
        return { changed, P };
      });
      expect(moved.changed > 0 && moved.changed < moved.P / 2, `a left-arm variation moved ${moved.changed} of ${moved.P} points`);
      await page.selectOption('#vary-joints', '');
    });

    const visibleRows = () => page.evaluate(() => [...document.querySelectorAll('#takes li')].filter((li) => !li.hidden).length);
    await test('the library filters by name, kind, model and star', async () => {
      const total = await page.evaluate(() => window.choreoStudio.state.takes.length);
      await page.fill('#take-search', 'pc_real');
      expect(await visibleRows() === 1, `search 'pc_real': ${await visibleRows()} rows shown`);
      expect((await page.textContent('#take-count')).trim() === `1 of ${total} takes`, 'count line not updated');
      await page.fill('#take-search', '');
      expect(await visibleRows() === total, 'clearing the search does not show every take');
      await page.selectOption('#take-kind', 'imported');
      expect(await visibleRows() === 2, `kind imported: ${await visibleRows()} rows`);
      await page.selectOption('#take-kind', 'kept');
      expect(await visibleRows() === total - 2, `kind kept: ${await visibleRows()} rows`);
      await page.selectOption('#take-kind', '');
      if (vae !== null) {
        await page.selectOption('#take-model', String(vae));
        expect(await visibleRows() === 4, `model filter: ${await visibleRows()} rows`);
        await page.selectOption('#take-model', '');
      }
      await page.click('#takes li:nth-child(2) button.star');
      await page.waitForFunction(() => window.choreoStudio.state.takes[1].favourite === true);
      await page.check('#take-starred');
      expect(await visibleRows() === 1, `starred: ${await visibleRows()} rows`);
      await page.screenshot({ path: path.join(artifacts, 'studio-library-filter.png') });
      await page.uncheck('#take-starred');
      expect(await visibleRows() === total, 'unticking ★ only does not show every take');
    });

    await test('"Sample K phrases" puts K new phrases in the library (or the server\'s reason)', async () => {
      await page.click('#tabs button[data-tab="sample"]');
      const before = await page.evaluate(() => window.choreoStudio.state.takes.length);
      if (vae !== null) await page.selectOption('#sample-model', String(vae));
      await page.fill('#sample-count', '3');
      await page.click('#sample-run');
      await page.waitForFunction(() => document.querySelector('#sample-msg').textContent.length > 0, null, { timeout: 30000 });
      const text = await page.textContent('#sample-msg');
      if (vae === null) return expect(/model/.test(text), `unexpected sample message: ${text}`);
      expect(/^sampled 3 phrase\(s\)/.test(text), `unexpected sample message: ${text}`);
      await page.waitForFunction(() => window.choreoStudio.state.stage.length === 3);
      const after = await page.evaluate(() => window.choreoStudio.state.takes.length);
      expect(after === before + 3, `library grew from ${before} to ${after}, expected 3 more`);
      await page.screenshot({ path: path.join(artifacts, 'studio-sample.png') });
      await page.selectOption('#layout', 'ghost');
    });

    await test('"Generate from scratch" dances a new take from the RNN (or the server\'s reason)', async () => {
      await page.click('#tabs button[data-tab="sample"]');
      if (rnn !== null) await page.selectOption('#scratch-model', String(rnn));
      await page.fill('#scratch-length', '60');
      await page.evaluate(() => { document.querySelector('#sample-msg').textContent = ''; });
      await page.click('#scratch-run');
      await page.waitForFunction(() => document.querySelector('#sample-msg').textContent.length > 0, null, { timeout: 60000 });
      const text = await page.textContent('#sample-msg');
      if (rnn === null) return expect(/model/.test(text), `unexpected generate message: ${text}`);
      expect(/^generated 1 take\(s\) from scratch/.test(text), `unexpected generate message: ${text}`);
      const last = await page.evaluate(() => window.choreoStudio.state.takes.at(-1));
      expect(last.frames === 60 && last.parent_id === null && last.model_id === rnn, `unexpected take ${JSON.stringify(last)}`);
      expect(await page.evaluate(() => window.choreoStudio.viewer.frameCount) === 60, 'the new take is not on stage');
    });

    await test('a piece of three clips with blended seams: saved, reloaded, undone, exported, re-imported', async () => {
      const clips = () => page.evaluate(() => window.choreoStudio.state.piece?.body.clips.length ?? 0);
      for (let k = 1; k <= 3; k++) {
        await takeMenu(page, 1, 'Add to timeline');
        await page.waitForFunction((n) => (window.choreoStudio.state.piece?.body.clips.length ?? 0) === n, k);
      }
      expect(await clips() === 3, 'three clips expected');
      const commit = async (label, value) => {
        const input = page.locator(`#track input[aria-label="${label}"]`);
        await input.fill(String(value));
        await input.dispatchEvent('change');
      };
      await commit('clip 2 in', 100);
      await page.waitForFunction(() => window.choreoStudio.state.piece.body.clips[1].in === 100);
      await commit('seam 1 frames', 20);
      await page.waitForFunction(() => window.choreoStudio.state.piece.body.seams[0].frames === 20);
      const piece = await page.evaluate(() => window.choreoStudio.state.piece);
      expect(piece.layout.frames === 1197 + 1097 + 1197 - 20 - 15, `piece length ${piece.layout.frames}`);
      expect(JSON.stringify(piece.layout.starts) === JSON.stringify([0, 1177, 2259]), `clip starts ${piece.layout.starts}`);
      // A bad edit is refused in words and changes nothing.
      await commit('seam 2 frames', 0);
      await page.waitForFunction(() => /seam 2 must be at least 1 frame, got 0/.test(document.querySelector('#timeline-msg').textContent));
      expect(await page.evaluate(() => window.choreoStudio.state.piece.version) === piece.version, 'a refused edit made a version');

      await page.click('#piece-play');
      await page.waitForFunction((n) => window.choreoStudio.viewer.frameCount === n, piece.layout.frames);
      await page.waitForTimeout(300);
      await page.screenshot({ path: path.join(artifacts, 'studio-timeline.png') });

      await page.reload();
      await page.waitForFunction((id) => window.choreoStudio.state.piece?.id === id, piece.id);
      expect(await page.evaluate(() => window.choreoStudio.state.piece.version) === piece.version, 'reload lost the version');
      await page.click('#piece-undo');
      await page.waitForFunction((v) => window.choreoStudio.state.piece.version === v - 1, piece.version);
      expect(await page.evaluate(() => window.choreoStudio.state.piece.body.seams[0].frames) === 15, 'undo did not restore the seam');
      await page.reload();
      await page.waitForFunction((id) => window.choreoStudio.state.piece?.id === id, piece.id);
      const undone = await page.evaluate(() => window.choreoStudio.state.piece);
      expect(undone.version === piece.version - 1 && undone.body.seams[0].frames === 15 && undone.can_redo, 'the undo did not survive a reload');

      const download = async (format) => {
        await page.selectOption('#piece-format', format);
        const [d] = await Promise.all([page.waitForEvent('download'), page.click('#piece-export')]);
        const out = path.join(artifacts, `piece.${format.replace(':', '-')}`);
        await d.saveAs(out);
        return out;
      };
      const npy = await download('npy');
      expect(fs.readFileSync(npy).subarray(0, 6).toString('latin1') === '\x93NUMPY', 'piece NPY is not an NPY file');
      const bvhOut = fs.readFileSync(await download('bvh'), 'latin1');
      expect(bvhOut.startsWith('HIERARCHY') && bvhOut.includes(`Frames: ${undone.layout.frames}`), 'piece BVH has the wrong header or length');
      // A GLB on a rig's joint names, for a character rigged elsewhere.
      const glb = fs.readFileSync(await download('glb:mixamo'), 'latin1');
      expect(glb.startsWith('glTF') && glb.includes('mixamorig:Hips'), 'piece GLB for Mixamo lacks the rig names');
      const html = fs.readFileSync(await download('html'), 'utf8');
      expect(html.includes('<html') && html.length > 100000, 'piece HTML is not a player page');
      await page.setInputFiles('#file-input', npy);
      await page.waitForFunction((n) => document.querySelector('#frame-counter').textContent.includes(`/ ${n}`), undone.layout.frames, { timeout: 30000 });
      // C3D too: exported, re-imported, the same length on stage.
      const c3d = await download('c3d');
      expect(fs.readFileSync(c3d)[1] === 0x50, 'piece C3D lacks the C3D header byte');
      const before = await page.evaluate(() => window.choreoStudio.state.takes.length);
      await page.setInputFiles('#file-input', c3d);
      await page.waitForFunction((n) => window.choreoStudio.state.takes.length === n + 1, before, { timeout: 30000 });
      await page.waitForFunction(() => window.choreoStudio.state.stage[0]?.meta.format === 'c3d', null, { timeout: 30000 });
      const c3dTake = await page.evaluate(() => window.choreoStudio.state.stage[0].meta);
      expect(c3dTake.frames === undone.layout.frames && c3dTake.points === 43, `re-imported C3D: ${c3dTake.frames} frames, ${c3dTake.points} points`);
      if (ae !== null) {
        // A seam that walks the pose AE's latent space instead of cross-fading: same length.
        await page.selectOption('#track select[aria-label="seam 1 blend"]', String(ae));
        await page.waitForFunction((m) => window.choreoStudio.state.piece.body.seams[0].model_id === m, ae);
        const latest = await page.evaluate(() => window.choreoStudio.state.piece);
        await page.click('#piece-play');
        await page.waitForFunction((want) => window.choreoStudio.state.stage[0]?.meta.name === want, `${latest.name} (v${latest.version})`, { timeout: 30000 });
        expect(await page.evaluate(() => window.choreoStudio.viewer.frameCount) === undone.layout.frames, 'the latent seam changed the length');
      }
      if (rnn !== null) {
        // A seam generated by the RNN (the model's frames between the two clips): same length.
        await page.selectOption('#track select[aria-label="seam 1 blend"]', String(rnn));
        await page.waitForFunction((m) => window.choreoStudio.state.piece.body.seams[0].model_id === m, rnn);
        const latest = await page.evaluate(() => window.choreoStudio.state.piece);
        await page.click('#piece-play');
        await page.waitForFunction((want) => window.choreoStudio.state.stage[0]?.meta.name === want, `${latest.name} (v${latest.version})`, { timeout: 60000 });
        expect(await page.evaluate(() => window.choreoStudio.viewer.frameCount) === undone.layout.frames, 'the generated seam changed the length');
      }
    });

    await test('dragging a take onto the track places it, dragging a clip moves it', async () => {
      const clipTakes = () => page.evaluate(() => window.choreoStudio.state.piece.body.clips.map((c) => c.take_id));
      const start = await clipTakes();
      const phrase = page.locator('#takes li').filter({ has: page.locator('.take-name', { hasText: /vary|sample/ }) }).first();
      const phraseId = Number(await phrase.getAttribute('data-id'));
      await phrase.dragTo(page.locator('#track'), { targetPosition: { x: 4, y: 20 } });
      // Until the clip lands or the drop is refused: the message line already holds the last
      // piece's summary ("4 clip(s), …"), so only an error there means a refusal.
      await page.waitForFunction((n) => window.choreoStudio.state.piece.body.clips.length === n || document.querySelector('#timeline-msg').classList.contains('error'), start.length + 1, { timeout: 30000 });
      expect(await page.evaluate(() => window.choreoStudio.state.piece.body.clips.length) === start.length + 1, `the drop was refused: ${await page.textContent('#timeline-msg')}`);
      const placed = await clipTakes();
      expect(placed[0] === phraseId, `the dropped take is not the first clip: ${placed}`);
      await page.screenshot({ path: path.join(artifacts, 'studio-timeline-drop.png') });
      // The new first clip dragged past the second one's middle goes after it.
      const second = page.locator('#track .clip').nth(1);
      const box = await second.boundingBox();
      await page.locator('#track .clip').first().locator('.clip-name').dragTo(second, { targetPosition: { x: box.width - 10, y: 10 } });
      await page.waitForFunction((id) => window.choreoStudio.state.piece.body.clips[1].take_id === id, phraseId, { timeout: 30000 });
      const moved = await clipTakes();
      expect(JSON.stringify(moved) === JSON.stringify([start[0], phraseId, ...start.slice(1)]), `clips after the move: ${moved}`);
    });

    if (BENCH_MOVES > 0 && vae !== null) {
      await test(`benchmark: σ release → drawn over ${BENCH_MOVES} moves`, async () => {
        await viewTake(page, 1, '60_10_scaled');
        await page.selectOption('#layout', 'ghost');
        // Paused, as when a choreographer tries σ values: a playing stage redraws every frame,
        // and in headless Chromium's software WebGL each draw takes tens of milliseconds.
        await page.evaluate(() => { window.choreoStudio.viewer.playing = false; });
        const details = await page.evaluate(async (moves) => {
          const out = [];
          const slider = document.querySelector('#vary-sigma');
          for (let i = 0; i < moves; i++) {
            const done = new Promise((r) => window.addEventListener('choreo:varied', (ev) => r(ev.detail), { once: true }));
            slider.value = String(((i * 37) % 400) / 100);
            slider.dispatchEvent(new Event('change'));
            out.push(await done);
          }
          return out;
        }, BENCH_MOVES);
        const summary = (key) => {
          const v = details.map((d) => d[key]).sort((a, b) => a - b);
          return `median ${quantile(v, 0.5).toFixed(1)} ms, p95 ${quantile(v, 0.95).toFixed(1)} ms`;
        };
        console.log(`bench: σ release → drawn, ${details.length} moves: ${summary('ms')}`);
        // Where the time goes: the request (fetch and JSON), putting it on stage, the draw.
        for (const key of ['requestMs', 'stageMs', 'drawMs'])
          console.log(`bench:   ${key}: ${summary(key)}`);
        // The same request from the page without the panel, then from node: what is left of
        // requestMs above is the page's own work between the reply and the panel.
        const alone = await page.evaluate(async ([model, take]) => {
          const out = [];
          for (let i = 0; i < 20; i++) {
            const t0 = performance.now();
            await (await fetch('/api/vary', { method: 'POST', headers: { 'Content-Type': 'application/json' },
              body: JSON.stringify({ model_id: model, take_id: take, sigma: 1, start: 0, count: 1 }) })).json();
            out.push(performance.now() - t0);
          }
          return out.sort((a, b) => a - b);
        }, [vae, await page.evaluate(() => window.choreoStudio.state.takes[0].id)]);
        console.log(`bench:   /api/vary fetched by the page alone: median ${quantile(alone, 0.5).toFixed(1)} ms, p95 ${quantile(alone, 0.95).toFixed(1)} ms`);
        // Requests per second for /api/vary from 4 concurrent clients.
        const take = await page.evaluate(() => window.choreoStudio.state.stage[0].meta.id);
        const per = 25;
        const t0 = performance.now();
        await Promise.all([0, 1, 2, 3].map(async (c) => {
          for (let i = 0; i < per; i++) {
            const res = await fetch(url + 'api/vary', { method: 'POST', headers: { 'Content-Type': 'application/json' },
              body: JSON.stringify({ model_id: vae, take_id: take, sigma: 1.0, count: 1, seed: c * 1000 + i }) });
            expect(res.ok, `vary failed: ${res.status}`);
            await res.arrayBuffer();
          }
        }));
        const secs = (performance.now() - t0) / 1000;
        console.log(`bench: /api/vary, 4 concurrent clients, ${4 * per} requests: ${(4 * per / secs).toFixed(1)} requests/s`);
      });

      await test('benchmark: filtering a 200-take library', async () => {
        const take = await page.evaluate(() => window.choreoStudio.state.takes[0].id);
        let count = (await (await fetch(url + 'api/takes')).json()).takes.length;
        while (count < 200) {
          const res = await fetch(url + 'api/vary', { method: 'POST', headers: { 'Content-Type': 'application/json' },
            body: JSON.stringify({ model_id: vae, take_id: take, sigma: 1.0, count: Math.min(16, 200 - count) }) });
          for (const v of (await res.json()).variations) {
            await fetch(url + 'api/vary/keep', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ vid: v.vid }) });
            count++;
          }
        }
        await page.evaluate(() => window.choreoStudio.refresh());
        await page.waitForFunction(() => document.querySelectorAll('#takes li').length >= 200);
        const times = await page.evaluate(async () => {
          const box = document.querySelector('#take-search');
          const out = [];
          for (let round = 0; round < 5; round++)
            for (const q of ['v', 'va', 'var', 'vary-s1', 'pc', '60_10', 'zzz', '']) {
              const t0 = performance.now();
              box.value = q;
              box.dispatchEvent(new Event('input'));
              // Until the filtered list has been laid out and painted.
              await new Promise((r) => requestAnimationFrame(() => setTimeout(r, 0)));
              out.push(performance.now() - t0);
            }
          return out.sort((a, b) => a - b);
        });
        const rows = await page.evaluate(() => document.querySelectorAll('#takes li').length);
        console.log(`bench: ${rows}-take library, search typed → list painted, ${times.length} filters: median ${quantile(times, 0.5).toFixed(1)} ms, p95 ${quantile(times, 0.95).toFixed(1)} ms`);
      });
    }

    await test('drawing on the latent map decodes a dance (or the server\'s reason)', async () => {
      await viewTake(page, 1, '60_10_scaled');
      await page.click('#tabs button[data-tab="latent"]');
      if (ae !== null) {
        await page.selectOption('#latent-model', String(ae));
        await page.waitForFunction(() => /training poses/.test(document.querySelector('#latent-msg').textContent), null, { timeout: 60000 });
      }
      const box = await page.locator('#latent-map').boundingBox();
      await page.mouse.move(box.x + 40, box.y + 40);
      await page.mouse.down();
      for (let i = 0; i < 20; i++) await page.mouse.move(box.x + 40 + i * 10, box.y + 120 + Math.sin(i / 3) * 60);
      await page.mouse.up();
      await page.waitForFunction(() => /decoded|not available|error|model/.test(document.querySelector('#latent-msg').textContent), null, { timeout: 30000 });
      const text = await page.textContent('#latent-msg');
      await page.screenshot({ path: path.join(artifacts, 'studio-latent.png') });
      if (ae === null) return expect(text.length > 0, 'no message after drawing');
      expect(/decoded a 120-frame dance/.test(text), `unexpected latent message: ${text}`);
      expect(await page.evaluate(() => window.choreoStudio.viewer.frameCount) === 120, 'the drawn dance is not on stage');
    });

    await test('t-SNE and UMAP maps of the same poses are drawn off the page\'s thread, and a path drawn on one dances', async () => {
      if (ae === null) return;
      await page.click('#tabs button[data-tab="latent"]');
      await page.waitForFunction(() => /training poses/.test(document.querySelector('#latent-msg').textContent), null, { timeout: 60000 });
      await page.click('#latent-embed');
      await page.waitForFunction(() => /poses in/.test(document.querySelector('#latent-tsne-info').textContent)
        && /poses in/.test(document.querySelector('#latent-umap-info').textContent), null, { timeout: 120000 });
      console.log(`     t-SNE: ${await page.textContent('#latent-tsne-info')}; UMAP: ${await page.textContent('#latent-umap-info')}`);
      for (const id of ['#latent-map-tsne', '#latent-map-umap']) {
        const lit = await page.evaluate((sel) => {
          const c = document.querySelector(sel), d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
          let n = 0;
          for (let i = 0; i < d.length; i += 4) if (d[i + 2] > 60) n++;
          return n;
        }, id);
        expect(lit > 200, `${id}: only ${lit} lit pixels, the map is not drawn`);
      }
      const box = await page.locator('#latent-map-tsne').boundingBox();
      await page.mouse.move(box.x + 60, box.y + 60);
      await page.mouse.down();
      for (let i = 0; i < 15; i++) await page.mouse.move(box.x + 60 + i * 10, box.y + 100 + Math.sin(i / 3) * 40);
      await page.mouse.up();
      await page.waitForFunction(() => /decoded|error|must/.test(document.querySelector('#latent-msg').textContent), null, { timeout: 30000 });
      const text = await page.textContent('#latent-msg');
      expect(/decoded a 120-frame dance from the path on the t-SNE map/.test(text), `unexpected message: ${text}`);
      expect(await page.evaluate(() => window.choreoStudio.viewer.frameCount) === 120, 'the drawn dance is not on stage');
      await page.screenshot({ path: path.join(artifacts, 'studio-latent-maps.png'), fullPage: true });
    });

    // CHOREO_BENCH_UMAP=N: UMAP of N poses (issue 16: 20,000 in < 10 s without freezing the
    // page), from a pose AE trained briefly on enough CMU salsa takes.
    if (Number(process.env.CHOREO_BENCH_UMAP) > 0) await test('bench: UMAP of many poses', async () => {
      const want = Number(process.env.CHOREO_BENCH_UMAP);
      const dir = path.join(shared, 'data', 'cmu-salsa');
      const ids = [];
      let frames = 0;
      for (const f of fs.readdirSync(dir).filter((n) => n.endsWith('.bvh')).sort()) {
        if (frames >= want) break;
        const res = await fetch(`${url}api/import?name=${f}`, { method: 'POST', body: fs.readFileSync(path.join(dir, f)) });
        const take = (await res.json()).take;
        ids.push(take.id);
        frames += take.frames;
      }
      expect(frames >= want, `only ${frames} frames in ${dir}`);
      const res = await fetch(url + 'api/train', {
        method: 'POST', headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ take_ids: ids, family: 'pose-ae', preset: 'quick', name: 'bench-umap', settings: { steps: 4, hidden: 32, latent: 8, 'checkpoint-every': 4 } }),
      });
      const job = (await res.json()).job;
      let model = null;
      while (model === null) {
        const j = (await (await fetch(url + 'api/jobs')).json()).jobs.find((x) => x.id === job.id);
        if (j.status !== 'running') { expect(j.status === 'finished', `bench pose AE ${j.status}: ${j.message}`); model = j.model_id; }
        else await new Promise((r) => setTimeout(r, 250));
      }
      await page.evaluate(() => window.choreoStudio.refresh());
      await page.click('#tabs button[data-tab="latent"]');
      await page.selectOption('#latent-model', String(model));
      // The map shows at most 4000 of the poses (the earlier model's had 1197).
      await page.waitForFunction(() => /^4000 training poses/.test(document.querySelector('#latent-msg').textContent), null, { timeout: 120000 });
      // The page's longest stall while UMAP runs: the worst lateness of a 10 ms timer.
      await page.evaluate(() => {
        const s = window.benchStall = { worst: 0, last: performance.now() };
        s.timer = setInterval(() => { const now = performance.now(); s.worst = Math.max(s.worst, now - s.last - 10); s.last = now; }, 10);
      });
      const started = Date.now();
      await page.click('#latent-embed');
      await page.waitForFunction((n) => Number(/^(\d+) poses in/.exec(document.querySelector('#latent-umap-info').textContent)?.[1]) >= n, want, { timeout: 300000 });
      const wall = Date.now() - started;
      const stall = await page.evaluate(() => { clearInterval(window.benchStall.timer); return window.benchStall.worst; });
      const info = await page.textContent('#latent-umap-info');
      console.log(`     bench UMAP: ${info} (worker); click → drawn ${(wall / 1000).toFixed(1)} s (loading the codes too); longest page stall ${stall.toFixed(0)} ms; load ${os.loadavg()[0].toFixed(2)}`);
      expect(Number(/^(\d+) poses/.exec(info)[1]) >= want, `UMAP of fewer poses than asked: ${info}`);
      await page.screenshot({ path: path.join(artifacts, 'studio-umap-bench.png'), fullPage: true });
    });

    await test('comparing two dancers draws both paths, the distance and 3 moments (or the server\'s reason)', async () => {
      await page.click('#tabs button[data-tab="compare"]');
      if (ae !== null) await page.selectOption('#compare-model', String(ae));
      const [a, b] = await page.evaluate(() => {
        const t = window.choreoStudio.state.takes;
        return [t.find((x) => x.name === '60_10_scaled').id, (t.find((x) => /vary/.test(x.name)) || t[0]).id];
      });
      await page.selectOption('#compare-a', String(a));
      await page.selectOption('#compare-b', String(b));
      await page.click('#compare-run');
      await page.waitForFunction(() => document.querySelector('#compare-msg').textContent.length > 0, null, { timeout: 60000 });
      const text = await page.textContent('#compare-msg');
      if (ae === null) return expect(/pose autoencoder|model/.test(text), `unexpected compare message: ${text}`);
      expect(/aligned frame pairs, mean distance/.test(text), `unexpected compare message: ${text}`);
      const moments = page.locator('#compare-moments button');
      expect(await moments.count() === 3, `expected 3 moments, got ${await moments.count()}`);
      const first = await moments.first().textContent();
      const aFrame = Number(/A frame (\d+)/.exec(first)[1]);
      await moments.first().click();
      await page.waitForFunction(() => window.choreoStudio.state.stage.length === 2);
      expect(await page.evaluate(() => window.choreoStudio.viewer.frame) === aFrame, 'the stage is not at the moment');
      await page.screenshot({ path: path.join(artifacts, 'studio-compare.png') });
    });

    await test('recording the stage gives a WebM kept in the workspace that plays in a <video>', async () => {
      await viewTake(page, 1, '60_10_scaled');
      const [download] = await Promise.all([
        page.waitForEvent('download', { timeout: 30000 }),
        (async () => { await page.click('#record'); await page.waitForTimeout(2500); await page.click('#record'); })(),
      ]);
      const out = path.join(artifacts, 'stage.webm');
      await download.saveAs(out);
      const bytes = fs.readFileSync(out);
      expect(bytes.length > 1000 && bytes.readUInt32BE(0) === 0x1a45dfa3, `not a WebM file (${bytes.length} bytes)`);
      const list = (await (await fetch(url + 'api/recordings')).json()).recordings;
      expect(list.length === 1 && list[0].bytes === bytes.length, `workspace recordings: ${JSON.stringify(list)}`);
      const played = await page.evaluate(async (name) => {
        const v = document.createElement('video');
        v.muted = true;
        v.src = `/api/recordings/${name}`;
        document.body.append(v);
        await new Promise((ok, bad) => { v.onloadeddata = ok; v.onerror = () => bad(new Error(`video error: ${v.error && v.error.message}`)); });
        await v.play();
        await new Promise((r) => setTimeout(r, 800));
        const result = { width: v.videoWidth, height: v.videoHeight, time: v.currentTime };
        v.remove();
        return result;
      }, list[0].name);
      expect(played.width > 0 && played.height > 0 && played.time > 0, `the recording does not play: ${JSON.stringify(played)}`);
      // The Recordings tab lists it, downloads it again and deletes it.
      await page.click('#tabs button[data-tab="recordings"]');
      const row = page.locator(`#recordings li[data-name="${list[0].name}"]`);
      await row.waitFor();
      const [again] = await Promise.all([page.waitForEvent('download'), row.locator('button:text-is("Download")').click()]);
      expect(fs.readFileSync(await again.path()).length === bytes.length, 'the downloaded recording differs');
      page.once('dialog', (d) => d.accept());
      await row.locator('button:text-is("Delete")').click();
      await page.waitForFunction(() => /deleted/.test(document.querySelector('#recordings-msg').textContent));
      expect(await page.locator('#recordings li').count() === 0, 'the deleted recording is still listed');
      const left = (await (await fetch(url + 'api/recordings')).json()).recordings;
      expect(left.length === 0, `recordings left in the workspace: ${JSON.stringify(left)}`);
    });

    await test('the Live panel streams OSC to a host:port, moves σ on the running stream, names a bad address, stops', async () => {
      await page.click('#tabs button[data-tab="live"]');
      if (rnn === null) return;
      const dgram = await import('node:dgram');
      const socket = dgram.createSocket('udp4');
      let bundles = 0;
      socket.on('message', () => { bundles += 1; });
      await new Promise((ok) => socket.bind(0, '127.0.0.1', ok));
      try {
        await page.selectOption('#live-model', String(rnn));
        await page.fill('#live-to', 'nocolon');
        await page.click('#live-start');
        await page.waitForFunction(() => document.querySelector('#live-msg').textContent.length > 0);
        const bad = await page.textContent('#live-msg');
        expect(/^to 'nocolon': expected HOST:PORT/.test(bad), `unexpected message for a bad address: ${bad}`);
        await page.fill('#live-to', `127.0.0.1:${socket.address().port}`);
        await page.click('#live-start');
        await page.waitForFunction(() => /frames\/s/.test(document.querySelector('#live-figures').textContent), null, { timeout: 30000 });
        for (let i = 0; i < 100 && bundles < 10; ++i) await new Promise((r) => setTimeout(r, 50));
        expect(bundles >= 10, `only ${bundles} OSC bundles arrived`);
        await page.$eval('#live-sigma', (el) => { el.value = '1.5'; el.dispatchEvent(new Event('input')); });
        let sigma = null;
        for (let i = 0; i < 100 && sigma !== 1.5; ++i) {
          sigma = (await (await fetch(url + 'api/live')).json()).sigma;
          if (sigma !== 1.5) await new Promise((r) => setTimeout(r, 50));
        }
        expect(sigma === 1.5, `the running stream's σ is ${sigma} after the slider moved to 1.5`);
        await page.screenshot({ path: path.join(artifacts, 'studio-live.png') });
        await page.click('#live-stop');
        await page.waitForFunction(() => document.querySelector('#live-figures').textContent === 'not streaming');
        expect((await (await fetch(url + 'api/live')).json()).running === false, 'the stream still runs after Stop');
      } finally {
        socket.close();
      }
    });

    await test('the Direct panel regenerates a stretch as K choices, keeps one and undoes the keep', async () => {
      if (vae === null) return;
      await page.selectOption('#layout', 'ghost');
      await viewTake(page, 1, '60_10_scaled');
      const source = await page.evaluate(() => window.choreoStudio.state.stage[0].meta);
      await page.click('#tabs button[data-tab="direct"]');
      await page.selectOption('#direct-model', String(vae));
      const mark = async (frame, button) => {
        await page.evaluate((f) => { const v = window.choreoStudio.viewer; v.playing = false; v.seek(f); }, frame);
        await page.click(button);
      };
      await mark(100, '#direct-mark-in');
      await mark(160, '#direct-mark-out');
      expect(await page.inputValue('#direct-in') === '100' && await page.inputValue('#direct-out') === '160', 'mark in / out did not take the frame on stage');
      await mark(130, '#direct-pin');
      expect(await page.locator('#direct-keys li').count() === 1, 'the pinned pose is not listed');
      // A whole-body key cannot go with a body region: the server's reason, in words.
      const regions = await page.evaluate(() => [...document.querySelectorAll('#direct-joints option')].map((o) => o.value));
      expect(regions.includes('arms') && regions.includes('left-leg'), `body regions offered: ${regions}`);
      await page.selectOption('#direct-joints', 'arms');
      await page.click('#direct-run');
      await page.waitForFunction(() => /whole-body key cannot steer a body region/.test(document.querySelector('#direct-msg').textContent), null, { timeout: 30000 });
      await page.selectOption('#direct-joints', '');
      // A floor path drawn across the top view.
      const box = await page.locator('#direct-path').boundingBox();
      await page.mouse.move(box.x + box.width * 0.3, box.y + box.height * 0.5);
      await page.mouse.down();
      for (let i = 1; i <= 10; i++) await page.mouse.move(box.x + box.width * (0.3 + 0.04 * i), box.y + box.height * (0.5 - 0.02 * i));
      await page.mouse.up();
      await page.fill('#direct-count', '3');
      await page.click('#direct-run');
      await page.waitForFunction(() => /3 choice\(s\) for frames 100–160/.test(document.querySelector('#direct-msg').textContent), null, { timeout: 60000 });
      const shown = await page.evaluate(() => {
        const s = window.choreoStudio.state.stage;
        const P = s[0].frames.points, at = (f) => f * P * 3;
        const same = (a, b, from, to) => a.frames.data.slice(at(from), at(to)).every((x, i) => x === b.frames.data[at(from) + i]);
        return { n: s.length, offset: s[0].meta.offset, before: same(s[1], s[0], 0, 60), after: same(s[1], s[0], 120, 180), inside: same(s[1], s[0], 70, 110) };
      });
      expect(shown.n === 4 && shown.offset === 40, `stage after Regenerate: ${JSON.stringify(shown)}`);
      expect(shown.before && shown.after && !shown.inside, `a choice does not keep the frames outside the stretch: ${JSON.stringify(shown)}`);
      await page.waitForTimeout(200);
      await page.screenshot({ path: path.join(artifacts, 'studio-direct.png') });
      const before = await page.evaluate(() => window.choreoStudio.state.takes.length);
      await page.click('#direct-choices button:text-is("Keep 2")');
      await page.waitForFunction(() => /kept choice 2/.test(document.querySelector('#direct-msg').textContent), null, { timeout: 30000 });
      const kept = await page.evaluate(() => window.choreoStudio.state.takes.at(-1));
      expect(kept.parent_id === source.id && kept.frames === source.frames && kept.settings.kind === 'fill', `kept take: ${JSON.stringify(kept)}`);
      expect(await page.evaluate(() => window.choreoStudio.state.takes.length) === before + 1, 'Keep did not add one take');
      await page.click('#direct-undo');
      await page.waitForFunction(() => /undone/.test(document.querySelector('#direct-msg').textContent), null, { timeout: 30000 });
      expect(await page.evaluate(() => window.choreoStudio.state.takes.length) === before, 'Undo keep left the kept take');
      expect(await page.evaluate(() => window.choreoStudio.state.stage[0].meta.id) === source.id, 'Undo keep did not return to the source');
    });

    // Last but one: the couple joins the library, which the tests above count.
    await test('a duet take plays both dancers, each in its own colour with its own head', async () => {
      // A CMU salsa couple joined by the CLI, as a user would (choreo duet join).
      const couple = path.join(tmp, 'couple_02.json');
      const join = spawnSync(exe, ['duet', 'join', path.join(shared, 'data', 'cmu-salsa', '60_02_scaled.bvh'),
        path.join(shared, 'data', 'cmu-salsa', '61_02_scaled.bvh'), couple, '--fps', '30'], { encoding: 'utf8' });
      expect(join.status === 0, `duet join failed: ${join.stdout}${join.stderr}`);
      await page.setInputFiles('#file-input', couple);
      await page.waitForFunction(() => document.querySelector('#frame-counter').textContent.includes('/ 526'), null, { timeout: 30000 });
      const s = await page.evaluate(() => window.choreoStudio.viewer.stats());
      expect(s.bodies === 1 && s.dancers === 2 && s.heads === 2 && s.capsules >= 40, `duet stats: ${JSON.stringify(s)}`);
      await page.locator('#viewport').screenshot({ path: path.join(artifacts, 'studio-duet.png') });
      const px = await canvasPixels(page);
      expect(px.figure > 400 && px.blue > 400, `the two dancers are not drawn in two colours: ${JSON.stringify(px)}`);
    });

    await test('no uncaught errors in the page', async () => {
      expect(consoleErrors.length === 0, consoleErrors.join('\n'));
    });
  } catch (e) {
    results.push(['setup', false]);
    console.log(`FAIL setup: ${e.stack || e}\n--- server output ---\n${serverLog}`);
  } finally {
    await context?.close().catch(() => {});
    child.kill('SIGTERM');
    await new Promise((r) => (child.exitCode !== null ? r() : child.once('exit', r)));
    fs.rmSync(tmp, { recursive: true, force: true });
  }
  const passed = results.filter((r) => r[1]).length;
  const failed = results.length - passed;
  console.log(`${passed} passed, ${failed} failed`);
  process.exit(failed ? 1 : 0);
}

main();
