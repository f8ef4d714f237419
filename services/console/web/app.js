// The AFEIS web console's page (docs/web-console.md): one EventSource on
// /events, a full `state` snapshot at most 5 times a second and a `preview`
// per camera frame sent. No framework: each section is rebuilt as one HTML
// string, and written to the DOM only when that string changed; cameras and
// vehicles are cards kept by id, so the preview image and the plots are
// touched only when their own data changed. Every text taken from the JSON
// goes through esc() (ids and gesture names come from the network).

const CONFIRM_TIMEOUT_MS = 10000;  // an unconfirmed ABORT goes back to rest
const RETRY_MS = 2000;             // a stream the browser gave up on is reopened

// ---- small helpers ---------------------------------------------------------

const ESC = {'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;'};
function esc(v) {
  return String(v ?? '').replace(/[&<>"']/g, (c) => ESC[c]);
}

// Writes html into el unless it is what el already holds.
function setHTML(el, html) {
  if (el.__html !== html) {
    el.innerHTML = html;
    el.__html = html;
  }
}

function setText(el, text) {
  if (el.textContent !== text) el.textContent = text;
}

function byTestId(root, id) {
  for (const el of root.querySelectorAll('[data-testid]')) {
    if (el.getAttribute('data-testid') === id) return el;
  }
  return null;
}

const num = (v, d = 0) => (Number.isFinite(Number(v)) ? Number(v) : d);
const fixed = (v, n) => num(v).toFixed(n);
const pct = (p) => `${Math.round(num(p) * 100)} %`;
const pad = (n) => String(n).padStart(2, '0');

function clock(ms) {
  if (!(num(ms) > 0)) return '—';
  const d = new Date(num(ms));
  return `${pad(d.getHours())}:${pad(d.getMinutes())}:${pad(d.getSeconds())}`;
}

function gestureUrl(name) {
  return `/gesture/${encodeURIComponent(name)}.png`;
}

// A gesture as its picture, its name and (optionally) its meaning.
function gestureFigure(name, meaning, extraClass = '') {
  const g = String(name ?? '');
  const pic = g ? `<img src="${esc(gestureUrl(g))}" alt="" width="96" height="96" loading="lazy" decoding="async">`
                : '<span class="nopic" aria-hidden="true">?</span>';
  const m = meaning === undefined ? '' : `<span class="meaning">${esc(meaning)}</span>`;
  return `<figure class="gesture ${extraClass}" data-gesture="${esc(g)}">${pic}` +
         `<figcaption><b class="gname">${esc(g || '(none)')}</b>${m}</figcaption></figure>`;
}

function targetWords(target) {
  return !target || target === '*' ? 'all vehicles' : `vehicle ${target}`;
}

// Ticks for an axis from lo to hi: round steps, about n of them.
function ticks(lo, hi, n) {
  const span = Math.max(hi - lo, 1e-9);
  const raw = span / n;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((k) => k * mag).find((s) => s >= raw) || raw;
  const out = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + 1e-9; v += step) out.push(Math.abs(v) < 1e-9 ? 0 : v);
  return out;
}

function tickLabel(v) {
  return String(Math.round(v * 100) / 100);
}

// ---- connection ------------------------------------------------------------

const connEl = document.querySelector('[data-testid="connection"]');
let source = null;

function setConnection(live) {
  setText(connEl, live ? 'live' : 'reconnecting');
  connEl.classList.toggle('conn-live', live);
  connEl.classList.toggle('conn-reconnecting', !live);
  document.body.classList.toggle('stale', !live);
}

function connect() {
  source = new EventSource('/events');
  source.addEventListener('open', () => setConnection(true));
  source.addEventListener('error', () => {
    setConnection(false);
    // EventSource retries by itself unless the answer was not a stream
    // (a 503 when too many browsers are connected, a restarting server).
    if (source.readyState === EventSource.CLOSED) {
      source = null;
      setTimeout(connect, RETRY_MS);
    }
  });
  source.addEventListener('state', (ev) => {
    let s;
    try {
      s = JSON.parse(ev.data);
    } catch {
      return;  // a broken snapshot: the next one puts the page right
    }
    setConnection(true);
    render(s);
  });
  source.addEventListener('preview', (ev) => {
    let p;
    try {
      p = JSON.parse(ev.data);
    } catch {
      return;
    }
    onPreview(p);
  });
}

// ---- the whole picture -----------------------------------------------------

let latest = null;

function render(s) {
  latest = s;
  renderHeader(s);
  renderCameras(s.cameras || []);
  renderVehicles(s.vehicles || [], s.now_ms);
  renderInterpreters(s.interpreters || [], s.signals || []);
  renderPrograms(s.programs || []);
  renderAlerts(s.alerts || []);
}

function renderHeader(s) {
  const c = s.console || {};
  setText(document.getElementById('console-info'),
          `console id ${c.id ?? '?'} · DDS domain ${c.domain ?? '?'} · snapshot ${num(s.version)} at ${clock(s.now_ms)}`);
  const abort = document.querySelector('[data-testid="abort"]');
  const allowed = !!c.allow_abort;
  if (abort.disabled === allowed) abort.disabled = !allowed;
  abort.title = allowed ? 'Stop every vehicle now (asks to confirm)' : 'ABORT is off: the console was started without --allow-abort';
  if (!allowed) hideConfirm();
  const note = allowed ? '' : 'ABORT button off (console started without --allow-abort)';
  const result = document.querySelector('[data-testid="abort-result"]');
  if (!result.dataset.answered) setText(result, note);
}

// ---- cameras ---------------------------------------------------------------

const cameraCards = new Map();  // id -> {el, img, seq, gesture, top, box, info}
const previews = new Map();     // camera id -> newest preview event

function cameraCard(id) {
  let c = cameraCards.get(id);
  if (c) return c;
  const el = document.createElement('article');
  el.className = 'card camera';
  el.innerHTML =
    '<div class="card-head"><h3 class="cid"></h3><span class="muted info"></span></div>' +
    '<div class="preview-wrap"><img class="preview" width="320" height="240" alt="">' +
    '<div class="hand" hidden><span>hand</span></div>' +
    '<p class="preview-wait">waiting for a preview…</p></div>' +
    '<p class="frame-line">frame <b class="seq">—</b> shown</p>' +
    '<p class="now-line"><span class="label">Now</span> <span class="now"></span></p>' +
    '<h4>Top three</h4><ol class="top3"></ol>';
  el.setAttribute('data-testid', `camera-${id}`);
  el.querySelector('.cid').textContent = id;
  const img = el.querySelector('.preview');
  img.setAttribute('data-testid', `preview-${id}`);
  img.alt = `camera ${id}, newest preview frame`;
  const seq = el.querySelector('.seq');
  seq.setAttribute('data-testid', `preview-seq-${id}`);
  const gesture = el.querySelector('.now');
  gesture.setAttribute('data-testid', `gesture-${id}`);
  const top = el.querySelector('.top3');
  top.setAttribute('data-testid', `top-${id}`);
  img.addEventListener('load', () => el.classList.add('has-preview'));
  c = {el, img, seq, gesture, top, box: el.querySelector('.hand'), info: el.querySelector('.info'),
       wait: el.querySelector('.preview-wait'), shown: -1};
  cameraCards.set(id, c);
  const p = previews.get(id);
  if (p) showPreview(c, p);
  return c;
}

function showPreview(c, p) {
  if (num(p.seq) === c.shown || typeof p.jpeg !== 'string' || !p.jpeg) return;
  c.shown = num(p.seq);
  c.img.src = `data:image/jpeg;base64,${p.jpeg}`;
  setText(c.seq, String(num(p.seq)));
}

function onPreview(p) {
  const id = String(p.camera ?? '');
  previews.set(id, p);
  const c = cameraCards.get(id);
  if (c) showPreview(c, p);
}

function renderCameras(cams) {
  const host = document.getElementById('cameras');
  const seen = new Set();
  for (const cam of cams) {
    const id = String(cam.id ?? '');
    seen.add(id);
    const c = cameraCard(id);
    if (c.el.parentNode !== host) host.appendChild(c.el);
    setText(c.info, `${cam.model ?? ''} · ${num(cam.frames)} frames recognized`);
    const g = String(cam.gesture ?? '');
    setHTML(c.gesture, g ? `<b>${esc(g)}</b> · ${esc(pct(cam.confidence))}` : '<span class="muted">no hand</span>');
    const top = (cam.top || []).slice(0, 3).filter((t) => t && t.gesture);
    setHTML(c.top, top.length
      ? top.map((t) => `<li>${gestureFigure(t.gesture, pct(t.p), 'small')}</li>`).join('')
      : '<li class="muted">nothing recognized</li>');
    const h = cam.hand || {};
    const w = num(cam.width), ht = num(cam.height);
    if (g && w > 0 && ht > 0 && num(h.width) > 0 && num(h.height) > 0) {
      const st = c.box.style;
      st.left = `${(100 * num(h.x)) / w}%`;
      st.top = `${(100 * num(h.y)) / ht}%`;
      st.width = `${(100 * num(h.width)) / w}%`;
      st.height = `${(100 * num(h.height)) / ht}%`;
      c.box.hidden = false;
    } else {
      c.box.hidden = true;
    }
  }
  for (const [id, c] of cameraCards) {
    if (!seen.has(id)) {
      c.el.remove();
      cameraCards.delete(id);
    }
  }
  toggleEmpty(host, cams.length === 0, 'No camera seen yet.');
  document.getElementById('h-cameras').textContent = cams.length > 1 ? 'Cameras' : 'Camera';
}

function toggleEmpty(host, empty, text) {
  let p = host.querySelector(':scope > .empty');
  if (empty && !p) {
    p = document.createElement('p');
    p.className = 'empty';
    p.textContent = text;
    host.appendChild(p);
  } else if (!empty && p) {
    p.remove();
  }
}

// ---- vehicles --------------------------------------------------------------

const vehicleCards = new Map();

function vehicleCard(id) {
  let v = vehicleCards.get(id);
  if (v) return v;
  const el = document.createElement('article');
  el.className = 'card vehicle';
  el.innerHTML =
    '<div class="card-head"><h3 class="vid"></h3><span class="muted kind"></span>' +
    '<span class="live" data-field="liveliness"></span><span class="muted lost-since"></span></div>' +
    '<dl class="stats">' +
    '<div class="stat stat-mode"><dt>Mode</dt><dd data-field="mode"></dd></div>' +
    '<div class="stat"><dt>Depth</dt><dd data-field="depth"></dd></div>' +
    '<div class="stat"><dt>Heading</dt><dd data-field="heading"></dd></div>' +
    '<div class="stat"><dt>Battery</dt><dd data-field="battery"></dd></div>' +
    '<div class="stat"><dt>Photos</dt><dd data-field="snapshots"></dd></div>' +
    '<div class="stat stat-wide"><dt>Running</dt><dd data-field="command"></dd></div>' +
    '</dl>' +
    '<p class="faults" data-field="faults"></p>' +
    '<div class="plots">' +
    '<figure class="plot-depth"><div class="svg-host depth-host"></div><figcaption>Depth over time</figcaption></figure>' +
    '<figure class="plot-track"><div class="svg-host track-host"></div><figcaption>Track seen from above</figcaption></figure>' +
    '</div>';
  el.setAttribute('data-testid', `vehicle-${id}`);
  el.querySelector('.vid').textContent = id;
  const f = (name) => el.querySelector(`[data-field="${name}"]`);
  v = {el, id, kind: el.querySelector('.kind'), lostSince: el.querySelector('.lost-since'),
       mode: f('mode'), depth: f('depth'), heading: f('heading'), battery: f('battery'),
       snapshots: f('snapshots'), command: f('command'), live: f('liveliness'), faults: f('faults'),
       depthHost: el.querySelector('.depth-host'), trackHost: el.querySelector('.track-host'), histKey: ''};
  vehicleCards.set(id, v);
  return v;
}

function renderVehicles(vehicles, nowMs) {
  const host = document.getElementById('vehicles');
  const seen = new Set();
  for (const veh of vehicles) {
    const id = String(veh.id ?? '');
    seen.add(id);
    const v = vehicleCard(id);
    if (v.el.parentNode !== host) host.appendChild(v.el);
    const alive = veh.alive !== false;
    v.el.classList.toggle('lost', !alive);
    setText(v.kind, veh.kind ? `${veh.kind}` : '');
    setText(v.live, alive ? 'alive' : 'LOST');
    v.live.className = `live ${alive ? 'live-ok' : 'live-lost'}`;
    const since = !alive && num(veh.lost_ms) > 0
      ? `since ${clock(veh.lost_ms)} (${Math.max(0, Math.round((num(nowMs) - num(veh.lost_ms)) / 1000))} s)` : '';
    setText(v.lostSince, since);
    const mode = String(veh.mode ?? '?');
    setText(v.mode, mode);
    v.mode.className = `mode mode-${mode.toLowerCase().replace(/[^a-z]/g, '')}`;
    setText(v.depth, `${fixed(veh.depth, 2)} m`);
    setText(v.heading, `${fixed(veh.heading, 0)}°`);
    setText(v.battery, pct(veh.battery));
    setText(v.snapshots, String(num(veh.snapshots)));
    const idx = num(veh.command_index, -1);
    setText(v.command, veh.command_name && idx >= 0
      ? `${veh.command_name} · command index ${idx} · program ${veh.program_id ?? ''}`
      : veh.program_id ? `nothing · last program ${veh.program_id}` : 'nothing');
    const faults = veh.faults || [];
    setText(v.faults, faults.length ? `FAULT: ${faults.join('; ')}` : '');
    v.faults.hidden = faults.length === 0;
    const hist = veh.history || [];
    const last = hist[hist.length - 1] || [];
    const key = `${hist.length}|${hist[0]?.[0]}|${last.join(',')}|${fixed(veh.heading, 0)}`;
    if (key !== v.histKey) {
      v.histKey = key;
      setHTML(v.depthHost, depthPlot(id, hist));
      setHTML(v.trackHost, trackPlot(id, hist, num(veh.heading)));
    }
  }
  for (const [id, v] of vehicleCards) {
    if (!seen.has(id)) {
      v.el.remove();
      vehicleCards.delete(id);
    }
  }
  toggleEmpty(host, vehicles.length === 0, 'No vehicle seen yet.');
}

// Depth over time, depth downward; one polyline point per sample.
function depthPlot(id, hist) {
  const W = 440, H = 230, L = 70, R = 14, T = 14, B = 50;
  const pw = W - L - R, ph = H - T - B;
  const n = hist.length;
  const t0 = n ? num(hist[0][0]) : 0;
  const t1 = Math.max(n ? num(hist[n - 1][0]) : 0, t0 + 10);
  const dmaxRaw = Math.max(1, ...hist.map((h) => num(h[1])));
  const dt = ticks(0, dmaxRaw, 3);
  const dmax = Math.max(dmaxRaw, dt[dt.length - 1] || 1);
  const X = (t) => L + ((t - t0) / (t1 - t0)) * pw;
  const Y = (d) => T + (d / dmax) * ph;
  let g = '';
  for (const d of ticks(0, dmax, 3)) {
    g += `<line class="grid" x1="${L}" x2="${L + pw}" y1="${Y(d).toFixed(1)}" y2="${Y(d).toFixed(1)}"/>` +
         `<text class="tick" x="${L - 8}" y="${(Y(d) + 7).toFixed(1)}" text-anchor="end">${tickLabel(d)}</text>`;
  }
  for (const t of ticks(t0, t1, 5)) {
    g += `<line class="grid" y1="${T}" y2="${T + ph}" x1="${X(t).toFixed(1)}" x2="${X(t).toFixed(1)}"/>` +
         `<text class="tick" x="${X(t).toFixed(1)}" y="${T + ph + 24}" text-anchor="middle">${tickLabel(t)}</text>`;
  }
  const pts = hist.map((h) => `${X(num(h[0])).toFixed(1)},${Y(num(h[1])).toFixed(1)}`).join(' ');
  const lastPt = n ? `<circle class="now" r="6" cx="${X(num(hist[n - 1][0])).toFixed(1)}" cy="${Y(num(hist[n - 1][1])).toFixed(1)}"/>` : '';
  const empty = n ? '' : `<text class="tick" x="${L + pw / 2}" y="${T + ph / 2}" text-anchor="middle">no samples yet</text>`;
  return `<svg viewBox="0 0 ${W} ${H}" role="img" data-testid="plot-${esc(id)}" data-points="${n}" ` +
         `aria-label="depth of ${esc(id)} over time, ${n} samples">` +
         `<rect class="frame" x="${L}" y="${T}" width="${pw}" height="${ph}"/>${g}` +
         `<polyline class="line" points="${pts}"/>${lastPt}${empty}` +
         `<text class="axis" x="${L + pw / 2}" y="${H - 4}" text-anchor="middle">time [s]</text>` +
         `<text class="axis" transform="translate(18 ${T + ph / 2}) rotate(-90)" text-anchor="middle">depth [m] ↓</text>` +
         '</svg>';
}

// The x/y track seen from above: x north (up), y east (right), equal scales.
function trackPlot(id, hist, heading) {
  const S = 260, L = 46, R = 12, T = 30, B = 46;
  const pw = S - L - R, ph = S - T - B;
  const xs = hist.map((h) => num(h[2])), ys = hist.map((h) => num(h[3]));
  const lo = (a) => (a.length ? Math.min(...a) : 0), hi = (a) => (a.length ? Math.max(...a) : 0);
  const cx = (lo(xs) + hi(xs)) / 2, cy = (lo(ys) + hi(ys)) / 2;
  const half = Math.max(1, (Math.max(hi(xs) - lo(xs), hi(ys) - lo(ys)) / 2) * 1.15);
  const side = Math.min(pw, ph);
  const ox = L + (pw - side) / 2, oy = T + (ph - side) / 2;
  const PX = (y) => ox + ((y - (cy - half)) / (2 * half)) * side;  // east → right
  const PY = (x) => oy + ((cx + half - x) / (2 * half)) * side;    // north → up
  let g = '';
  for (const y of ticks(cy - half, cy + half, 3)) {
    g += `<line class="grid" x1="${PX(y).toFixed(1)}" x2="${PX(y).toFixed(1)}" y1="${oy}" y2="${oy + side}"/>` +
         `<text class="tick" x="${PX(y).toFixed(1)}" y="${oy + side + 22}" text-anchor="middle">${tickLabel(y)}</text>`;
  }
  for (const x of ticks(cx - half, cx + half, 3)) {
    g += `<line class="grid" y1="${PY(x).toFixed(1)}" y2="${PY(x).toFixed(1)}" x1="${ox}" x2="${ox + side}"/>` +
         `<text class="tick" x="${ox - 6}" y="${(PY(x) + 7).toFixed(1)}" text-anchor="end">${tickLabel(x)}</text>`;
  }
  const pts = hist.map((h) => `${PX(num(h[3])).toFixed(1)},${PY(num(h[2])).toFixed(1)}`).join(' ');
  let marks = '';
  if (hist.length) {
    const f = hist[0], l = hist[hist.length - 1];
    const px = PX(num(l[3])), py = PY(num(l[2]));
    const a = (heading * Math.PI) / 180;
    marks = `<rect class="start" x="${(PX(num(f[3])) - 5).toFixed(1)}" y="${(PY(num(f[2])) - 5).toFixed(1)}" width="10" height="10"/>` +
            `<line class="heading" x1="${px.toFixed(1)}" y1="${py.toFixed(1)}" x2="${(px + 22 * Math.sin(a)).toFixed(1)}" y2="${(py - 22 * Math.cos(a)).toFixed(1)}"/>` +
            `<circle class="now" r="6" cx="${px.toFixed(1)}" cy="${py.toFixed(1)}"/>`;
  }
  return `<svg viewBox="0 0 ${S} ${S}" role="img" data-testid="track-${esc(id)}" data-points="${hist.length}" ` +
         `aria-label="track of ${esc(id)} seen from above">` +
         `<rect class="frame" x="${ox}" y="${oy}" width="${side}" height="${side}"/>${g}` +
         `<polyline class="line" points="${pts}"/>${marks}` +
         `<text class="axis" x="${ox + side / 2}" y="${S - 4}" text-anchor="middle">y east [m] →</text>` +
         `<text class="axis" x="${ox}" y="20" text-anchor="start">↑ x north [m]</text>` +
         '</svg>';
}

// ---- interpreters: statement in progress, keymap, functions, variables -------

function renderInterpreters(interps, signals) {
  const several = interps.length > 1;
  // The first interpreter's elements carry the plain test ids of the doc;
  // any further one's carry "-<id>" after them.
  const tid = (name, i, id) => esc(i === 0 ? name : `${name}-${id}`);
  let st = '', mem = '', km = '';
  interps.forEach((it, i) => {
    const id = String(it.id ?? '');
    const head = several ? `<h3>${esc(id)}</h3>` : '';
    const pending = it.pending || [];
    const expected = it.expected || [];
    const kinds = it.expected_kinds || [];
    const keymap = it.keymap || {};
    const mine = signals.filter((s) => s.interpreter === it.id);
    st += `<div class="interp" data-interpreter="${esc(id)}">${head}` +
      `<p class="meta">interpreter ${esc(id)} · keymap slot ${esc(num(it.active_keymap))}` +
      `${keymap.name ? ` (${esc(keymap.name)})` : ''} · target ${esc(targetWords(it.target))} · ` +
      `${esc(num(it.programs_sent))} program${num(it.programs_sent) === 1 ? '' : 's'} sent</p>` +
      `<h4>Signed so far <span class="count">${pending.length}</span></h4>` +
      `<div class="gestures pending" data-testid="${tid('pending', i, id)}" data-count="${pending.length}">` +
      (pending.length ? pending.map((p) => gestureFigure(p.gesture, p.meaning)).join('')
                      : '<p class="empty">nothing: waiting for the diver to begin</p>') +
      '</div>' +
      '<h4>What may come next</h4>' +
      `<p class="kinds" data-testid="${tid('expected-kinds', i, id)}">` +
      (kinds.length ? kinds.map((k) => `<span class="kind">${esc(k)}</span>`).join(' ') : '<span class="muted">anything</span>') +
      '</p>' +
      `<div class="gestures expected" data-testid="${tid('expected', i, id)}">` +
      (expected.length ? expected.map((e) => gestureFigure(e.gesture, e.meaning, 'small')).join('')
                       : '<p class="empty">no gesture listed</p>') +
      '</div>' +
      lastError(it, mine, tid('last-error', i, id)) +
      recentSignals(mine, tid('signals', i, id)) +
      '</div>';
    mem += `<div class="interp">${head}${functionsTable(it.functions || [], tid('functions', i, id))}` +
           `${variablesTable(it.variables || [], tid('variables', i, id))}</div>`;
    km += `<div class="interp">${head}${keymapTable(keymap, num(it.active_keymap), tid('keymap', i, id))}</div>`;
  });
  if (!interps.length) {
    st = '<p class="empty">No interpreter seen yet.</p>';
    mem = '<p class="empty">No interpreter seen yet.</p>';
    km = '<p class="empty">No interpreter seen yet.</p>';
  }
  setHTML(document.getElementById('interpreters'), st);
  setHTML(document.getElementById('memory'), mem);
  setHTML(document.getElementById('keymaps'), km);
}

function lastError(it, signals, testid) {
  const msg = String(it.last_error ?? '');
  if (!msg) return `<p class="last-error ok" data-testid="${testid}"><span class="word">No error</span></p>`;
  const idx = num(it.last_error_index, -1);
  const sig = signals.find((s) => num(s.index, -2) === idx);
  const at = idx >= 0 ? `signal ${idx}${sig ? ` (${esc(sig.gesture)})` : ''}: ` : '';
  return `<p class="last-error bad" data-testid="${testid}"><span class="word">ERROR</span> ${at}${esc(msg)}</p>`;
}

function recentSignals(signals, testid) {
  const last = signals.slice(-12).reverse();
  if (!last.length) return '';
  return `<h4>Recent signals, newest first</h4><ol class="signals" data-testid="${testid}">` +
    last.map((s) => {
      const d = String(s.disposition ?? '');
      return `<li class="sig sig-${esc(d.toLowerCase())}"><b>${esc(s.gesture)}</b> ` +
             `<span class="disp">${esc(d.toLowerCase())}</span> <span class="muted">#${esc(num(s.index))}</span></li>`;
    }).join('') + '</ol>';
}

function functionsTable(fns, testid) {
  if (!fns.length) return `<div data-testid="${testid}"><h4>Functions</h4><p class="empty">none defined</p></div>`;
  return `<div data-testid="${testid}"><h4>Functions</h4><table class="tbl"><thead><tr>` +
    '<th scope="col">Slot</th><th scope="col">Commands</th><th scope="col">Signed as</th></tr></thead><tbody>' +
    fns.map((f) => `<tr data-function="${esc(num(f.slot))}"><td class="n">${esc(num(f.slot))}</td>` +
      `<td class="n">${esc(num(f.commands))}</td><td class="src">` +
      (f.source || []).map((g) => `<span class="chip">${esc(g)}</span>`).join(' ') + '</td></tr>').join('') +
    '</tbody></table></div>';
}

function variablesTable(vars, testid) {
  if (!vars.length) return `<div data-testid="${testid}"><h4>Variables</h4><p class="empty">none set</p></div>`;
  return `<div data-testid="${testid}"><h4>Variables</h4><table class="tbl"><thead><tr>` +
    '<th scope="col">Slot</th><th scope="col">Value</th></tr></thead><tbody>' +
    vars.map((v) => `<tr data-variable="${esc(num(v.slot))}"><td class="n">${esc(num(v.slot))}</td>` +
      `<td class="n">${esc(num(v.value))}</td></tr>`).join('') +
    '</tbody></table></div>';
}

function keymapTable(km, active, testid) {
  const entries = km.entries || [];
  const cap = `slot ${esc(num(km.slot, active))}${km.name ? ` · ${esc(km.name)}` : ''} · ${entries.length} gestures`;
  return `<div class="scroll"><table class="tbl keymap" data-testid="${testid}"><caption>${cap}</caption>` +
    '<thead><tr><th scope="col">Picture</th><th scope="col">Gesture</th><th scope="col">Meaning</th></tr></thead><tbody>' +
    (entries.length ? entries.map((e) => `<tr data-gesture="${esc(e.gesture)}"><td class="pic">` +
      `<img src="${esc(gestureUrl(String(e.gesture ?? '')))}" alt="" width="96" height="96" loading="lazy" decoding="async"></td>` +
      `<td><b>${esc(e.gesture)}</b></td><td>${esc(e.meaning)}</td></tr>`).join('')
      : '<tr><td colspan="3" class="empty">no keymap received yet</td></tr>') +
    '</tbody></table></div>';
}

// ---- programs and alerts -----------------------------------------------------

const MAX_COMMANDS_SHOWN = 60;

function renderPrograms(programs) {
  const html = programs.map((p) => {
    const cmds = p.commands || [];
    const shown = cmds.slice(0, MAX_COMMANDS_SHOWN);
    const more = cmds.length > shown.length ? `<li class="muted">… ${cmds.length - shown.length} more</li>` : '';
    const outcome = p.outcome || {};
    const vehicles = Object.keys(outcome);
    const reasons = (p.acks || []).filter((a) => a.reason)
      .map((a) => `<li>${esc(a.vehicle)} ${esc(a.kind)}: ${esc(a.reason)}</li>`).join('');
    return `<article class="program" data-program="${esc(p.id)}">` +
      `<header><b class="pid">${esc(p.id)}</b> <span class="pkind">${esc(p.kind)}</span>` +
      ` <span>to ${esc(targetWords(p.target))}</span> <time class="muted">${esc(clock(p.t_ms))}</time></header>` +
      (cmds.length ? `<ol class="commands">${shown.map((c) => `<li>${esc(c)}</li>`).join('')}${more}</ol>` : '') +
      '<ul class="outcomes">' +
      (vehicles.length ? vehicles.map((v) => {
        const o = String(outcome[v] ?? '');
        return `<li><span class="ovid">${esc(v)}</span> <span class="outcome o-${esc(o.toLowerCase())}" ` +
               `data-outcome="${esc(v)}">${esc(o)}</span></li>`;
      }).join('') : '<li class="muted">no vehicle answered yet</li>') +
      '</ul>' + (reasons ? `<ul class="reasons">${reasons}</ul>` : '') + '</article>';
  }).join('');
  setHTML(document.getElementById('programs'), html || '<p class="empty">No program sent yet.</p>');
}

let dismissedAlarm = '';

function renderAlerts(alerts) {
  setHTML(document.getElementById('alerts'), alerts.map((a) => {
    const lvl = a.level === 'alarm' ? 'alarm' : 'warn';
    return `<li class="alert alert-${lvl}"><span class="level">${lvl === 'alarm' ? 'ALARM' : 'WARNING'}</span>` +
           ` <time>${esc(clock(a.t_ms))}</time> <span class="text">${esc(a.text)}</span></li>`;
  }).join(''));
  document.getElementById('alerts-empty').hidden = alerts.length > 0;
  const alarm = alerts.find((a) => a.level === 'alarm');
  const banner = document.getElementById('alarm-banner');
  const key = alarm ? `${alarm.t_ms}|${alarm.text}` : '';
  banner.dataset.key = key;
  if (alarm) setText(banner.querySelector('.banner-text'), `${clock(alarm.t_ms)} ${alarm.text}`);
  banner.hidden = !alarm || key === dismissedAlarm;
}

document.getElementById('alarm-dismiss').addEventListener('click', () => {
  const banner = document.getElementById('alarm-banner');
  dismissedAlarm = banner.dataset.key || '';
  banner.hidden = true;
});

// ---- ABORT -------------------------------------------------------------------

const abortBtn = document.querySelector('[data-testid="abort"]');
const confirmBox = document.getElementById('abort-confirm-box');
const confirmBtn = document.querySelector('[data-testid="abort-confirm"]');
const cancelBtn = document.querySelector('[data-testid="abort-cancel"]');
const resultEl = document.querySelector('[data-testid="abort-result"]');
let confirmTimer = 0;

function hideConfirm() {
  clearTimeout(confirmTimer);
  confirmBox.hidden = true;
  abortBtn.classList.remove('armed');
}

function answer(text, ok) {
  resultEl.dataset.answered = '1';
  resultEl.className = `abort-result ${ok ? 'res-ok' : 'res-bad'}`;
  setText(resultEl, text);
}

abortBtn.addEventListener('click', () => {
  if (abortBtn.disabled) return;
  confirmBox.hidden = false;
  abortBtn.classList.add('armed');
  confirmBtn.disabled = false;
  confirmBtn.focus();
  clearTimeout(confirmTimer);
  confirmTimer = setTimeout(() => {
    hideConfirm();
    answer('ABORT not sent: not confirmed within 10 s', false);
  }, CONFIRM_TIMEOUT_MS);
});

cancelBtn.addEventListener('click', () => {
  hideConfirm();
  answer('ABORT cancelled: nothing sent', true);
});

confirmBtn.addEventListener('click', async () => {
  confirmBtn.disabled = true;
  hideConfirm();
  answer('ABORT: sending…', true);
  try {
    const headers = {'X-AFEIS-Confirm': 'ABORT'};
    // A console started with --token-file wants its token: asked once, kept for this tab.
    if (latest && latest.console && latest.console.token_required) {
      let token = sessionStorage.getItem('afeis-token') || '';
      if (!token) token = (window.prompt('The console\'s ABORT token (its --token-file):') || '').trim();
      if (!token) {
        answer('ABORT not sent: the console needs its token', false);
        return;
      }
      sessionStorage.setItem('afeis-token', token);
      headers['X-AFEIS-Token'] = token;
    }
    const res = await fetch('/api/abort', {method: 'POST', headers, cache: 'no-store'});
    if (res.status === 401) sessionStorage.removeItem('afeis-token');  // asked again next time
    const body = await res.text();
    if (res.ok) {
      let id = '';
      try {
        id = JSON.parse(body).program_id || '';
      } catch { /* the answer is still a yes */ }
      answer(`ABORT sent to all vehicles at ${clock(Date.now())}${id ? ` (program ${id})` : ''}`, true);
    } else {
      answer(`ABORT refused by the console: HTTP ${res.status} ${body.trim().slice(0, 200)}`, false);
    }
  } catch (e) {
    answer(`ABORT not sent: no answer from the console (${e && e.message ? e.message : e})`, false);
  }
});

// ---- start -------------------------------------------------------------------

setConnection(false);
connect();
window.afeisLatest = () => latest;  // for a look from the browser's devtools
