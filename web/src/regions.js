// The body-region picker of the Vary and Direct panels: the groups the take on stage has
// (its metadata's `regions`, from the library's regions_of), "whole body" first. The value is
// what /api/vary and /api/fill take as `joints` ('' for the whole body).
export function bindRegionSelect(store, select) {
  const fill = ({ stage }) => {
    const keep = select.value;
    const regions = (stage[0] && stage[0].meta.regions) || [];
    select.replaceChildren(new Option('whole body', ''));
    for (const r of regions.filter((x) => x !== 'all')) select.append(new Option(r, r));
    if ([...select.options].some((o) => o.value === keep)) select.value = keep;
  };
  store.subscribe(['stage'], fill);
  fill(store.state);
}
