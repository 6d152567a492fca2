// The tool tabs on the right. Each panel adds its own tab with its own markup, so a new panel
// is one new file and one line in main.js; `shown` fires on the section when its tab opens.
const nav = () => document.getElementById('tabs');

export function addTab(id, label, html) {
  const button = document.createElement('button');
  button.dataset.tab = id;
  button.textContent = label;
  const section = document.createElement('section');
  section.id = `tab-${id}`;
  section.className = 'tab';
  section.innerHTML = html;
  if (!nav().children.length) { button.classList.add('active'); section.classList.add('active'); }
  button.onclick = () => {
    for (const b of nav().children) b.classList.toggle('active', b === button);
    for (const s of document.querySelectorAll('#tools .tab')) s.classList.toggle('active', s === section);
    section.dispatchEvent(new Event('shown'));
  };
  nav().append(button);
  document.getElementById('tools').append(section);
  return section;
}

// Sets a panel's message line; errors are red.
export function say(el, text, isError = false) {
  el.textContent = text;
  el.classList.toggle('error', isError);
}
