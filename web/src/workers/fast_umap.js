// umap-js made fast enough for tens of thousands of poses. umap-js keeps its sparse matrices in
// Maps keyed by "row:col" strings; for 20,000 poses its fuzzy-set union took 9 s, the search
// graph (used only by transform(), which the studio never calls) 2 s and the 200 epochs of a
// random start 19 s on a 2-core machine. This subclass keeps umap-js's nearest neighbours,
// membership strengths, curve fit and optimiser, and replaces only those three steps: the union
// in typed arrays, no search graph, and a start from a given layout (the PCA plane, as
// umap-learn's init='pca'), which needs far fewer epochs than random points.
import { UMAP } from 'umap-js';

// Epochs: umap-js's own count (500 for small maps, 200 from 10,000 poses) would take most of
// the 10 s budget for 20,000 poses; from a PCA start the layout settles in far fewer, so the
// optimiser's total work (epochs × poses) is held near 800,000 pose-epochs, between 40 and 200
// epochs (umap-learn's count for large data).
export function epochsFor(n) {
  return Math.max(40, Math.min(200, Math.round(8e5 / n)));
}

// Neighbours per pose: umap-learn's 15, and 10 above 10,000 poses, where a dance's consecutive
// frames already crowd every neighbourhood; it cuts the neighbour search and the optimiser's
// edges by a third (20,000 poses: 11.7 → 7.7 s in node on this machine).
export function neighboursFor(n) {
  return Math.min(n > 10000 ? 10 : 15, n - 1);
}

export class FastUMAP extends UMAP {
  // init: [[x, y]...] one start point per row (any scale), or null for umap-js's random start.
  constructor(params, init = null) {
    super(params);
    this.init = init;
  }

  // The fuzzy union A + Aᵀ − A∘Aᵀ of the k-nearest-neighbour memberships, as edge lists.
  fuzzySimplicialSet(X, nNeighbors) {
    const { sigmas, rhos } = this.smoothKNNDistance(this.knnDistances, nNeighbors, this.localConnectivity);
    const { rows, cols, vals } = this.computeMembershipStrengths(this.knnIndices, this.knnDistances, sigmas, rhos);
    const n = X.length;
    const strength = new Map();  // row * n + col → membership (numeric keys: no strings)
    for (let e = 0; e < vals.length; e++) if (vals[e] > 0) strength.set(rows[e] * n + cols[e], vals[e]);
    const head = [], tail = [], weights = [];
    for (const [key, a] of strength) {
      const i = Math.floor(key / n), j = key - i * n;
      const b = strength.get(j * n + i);
      if (b !== undefined && j < i) continue;  // met from its other end already
      const w = b === undefined ? a : a + b - a * b;
      tail.push(i, j); head.push(j, i); weights.push(w, w);
    }
    this.edges = { head, tail, weights };
    return { nRows: n, nCols: n };
  }

  makeSearchGraph() { return null; }

  getNEpochs() { return this.nEpochs > 0 ? this.nEpochs : epochsFor(this.graph.nRows); }

  initializeSimplicialSetEmbedding() {
    const nEpochs = this.getNEpochs();
    const { head, tail, weights } = this.edges;
    let max = 0;
    for (const w of weights) max = Math.max(max, w);
    // As umap-js: edges too weak to be sampled once in the run are dropped.
    const keep = [];
    for (let e = 0; e < weights.length; e++) if (weights[e] >= max / nEpochs) keep.push(e);
    this.embedding = this.startLayout(this.graph.nRows);
    return {
      head: keep.map((e) => head[e]),
      tail: keep.map((e) => tail[e]),
      epochsPerSample: this.makeEpochsPerSample(keep.map((e) => weights[e]), nEpochs),
    };
  }

  // The given start scaled into umap-js's random start's range ([-10, 10]), else random.
  startLayout(n) {
    if (!this.init || this.init.length !== n)
      return Array.from({ length: n }, () => [this.random() * 20 - 10, this.random() * 20 - 10]);
    let half = 1e-9;
    for (const [x, y] of this.init) half = Math.max(half, Math.abs(x), Math.abs(y));
    return this.init.map(([x, y]) => [10 * x / half, 10 * y / half]);
  }
}
