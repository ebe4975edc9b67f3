#!/usr/bin/env node
// The operator's console in a real browser: loads the page `empcc console` wrote into Debian's
// headless Chromium (playwright-core drives it; no browser download), plays operator scripts in
// virtual time with key presses, and requires the browser's trace to equal `empcc simulate
// --events` on the same script (simulate --digits 17, within 1e-9 of each column); then the jog buttons (mouse, touch), the status
// display, saving and replaying a script, real-time stepping, a screenshot, and that a controller
// directory failing its manifest gets no page.
//
//   node console_test.mjs --site SITE --empcc EMPCC --crane CRANE.json --controller CTRL_DIR
//        --work TMPDIR [--plant ERRORS.json] [--screenshot out.png]
//        [--hoist-site SITE2 --hoist-crane HOIST_CRANE.json --hoist-controller FAMILY_DIR]
//
// --plant: the crane file of the spec's parameter errors; the run with the page's errors switch on
// is then compared with `simulate --plant` too. --hoist-*: a second page, of a controller family
// on a crane with a hoist (`empcc console FAMILY_DIR -o SITE2 --crane HOIST_CRANE.json`): jog and
// hoist keys in virtual time, one event per sample, the trace with its rope length against
// simulate, the script, the rope display, the hoist buttons, save and replay, the errors switch.
// Prints PASS/FAIL per check; exit 1 on any failure.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { parseArgs, isDeepStrictEqual } from 'node:util';

const { values: opt } = parseArgs({
  options: {
    site: { type: 'string' }, empcc: { type: 'string' }, crane: { type: 'string' }, controller: { type: 'string' },
    work: { type: 'string' }, plant: { type: 'string' }, screenshot: { type: 'string' },
    chromium: { type: 'string', default: '/usr/bin/chromium' },
    'hoist-site': { type: 'string' }, 'hoist-crane': { type: 'string' }, 'hoist-controller': { type: 'string' },
  },
});
const hoisting = ['hoist-site', 'hoist-crane', 'hoist-controller'].filter((k) => opt[k]).length;
if (['site', 'empcc', 'crane', 'controller', 'work'].some((k) => !opt[k]) || (hoisting !== 0 && hoisting !== 3)) {
  console.error('usage: node console_test.mjs --site SITE --empcc EMPCC --crane CRANE.json --controller CTRL_DIR --work TMPDIR ' +
    '[--plant ERRORS.json] [--screenshot out.png] [--hoist-site SITE2 --hoist-crane CRANE2.json --hoist-controller FAMILY_DIR]');
  process.exit(1);
}
const work = path.resolve(opt.work);
fs.mkdirSync(work, { recursive: true });

let passed = 0, failed = 0;
function check(name, ok, detail = '') {
  console.log((ok ? 'PASS ' : 'FAIL ') + name + (detail ? ': ' + detail : ''));
  if (ok) ++passed; else ++failed;
  return ok;
}
// A hung browser must not hang the test suite.
setTimeout(() => { console.log('FAIL the test did not finish within 240 s'); process.exit(1); }, 240000).unref();

// The run of one operator script: key presses at sample times, in virtual time.
const down = (key) => (page) => page.keyboard.down(key);
const up = (key) => (page) => page.keyboard.up(key);
const RUNS = [
  {
    // forward, reverse while still holding forward (last pressed wins), an auto-repeat of the
    // first key (ignored), release of both, a 0.3 s tap
    name: 'keys', errors: false, sway0: 0, t_end: 12,
    actions: [[1, down('ArrowRight')], [4, down('ArrowLeft')], [5, down('ArrowRight')],
      [7, up('ArrowRight'), up('ArrowLeft')], [9, down('ArrowRight')], [9.3, up('ArrowRight')]],
    expect: [[1, 'forward'], [4, 'backward'], [7, 'release'], [9, 'forward'], [9.3, 'release']],
  },
  {
    name: 'swinging', errors: false, sway0: 0.05, t_end: 6,
    actions: [[0.5, down('ArrowLeft')], [3, up('ArrowLeft')]],
    expect: [[0.5, 'backward'], [3, 'release']],
  },
];
if (opt.plant) {
  RUNS.push({
    name: 'errors', errors: true, sway0: 0, t_end: 10,
    actions: [[1, down('ArrowRight')], [7, up('ArrowRight')]], expect: [[1, 'forward'], [7, 'release']],
  });
}
const COLUMNS = ['t', 'x', 'xdot', 'theta', 'thetadot', 'u', 'w1', 'payload_position', 'payload_velocity'];

const { chromium } = await import('playwright-core').catch((e) => {
  console.log('FAIL playwright-core is not installed: run (cd tests/browser && npm ci) [' + e.message + ']');
  process.exit(1);
});
const browser = await chromium.launch({
  executablePath: opt.chromium,
  // No network here: without these Chromium tries to reach its services.
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
}).catch((e) => {
  console.log('FAIL Chromium (' + opt.chromium + ') did not start: ' + e.message);
  process.exit(1);
});
let exitCode = 1;
try {
  await main();
  if (hoisting) await hoistMain();
  exitCode = failed ? 1 : 0;
} catch (e) {
  check('the test ran to its end', false, e && e.stack ? e.stack : String(e));
} finally {
  await browser.close().catch(() => {});
  console.log(passed + ' passed, ' + failed + ' failed');
  process.exit(exitCode);
}

async function main() {
  const context = await browser.newContext({ viewport: { width: 1280, height: 860 }, acceptDownloads: true });
  const page = await context.newPage();
  const pageErrors = [], foreign = [];
  page.on('pageerror', (e) => pageErrors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
  page.on('request', (r) => { if (!/^(file|data|blob):/.test(r.url())) foreign.push(r.url()); });

  // 1. load from the file system
  await page.goto(pathToFileURL(path.join(path.resolve(opt.site), 'index.html')).href);
  const loadMs = await page.evaluate(async () => {
    if (!window.empcc) throw new Error('console.js did not define window.empcc');
    await window.empcc.ready;
    return window.empcc.loadMs;
  });
  check('load', loadMs < 1000, 'navigation start to ready in ' + loadMs.toFixed(1) + ' ms (limit 1000 ms)');
  check('no error shown on the page', await page.locator('#error').isHidden(),
    await page.locator('#error').textContent());
  const cfg = await page.evaluate(() => {
    const d = window.EMPCC_CONSOLE;
    return { Ts: d.Ts, dt: d.dt, substeps: d.substeps, alpha: d.alpha, zv_alpha: d.zv_alpha, prefix: d.prefix,
      real: d.real, names: d.status_names, wasm: d.controller_wasm_bytes, plantBytes: d.plant_wasm_bytes };
  });
  console.log('  controller: ' + cfg.prefix + ', ' + cfg.real + ', Ts = ' + cfg.Ts + ' s, alpha = ' + cfg.alpha +
    ' m/s; controller.wasm ' + cfg.wasm + ' B, plant.wasm ' + cfg.plantBytes + ' B');
  const sampleOf = (t) => Math.round(t / cfg.Ts);
  const timeOf = (k) => (k * cfg.substeps) * cfg.dt;  // the page's and simulate's sample time
  const nextFrame = () => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const advance = (n) => page.evaluate((m) => window.empcc.advance(m), n);

  // 2./3. operator scripts by key presses in virtual time, against simulate
  const results = {};
  const saved = path.join(work, 'saved_events.json');
  for (const run of RUNS) {
    await page.evaluate((o) => { window.empcc.pause(); window.empcc.reset(o); }, { errors: run.errors, sway0: run.sway0 });
    let k = 0;
    for (const [t, ...acts] of run.actions) {
      k += await advance(sampleOf(t) - k);
      for (const act of acts) await act(page);
    }
    k += await advance(sampleOf(run.t_end) - k);
    const got = await page.evaluate(() => {
      window.empcc.finish();
      return { time: window.empcc.time(), trace: window.empcc.trace(), script: window.empcc.script(), status: window.empcc.status() };
    });
    results[run.name] = got;
    if (run.name === 'keys') {
      // 5. the status display: each named bit lit as in the last sample, counts as status()
      await nextFrame();
      checkStatusDisplay('status display after the keys run', await readStatus(page), got.status);
      // 6. saving the script: the download is script()
      const [download] = await Promise.all([page.waitForEvent('download'), page.click('#btn-save')]);
      await download.saveAs(saved);
      const savedScript = JSON.parse(fs.readFileSync(saved, 'utf8'));
      check('save button downloads events.json equal to script()', download.suggestedFilename() === 'events.json' &&
        isDeepStrictEqual(savedScript, got.script), download.suggestedFilename() + ': ' + JSON.stringify(savedScript));
    }
    const want = { t_end: timeOf(sampleOf(run.t_end)) };
    if (run.sway0) want.initial_sway = run.sway0;
    want.events = run.expect.map(([t, button]) => ({ t: timeOf(sampleOf(t)), button }));
    check(run.name + ': virtual time', k === sampleOf(run.t_end) && got.time === want.t_end,
      k + ' samples, time() = ' + got.time + ' s');
    check(run.name + ': script() holds the presses at their sample times', isDeepStrictEqual(got.script, want),
      JSON.stringify(got.script) + (isDeepStrictEqual(got.script, want) ? '' : ', expected ' + JSON.stringify(want)));

    const dir = path.join(work, run.name);
    fs.rmSync(dir, { recursive: true, force: true });
    fs.mkdirSync(dir, { recursive: true });
    const events = run.name === 'keys' ? path.join(work, 'events.json') : path.join(dir, 'events.json');
    fs.writeFileSync(events, JSON.stringify(got.script) + '\n');
    const out = run.name === 'keys' ? path.join(work, 'sim') : path.join(dir, 'sim');
    fs.rmSync(out, { recursive: true, force: true });
    const argv = ['simulate', opt.crane, '--explicit', opt.controller, '--events', events, '--controller', 'explicit,zv',
      '--digits', '17', '-o', out];
    if (run.errors) argv.push('--plant', opt.plant);
    const t0 = Date.now();
    try {
      execFileSync(opt.empcc, argv, { stdio: ['ignore', 'ignore', 'pipe'], timeout: 180000 });
    } catch (e) {
      check(run.name + ': empcc simulate', false, opt.empcc + ' ' + argv.join(' ') + ' failed: ' + String(e.stderr || e.message).trim());
      continue;
    }
    console.log('  ' + run.name + ': empcc ' + argv.join(' ') + ' (' + ((Date.now() - t0) / 1000).toFixed(1) + ' s)');
    compareTrace(run.name + ': MPC crane equals simulate explicit.csv', got.trace.mpc, path.join(out, 'explicit.csv'));
    compareTrace(run.name + ': ZV ghost equals simulate zv.csv', got.trace.zv, path.join(out, 'zv.csv'));
  }
  const keys = results.keys;

  // ... and a run that starts with the load swung out of the box: CLAMPED counted as the C runtime
  // clamps (theta cast to its real type, compared with the box of the controller's config header).
  const box = readBox(opt.controller, cfg.prefix, cfg.real);
  await page.evaluate(() => { window.empcc.reset({ errors: false, sway0: 0.5 }); window.empcc.advance(300); });
  const swung = await page.evaluate(() => ({ trace: window.empcc.trace(), status: window.empcc.status() }));
  await nextFrame();
  checkStatusDisplay('status display after a start at 0.5 rad sway', await readStatus(page), swung.status);
  if (box) {
    const cast = cfg.real === 'float' ? Math.fround : (v) => v;
    let outside = 0;
    for (let r = 0; r < swung.trace.mpc.length; r += cfg.substeps) {
      const row = swung.trace.mpc[r], theta = [row[2], row[3], row[4], row[6]];
      if (theta.some((v, i) => cast(v) < box.lo[i] || cast(v) > box.hi[i])) ++outside;
    }
    check('CLAMPED counted as the box in the config header says', swung.status.counts[0] === outside,
      swung.status.counts[0] + ' of 300 samples CLAMPED, ' + outside + ' outside [' + box.lo + '] .. [' + box.hi + ']');
  } else {
    console.log('  (CLAMPED not recounted: ' + cfg.real + ' controller, or no box in its config header)');
  }

  // 6b. replaying the saved script from the file input
  await page.evaluate(() => window.empcc.reset({ errors: false, sway0: 0 }));
  await page.setInputFiles('#file-replay', saved);
  await page.waitForFunction(() => window.empcc.replaying());
  const played = await advance(sampleOf(keys.script.t_end) + 100);
  const replayed = await page.evaluate(() => ({ trace: window.empcc.trace(), script: window.empcc.script(), replaying: window.empcc.replaying() }));
  check('replay of the saved script stops at t_end', played === sampleOf(keys.script.t_end) && !replayed.replaying,
    played + ' samples');
  check('replay of the saved script gives the same trace, bit for bit',
    sameNumbers(replayed.trace, keys.trace) && isDeepStrictEqual(replayed.script, keys.script),
    replayed.trace.mpc.length + ' + ' + replayed.trace.zv.length + ' rows');

  // 4. the on-page jog buttons: mouse held, mouse leaving the button, touch
  await page.evaluate(() => { window.empcc.pause(); window.empcc.reset({ errors: false, sway0: 0 }); window.empcc.advance(10); });
  const fwd = await page.locator('#btn-forward').boundingBox();
  await page.mouse.move(fwd.x + fwd.width / 2, fwd.y + fwd.height / 2);
  await page.mouse.down();
  await advance(50);
  await nextFrame();
  let s = await lastRows(page, '#btn-forward');
  check('FORWARD held with the mouse: w1 = +alpha, the cart moves, the button lit',
    s.w === cfg.alpha && s.wz === cfg.zv_alpha && s.x > 0 && s.lit,
    'w1 = ' + s.w + ', ZV w1 = ' + s.wz + ', x = ' + s.x.toFixed(4) + ' m');
  await page.mouse.up();
  await advance(20);
  s = await lastRows(page, '#btn-forward');
  check('FORWARD released (mouse up): w1 = 0', s.w === 0 && s.wz === 0 &&
    isDeepStrictEqual(s.script.events, [{ t: timeOf(10), button: 'forward' }, { t: timeOf(60), button: 'release' }]),
    JSON.stringify(s.script.events));
  await page.mouse.down();
  await advance(10);
  await page.mouse.move(fwd.x + fwd.width / 2, fwd.y + fwd.height + 80);  // off the button, still down
  await advance(10);
  await page.mouse.up();
  s = await lastRows(page, '#btn-forward');
  check('the mouse leaving a held button releases it', s.w === 0 && s.script.events.length === 4 &&
    s.script.events[3].button === 'release' && s.script.events[3].t === timeOf(90), JSON.stringify(s.script.events.slice(2)));
  await page.dispatchEvent('#btn-backward', 'pointerdown', { pointerType: 'touch', pointerId: 5, isPrimary: true, bubbles: true });
  await advance(30);
  await nextFrame();
  s = await lastRows(page, '#btn-backward');
  check('BACKWARD held by touch: w1 = -alpha, the button lit', s.w === -cfg.alpha && s.wz === -cfg.zv_alpha && s.lit,
    'w1 = ' + s.w);
  await page.dispatchEvent('#btn-backward', 'pointerup', { pointerType: 'touch', pointerId: 5, isPrimary: true, bubbles: true });
  await advance(10);
  s = await lastRows(page, '#btn-backward');
  check('BACKWARD touch released: w1 = 0', s.w === 0 && s.script.events.at(-1).button === 'release', JSON.stringify(s.script.events.slice(4)));

  // 4b. the switches: clicking them resets the run with the errors plant and the swinging load
  await page.evaluate(() => window.empcc.reset({ errors: false, sway0: 0 }));
  await page.click('#sw-errors');
  await page.click('#sw-sway');
  const bySwitch = await page.evaluate(() => { window.empcc.advance(200); return { trace: window.empcc.trace(), script: window.empcc.script() }; });
  const byApi = await page.evaluate(() => {
    const run = (o) => { window.empcc.reset(o); window.empcc.advance(200); return window.empcc.trace(); };
    return { errors: run({ errors: true, sway0: 0.05 }), nominal: run({ errors: false, sway0: 0.05 }) };
  });
  check('the switches: errors plant and swinging load, the run reset', sameNumbers(bySwitch.trace, byApi.errors) &&
    !sameNumbers(bySwitch.trace, byApi.nominal) && bySwitch.script.initial_sway === 0.05 && bySwitch.trace.mpc[0][0] === 0,
    'sway at t = 0: ' + bySwitch.trace.mpc[0][3] + ' rad, script ' + JSON.stringify(bySwitch.script));
  await page.evaluate(() => window.empcc.reset({ errors: false, sway0: 0 }));

  // 8. screenshot mid-run: the paper's jog, 2 s after the release, stopping marks and traces drawn
  if (opt.screenshot) {
    await page.evaluate(() => window.empcc.reset({ errors: false, sway0: 0 }));
    await advance(sampleOf(1));
    await page.keyboard.down('ArrowRight');
    await advance(sampleOf(7) - sampleOf(1));
    await page.keyboard.up('ArrowRight');
    await advance(sampleOf(9) - sampleOf(7));
    await page.evaluate(() => document.activeElement && document.activeElement.blur());  // no focus ring in the picture
    await nextFrame();
    await page.screenshot({ path: opt.screenshot });
    check('screenshot', fs.statSync(opt.screenshot).size > 10000, opt.screenshot);
  }

  // 7. real time: the wall clock drives the samples, with the frame budget to spare
  await page.evaluate(() => { window.empcc.reset({ errors: false, sway0: 0 }); window.empcc.resume(); });
  await page.keyboard.down('ArrowRight');
  await page.waitForTimeout(2000);
  const g = await page.evaluate(() => window.empcc.stepTiming());
  await page.keyboard.up('ArrowRight');
  await page.evaluate(() => window.empcc.pause());
  const half = 0.5 * (1000 / 60);
  console.log('  real time: ' + g.frames + ' frames in ' + g.wallSeconds.toFixed(3) + ' s wall, ' + g.simSeconds.toFixed(3) +
    ' s simulated; stepping per frame mean ' + g.meanMs.toFixed(3) + ' ms, p95 ' + g.p95Ms.toFixed(3) + ' ms, max ' +
    g.maxMs.toFixed(3) + ' ms (' + (100 * g.budget).toFixed(2) + ' % of 16.7 ms); ' + g.samplesPerSecond.toFixed(1) +
    ' samples/s, ' + g.framesPerSecond.toFixed(1) + ' frames/s');
  check('real time: the simulation kept up with the wall clock', g.wallSeconds > 1.5 && g.simSeconds >= 0.9 * g.wallSeconds,
    (g.simSeconds / g.wallSeconds * 100).toFixed(1) + ' % of wall time simulated (>= 90 %)');
  check('real time: stepping within half a 16.7 ms frame', g.meanMs < half && g.p95Ms < half,
    'mean ' + g.meanMs.toFixed(3) + ' ms, p95 ' + g.p95Ms.toFixed(3) + ' ms (< ' + half.toFixed(2) + ' ms)');

  // 9. building the page from a controller directory that fails its manifest is refused
  const tampered = path.join(work, 'tampered'), refused = path.join(work, 'refused_site');
  fs.rmSync(tampered, { recursive: true, force: true });
  fs.rmSync(refused, { recursive: true, force: true });
  fs.cpSync(opt.controller, tampered, { recursive: true });
  fs.appendFileSync(path.join(tampered, cfg.prefix + '_mpc.c'), '/* edited after generation */\n');
  let code = 0, stderr = '';
  try {
    execFileSync(opt.empcc, ['console', tampered, '-o', refused, '--crane', opt.crane, '-q'], { stdio: ['ignore', 'ignore', 'pipe'], timeout: 120000 });
  } catch (e) {
    code = e.status;
    stderr = String(e.stderr || '').trim();
  }
  check('empcc console refuses a controller directory that fails its manifest', code === 2 &&
    !fs.existsSync(path.join(refused, 'index.html')), 'exit ' + code + ': ' + stderr);

  check('no script error on the page', pageErrors.length === 0, pageErrors.slice(0, 3).join(' | '));
  check('nothing requested from outside the file system', foreign.length === 0, foreign.slice(0, 3).join(' '));
}

// Every row of the browser's trace against simulate's CSV written with --digits 17 (%.17g, which
// round-trips a double; t as %.6f). Tolerance 1e-9 of each column's largest magnitude (the
// issue's bound): the page runs the same code with the same arithmetic, but its sin and cos are
// wasi-libc's (musl), the host's glibc's; the two differ in the last bit for some arguments, and
// those ulps travel through RK4 (measured: ~1e-15 of the column's scale). The largest difference
// is printed. rope: a run on a hoisting plant, whose CSV ends in overshoot and l and whose l (the
// browser row's 10th column) is compared too.
function compareTrace(name, rows, csvFile, rope = false) {
  const lines = fs.readFileSync(csvFile, 'utf8').split('\n').filter((l) => l.length);
  const header = lines[0].split(',');
  const names = rope ? COLUMNS.concat(['l']) : COLUMNS;  // at 0 .. names.length - 1 in the browser's row
  const headerOk = rope ? isDeepStrictEqual(header, COLUMNS.concat(['overshoot', 'l'])) : isDeepStrictEqual(header.slice(0, 9), COLUMNS);
  if (!check(name + ' (header)', headerOk, lines[0])) return;
  const at = names.map((c) => header.indexOf(c));  // and in the CSV's
  const csv = lines.slice(1).map((l) => l.split(','));
  const scale = names.map((_, c) => Math.max(...csv.map((f) => Math.abs(parseFloat(f[at[c]])))));
  const bad = [];
  let nbad = 0, nexact = 0, worst = 0, worstAt = '';
  const n = Math.min(rows.length, csv.length);
  for (let r = 0; r < n; ++r) {
    for (let c = 0; c < names.length; ++c) {
      const v = rows[r][c], s = csv[r][at[c]], w = parseFloat(s);
      let same;
      if (c === 0) same = v.toFixed(6) === s;
      else if (Number.isNaN(v) || Number.isNaN(w)) same = Number.isNaN(v) && Number.isNaN(w);
      else {
        const d = Math.abs(v - w) / (scale[c] || 1);
        if (d > worst) { worst = d; worstAt = names[c] + ' at t = ' + csv[r][0] + ' s'; }
        same = d <= 1e-9;
      }
      if (c > 0 && Object.is(v, w)) ++nexact;
      if (!same && nbad++ < 5) bad.push('row ' + r + ' (t = ' + csv[r][0] + ' s) ' + names[c] + ': browser ' + v + ', csv ' + s);
    }
  }
  const ok = rows.length === csv.length && nbad === 0;
  check(name, ok, rows.length + ' browser rows, ' + csv.length + ' CSV rows; ' + nexact + ' of ' + (names.length - 1) * n +
    ' values bit for bit, the largest difference ' + worst.toExponential(2) + ' of its column\'s scale' +
    (worstAt ? ' (' + worstAt + ')' : '') + ' (tolerance 1e-9)' +
    (nbad ? '; ' + nbad + ' values differ, first: ' + bad.join('; ') : ''));
}

function sameNumbers(a, b) {
  for (const k of ['mpc', 'zv']) {
    if (a[k].length !== b[k].length) return false;
    for (let r = 0; r < a[k].length; ++r) {
      if (a[k][r].length !== b[k][r].length) return false;
      for (let c = 0; c < a[k][r].length; ++c) if (!Object.is(a[k][r][c], b[k][r][c])) return false;
    }
  }
  return true;
}

async function readStatus(page) {
  return page.evaluate(() => [...document.querySelectorAll('#status li')].map((li) => ({
    bit: li.dataset.bit, lit: li.classList.contains('on') || li.classList.contains('ok'),
    name: li.querySelector('.name').textContent, count: Number(li.querySelector('.count').textContent),
  })));
}

function checkStatusDisplay(name, dom, st) {
  const why = [];
  const samples = dom.find((d) => d.bit === 'ok');
  if (!samples || samples.count !== st.samples || samples.lit !== (st.last === 0)) why.push('samples/OK item ' + JSON.stringify(samples));
  st.names.forEach((full, b) => {
    const d = dom.find((x) => x.bit === String(b));
    if (!d) { why.push('no item for bit ' + b); return; }
    if (d.name !== full.split(':')[0] || d.count !== st.counts[b] || d.lit !== ((st.last & (1 << b)) !== 0))
      why.push('bit ' + b + ' shown ' + JSON.stringify(d));
  });
  check(name, why.length === 0, 'status() last = ' + st.last + ', counts ' + JSON.stringify(st.counts) + ' of ' +
    st.samples + ' samples' + (why.length ? '; ' + why.join('; ') : ''));
}

// The box the tables cover, from CTRL_DIR/<prefix>_mpc_config.h (float and double controllers).
function readBox(dir, prefix, real) {
  if (real !== 'float' && real !== 'double') return null;
  let text;
  try { text = fs.readFileSync(path.join(dir, prefix + '_mpc_config.h'), 'utf8'); } catch { return null; }
  const list = (which) => {
    const m = text.match(new RegExp('#define ' + prefix.toUpperCase() + '_MPC_BOX_' + which + '_LIST ([^/\\n]*)'));
    return m ? m[1].split(',').map((v) => parseFloat(v.trim().replace(/f$/, ''))) : null;
  };
  const lo = list('LO'), hi = list('HI');
  return lo && hi && lo.length === 4 && hi.length === 4 ? { lo, hi } : null;
}

async function lastRows(page, button) {
  return page.evaluate((sel) => {
    const t = window.empcc.trace(), m = t.mpc.at(-1), z = t.zv.at(-1);
    return { w: m[6], wz: z[6], x: m[1], script: window.empcc.script(), lit: document.querySelector(sel).classList.contains('active') };
  }, button);
}

// The second page: a controller family on a crane with a hoist. The keys jog and hoist in virtual
// time; the browser's trace, rope length included, against simulate on the script the page saved.
async function hoistMain() {
  const hoistCrane = opt['hoist-crane'], family = opt['hoist-controller'];
  const context = await browser.newContext({ viewport: { width: 1280, height: 1000 }, acceptDownloads: true });
  const page = await context.newPage();
  const pageErrors = [], foreign = [];
  page.on('pageerror', (e) => pageErrors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
  page.on('request', (r) => { if (!/^(file|data|blob):/.test(r.url())) foreign.push(r.url()); });
  await page.goto(pathToFileURL(path.join(path.resolve(opt['hoist-site']), 'index.html')).href);
  const loadMs = await page.evaluate(async () => { await window.empcc.ready; return window.empcc.loadMs; });
  check('hoist: load', loadMs < 1000, 'navigation start to ready in ' + loadMs.toFixed(1) + ' ms (limit 1000 ms)');
  check('hoist: no error shown on the page', await page.locator('#error').isHidden(), await page.locator('#error').textContent());
  const cfg = await page.evaluate(() => {
    const d = window.EMPCC_CONSOLE;
    return { Ts: d.Ts, dt: d.dt, substeps: d.substeps, family: d.family, hoist: d.hoist, n_theta: d.n_theta, row_size: d.row_size,
      l: d.crane.l, crane_errors: d.crane_errors, prefix: d.prefix, real: d.real, knots: d.alpha_schedule && d.alpha_schedule.l.length };
  });
  console.log('  hoist controller: ' + cfg.prefix + ' family, ' + cfg.real + ', Ts = ' + cfg.Ts + ' s, rope ' + cfg.l + ' m in [' +
    (cfg.hoist && [cfg.hoist.l_min, cfg.hoist.l_max]) + '] m, ZV alpha(l) at ' + cfg.knots + ' knots');
  if (!check('hoist: console_data.js states a family on a crane with a hoist', cfg.family === true && !!cfg.hoist &&
    cfg.n_theta === 5 && cfg.row_size === 10, JSON.stringify({ family: cfg.family, hoist: cfg.hoist, n_theta: cfg.n_theta, row_size: cfg.row_size }))) return;
  check('hoist: the hoist buttons, the rope display and the rope trace are shown', await page.locator('#btn-lower').isVisible() &&
    await page.locator('#btn-raise').isVisible() && await page.locator('#rope').isVisible() && await page.locator('#ch-rope').isVisible());
  const sampleOf = (t) => Math.round(t / cfg.Ts);
  const timeOf = (k) => (k * cfg.substeps) * cfg.dt;
  const nextFrame = () => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const advance = (n) => page.evaluate((m) => window.empcc.advance(m), n);
  const L = 9;  // the rope length's column in the browser's rows

  // Plays actions [[t, act...], ...] from a reset to t_end: the script, the trace and what the page shows.
  async function play(o, actions, t_end) {
    await page.evaluate((x) => { window.empcc.pause(); window.empcc.reset(x); }, o);
    let k = 0;
    for (const [t, ...acts] of actions) {
      k += await advance(sampleOf(t) - k);
      for (const act of acts) await act(page);
    }
    k += await advance(sampleOf(t_end) - k);
    await nextFrame();
    const shown = await page.locator('#rope').textContent();
    const got = await page.evaluate(() => {
      window.empcc.finish();
      return { time: window.empcc.time(), trace: window.empcc.trace(), script: window.empcc.script() };
    });
    return { k, shown, ...got };
  }
  // simulate on the page's script (with --plant: that crane file); null when it failed.
  function simulate(name, script, plant) {
    const dir = path.join(work, name);
    fs.rmSync(dir, { recursive: true, force: true });
    fs.mkdirSync(dir, { recursive: true });
    const events = path.join(dir, 'events.json'), out = path.join(dir, 'sim');
    fs.writeFileSync(events, JSON.stringify(script) + '\n');
    const argv = ['simulate', hoistCrane, '--explicit', family, '--events', events, '--controller', 'explicit,zv', '--digits', '17', '-o', out];
    if (plant) argv.push('--plant', plant);
    const t0 = Date.now();
    try {
      execFileSync(opt.empcc, argv, { stdio: ['ignore', 'ignore', 'pipe'], timeout: 180000 });
    } catch (e) {
      check(name + ': empcc simulate', false, opt.empcc + ' ' + argv.join(' ') + ' failed: ' + String(e.stderr || e.message).trim());
      return null;
    }
    console.log('  ' + name + ': empcc ' + argv.join(' ') + ' (' + ((Date.now() - t0) / 1000).toFixed(1) + ' s)');
    return out;
  }
  const ropeRange = (rows) => rows.reduce(([lo, hi], r) => [Math.min(lo, r[L]), Math.max(hi, r[L])], [Infinity, -Infinity]);
  const atSample = (t) => timeOf(sampleOf(t)), nextSample = (t) => timeOf(sampleOf(t) + 1);

  // 1. jog and hoist by keys; at 8 s and 9 s a jog key and a hoist key change between the same two
  // samples: the jog's event at the first, the hoist's at the next (one event a sample)
  const t_end = 10;
  const run = await play({ errors: false, sway0: 0 }, [[1, down('ArrowRight')], [1.5, down('ArrowDown')], [3, up('ArrowDown')],
    [5, up('ArrowRight')], [6, down('ArrowUp')], [7, up('ArrowUp')], [8, down('ArrowLeft'), down('ArrowDown')],
    [9, up('ArrowLeft'), up('ArrowDown')]], t_end);
  const want = { t_end: atSample(t_end), events: [
    { t: atSample(1), button: 'forward' }, { t: atSample(1.5), hoist: 'down' }, { t: atSample(3), hoist: 'stop' },
    { t: atSample(5), button: 'release' }, { t: atSample(6), hoist: 'up' }, { t: atSample(7), hoist: 'stop' },
    { t: atSample(8), button: 'backward' }, { t: nextSample(8), hoist: 'down' },
    { t: atSample(9), button: 'release' }, { t: nextSample(9), hoist: 'stop' }] };
  check('hoist keys: virtual time', run.k === sampleOf(t_end) && run.time === want.t_end, run.k + ' samples, time() = ' + run.time + ' s');
  check('hoist keys: script() holds the jog and hoist events, one a sample', isDeepStrictEqual(run.script, want),
    JSON.stringify(run.script) + (isDeepStrictEqual(run.script, want) ? '' : ', expected ' + JSON.stringify(want)));
  const [lo, hi] = ropeRange(run.trace.mpc);
  const lowered = run.trace.mpc[sampleOf(4) * cfg.substeps][L], raised = run.trace.mpc[sampleOf(7.9) * cfg.substeps][L];
  check('hoist keys: the rope lowered, then raised', lo === cfg.l && lowered > cfg.l + 0.1 && raised < lowered - 0.1,
    'l from ' + cfg.l + ' m: ' + lowered.toFixed(4) + ' m at 4 s, ' + raised.toFixed(4) + ' m at 7.9 s; range ' + lo.toFixed(4) + ' .. ' + hi.toFixed(4) + ' m');
  const lShown = run.trace.mpc[run.k * cfg.substeps - 1][L];
  check('hoist keys: the rope length shown', run.shown.startsWith('rope l = ' + lShown.toFixed(3) + ' m') && run.shown.includes('hoist stop'),
    JSON.stringify(run.shown) + ' (last row l = ' + lShown + ' m)');
  const out = simulate('hoist_keys', run.script);
  if (out) {
    compareTrace('hoist keys: MPC crane (family) equals simulate explicit.csv', run.trace.mpc, path.join(out, 'explicit.csv'), true);
    compareTrace('hoist keys: ZV ghost equals simulate zv.csv', run.trace.zv, path.join(out, 'zv.csv'), true);
  }

  // 2. save and replay
  const saved = path.join(work, 'hoist_saved_events.json');
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#btn-save')]);
  await download.saveAs(saved);
  const savedScript = JSON.parse(fs.readFileSync(saved, 'utf8'));
  check('hoist: save button downloads events.json equal to script()', isDeepStrictEqual(savedScript, run.script), JSON.stringify(savedScript));
  await page.evaluate(() => window.empcc.reset({ errors: false, sway0: 0 }));
  await page.setInputFiles('#file-replay', saved);
  await page.waitForFunction(() => window.empcc.replaying());
  const played = await advance(sampleOf(t_end) + 100);
  const replayed = await page.evaluate(() => { window.empcc.finish(); return { trace: window.empcc.trace(), script: window.empcc.script() }; });
  check('hoist: replay of the saved script gives the same trace, rope included, bit for bit', played === sampleOf(t_end) &&
    sameNumbers(replayed.trace, run.trace) && isDeepStrictEqual(replayed.script, run.script),
    played + ' samples, ' + replayed.trace.mpc.length + ' + ' + replayed.trace.zv.length + ' rows of ' + replayed.trace.mpc[0].length + ' columns');
  const offGrid = await page.evaluate((t) => {
    try { window.empcc.play({ t_end: 2, events: [{ t, hoist: 'down' }] }); return 'accepted'; } catch (e) { return e.message; }
  }, cfg.Ts * 10.5);
  check('hoist: a replayed hoist event off the sample times is refused', /sample/.test(offGrid), offGrid);

  // 3. the hoist buttons by mouse: LOWER held, released, RAISE held
  const rope = (sel) => page.evaluate((s) => {
    const t = window.empcc.trace();
    return { l: t.mpc.at(-1)[9], lz: t.zv.at(-1)[9], events: window.empcc.script().events, lit: document.querySelector(s).classList.contains('active'),
      shown: document.querySelector('#rope').textContent };
  }, sel);
  await page.evaluate(() => { window.empcc.pause(); window.empcc.reset({ errors: false, sway0: 0 }); window.empcc.advance(10); });
  const lower = await page.locator('#btn-lower').boundingBox(), raise = await page.locator('#btn-raise').boundingBox();
  await page.mouse.move(lower.x + lower.width / 2, lower.y + lower.height / 2);
  await page.mouse.down();
  await advance(50);
  await nextFrame();
  let s = await rope('#btn-lower');
  check('hoist: LOWER held with the mouse: the rope lengthens, the button lit, the rope shown', s.lit && s.l > cfg.l && s.lz === s.l &&
    isDeepStrictEqual(s.events, [{ t: timeOf(10), hoist: 'down' }]) && s.shown.startsWith('rope l = ' + s.l.toFixed(3) + ' m') && s.shown.includes('lowering'),
    'l = ' + s.l.toFixed(4) + ' m; ' + JSON.stringify(s.shown) + '; ' + JSON.stringify(s.events));
  await page.mouse.up();
  await advance(40);
  await nextFrame();
  s = await rope('#btn-lower');
  const l1 = s.l;
  check('hoist: LOWER released: stop, the rope at rest', !s.lit && isDeepStrictEqual(s.events.slice(1), [{ t: timeOf(60), hoist: 'stop' }]) &&
    s.shown.includes('hoist stop, at rest'), JSON.stringify(s.shown) + '; ' + JSON.stringify(s.events.slice(1)));
  await page.mouse.move(raise.x + raise.width / 2, raise.y + raise.height / 2);
  await page.mouse.down();
  await advance(50);
  await nextFrame();
  s = await rope('#btn-raise');
  await page.mouse.up();
  await advance(1);
  await nextFrame();
  const after = await rope('#btn-raise');
  check('hoist: RAISE held with the mouse: the rope shortens, the button lit; released: stop', s.lit && s.l < l1 && s.shown.includes('raising') &&
    isDeepStrictEqual(after.events.slice(2), [{ t: timeOf(100), hoist: 'up' }, { t: timeOf(150), hoist: 'stop' }]) && !after.lit,
    'l = ' + l1.toFixed(4) + ' -> ' + s.l.toFixed(4) + ' m; ' + JSON.stringify(s.shown) + '; ' + JSON.stringify(after.events.slice(2)));

  // 4. the errors switch on a hoist: crane_errors but the rope from crane.l, which the script says
  // (initial_rope), so that simulate --plant of the errors crane (with the hoist) starts there too
  const errs = await play({ errors: true, sway0: 0 }, [[1, down('ArrowRight')], [1.5, down('ArrowDown')], [2.5, up('ArrowDown')],
    [4, up('ArrowRight')]], 6);
  check('hoist errors: the rope starts at crane.l and the script says so', errs.trace.mpc[0][L] === cfg.l && errs.script.initial_rope === cfg.l,
    'l(0) = ' + errs.trace.mpc[0][L] + ' m, crane_errors.l = ' + cfg.crane_errors.l + ' m; ' + JSON.stringify(errs.script));
  const file = JSON.parse(fs.readFileSync(hoistCrane, 'utf8'));
  file.description = 'the spec\'s parameter errors of ' + hoistCrane + ' (console_data.js crane_errors)';
  file.crane = cfg.crane_errors;
  const errorsFile = path.join(work, 'hoist_errors.json');
  fs.writeFileSync(errorsFile, JSON.stringify(file, null, 1) + '\n');
  const eout = simulate('hoist_errors', errs.script, errorsFile);
  if (eout) {
    compareTrace('hoist errors: MPC crane equals simulate --plant explicit.csv', errs.trace.mpc, path.join(eout, 'explicit.csv'), true);
    compareTrace('hoist errors: ZV ghost equals simulate --plant zv.csv', errs.trace.zv, path.join(eout, 'zv.csv'), true);
  }

  // 5. real time while jogging and lowering
  await page.evaluate(() => { window.empcc.reset({ errors: false, sway0: 0 }); window.empcc.resume(); });
  await page.keyboard.down('ArrowRight');
  await page.keyboard.down('ArrowDown');
  await page.waitForTimeout(2000);
  const g = await page.evaluate(() => window.empcc.stepTiming());
  await page.keyboard.up('ArrowDown');
  await page.keyboard.up('ArrowRight');
  await page.evaluate(() => window.empcc.pause());
  const half = 0.5 * (1000 / 60);
  check('hoist: real time, jogging and lowering: kept up, stepping within half a 16.7 ms frame',
    g.wallSeconds > 1.5 && g.simSeconds >= 0.9 * g.wallSeconds && g.meanMs < half && g.p95Ms < half,
    (g.simSeconds / g.wallSeconds * 100).toFixed(1) + ' % of ' + g.wallSeconds.toFixed(3) + ' s wall simulated; per frame mean ' +
    g.meanMs.toFixed(3) + ' ms, p95 ' + g.p95Ms.toFixed(3) + ' ms, max ' + g.maxMs.toFixed(3) + ' ms');

  check('hoist: no script error on the page', pageErrors.length === 0, pageErrors.slice(0, 3).join(' | '));
  check('hoist: nothing requested from outside the file system', foreign.length === 0, foreign.slice(0, 3).join(' '));
  await context.close();
}
