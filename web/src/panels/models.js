// The Models list in the library column, and the model pickers of the tool panels: a picker
// bound here follows the `models` slice, showing the models of the families it accepts.
const $ = (id) => document.getElementById(id);

export function setupModels({ store }) {
  store.subscribe(['models'], ({ models }) => {
    const ul = $('models');
    ul.replaceChildren();
    if (!models.length) {
      const li = document.createElement('li');
      li.className = 'meta';
      li.textContent = 'No models yet: train one in the Train panel.';
      ul.append(li);
    }
    for (const m of models) {
      const li = document.createElement('li');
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
  });
}

// Keeps `select` listing the models whose family is one of `families`, keeping its choice.
export function bindModelSelect(store, select, families) {
  const fill = ({ models }) => {
    const keep = select.value;
    select.replaceChildren();
    for (const m of models.filter((x) => families.includes(x.family))) select.append(new Option(`${m.name} (${m.family})`, m.id));
    if (!select.options.length) select.append(new Option('(no model of this kind)', ''));
    if ([...select.options].some((o) => o.value === keep)) select.value = keep;
    select.dispatchEvent(new Event('models-changed'));
  };
  store.subscribe(['models'], fill);
  fill(store.state);
}
