// The web console in a real browser (tests/browser/README.md): the real
// services of the build tree on a private DDS domain, each its own process,
// and Debian's chromium driven by playwright-core looking at the page as a
// person on the boat would.
//
//   node tests/browser/console_test.mjs --afeis build/app/afeis --source . --domain 92 \
//        [--out build/tests/browser/screenshots]
//
// (or AFEIS_BINARY, AFEIS_SOURCE_DIR, AFEIS_DOMAIN, AFEIS_SCREENSHOTS). Two sets
// of services, one after the other, on domains D and D+1:
//   set 1: a. the page loads with no console error and no failed request;
//          b. during the paper's worked example the preview updates, the
//             statement in progress grows, the program appears, the depth
//             reaches 3.00 m and the plot has its points;
//          c. a second browser sees the same vehicle, mode and depth;
//          d. a reload is up to date at once (2 s);
//          then the console stops and the page says "reconnecting".
//   set 2: e. ABORT from the page mid-dive: HOLDING, ABORTED, an alert;
//          f. the vehicle killed with SIGKILL shows LOST within 2 s.
// Prints one line per check and "N passed, N failed"; exit 1 on any failure.

import {spawn} from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const CHROMIUM = '/usr/bin/chromium';
const INSTALL_HINT = 'run `sudo bash deploy/install-deps.sh` (it installs chromium and runs `npm ci` in tests/browser)';
const BUDGET_MS = 170000;  // the whole script; ctest's TIMEOUT is above it
const VEHICLE = 'sim-1';   // deploy/config/vehicle-sim.yaml
const CAMERA = 'camera-1'; // deploy/config/recognizer.yaml

// ---- arguments -------------------------------------------------------------

function arg(name, env, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  if (i > 0 && i + 1 < process.argv.length) return process.argv[i + 1];
  return process.env[env] || fallback;
}

const SOURCE = path.resolve(arg('source', 'AFEIS_SOURCE_DIR', path.join(HERE, '..', '..')));
const AFEIS = path.resolve(arg('afeis', 'AFEIS_BINARY', path.join(SOURCE, 'build', 'app', 'afeis')));
const DOMAIN = Number(arg('domain', 'AFEIS_DOMAIN', '92'));
const OUT = path.resolve(arg('out', 'AFEIS_SCREENSHOTS', path.join(SOURCE, 'build', 'tests', 'browser', 'screenshots')));

function die(msg) {
  console.error(`console_test: ${msg}`);
  console.log('0 passed, 1 failed');
  process.exit(1);
}

// A missing dependency fails the test, never skips it.
let chromium;
try {
  ({chromium} = await import('playwright-core'));
} catch (e) {
  die(`playwright-core is not installed in ${HERE}/node_modules (${e.code || e.message}): ${INSTALL_HINT}`);
}
if (!fs.existsSync(CHROMIUM)) die(`${CHROMIUM} is missing: ${INSTALL_HINT}`);
if (!fs.existsSync(AFEIS)) die(`no afeis binary at ${AFEIS} (build it, or pass --afeis PATH)`);
if (!Number.isInteger(DOMAIN) || DOMAIN < 0 || DOMAIN > 231) die(`bad --domain ${DOMAIN}: 0-231 (two domains are used: D and D+1)`);

fs.rmSync(OUT, {recursive: true, force: true});
fs.mkdirSync(OUT, {recursive: true});
console.log(`console_test: afeis ${AFEIS}, source ${SOURCE}, domains ${DOMAIN} and ${DOMAIN + 1}`);
console.log(`console_test: screenshots and service logs in ${OUT}`);

// ---- checks ----------------------------------------------------------------

const T0 = Date.now();
const since = () => `${((Date.now() - T0) / 1000).toFixed(1)} s`;
let passed = 0;
let failed = 0;

function check(name, ok, detail) {
  if (ok) {
    passed++;
    console.log(`ok     [${since()}] ${name}${detail ? ` (${detail})` : ''}`);
  } else {
    failed++;
    console.log(`FAILED [${since()}] ${name}${detail ? `: ${detail}` : ''}`);
  }
  return ok;
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// ---- services ----------------------------------------------------------------

const children = new Set();
const tmpRoot = fs.mkdtempSync(path.join(os.tmpdir(), 'afeis-browser-'));

process.on('exit', () => {
  for (const c of children) {
    try {
      c.proc.kill('SIGKILL');
    } catch { /* gone */ }
  }
  fs.rmSync(tmpRoot, {recursive: true, force: true});
});
for (const sig of ['SIGINT', 'SIGTERM']) process.on(sig, () => process.exit(1));

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.unref();
    s.on('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const {port} = s.address();
      s.close(() => resolve(port));
    });
  });
}

// One afeis service, its output kept in OUT/<set>-<name>.log.
function start(set, name, args) {
  const log = fs.createWriteStream(path.join(OUT, `${set}-${name}.log`));
  const proc = spawn(AFEIS, args, {cwd: SOURCE, stdio: ['ignore', 'pipe', 'pipe']});
  const svc = {name, proc, exited: false, code: null};
  proc.stdout.pipe(log);
  proc.stderr.pipe(log);
  proc.on('exit', (code, signal) => {
    svc.exited = true;
    svc.code = code ?? signal;
    children.delete(svc);
  });
  children.add(svc);
  return svc;
}

async function stop(svc) {
  if (svc.exited) return;
  svc.proc.kill('SIGINT');
  for (let i = 0; i < 50 && !svc.exited; i++) await sleep(100);
  if (!svc.exited) svc.proc.kill('SIGKILL');
  for (let i = 0; i < 20 && !svc.exited; i++) await sleep(100);
}

async function startSet(set, domain) {
  const port = await freePort();
  const state = fs.mkdtempSync(path.join(tmpRoot, `${set}-`));
  const d = ['--domain', String(domain)];
  const s = {port, url: `http://127.0.0.1:${port}/`};
  s.console = start(set, 'console', ['console', '--http', `127.0.0.1:${port}`, '--allow-abort', '--quiet-frames', ...d]);
  // Up when /api/state answers.
  const deadline = Date.now() + 20000;
  for (;;) {
    try {
      const r = await fetch(`${s.url}api/state`);
      if (r.ok) break;
    } catch { /* not yet */ }
    if (s.console.exited) throw new Error(`afeis console exited (${s.console.code}) before serving ${s.url}: see ${OUT}/${set}-console.log`);
    if (Date.now() > deadline) throw new Error(`afeis console does not answer on ${s.url}api/state after 20 s`);
    await sleep(200);
  }
  s.vehicle = start(set, 'vehicle', ['vehicle', '--config', 'deploy/config/vehicle-sim.yaml', '--state-dir', path.join(state, 'vehicle'), ...d]);
  s.interpreter = start(set, 'interpreter', ['interpreter', '--config', 'deploy/config/interpreter.yaml', '--state-dir', path.join(state, 'interpreter'), ...d]);
  return s;
}

// The recognizer's script starts once someone reads gesture/frames: start it
// after the console shows the vehicle and the interpreter, as afeis demo does.
function startRecognizer(set, s, domain) {
  s.recognizer = start(set, 'recognizer', ['recognizer', '--config', 'deploy/config/recognizer.yaml', '--domain', String(domain)]);
}

async function stopSet(s) {
  for (const k of ['recognizer', 'interpreter', 'vehicle', 'console']) if (s[k]) await stop(s[k]);
}

// ---- the browser -------------------------------------------------------------

const ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

// A browser of its own (a fresh temporary --user-data-dir) and one page whose
// console errors, page errors and failed requests are recorded.
async function openBrowser(name, viewport = {width: 1280, height: 800}) {
  const dir = fs.mkdtempSync(path.join(tmpRoot, `chromium-${name}-`));
  const ctx = await chromium.launchPersistentContext(dir, {executablePath: CHROMIUM, headless: true, args: ARGS, viewport});
  const page = ctx.pages()[0] || await ctx.newPage();
  const b = {name, ctx, page, problems: []};
  page.on('console', (m) => {
    if (m.type() === 'error') b.problems.push(`console error: ${m.text()}`);
  });
  page.on('pageerror', (e) => b.problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => {
    // Leaving the page (a reload) cancels its event stream: not a fault.
    if (r.failure()?.errorText === 'net::ERR_ABORTED' && r.url().endsWith('/events')) return;
    b.problems.push(`request failed: ${r.method()} ${r.url().slice(0, 120)} ${r.failure()?.errorText}`);
  });
  page.on('response', (r) => {
    if (r.status() >= 400) b.problems.push(`HTTP ${r.status()}: ${r.request().method()} ${r.url().slice(0, 120)}`);
  });
  return b;
}

async function shot(page, name, fullPage = false) {
  try {
    await page.screenshot({path: path.join(OUT, `${name}.png`), fullPage});
  } catch (e) {
    console.log(`console_test: screenshot ${name} failed: ${e.message}`);
  }
}

// What the page shows, read from its DOM (text, never pixels).
function read(page) {
  return page.evaluate(({vehicle, camera}) => {
    const q = (sel, root = document) => root.querySelector(sel);
    const t = (el) => (el ? el.textContent.trim() : null);
    const card = q(`[data-testid="vehicle-${vehicle}"]`);
    const plot = q(`[data-testid="plot-${vehicle}"]`);
    const line = plot ? q('polyline', plot) : null;
    const pts = line ? line.getAttribute('points').trim() : '';
    const programs = [...document.querySelectorAll('[data-testid="programs"] [data-program]')].map((p) => ({
      id: p.getAttribute('data-program'),
      text: p.textContent,
      outcome: t(q(`[data-outcome="${vehicle}"]`, p)),
    }));
    return {
      connection: t(q('[data-testid="connection"]')),
      previewSeq: t(q(`[data-testid="preview-seq-${camera}"]`)),
      previewSrc: (q(`[data-testid="preview-${camera}"]`)?.getAttribute('src') || '').slice(0, 23),
      pending: document.querySelectorAll('[data-testid="pending"] .gesture').length,
      pendingPics: document.querySelectorAll('[data-testid="pending"] .gesture img[src^="/gesture/"]').length,
      interpreter: !!q('[data-testid="pending"]'),
      vehicle: !!card,
      lostClass: card ? card.classList.contains('lost') : false,
      mode: t(card && q('[data-field="mode"]', card)),
      depth: t(card && q('[data-field="depth"]', card)),
      liveliness: t(card && q('[data-field="liveliness"]', card)),
      command: t(card && q('[data-field="command"]', card)),
      plotPoints: plot ? Number(plot.getAttribute('data-points')) : -1,
      polylinePoints: pts ? pts.split(/\s+/).length : 0,
      track: !!q(`[data-testid="track-${vehicle}"]`),
      programs,
      alerts: [...document.querySelectorAll('[data-testid="alerts"] li')].map((li) => li.textContent.trim()),
      abortResult: t(q('[data-testid="abort-result"]')),
      abortDisabled: q('[data-testid="abort"]')?.disabled ?? null,
    };
  }, {vehicle: VEHICLE, camera: CAMERA});
}

const depthOf = (v) => (v && /^-?\d+\.\d\d m$/.test(v.depth || '') ? parseFloat(v.depth) : NaN);

// Polls what the page shows until pred(view) holds; returns the view or null.
async function until(page, pred, timeoutMs, everyMs = 100) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const v = await read(page);
    if (pred(v)) return v;
    if (Date.now() > end) return null;
    await sleep(everyMs);
  }
}

// ---- set 1: a, b, c, d ---------------------------------------------------------

async function set1() {
  const s = await startSet('set1', DOMAIN);
  const b1 = await openBrowser('first');
  const page = b1.page;

  // a. The page loads; nothing fails.
  await page.goto(s.url, {waitUntil: 'load'});
  const live = await until(page, (v) => v.connection === 'live', 5000);
  check('a. the page connects: connection says "live"', !!live, live ? '' : `connection: ${(await read(page)).connection}`);
  const ready = await until(page, (v) => v.vehicle && v.interpreter, 20000);
  check(`a. the page shows vehicle ${VEHICLE} and the interpreter`, !!ready,
        ready ? '' : `after 20 s: ${JSON.stringify(await read(page))}`);
  await sleep(1000);  // the gesture pictures of the keymap load
  await shot(page, 'a-loaded');
  check('a. no console error and no failed request on load', b1.problems.length === 0, b1.problems.join('; '));
  const v0 = await read(page);
  check('a. ABORT is enabled (--allow-abort)', v0.abortDisabled === false, `disabled: ${v0.abortDisabled}`);

  // b. The paper's worked example, signed by the synthetic diver.
  startRecognizer('set1', s, DOMAIN);
  const seqs = new Set();
  let maxPending = 0, maxPics = 0, program = null, depthMax = -1, points = -1, polyline = 0;
  let shotPending = false;
  const end = Date.now() + 80000;
  let v;
  while (Date.now() < end) {
    v = await read(page);
    if (v.previewSeq && /^\d+$/.test(v.previewSeq) && v.previewSrc.startsWith('data:image/jpeg;base64')) seqs.add(v.previewSeq);
    if (v.pending > maxPending) {
      maxPending = v.pending;
      maxPics = Math.max(maxPics, v.pendingPics);
    }
    if (!shotPending && v.pending >= 5) {
      shotPending = true;
      await shot(page, 'b-statement-growing');
    }
    if (!program && v.programs.length) {
      program = v.programs[0];
      await shot(page, 'b-program-sent');
    }
    const d = depthOf(v);
    if (d > depthMax) depthMax = d;
    points = v.plotPoints;
    polyline = v.polylinePoints;
    if (depthMax >= 2.95 && program) break;
    if (s.recognizer.exited || s.vehicle.exited || s.interpreter.exited || s.console.exited) break;
    await sleep(200);
  }
  await shot(page, 'b-depth-3m');
  let previews = '?';
  try {
    const st = await (await fetch(`${s.url}api/state`)).json();
    previews = (st.cameras || []).map((c) => `${c.id}: ${c.previews ?? '?'}`).join(', ') || 'no camera';
  } catch (e) {
    previews = `/api/state: ${e.message}`;
  }
  check('b. the camera preview updates (the shown frame seq changes)', seqs.size >= 3,
        `${seqs.size} different seqs seen; camera/preview samples the console received: ${previews}`);
  check('b. the statement in progress grows gesture by gesture (max pending >= 3)', maxPending >= 3,
        `max ${maxPending} gestures, ${maxPics} with pictures`);
  check('b. each pending gesture has its picture', maxPics === maxPending && maxPics > 0, `${maxPics} of ${maxPending}`);
  check('b. the program appears in the programs list', !!program && /DOWN/.test(program.text),
        program ? `${program.id}: ${program.text.replace(/\s+/g, ' ').slice(0, 120)}` : 'none');
  check(`b. the vehicle card's depth reaches 3.00 m (>= 2.95)`, depthMax >= 2.95, `max ${depthMax} m, now "${v && v.depth}"`);
  check('b. the depth plot has its points (data-points = polyline points > 0)', points > 0 && points === polyline,
        `data-points ${points}, polyline ${polyline}`);
  check('b. the track plot is drawn', !!(v && v.track));

  // The program finishes (the last SNAPSHOT after the last DOWN).
  const done = await until(page, (x) => x.programs.length && x.programs[0].outcome === 'COMPLETED', 15000, 200);
  check(`b. the program's outcome for ${VEHICLE} becomes COMPLETED`, !!done,
        done ? `mode ${done.mode}` : `outcome ${(await read(page)).programs[0]?.outcome}`);

  // c. A second browser sees the same.
  const b2 = await openBrowser('second');
  await b2.page.goto(s.url, {waitUntil: 'load'});
  let same = null, v1, v2;
  for (let i = 0; i < 30 && !same; i++) {
    [v1, v2] = await Promise.all([read(page), read(b2.page)]);
    if (v2.vehicle && v1.mode === v2.mode && v1.depth === v2.depth && v1.mode) same = v2;
    else await sleep(100);
  }
  await shot(b2.page, 'c-second-browser');
  check(`c. a second browser shows vehicle ${VEHICLE} with the same mode and depth`, !!same,
        same ? `${same.mode}, ${same.depth}` : `first: ${v1.mode} ${v1.depth}; second: ${v2.vehicle} ${v2.mode} ${v2.depth}`);
  check('c. the second browser logs no error', b2.problems.length === 0, b2.problems.join('; '));
  await b2.ctx.close();

  // d. A reload is up to date at once.
  const t = Date.now();
  await page.reload({waitUntil: 'commit'});
  const up = await until(page, (x) => x.vehicle && x.depth && x.programs.length > 0, 2000, 25);
  const ms = Date.now() - t;
  await shot(page, 'd-reloaded');
  check('d. after a reload the vehicle card and the program are there within 2 s', !!up,
        up ? `${ms} ms, ${up.mode} ${up.depth}` : `after ${ms} ms: ${JSON.stringify(await read(page))}`);

  await page.setViewportSize({width: 390, height: 844});
  await sleep(300);
  await shot(page, 'set1-narrow-390', true);
  await page.setViewportSize({width: 1280, height: 800});
  await shot(page, 'set1-wide-1280', true);
  check('a-d. no console error and no failed request during the whole run', b1.problems.length === 0, b1.problems.join('; '));

  // The console stops: the page says so.
  await stopSet(s);
  const gone = await until(page, (x) => x.connection === 'reconnecting', 6000, 100);
  await shot(page, 'set1-console-stopped');
  check('the console stopped: connection says "reconnecting"', !!gone);
  return b1;
}

// ---- set 2: e, f -------------------------------------------------------------

async function set2(b1) {
  const s = await startSet('set2', DOMAIN + 1);
  const page = b1.page;
  b1.problems.length = 0;  // the stopped console's refused reconnections
  await page.goto(s.url, {waitUntil: 'load'});
  const ready = await until(page, (v) => v.vehicle && v.interpreter && v.connection === 'live', 20000);
  check('e. a second set of services: the page shows the vehicle and the interpreter', !!ready);
  startRecognizer('set2', s, DOMAIN + 1);

  // e. ABORT mid-dive.
  const dive = await until(page, (v) => v.mode === 'EXECUTING' && depthOf(v) >= 0.5, 75000, 100);
  check('e. the vehicle is mid-dive (EXECUTING, depth >= 0.50 m)', !!dive, dive ? dive.depth : JSON.stringify(await read(page)));
  if (!dive) return;
  const running = dive.programs.find((p) => p.outcome === 'ACCEPTED') || dive.programs[0];
  await shot(page, 'e-mid-dive');
  await page.click('[data-testid="abort"]');
  await page.waitForSelector('[data-testid="abort-confirm"]', {state: 'visible', timeout: 2000});
  await shot(page, 'e-abort-confirm');
  const confirmText = await page.textContent('[data-testid="abort-confirm"]');
  check('e. the first click asks to confirm', /Confirm ABORT of all vehicles/.test(confirmText), confirmText);
  const tAbort = Date.now();
  await page.click('[data-testid="abort-confirm"]');
  const held = await until(page, (v) => v.mode === 'HOLDING', 5000, 50);
  check(`e. the vehicle's mode becomes HOLDING`, !!held,
        held ? `${Date.now() - tAbort} ms, at ${held.depth}` : `mode ${(await read(page)).mode}`);
  const d1 = held ? depthOf(held) : NaN;
  await sleep(1000);
  let v = await read(page);
  check('e. the vehicle stays where it was held (depth change < 0.15 m in 1 s)', Math.abs(depthOf(v) - d1) < 0.15,
        `${held && held.depth} then ${v.depth}`);
  const abortedRow = await until(page, (x) => x.programs.some((p) => p.id === running.id && p.outcome === 'ABORTED'), 5000);
  check(`e. program ${running && running.id}'s outcome for ${VEHICLE} becomes ABORTED`, !!abortedRow,
        abortedRow ? '' : JSON.stringify((await read(page)).programs.map((p) => [p.id, p.outcome])));
  v = await until(page, (x) => x.alerts.some((a) => /ABORT/.test(a)), 5000) || await read(page);
  check('e. an alert says ABORT', v.alerts.some((a) => /ABORT/.test(a)), v.alerts.slice(0, 3).join(' | '));
  check('e. abort-result says the ABORT was sent', /ABORT sent/.test(v.abortResult || ''), v.abortResult);
  await shot(page, 'e-aborted');
  check('e. no console error and no failed request', b1.problems.length === 0, b1.problems.join('; '));

  // f. The vehicle process dies: its card says LOST.
  const tKill = Date.now();
  s.vehicle.proc.kill('SIGKILL');
  const lost = await until(page, (x) => x.liveliness === 'LOST', 5000, 25);
  const lostMs = Date.now() - tKill;
  await shot(page, 'f-vehicle-lost');
  check('f. kill -9 of the vehicle: its card shows LOST within 2 s', !!lost && lostMs <= 2000,
        lost ? `${lostMs} ms` : `after ${lostMs} ms liveliness "${(await read(page)).liveliness}"`);
  check('f. the lost card is marked lost', !!lost && lost.lostClass);
  await stopSet(s);
}

// ---- main --------------------------------------------------------------------

const watchdog = setTimeout(() => {
  check(`the whole test within ${BUDGET_MS / 1000} s`, false, 'out of time');
  console.log(`${passed} passed, ${failed} failed`);
  process.exit(1);
}, BUDGET_MS);

let browser = null;
try {
  browser = await set1();
  await set2(browser);
} catch (e) {
  check('the test ran to its end', false, e && e.stack ? e.stack : String(e));
} finally {
  clearTimeout(watchdog);
  if (browser) await browser.ctx.close().catch(() => {});
}
for (const c of [...children]) await stop(c);
console.log(`console_test: screenshots in ${OUT} (${since()})`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
