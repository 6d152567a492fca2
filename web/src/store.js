// The state the panels share, in named slices (takes, models, stage, ...). A panel reads the
// slices it needs, changes them with set(), and subscribes to the ones it draws: set() calls
// each subscriber once, after all the changed slices are in, so a panel never draws half an
// update and never needs to know which other panel changed something.
export function createStore(initial) {
  const state = { ...initial };
  const listeners = new Map();  // slice name -> Set of callbacks

  function set(patch) {
    const due = new Set();
    for (const [key, value] of Object.entries(patch)) {
      state[key] = value;
      for (const fn of listeners.get(key) || []) due.add(fn);
    }
    for (const fn of due) fn(state);
  }

  // fn(state) runs after any of `keys` changes; returns a function that unsubscribes.
  function subscribe(keys, fn) {
    for (const key of keys) {
      if (!listeners.has(key)) listeners.set(key, new Set());
      listeners.get(key).add(fn);
    }
    return () => { for (const key of keys) listeners.get(key).delete(fn); };
  }

  return { state, set, subscribe };
}
