#include "export/html_player.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/presets.h"

namespace choreo {

namespace fs = std::filesystem;

namespace {

std::string base64(const void* data, size_t size) {
  static const char* kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (size_t i = 0; i < size; i += 3) {
    const unsigned v = unsigned(p[i]) << 16 | (i + 1 < size ? unsigned(p[i + 1]) << 8 : 0) |
                       (i + 2 < size ? unsigned(p[i + 2]) : 0);
    out += kTable[v >> 18 & 63];
    out += kTable[v >> 12 & 63];
    out += i + 1 < size ? kTable[v >> 6 & 63] : '=';
    out += i + 2 < size ? kTable[v & 63] : '=';
  }
  return out;
}

// JSON inside <script type="application/json">: "</" would end the element early.
std::string script_safe(std::string json) {
  for (size_t at = 0; (at = json.find("</", at)) != std::string::npos; at += 3)
    json.replace(at, 2, "<\\/");
  return json;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

// The player: plays on a timer (so the counter advances even where rendering stalls), draws
// with three.js when WebGL works, else with a 2D canvas; a small orbit control of its own
// (drag to turn, wheel to zoom) keeps three's example modules out of the file.
constexpr const char* kPlayerJs = R"JS(
const data = JSON.parse(document.getElementById('choreo-data').textContent);
const bytes = (s) => { const b = atob(s); const u = new Uint8Array(b.length);
  for (let i = 0; i < b.length; i++) u[i] = b.charCodeAt(i); return u; };
const takes = data.takes.map((t) => ({ ...t, pos: new Float32Array(bytes(t.positions).buffer) }));
const frames = Math.max(1, ...takes.map((t) => t.frames));
const frameEl = document.getElementById('frame'), scrub = document.getElementById('scrub');
const playBtn = document.getElementById('play');
let frame = 0, playing = true, draw = () => {};
scrub.max = String(frames - 1);
function setFrame(f) { frame = f; frameEl.textContent = String(f); scrub.value = String(f); draw(); }
playBtn.onclick = () => { playing = !playing; playBtn.textContent = playing ? 'Pause' : 'Play'; };
scrub.oninput = () => { playing = false; playBtn.textContent = 'Play'; setFrame(Number(scrub.value)); };
setInterval(() => { if (playing) setFrame((frame + 1) % frames); }, 1000 / data.fps);
document.addEventListener('keydown', (e) => { if (e.key === ' ') playBtn.onclick(); });

// Segment endpoints of take t at frame f: the mean of each edge group; null when unobserved.
function mean(t, f, group) {
  const out = [0, 0, 0];
  for (const p of group) {
    const o = (Math.min(f, t.frames - 1) * t.points + p) * 3;
    if (!Number.isFinite(t.pos[o])) return null;
    out[0] += t.pos[o]; out[1] += t.pos[o + 1]; out[2] += t.pos[o + 2];
  }
  return out.map((v) => v / group.length);
}
function segments(t, f) {
  const out = [];
  for (const [a, b] of t.edges) { const p = mean(t, f, a), q = mean(t, f, b); if (p && q) out.push([p, q]); }
  return out;
}
function joints(t, f) {
  const out = [];
  for (let p = 0; p < t.points; p++) { const v = mean(t, f, [p]); if (v) out.push(v); }
  return out;
}

// Orbit camera around the figures' centre.
const orbit = { theta: 0.6, phi: 1.2, radius: data.radius, target: [data.centre_x, 0.9, 0] };
const eye = () => [orbit.target[0] + orbit.radius * Math.sin(orbit.phi) * Math.sin(orbit.theta),
  orbit.target[1] + orbit.radius * Math.cos(orbit.phi),
  orbit.target[2] + orbit.radius * Math.sin(orbit.phi) * Math.cos(orbit.theta)];
let drag = null;
addEventListener('pointerdown', (e) => { if (e.target.tagName === 'CANVAS') drag = [e.clientX, e.clientY]; });
addEventListener('pointerup', () => { drag = null; });
addEventListener('pointermove', (e) => { if (!drag) return;
  orbit.theta -= (e.clientX - drag[0]) * 0.01;
  orbit.phi = Math.min(3.0, Math.max(0.1, orbit.phi - (e.clientY - drag[1]) * 0.01));
  drag = [e.clientX, e.clientY]; draw(); });
addEventListener('wheel', (e) => { orbit.radius = Math.min(100, Math.max(0.5, orbit.radius * Math.exp(e.deltaY * 0.001))); draw(); });
const colours = [0x4fc3f7, 0xffb74d, 0x81c784, 0xe57373, 0xba68c8, 0xfff176];

function three3d(THREE) {
  const renderer = new THREE.WebGLRenderer({ antialias: true });
  renderer.setPixelRatio(devicePixelRatio);
  document.getElementById('view').appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x111111);
  scene.add(new THREE.GridHelper(20, 40, 0x555555, 0x2a2a2a));
  const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 500);
  const figures = takes.map((t, i) => {
    const lines = new THREE.LineSegments(new THREE.BufferGeometry(),
      new THREE.LineBasicMaterial({ color: colours[i % colours.length] }));
    const dots = new THREE.Points(new THREE.BufferGeometry(),
      new THREE.PointsMaterial({ color: 0xffffff, size: 0.03 }));
    scene.add(lines, dots);
    return { t, lines, dots };
  });
  const resize = () => { renderer.setSize(innerWidth, innerHeight); camera.aspect = innerWidth / innerHeight; camera.updateProjectionMatrix(); };
  addEventListener('resize', () => { resize(); draw(); });
  resize();
  return () => {
    for (const { t, lines, dots } of figures) {
      lines.geometry.setAttribute('position', new THREE.Float32BufferAttribute(segments(t, frame).flat(2), 3));
      dots.geometry.setAttribute('position', new THREE.Float32BufferAttribute(joints(t, frame).flat(), 3));
    }
    camera.position.set(...eye());
    camera.lookAt(...orbit.target);
    renderer.render(scene, camera);
  };
}

function canvas2d() {
  const canvas = document.createElement('canvas');
  document.getElementById('view').appendChild(canvas);
  const ctx = canvas.getContext('2d');
  return () => {
    canvas.width = innerWidth; canvas.height = innerHeight;
    ctx.fillStyle = '#111'; ctx.fillRect(0, 0, canvas.width, canvas.height);
    const e = eye(), o = orbit.target;
    const fwd = [o[0] - e[0], o[1] - e[1], o[2] - e[2]].map((v) => v / orbit.radius);
    let right = [fwd[2], 0, -fwd[0]]; const n = Math.hypot(...right) || 1; right = right.map((v) => -v / n);
    const up = [right[1] * fwd[2] - right[2] * fwd[1], right[2] * fwd[0] - right[0] * fwd[2], right[0] * fwd[1] - right[1] * fwd[0]];
    const f = canvas.height / 0.83;
    const project = (p) => { const d = [p[0] - e[0], p[1] - e[1], p[2] - e[2]];
      const z = Math.max(0.01, d[0] * fwd[0] + d[1] * fwd[1] + d[2] * fwd[2]);
      return [canvas.width / 2 + f * (d[0] * right[0] + d[1] * right[1] + d[2] * right[2]) / z,
        canvas.height / 2 - f * (d[0] * up[0] + d[1] * up[1] + d[2] * up[2]) / z]; };
    ctx.strokeStyle = '#2a2a2a';
    for (let k = -10; k <= 10; k++) for (const [a, b] of [[[k, 0, -10], [k, 0, 10]], [[-10, 0, k], [10, 0, k]]]) {
      const p = project(a), q = project(b); ctx.beginPath(); ctx.moveTo(...p); ctx.lineTo(...q); ctx.stroke(); }
    takes.forEach((t, i) => {
      ctx.strokeStyle = '#' + colours[i % colours.length].toString(16).padStart(6, '0'); ctx.lineWidth = 2;
      for (const [a, b] of segments(t, frame)) { ctx.beginPath(); ctx.moveTo(...project(a)); ctx.lineTo(...project(b)); ctx.stroke(); }
    });
  };
}

try {
  const src = (id) => new TextDecoder().decode(bytes(document.getElementById(id).textContent.trim()));
  const blob = (text) => URL.createObjectURL(new Blob([text], { type: 'text/javascript' }));
  let module = src('three-module');
  const core = document.getElementById('three-core').textContent.trim();
  if (core) module = module.replaceAll("'./three.core.js'", "'" + blob(src('three-core')) + "'");
  draw = three3d(await import(blob(module)));
  document.body.dataset.renderer = 'webgl';
} catch (err) {
  console.warn('choreo: WebGL unavailable, drawing on a 2D canvas:', err);
  draw = canvas2d();
  addEventListener('resize', () => draw());
  document.body.dataset.renderer = 'canvas';
}
draw();
)JS";

}  // namespace

std::string find_three_js(const std::string& explicit_path) {
  std::vector<std::string> tried;
  auto ok = [&](const fs::path& p) {
    std::error_code ec;
    tried.push_back(p.string());
    return fs::is_regular_file(p, ec);
  };
  if (!explicit_path.empty()) {
    if (ok(explicit_path)) return explicit_path;
    throw_io(explicit_path, "no such file (expected three.js's build/three.module.js)");
  }
  if (const char* env = std::getenv("CHOREO_THREE_JS"); env && *env && ok(env)) return env;
#ifdef CHOREO_THREE_JS
  if (ok(CHOREO_THREE_JS)) return CHOREO_THREE_JS;
#endif
  std::vector<fs::path> roots = {fs::current_path()};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (fs::path dir = exe.parent_path(); !dir.empty() && dir != dir.root_path(); dir = dir.parent_path())
      roots.push_back(dir);
  for (const fs::path& root : roots)
    for (const char* name : {"three.module.min.js", "three.module.js"}) {
      const fs::path p = root / "web/node_modules/three/build" / name;
      if (ok(p)) return p.string();
    }
  std::string list;
  for (size_t i = 0; i < tried.size() && i < 6; ++i) list += "\n  " + tried[i];
  throw_io("three.module.js",
           "not found; run `npm ci --prefix web` in the source tree, or set CHOREO_THREE_JS to "
           "three's build/three.module.js. Tried:" + list);
}

ThreeSources load_three_js(const std::string& module_path) {
  ThreeSources out;
  out.module_js = read_file(module_path);
  if (out.module_js.find("'./three.core.js'") != std::string::npos)
    out.core_js = read_file((fs::path(module_path).parent_path() / "three.core.js").string());
  return out;
}

std::string render_html(const std::vector<Motion>& takes, const std::vector<std::string>& titles,
                        const ThreeSources& three) {
  if (takes.empty()) throw_bad_argument("render: no take to play");
  nlohmann::json data;
  data["takes"] = nlohmann::json::array();
  float fps = takes[0].fps;
  double x_cursor = 0.0, widest = 1.0;
  std::vector<nlohmann::json> items;
  for (size_t i = 0; i < takes.size(); ++i) {
    const Motion& m = takes[i];
    // Y-up metres.
    std::vector<float> pos(m.positions.size(), std::numeric_limits<float>::quiet_NaN());
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (int f = 0; f < m.frames; ++f)
      for (int p = 0; p < m.points; ++p) {
        const float* v = m.at(f, p);
        if (!m.is_valid(f, p) || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
          continue;
        const float y_up[3] = {v[0], m.up == UpAxis::Z ? v[2] : v[1], m.up == UpAxis::Z ? -v[1] : v[2]};
        float* d = &pos[(size_t(f) * m.points + p) * 3];
        for (int k = 0; k < 3; ++k) d[k] = y_up[k], lo[k] = std::min(lo[k], double(y_up[k])),
                                    hi[k] = std::max(hi[k], double(y_up[k]));
      }
    if (lo[0] > hi[0]) throw_bad_input(titles[i], "render: the take has no observed sample");
    const double mm = millimetres_per_unit(m.unit);
    const double height = std::max(hi[1] - lo[1], 1e-9);
    const double scale = mm > 0 ? mm / 1000.0 : 1.7 / height;
    const double width = (hi[0] - lo[0]) * scale, depth = (hi[2] - lo[2]) * scale;
    const double shift_x = x_cursor - lo[0] * scale;
    const double centre_z = (lo[2] + hi[2]) / 2 * scale;
    for (size_t k = 0; k < pos.size(); k += 3) {
      pos[k] = float(pos[k] * scale + shift_x);
      pos[k + 1] = float((pos[k + 1] - lo[1]) * scale);
      pos[k + 2] = float(pos[k + 2] * scale - centre_z);
    }
    x_cursor += std::max(width, 0.8) + 0.5;
    widest = std::max({widest, width, depth, height * scale});
    std::vector<Edge> edges = m.edges;
    if (edges.empty() && m.skeleton) edges = edges_from_skeleton(*m.skeleton);
    nlohmann::json e = nlohmann::json::array();
    for (const Edge& edge : edges) e.push_back({edge.from, edge.to});
    items.push_back({{"title", titles[i]}, {"frames", m.frames}, {"points", m.points},
                     {"edges", e}, {"positions", base64(pos.data(), pos.size() * sizeof(float))}});
  }
  // The camera looks at the middle of the row of figures.
  const double row = x_cursor - 0.5;
  data["takes"] = items;
  data["fps"] = fps;
  data["centre_x"] = row / 2;
  data["radius"] = std::max(3.0, 1.2 * std::max(row, widest) + 2.0);

  std::string title;
  for (size_t i = 0; i < titles.size(); ++i)
    title += (i ? ", " : "") + fs::path(titles[i]).filename().string();
  int frames = 0;
  for (const Motion& m : takes) frames = std::max(frames, m.frames);

  std::string html;
  html += "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"generator\" content=\"choreo render\">\n";
  html += "<title>" + html_escape(title) + "</title>\n";
  html += "<style>body{margin:0;background:#111;color:#ddd;font:14px system-ui,sans-serif;"
          "overflow:hidden}canvas{display:block}#bar{position:fixed;left:0;right:0;bottom:0;"
          "display:flex;gap:12px;align-items:center;padding:8px 12px;background:rgba(0,0,0,.65)}"
          "#scrub{flex:1}button{min-width:5em}</style>\n</head>\n<body>\n<div id=\"view\"></div>\n";
  html += "<div id=\"bar\"><button id=\"play\">Pause</button><input id=\"scrub\" type=\"range\" "
          "min=\"0\" max=\"" + std::to_string(std::max(frames - 1, 0)) + "\" value=\"0\">";
  html += "<span>frame <span id=\"frame\">0</span> / " + std::to_string(frames) + "</span>";
  html += "<span id=\"titles\">" + html_escape(title) + "</span></div>\n";
  html += "<script id=\"choreo-data\" type=\"application/json\">" + script_safe(data.dump()) +
          "</script>\n";
  html += "<script id=\"three-core\" type=\"text/plain\">" +
          base64(three.core_js.data(), three.core_js.size()) + "</script>\n";
  html += "<script id=\"three-module\" type=\"text/plain\">" +
          base64(three.module_js.data(), three.module_js.size()) + "</script>\n";
  html += "<script type=\"module\">" + std::string(kPlayerJs) + "</script>\n</body>\n</html>\n";
  return html;
}

}  // namespace choreo
