// Runs t-SNE (tsne-js) or UMAP (umap-js) off the page's thread, so the studio stays responsive
// while the latent map is projected. In: {method: 'tsne' | 'umap', rows: [[code...]...], seed}.
// Out: {points: [[x, y]...] in [-0.95, 0.95], ms} or {error}.
import { UMAP } from 'umap-js';
import TSNE from 'tsne-js/build/tsne.min.js';

// A small seeded generator: the same poses give the same map each time.
function mulberry32(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function scaled(points) {
  let lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
  for (const [x, y] of points) {
    lo = [Math.min(lo[0], x), Math.min(lo[1], y)];
    hi = [Math.max(hi[0], x), Math.max(hi[1], y)];
  }
  const half = Math.max(hi[0] - lo[0], hi[1] - lo[1], 1e-9) / 2;
  const mid = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2];
  return points.map(([x, y]) => [0.95 * (x - mid[0]) / half, 0.95 * (y - mid[1]) / half]);
}

self.onmessage = (ev) => {
  const { method, rows, seed = 1 } = ev.data;
  const started = performance.now();
  try {
    let points;
    if (method === 'umap') {
      const umap = new UMAP({ nComponents: 2, nNeighbors: Math.min(15, rows.length - 1), minDist: 0.1, random: mulberry32(seed) });
      points = umap.fit(rows);
    } else {
      const tsne = new TSNE({ dim: 2, perplexity: Math.min(30, Math.floor((rows.length - 1) / 3)), earlyExaggeration: 4, learningRate: 100, nIter: 250, metric: 'euclidean' });
      tsne.init({ data: rows, type: 'dense' });
      tsne.run();
      points = tsne.getOutputScaled();
    }
    self.postMessage({ points: scaled(points), ms: performance.now() - started });
  } catch (e) {
    self.postMessage({ error: `${method}: ${e.message || e}` });
  }
};
