// Runs t-SNE (tsne-js) or UMAP (umap-js, through fast_umap.js) off the page's thread, so the
// studio stays responsive while the latent map is projected. In: {method: 'tsne' | 'umap',
// flat: Float32Array of rows × dims codes (transferred, not copied), dims, init: [[x, y]...] (the
// rows' PCA points, UMAP's start), seed}. Out: {progress: 0..1} during UMAP's epochs, then
// {points: [[x, y]...] in [-0.95, 0.95], ms, epochs} or {error}.
import TSNE from 'tsne-js/build/tsne.min.js';
import { FastUMAP, neighboursFor } from './fast_umap.js';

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
  const { method, flat, dims, init = null, seed = 1 } = ev.data;
  const started = performance.now();
  const n = flat.length / dims;
  try {
    let points, epochs;
    if (method === 'umap') {
      const rows = Array.from({ length: n }, (_, i) => flat.subarray(i * dims, (i + 1) * dims));
      const umap = new FastUMAP({ nComponents: 2, nNeighbors: neighboursFor(n), minDist: 0.1, random: mulberry32(seed) }, init);
      epochs = umap.initializeFit(rows);
      self.postMessage({ progress: 0, epochs });
      for (let e = 1; e <= epochs; e++) {
        umap.step();
        if (e % 10 === 0) self.postMessage({ progress: e / epochs, epochs });
      }
      points = umap.getEmbedding();
    } else {
      const rows = Array.from({ length: n }, (_, i) => Array.from(flat.subarray(i * dims, (i + 1) * dims)));
      const tsne = new TSNE({ dim: 2, perplexity: Math.min(30, Math.floor((rows.length - 1) / 3)), earlyExaggeration: 4, learningRate: 100, nIter: 250, metric: 'euclidean' });
      tsne.init({ data: rows, type: 'dense' });
      tsne.run();
      points = tsne.getOutputScaled();
    }
    self.postMessage({ points: scaled(points), ms: performance.now() - started, epochs });
  } catch (e) {
    self.postMessage({ error: `${method}: ${e.message || e}` });
  }
};
