// empcc console: the operator's seat. The controller is the emitted C of a controller directory
// compiled to WebAssembly (controller.wasm); the crane, its RK4 step and the ZV baseline are the
// project's own C++ compiled likewise (plant.wasm). This file only moves numbers between them,
// records and draws, so the browser's trace is simulate's trace. Both modules and every figure
// come from console_data.js (window.EMPCC_CONSOLE, written by `empcc console`): nothing is
// fetched, so the page opens from file:// with no server, and no eval or inline code is used.
'use strict';
(function () {
  const D = window.EMPCC_CONSOLE;
  const $ = (id) => document.getElementById(id);

  // A row of plant_hold / plant_final_row: the first 9 columns of simulate's CSV, then the rope
  // length l at that sub-step (simulate's column l on a hoisting plant; crane.l on a constant rope).
  const ROW = 10, T = 0, X = 1, XD = 2, TH = 3, U = 5, W = 6, YP = 7, VP = 8, L = 9;
  const BUTTON = new Map([[1, 'forward'], [-1, 'backward'], [0, 'release']]);
  const DIRECTION = new Map([['forward', 1], ['backward', -1], ['release', 0]]);
  const KEYS = new Map([['ArrowRight', 1], ['ArrowLeft', -1]]);
  // The hoist lever as simulate reads it: +1 down (lengthens the rope at v_max), -1 up, 0 stop.
  const HOIST = new Map([[1, 'down'], [-1, 'up'], [0, 'stop']]);
  const HOIST_DIRECTION = new Map([['down', 1], ['up', -1], ['stop', 0]]);
  const HOIST_KEYS = new Map([['ArrowDown', 1], ['ArrowUp', -1]]);
  const CHART_SECONDS = 20;
  const CATCH_UP_SECONDS = 0.25;  // a frame simulates at most this much: after a stall time is dropped, not raced
  const FRAME_MS = 1000 / 60;     // the budget figures are against a 60 Hz frame
  const TIMING_FRAMES = 3600;     // frame costs kept for the percentile (a minute at 60 Hz)
  const CHUNK_ROWS = 16384;
  const MAX_TRACE_ROWS = 600000;  // per crane for trace(): 10 min at dt = 1 ms (43 MB); the run goes on past it
  const MAX_SCRIPT_SECONDS = 3600;  // what simulate --events accepts
  const MAX_SWAY0 = 0.5;
  const SWAY0 = 0.05;             // "swinging load at start"
  // The payload has stopped when payload and cart velocity stay below 1 cm/s for 1 s; with
  // residual sway it never does, and the furthest point reached is the stop shown.
  const SETTLE_SPEED = 0.01, SETTLE_SECONDS = 1;

  let C = null, P = null;              // the modules' exports
  let cio = null, pio = null, prow = null;  // views of their buffers
  let S = 0, dt = 0, Ts = 0;           // substeps, sub-step, sampling period
  let run = null;                      // everything since the last reset
  let replay = null;                   // a loaded script driving the buttons: {events, t_end, kEnd, next, dir, done}
  let paused = false, fatal = null;
  let anchor = null;                   // real time: sample anchor.k is due at wall-clock anchor.wall
  let timing = null;
  const held = [];                     // jog inputs held, in press order: the last one decides
  const heldHoist = [];                // hoist inputs held, likewise (a crane with a hoist)
  let H = null;                        // D.hoist: {l_min, l_max, v_max, a_max}, or null on a constant rope
  const row0 = [new Float64Array(ROW), new Float64Array(ROW)];  // each crane's row at the last sample instant

  // ---- loading -------------------------------------------------------------------------------

  // A Float64Array on a module's memory, made anew if the memory grew (which detaches the old).
  function view(mem, ptr, n) {
    let a = new Float64Array(mem.buffer, ptr, n);
    return () => (a.buffer === mem.buffer ? a : (a = new Float64Array(mem.buffer, ptr, n)));
  }

  async function instantiate(name, b64, needed) {
    let instance;
    try {
      const s = atob(b64), bytes = new Uint8Array(s.length);
      for (let i = 0; i < s.length; ++i) bytes[i] = s.charCodeAt(i);
      ({ instance } = await WebAssembly.instantiate(bytes, {}));
    } catch (e) {
      throw new Error(name + ' did not instantiate: ' + e.message);
    }
    const missing = needed.filter((k) => !(k in instance.exports));
    if (missing.length) throw new Error(name + ' lacks the exports ' + missing.join(', '));
    return instance.exports;
  }

  async function load() {
    if (!D) throw new Error('console_data.js did not load: write the site with `empcc console CTRL_DIR -o SITE`');
    if (D.version !== 1) throw new Error('console_data.js is version ' + D.version + '; this page reads version 1');
    if (D.row_size !== ROW) throw new Error('console_data.js has rows of ' + D.row_size + ' columns; this page reads ' + ROW);
    H = D.hoist || null;
    if (D.n_theta !== (D.family ? 5 : 4)) throw new Error('console_data.js: n_theta = ' + D.n_theta + ' for a ' +
      (D.family ? 'controller family (5: theta and the rope length)' : 'controller of one rope length (4)'));
    if (D.family && !H) throw new Error('console_data.js: a controller family without a hoist');
    if (H && !(D.alpha_schedule && D.alpha_schedule.l.length >= 2 && D.alpha_schedule.l.length === D.alpha_schedule.alpha.length))
      throw new Error('console_data.js: a crane with a hoist needs the ZV ghost\'s alpha_schedule');
    [C, P] = await Promise.all([
      instantiate('controller.wasm', D.controller_wasm, ['memory', 'console_io', 'console_eval'].concat(H ? ['console_alpha'] : [])),
      instantiate('plant.wasm', D.plant_wasm, ['memory', 'plant_io', 'plant_rows', 'plant_reset', 'plant_theta',
        'plant_hold', 'plant_final_row', 'zv_reset', 'zv_force'].concat(H ? ['plant_reset_hoist', 'plant_hoist',
        'plant_rope', 'zv_reset_hoist', 'zv_force_rope', 'alpha_schedule_buffer', 'alpha_schedule_build',
        'alpha_schedule_at'] : [])),
    ]);
    // A WASI reactor (clang's wasm32-wasi) runs its static constructors in _initialize, once.
    for (const m of [C, P]) if (typeof m._initialize === 'function') m._initialize();
    S = D.substeps; dt = D.dt; Ts = D.Ts;
    cio = view(C.memory, C.console_io(), 8);
    pio = view(P.memory, P.plant_io(), 16);
    prow = view(P.memory, P.plant_rows(), ROW * S);
    if (H) {
      // the ZV ghost's jog step alpha(l), at the knots simulate interpolates
      const a = D.alpha_schedule, n = a.l.length;
      const buf = new Float64Array(P.memory.buffer, P.alpha_schedule_buffer(n), 2 * n);
      buf.set(a.l, 0);
      buf.set(a.alpha, n);
      const r = P.alpha_schedule_build(n);
      if (r !== 0) throw new Error('alpha_schedule_build refused the ZV ghost\'s alpha(l): ' + r);
      $('hoist').hidden = false;
      $('ch-rope').hidden = false;
      CHARTS.push({ id: 'ch-rope', title: 'rope length l [m]', col: L, limits: () => [H.l_min, H.l_max], ref: false });
      $('sw-errors').parentElement.title = 'on this crane with a hoist the rope starts at crane.l = ' + D.crane.l +
        ' m, not at the errors crane\'s ' + +D.crane_errors.l.toPrecision(6) + ' m (the hoist sets the rope); a saved script ' +
        'then says "initial_rope" so that simulate --plant starts there too';
    }
    showInfo();
    buildStatus();
    reset({});
    requestAnimationFrame(frame);
  }

  // ---- the run ---------------------------------------------------------------------------------

  // One crane's rows since the reset, in chunks (no object per row).
  class Rows {
    constructor() { this.chunks = []; this.n = 0; this.dropped = 0; }
    push(src, n) {
      for (let i = 0; i < n; ++i) {
        if (this.n === MAX_TRACE_ROWS) { this.dropped += n - i; return; }
        const c = this.n % CHUNK_ROWS;
        if (c === 0) this.chunks.push(new Float64Array(CHUNK_ROWS * ROW));
        this.chunks[this.chunks.length - 1].set(src.subarray(i * ROW, (i + 1) * ROW), c * ROW);
        ++this.n;
      }
    }
    arrays() {
      const out = new Array(this.n);
      for (let r = 0; r < this.n; ++r) {
        const o = (r % CHUNK_ROWS) * ROW;
        out[r] = Array.from(this.chunks[Math.floor(r / CHUNK_ROWS)].subarray(o, o + ROW));
      }
      return out;
    }
  }

  // The last CHART_SECONDS of samples for the strip charts: both cranes' rows at each sample instant.
  class Ring {
    constructor(cap) { this.cap = cap; this.data = new Float64Array(cap * 2 * ROW); this.n = 0; this.next = 0; }
    push(a, b) {
      const o = this.next * 2 * ROW;
      this.data.set(a, o);
      this.data.set(b, o + ROW);
      this.next = (this.next + 1) % this.cap;
      this.n = Math.min(this.n + 1, this.cap);
    }
    get(i, crane, col) {  // i = 0: the oldest kept
      const j = (this.next - this.n + i + this.cap) % this.cap;
      return this.data[(j * 2 + crane) * ROW + col];
    }
  }

  const sampleTime = (k) => (k * S) * dt;  // simulate's t = i * dt at sub-step i = k * substeps

  function reset(opts) {
    const errors = 'errors' in opts ? !!opts.errors : $('sw-errors').checked;
    const sway0 = 'sway0' in opts ? Number(opts.sway0) : ($('sw-sway').checked ? SWAY0 : 0);
    if (!(Math.abs(sway0) <= MAX_SWAY0)) throw new RangeError('sway0 = ' + opts.sway0 + ' rad is not within ±' + MAX_SWAY0);
    const c = errors ? D.crane_errors : D.crane;
    // On a hoist the rope starts at crane.l (or a replayed script's initial_rope), errors or not.
    const l0 = !H ? c.l : 'rope0' in opts ? Number(opts.rope0) : D.crane.l;
    if (H && !(l0 >= H.l_min && l0 <= H.l_max)) throw new RangeError('the rope ' + opts.rope0 + ' m is not within [l_min, l_max]');
    for (const k of [0, 1]) {
      const r = H ? P.plant_reset_hoist(k, c.mC, c.mp, l0, c.Cc, c.Cp, c.g, Ts, dt, sway0, H.l_min, H.l_max, H.v_max, H.a_max)
        : P.plant_reset(k, c.mC, c.mp, c.l, c.Cc, c.Cp, c.g, Ts, dt, sway0);
      if (r !== 0) throw new Error((H ? 'plant_reset_hoist(' : 'plant_reset(') + k + ') refused the crane: ' + r);
    }
    const z = D.zv, m = D.crane;  // the ZV ghost is designed on the model's crane, as simulate's
    const r = H ? P.zv_reset_hoist(m.mC, m.mp, m.l, m.Cc, m.Cp, m.g, z.u_min, z.u_max, z.xdot_min, z.xdot_max, Ts)
      : P.zv_reset(z.Cc, z.mass, z.tau, z.u_min, z.u_max, z.xdot_min, z.xdot_max, z.A1, z.A2, z.T2, Ts);
    if (r !== 0) throw new Error((H ? 'zv_reset_hoist' : 'zv_reset') + ' refused the ZV design: ' + r);
    $('sw-errors').checked = errors;
    $('sw-sway').checked = sway0 !== 0;
    replay = opts.replay || null;
    run = {
      k: 0, errors, sway0, l: c.l, l0, dir: 0, hoist: 0, waiting: null, events: [], last: 0, counts: [0, 0, 0, 0],
      u: [0, 0], w: [0, 0], rows: [new Rows(), new Rows()], final: null, stop: null, ropeSpeed: 0,
      hist: new Ring(Math.ceil(CHART_SECONDS / Ts) + 2),
      now: [0, 1].map((k) => { P.plant_final_row(k, 0, 0); return prow().slice(0, ROW); }),  // for drawing
    };
    anchor = null;
    startTiming();
    lastStatusKey = lastStopText = lastRopeText = '';
    message(replay ? 'replaying a script: ' + replay.events.length + ' events to t_end = ' + replay.t_end + ' s' +
      (paused ? ' (paused)' : '') : '');
  }

  // The jog button and the hoist lever at sample time t: held inputs (the last pressed wins), or
  // the replayed script's (as simulate: the last event with e.t <= t; replay.dirT is its time).
  function inputs(t) {
    if (!replay) return { d: held.length ? held[held.length - 1].d : 0, h: heldHoist.length ? heldHoist[heldHoist.length - 1].d : 0 };
    const ev = replay.events, due = (e) => (e.button !== undefined ? e.t <= t : e.k <= run.k);  // a hoist event at its sample
    for (; replay.next < ev.length && due(ev[replay.next]); ++replay.next) {
      const e = ev[replay.next];
      if (e.button !== undefined) { replay.dir = DIRECTION.get(e.button); replay.dirT = e.t; }
      else replay.hoist = HOIST_DIRECTION.get(e.hoist);
    }
    return { d: replay.dir, h: replay.hoist };
  }

  // One sampling period of both cranes: the MPC's and the ZV ghost's, on the same button and,
  // on a crane with a hoist, the same hoist commands.
  function stepSample() {
    const t = sampleTime(run.k);
    let { d, h } = inputs(t);
    if (!H) h = 0;
    // simulate takes event times strictly increasing: at most one change a sample from the live
    // inputs. Jog and hoist changing in the same sample: one now, the other at the next sample
    // (first the one kept waiting before, else the jog), so the saved script is what was run.
    if (!replay && d !== run.dir && h !== run.hoist) {
      if (run.waiting === 'hoist') { d = run.dir; run.waiting = 'jog'; } else { h = run.hoist; run.waiting = 'hoist'; }
    } else {
      run.waiting = null;
    }
    if (d !== run.dir) {  // recorded at the first sample that sees it: the script replays this run exactly
      // (a replay on a crane with a hoist: at the script's own time, which may precede a hoist
      // event at this sample, which simulate applies at its time, a sample time)
      run.events.push({ t: H && replay ? replay.dirT : t, button: BUTTON.get(d) });
      if (d === 0) run.stop = [0, 1].map(() => ({ d: run.dir, t, yRel: NaN, far: -Infinity, yFar: NaN, quiet: null, settled: null }));
      else run.stop = null;
      run.dir = d;
    }
    if (h !== run.hoist) {  // the drive of both cranes re-plans from this sample on
      run.events.push({ t, hoist: HOIST.get(h) });
      for (const k of [0, 1]) {
        const r = P.plant_hoist(k, t, h);
        if (r !== 0) throw new Error('plant_hoist(' + k + ', ' + t + ', ' + h + ') refused the command: ' + r);
      }
      run.hoist = h;
    }
    let w, wz, l = NaN, lz = NaN;
    if (H) {  // the jog step at the rope length measured at this sample
      l = P.plant_rope(0);
      lz = P.plant_rope(1);
      w = d * C.console_alpha(l);
      wz = d * P.alpha_schedule_at(lz);
    } else {
      w = d * D.alpha;
      wz = d * D.zv_alpha;
    }
    P.plant_theta(0, w);
    const pi = pio(), ci = cio();
    for (let i = 0; i < 4; ++i) ci[i] = pi[i];
    if (D.n_theta === 5) ci[4] = l;
    const status = C.console_eval();
    hold(0, cio()[D.n_theta], w);
    P.plant_theta(1, wz);
    const zi = pio();
    hold(1, H ? P.zv_force_rope(zi[0], zi[1], zi[2], wz, lz) : P.zv_force(zi[0], zi[1], zi[2], wz), wz);
    run.hist.push(row0[0], row0[1]);
    run.last = status;
    for (let b = 0; b < 4; ++b) if (status & (1 << b)) ++run.counts[b];
    run.final = null;
    ++run.k;
  }

  function hold(k, u, w) {
    const n = P.plant_hold(k, u, w);
    if (n !== S) throw new Error('plant_hold(' + k + ') wrote ' + n + ' rows, not substeps = ' + S);
    const rows = prow();
    run.rows[k].push(rows, n);
    row0[k].set(rows.subarray(0, ROW));
    run.now[k].set(rows.subarray((n - 1) * ROW, n * ROW));
    if (k === 0 && n > 1) run.ropeSpeed = (rows[(n - 1) * ROW + L] - rows[(n - 2) * ROW + L]) / dt;
    run.u[k] = u;
    run.w[k] = w;
    if (run.stop) trackStop(run.stop[k], rows, n);
  }

  // After a release: the furthest point in the direction of travel, and where the payload settles.
  function trackStop(s, rows, n) {
    if (Number.isNaN(s.yRel)) s.yRel = rows[YP];
    for (let i = 0; i < n; ++i) {
      const o = i * ROW, y = rows[o + YP], e = s.d * (y - s.yRel);
      if (e > s.far) { s.far = e; s.yFar = y; }
      if (Math.abs(rows[o + VP]) < SETTLE_SPEED && Math.abs(rows[o + XD]) < SETTLE_SPEED) {
        if (s.quiet === null) s.quiet = rows[o + T];
        if (!s.settled && rows[o + T] - s.quiet >= SETTLE_SECONDS) s.settled = { t: rows[o + T], y };
      } else {
        s.quiet = null;
      }
    }
  }

  const canStep = () => !fatal && !(replay && run.k >= replay.kEnd);

  function replayEnded() {
    if (!replay || replay.done || run.k < replay.kEnd) return;
    replay.done = true;
    finish();
    setPaused(true);
    message('replay finished at t = ' + sampleTime(run.k) + ' s (resume goes on live)');
  }

  // The final rows, as simulate writes them at t_end (the last u and w1 repeated).
  function finish() {
    if (run.final) return;
    run.final = [0, 1].map((k) => { P.plant_final_row(k, run.u[k], run.w[k]); return Array.from(prow().subarray(0, ROW)); });
  }

  function script() {
    const t_end = Math.min(sampleTime(run.k), MAX_SCRIPT_SECONDS);
    const s = { t_end };
    if (run.sway0 !== 0) s.initial_sway = run.sway0;
    // On a hoist the rope starts at crane.l; simulate --plant ERRORS would start at the errors
    // crane's l, so a run with the errors switch (or a replay from elsewhere) says where.
    if (H && (run.errors || run.l0 !== D.crane.l)) s.initial_rope = run.l0;
    s.events = run.events.filter((e) => e.t < t_end).map((e) => (e.button !== undefined ? { t: e.t, button: e.button } : { t: e.t, hoist: e.hoist }));
    return s;
  }

  // A script as simulate --events reads it: button events, and on a crane with a hoist hoist
  // events too, all at strictly increasing times. simulate's drive takes a hoist command at its
  // own time and the page at a sample: a hoist event must fall on a sample time.
  function parseScript(s) {
    const fail = (why) => { throw new Error('not an operator script: ' + why); };
    if (typeof s !== 'object' || s === null || Array.isArray(s)) fail('not a JSON object');
    if (!(typeof s.t_end === 'number' && s.t_end > 0 && s.t_end <= MAX_SCRIPT_SECONDS)) fail('t_end must be in (0, 3600] s');
    const sway = s.initial_sway === undefined ? 0 : s.initial_sway;
    if (!(typeof sway === 'number' && Math.abs(sway) <= MAX_SWAY0)) fail('initial_sway must be within ±0.5 rad');
    let rope;
    if (s.initial_rope !== undefined) {
      if (!H) fail('initial_rope: this crane has no hoist');
      if (!(typeof s.initial_rope === 'number' && s.initial_rope >= H.l_min && s.initial_rope <= H.l_max))
        fail('initial_rope must be within the hoist\'s [' + H.l_min + ', ' + H.l_max + '] m');
      rope = s.initial_rope;
    }
    if (!Array.isArray(s.events)) fail('events must be an array');
    let prev = -Infinity;
    const events = s.events.map((e, i) => {
      const where = 'events[' + i + ']';
      if (typeof e !== 'object' || e === null) fail(where + ' is not an object');
      if (!(typeof e.t === 'number' && e.t >= 0 && e.t < s.t_end && e.t > prev)) fail(where + '.t must increase within [0, t_end)');
      if ((e.button === undefined) === (e.hoist === undefined)) fail(where + ' must hold either "button" or "hoist"');
      prev = e.t;
      if (e.button !== undefined) {
        if (!DIRECTION.has(e.button)) fail(where + '.button must be forward, backward or release');
        return { t: e.t, button: e.button };
      }
      if (!H) fail(where + ': a hoist command, but this crane has no hoist');
      if (!HOIST_DIRECTION.has(e.hoist)) fail(where + '.hoist must be down, up or stop');
      const k = Math.round(e.t / Ts);
      if (!(Math.abs(e.t - sampleTime(k)) <= 1e-9 * dt))
        fail(where + '.t = ' + e.t + ' s: the page takes a hoist command at a sample, a multiple of Ts = ' + Ts + ' s');
      return { t: e.t, hoist: e.hoist, k };
    });
    return { t_end: s.t_end, initial_sway: sway, initial_rope: rope, events };
  }

  // Replay: the script drives the buttons (and the hoist) from a reset with its initial sway (and
  // rope), on the plant the switch selects; it stops at the last whole period before t_end (t_end
  // on a sample: all of it).
  function play(obj) {
    const s = parseScript(obj);
    const kEnd = Math.floor(Math.round(s.t_end / dt) / S);
    const o = { sway0: s.initial_sway, replay: { events: s.events, t_end: s.t_end, kEnd, next: 0, dir: 0, dirT: 0, hoist: 0, done: false } };
    if (s.initial_rope !== undefined) o.rope0 = s.initial_rope;
    reset(o);
  }

  // ---- time ----------------------------------------------------------------------------------

  function setPaused(p) {
    paused = p;
    $('btn-pause').textContent = p ? 'resume' : 'pause';
    if (!p) {
      anchor = null;
      startTiming();
      if (replay && replay.done) replay = null;  // the run goes on live from where the script ended
    }
  }

  function advance(n) {
    if (!paused) throw new Error('advance() steps in virtual time: pause() first');
    if (!(Number.isInteger(n) && n >= 0)) throw new RangeError('advance(n): n must be a whole number >= 0');
    let i = 0;
    for (; i < n && canStep(); ++i) stepSample();
    replayEnded();
    return i;
  }

  function startTiming() {
    timing = { start: null, last: null, frames: 0, samples: 0, sum: 0, max: 0, costs: [], dropped: 0 };
  }

  // As many samples as the wall clock asks for since the anchor, at most CATCH_UP_SECONDS' worth.
  function stepRealTime(now) {
    if (!anchor) anchor = { wall: now, k: run.k };
    let due = anchor.k + Math.floor((now - anchor.wall) / (1000 * Ts)) - run.k;
    const cap = Math.ceil(CATCH_UP_SECONDS / Ts);
    if (due > cap) {
      timing.dropped += due - cap;
      due = cap;
      anchor = { wall: now, k: run.k + cap };
    }
    const t0 = performance.now();
    let n = 0;
    for (; n < due && canStep(); ++n) stepSample();
    const cost = performance.now() - t0;
    if (timing.start === null) timing.start = now;
    timing.last = now;
    ++timing.frames;
    timing.samples += n;
    timing.sum += cost;
    timing.max = Math.max(timing.max, cost);
    timing.costs.push(cost);
    if (timing.costs.length > TIMING_FRAMES) timing.costs.shift();
    replayEnded();
  }

  function stepTiming() {
    const g = timing, wall = g.start === null ? 0 : (g.last - g.start) / 1000;
    const sorted = g.costs.slice().sort((a, b) => a - b);
    const meanMs = g.frames ? g.sum / g.frames : 0;
    return {
      frames: g.frames, samples: g.samples, wallSeconds: wall, simSeconds: g.samples * Ts,
      meanMs, maxMs: g.max, p95Ms: sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(0.95 * sorted.length))] : 0,
      budget: meanMs / FRAME_MS, samplesPerSecond: wall > 0 ? g.samples / wall : 0,
      framesPerSecond: wall > 0 ? (g.frames - 1) / wall : 0, droppedSamples: g.dropped,
    };
  }

  function frame(now) {
    requestAnimationFrame(frame);
    try {
      if (!paused && !fatal) stepRealTime(now);
      draw(now);
    } catch (e) {
      die(e);
    }
  }

  // ---- input ---------------------------------------------------------------------------------

  function press(list, src, d) { unpress(list, src); list.push({ src, d }); }
  function unpress(list, src) { const i = list.findIndex((h) => h.src === src); if (i >= 0) list.splice(i, 1); }

  function wireInput() {
    // the hoist's keys only on a crane with a hoist (elsewhere ArrowUp/ArrowDown scroll as usual);
    // H is known once loaded, and before that no key is taken
    const listOf = (key) => (KEYS.has(key) ? [held, KEYS.get(key)] : H && HOIST_KEYS.has(key) ? [heldHoist, HOIST_KEYS.get(key)] : null);
    addEventListener('keydown', (e) => {
      const x = listOf(e.key);
      if (!x) return;
      e.preventDefault();
      if (!e.repeat) press(x[0], 'key:' + e.key, x[1]);  // auto-repeat would re-win "last pressed"
    });
    addEventListener('keyup', (e) => { const x = listOf(e.key); if (x) { e.preventDefault(); unpress(x[0], 'key:' + e.key); } });
    // A key or button released while the page had no focus never reports: let go of everything.
    addEventListener('blur', () => { held.length = 0; heldHoist.length = 0; });
    document.addEventListener('visibilitychange', () => { if (document.hidden) held.length = heldHoist.length = 0; });
    for (const [id, list, d] of [['btn-forward', held, 1], ['btn-backward', held, -1], ['btn-lower', heldHoist, 1], ['btn-raise', heldHoist, -1]]) {
      const b = $(id), src = 'button:' + id;
      b.addEventListener('pointerdown', (e) => { e.preventDefault(); press(list, src, d); });
      for (const type of ['pointerup', 'pointerleave', 'pointercancel']) b.addEventListener(type, () => unpress(list, src));
      b.addEventListener('contextmenu', (e) => e.preventDefault());  // a long touch is a held button, not a menu
    }
    const guarded = (f) => () => { try { f(); } catch (e) { message(e.message); } };
    $('btn-reset').addEventListener('click', guarded(() => reset({})));
    $('btn-pause').addEventListener('click', () => setPaused(!paused));
    $('btn-save').addEventListener('click', guarded(save));
    $('sw-errors').addEventListener('change', guarded(() => reset({})));
    $('sw-sway').addEventListener('change', guarded(() => reset({})));
    $('file-replay').addEventListener('change', async (e) => {
      const f = e.target.files[0];
      e.target.value = '';  // the same file can be loaded again
      if (!f) return;
      try { play(JSON.parse(await f.text())); } catch (err) { message(f.name + ': ' + err.message); }
    });
  }

  function save() {
    const s = script();
    if (!(s.t_end > 0)) { message('nothing to save: no sample since the reset'); return; }
    const blob = new Blob([JSON.stringify(s, null, 1) + '\n'], { type: 'application/json' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = 'events.json';
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 60000);
    message('saved events.json: ' + s.events.length + ' events, t_end = ' + s.t_end + ' s' +
      (sampleTime(run.k) > MAX_SCRIPT_SECONDS ? ' (cut at 3600 s, the longest simulate takes)' : ''));
  }

  // ---- display -------------------------------------------------------------------------------

  const fmt = (v, d = 3) => (Number.isFinite(v) ? v.toFixed(d) : String(v));
  const COLOR = { mpc: '#2a6fdb', zv: '#777', ref: '#e08a00', lim: '#d33', stop: '#1a9a3a' };

  function message(text) { $('message').textContent = text; }

  function die(e) {
    fatal = e;
    setPaused(true);
    const p = $('error');
    p.textContent = 'The console stopped: ' + (e && e.message ? e.message : String(e));
    p.hidden = false;
  }

  function showInfo() {
    const p6 = (v) => +v.toPrecision(6);
    const alpha = H ? 'alpha(l) ' + p6(C.console_alpha(H.l_min)) + ' m/s at ' + H.l_min + ' m .. ' + p6(C.console_alpha(H.l_max)) +
      ' m/s at ' + H.l_max + ' m' : 'alpha ' + p6(D.alpha) + ' m/s';
    $('info').textContent = D.prefix + ' controller (' + D.real + ', ' + (D.family ? 'a family over the rope length' : D.representation) +
      ') from ' + D.controller_dir + ' for ' + D.crane_file + ' · Ts ' + D.Ts * 1000 + ' ms · ' + alpha +
      ' · dx_max ' + D.dx_max + ' m' + (H ? ' · hoist ' + H.l_min + ' .. ' + H.l_max + ' m at ' + H.v_max + ' m/s' : '') +
      ' · controller.wasm ' + D.controller_wasm_bytes + ' B' +
      ' · hold ArrowRight / ArrowLeft' +
      (H ? ' (jog), ArrowDown / ArrowUp (lower / raise)' : '') + ' or the buttons';
  }

  function buildStatus() {
    const ul = $('status');
    ul.textContent = '';
    const item = (bit, label, title) => {
      const li = document.createElement('li');
      li.dataset.bit = bit;
      li.title = title;
      for (const [cls, text] of [['lamp', ''], ['name', label], ['count', '0']]) {
        const s = document.createElement('span');
        s.className = cls;
        s.textContent = text;
        li.appendChild(s);
      }
      ul.appendChild(li);
    };
    item('ok', 'samples (last OK)', 'samples since the reset; green when the last returned status 0');
    D.status_names.forEach((full, b) => item(String(b), full.split(':')[0], full));
  }

  let lastStatusKey = '', lastStopText = '', lastTimingDraw = 0;

  function drawStatus() {
    const key = run.k + ' ' + run.last + ' ' + run.counts.join(' ');
    if (key === lastStatusKey) return;
    lastStatusKey = key;
    for (const li of $('status').children) {
      const b = li.dataset.bit;
      if (b === 'ok') {
        li.classList.toggle('ok', run.k > 0 && run.last === 0);
        li.lastChild.textContent = run.k;
      } else {
        li.classList.toggle('on', run.k > 0 && (run.last & (1 << Number(b))) !== 0);
        li.lastChild.textContent = run.counts[Number(b)];
      }
    }
  }

  function drawTiming(now) {
    if (!paused && now - lastTimingDraw < 250) return;  // live figures at 4 Hz; virtual time at once
    lastTimingDraw = now;
    const g = stepTiming();
    $('timing').textContent = paused
      ? 'paused at t = ' + fmt(sampleTime(run.k), 2) + ' s (virtual time)'
      : 'stepping ' + fmt(g.meanMs) + ' ms per frame (max ' + fmt(g.maxMs) + ', p95 ' + fmt(g.p95Ms) + '), ' +
        fmt(100 * g.budget, 1) + ' % of a 16.7 ms frame; ' + fmt(g.samplesPerSecond, 0) + ' samples/s, ' +
        fmt(g.framesPerSecond, 0) + ' frames/s' + (g.droppedSamples ? '; ' + g.droppedSamples + ' samples dropped (stalls)' : '');
  }

  let lastRopeText = '';

  // The rope length at the cranes' current instant, the command and the drive's motion.
  function drawRope() {
    const l = run.now[0][L], v = run.ropeSpeed, at = l <= H.l_min ? ' (at l_min)' : l >= H.l_max ? ' (at l_max)' : '';
    const moving = Math.abs(v) < 1e-9 ? 'at rest' : (v > 0 ? 'lowering ' : 'raising ') + fmt(Math.abs(v), 2) + ' m/s';
    const text = 'rope l = ' + fmt(l) + ' m' + at + ' · hoist ' + HOIST.get(run.hoist) + ', ' + moving + ' · range ' +
      H.l_min + ' .. ' + H.l_max + ' m';
    if (text !== lastRopeText) { $('rope').textContent = text; lastRopeText = text; }
  }

  function drawStopText() {
    let text = '';
    if (run.stop && !Number.isNaN(run.stop[0].yRel)) {
      const [m, z] = run.stop, dir = m.d > 0 ? 'forward' : 'backward';
      const stopOf = (s) => (s.settled ? 'settled at ' + fmt(s.settled.y) + ' m' : 'furthest so far ' + fmt(s.yFar) + ' m') +
        ' (overshoot ' + fmt(s.far) + ' m)';
      text = 'released ' + dir + ' at t = ' + fmt(m.t, 2) + ' s, payload at ' + fmt(m.yRel) + ' m. Bound (dx_max ' + D.dx_max +
        ' m): ' + fmt(m.yRel + m.d * D.dx_max) + ' m; MPC stop: ' + stopOf(m) + '. ZV ghost: released at ' + fmt(z.yRel) +
        ' m, ' + stopOf(z) + '.';
    }
    if (text !== lastStopText) { $('stop').textContent = text; lastStopText = text; }
  }

  function draw(now) {
    const live = !(replay && !replay.done);
    const d = live ? (held.length ? held[held.length - 1].d : 0) : replay.dir;
    $('btn-forward').classList.toggle('active', d > 0);
    $('btn-backward').classList.toggle('active', d < 0);
    if (H) {
      const h = live ? (heldHoist.length ? heldHoist[heldHoist.length - 1].d : 0) : replay.hoist;
      $('btn-lower').classList.toggle('active', h > 0);
      $('btn-raise').classList.toggle('active', h < 0);
      drawRope();
    }
    drawScene();
    for (const ch of CHARTS) drawChart(ch);
    drawStatus();
    drawStopText();
    drawTiming(now);
  }

  // The canvas at the device's pixel density, in CSS pixels.
  function fit(canvas) {
    const r = devicePixelRatio || 1, w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * r) || canvas.height !== Math.round(h * r)) {
      canvas.width = Math.round(w * r);
      canvas.height = Math.round(h * r);
    }
    const ctx = canvas.getContext('2d');
    ctx.setTransform(r, 0, 0, r, 0, 0);
    ctx.clearRect(0, 0, w, h);
    return { ctx, w, h };
  }

  function niceStep(raw) {
    const p = Math.pow(10, Math.floor(Math.log10(raw))), f = raw / p;
    return p * (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10);
  }

  let cam = null;  // the scene's view centre [m], eased so the picture does not jump

  function drawScene() {
    const { ctx, w, h } = fit($('scene'));
    const railY = 46, l = H ? H.l_max : run.l, [m, z] = run.now;  // on a hoist: the scale holds the longest rope
    const xs = [m[X], m[YP], z[X], z[YP]];
    if (run.stop && !Number.isNaN(run.stop[0].yRel)) {
      const s = run.stop[0];
      xs.push(s.yRel + s.d * D.dx_max, s.yFar, run.stop[1].yFar);
    }
    const fin = xs.filter(Number.isFinite), lo = Math.min(...fin), hi = Math.max(...fin);
    // True geometry: one scale for both axes, the rope fitting the height, everything the width.
    const scale = Math.min((h - railY - 70) / l, (w - 120) / Math.max(hi - lo, 1e-9));  // room below for the marks' labels
    const half = w / 2 / scale, mid = (lo + hi) / 2;
    // eased while live; in virtual time (paused, jumps of many samples) straight to the cranes
    cam = paused || cam === null || !Number.isFinite(cam) ? mid : cam + 0.15 * (mid - cam);
    cam = Math.min(Math.max(cam, hi - half + 60 / scale), lo + half - 60 / scale);
    const sx = (x) => w / 2 + (x - cam) * scale;

    // rail with a metre scale
    ctx.strokeStyle = '#555'; ctx.lineWidth = 3;
    ctx.beginPath(); ctx.moveTo(0, railY); ctx.lineTo(w, railY); ctx.stroke();
    const step = niceStep(90 / scale);
    ctx.fillStyle = '#666'; ctx.font = '11px system-ui, sans-serif'; ctx.lineWidth = 1; ctx.textAlign = 'center';
    for (let x = Math.ceil((cam - half) / step) * step; x <= cam + half; x += step) {
      ctx.beginPath(); ctx.moveTo(sx(x), railY - 8); ctx.lineTo(sx(x), railY - 3); ctx.stroke();
      if (sx(x) > 16 && sx(x) < w - 16) ctx.fillText(+x.toFixed(6) + ' m', sx(x), railY - 12);
    }

    if (run.stop && !Number.isNaN(run.stop[0].yRel)) {
      const [sm, sz] = run.stop, bound = sm.yRel + sm.d * D.dx_max;
      const mark = (x, color, dash, label, y) => {
        ctx.strokeStyle = color; ctx.fillStyle = color; ctx.setLineDash(dash); ctx.lineWidth = 2;
        ctx.beginPath(); ctx.moveTo(sx(x), railY + 4); ctx.lineTo(sx(x), h - 4); ctx.stroke(); ctx.setLineDash([]);
        ctx.textAlign = sm.d > 0 ? 'left' : 'right';
        ctx.fillText(label, sx(x) + (sm.d > 0 ? 4 : -4), y);
      };
      mark(sm.yRel, '#999', [2, 3], 'release', h - 8);
      mark(sz.settled ? sz.settled.y : sz.yFar, '#aaa', [3, 3], 'ZV stop', h - 50);
      mark(bound, COLOR.lim, [6, 4], 'bound (dx_max)', h - 36);
      mark(sm.settled ? sm.settled.y : sm.yFar, COLOR.stop, [], 'MPC stop', h - 22);
    }

    const crane = (r, color, alpha, label) => {
      const cx = sx(r[X]), px = sx(r[YP]), py = railY + r[L] * Math.cos(r[TH]) * scale;
      ctx.globalAlpha = alpha;
      ctx.strokeStyle = color; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.moveTo(cx, railY); ctx.lineTo(px, py); ctx.stroke();
      ctx.fillStyle = color;
      ctx.fillRect(cx - 24, railY - 10, 48, 18);
      ctx.beginPath(); ctx.arc(px, py, 10, 0, 2 * Math.PI); ctx.fill();
      ctx.fillStyle = '#fff'; ctx.textAlign = 'center'; ctx.fillText(label, cx, railY + 3);
      ctx.globalAlpha = 1;
    };
    crane(z, COLOR.zv, 0.35, 'ZV');
    crane(m, COLOR.mpc, 1, 'MPC');

    ctx.fillStyle = '#222'; ctx.textAlign = 'left'; ctx.font = '13px system-ui, sans-serif';
    const d = run.dir, st = replay && !replay.done ? ' · replay' : '';
    ctx.fillText('t = ' + fmt(sampleTime(run.k), 2) + ' s · w1 = ' + fmt(H ? run.w[0] : d * D.alpha) + ' m/s' +
      (d ? (d > 0 ? ' forward' : ' backward') : ' released') + (H ? ' · rope ' + fmt(m[L]) + ' m' : '') +
      (run.errors ? ' · plant with errors' : '') +
      (run.sway0 ? ' · initial sway ' + run.sway0 + ' rad' : '') + (paused ? ' · paused' : '') + st, 8, 16);
  }

  const xdotLimits = () => [D.limits.xdot_min, D.limits.xdot_max];
  const CHARTS = [
    { id: 'ch-force', title: 'force u [N]', col: U, limits: () => [D.limits.u_min, D.limits.u_max], ref: false },
    { id: 'ch-cart', title: 'cart velocity [m/s]', col: XD, limits: xdotLimits, ref: true },
    { id: 'ch-payload', title: 'payload velocity [m/s]', col: VP, limits: xdotLimits, ref: true },
    { id: 'ch-sway', title: 'sway angle [rad]', col: TH, limits: null, ref: false, least: 0.05 },
  ];

  function drawChart(ch) {
    const { ctx, w, h } = fit($(ch.id));
    const L = 48, R = 8, TOP = 18, B = 16, pw = w - L - R, ph = h - TOP - B;
    const hist = run.hist, n = hist.n;
    const t1 = Math.max(CHART_SECONDS, n ? hist.get(n - 1, 0, T) : 0), t0 = t1 - CHART_SECONDS;
    // y range: the limits with a margin, grown to hold the data (sway: symmetric, at least +-least)
    let lo = ch.limits ? ch.limits()[0] : -ch.least, hi = ch.limits ? ch.limits()[1] : ch.least;
    for (let i = 0; i < n; ++i) {
      for (let c = 0; c < 2; ++c) {
        const v = hist.get(i, c, ch.col);
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
    }
    if (!ch.limits) hi = -(lo = -Math.max(-lo, hi));
    const pad = 0.08 * (hi - lo);
    lo -= pad; hi += pad;
    const sx = (t) => L + ((t - t0) / CHART_SECONDS) * pw, sy = (v) => TOP + ((hi - v) / (hi - lo)) * ph;

    ctx.font = '11px system-ui, sans-serif'; ctx.lineWidth = 1;
    ctx.strokeStyle = '#eee'; ctx.fillStyle = '#666'; ctx.textAlign = 'right';
    const ys = niceStep((hi - lo) / 4);
    for (let v = Math.ceil(lo / ys) * ys; v <= hi; v += ys) {
      ctx.beginPath(); ctx.moveTo(L, sy(v)); ctx.lineTo(L + pw, sy(v)); ctx.stroke();
      ctx.fillText(String(+v.toPrecision(6)), L - 4, sy(v) + 4);
    }
    ctx.textAlign = 'center';
    for (let t = Math.ceil(t0 / 5) * 5; t <= t1; t += 5) {
      ctx.beginPath(); ctx.moveTo(sx(t), TOP); ctx.lineTo(sx(t), TOP + ph); ctx.stroke();
      if (sx(t) + 12 < w) ctx.fillText(t + ' s', sx(t), h - 3);
    }
    ctx.save();
    ctx.beginPath(); ctx.rect(L, TOP, pw, ph); ctx.clip();
    if (ch.limits) {
      ctx.strokeStyle = COLOR.lim; ctx.setLineDash([2, 3]);
      for (const v of ch.limits()) { ctx.beginPath(); ctx.moveTo(L, sy(v)); ctx.lineTo(L + pw, sy(v)); ctx.stroke(); }
    }
    if (ch.ref) {
      ctx.setLineDash([]); ctx.strokeStyle = COLOR.ref; ctx.lineWidth = 1.5;
      stepLine(ctx, hist, 0, W, sx, sy);
      if (D.zv_alpha !== D.alpha) { ctx.setLineDash([4, 3]); stepLine(ctx, hist, 1, W, sx, sy); }
    }
    ctx.lineWidth = 1.5;
    ctx.strokeStyle = COLOR.zv; ctx.setLineDash([5, 4]); series(ctx, hist, 1, ch.col, sx, sy, pw);
    ctx.strokeStyle = COLOR.mpc; ctx.setLineDash([]); series(ctx, hist, 0, ch.col, sx, sy, pw);
    ctx.restore();

    ctx.fillStyle = '#222'; ctx.textAlign = 'left'; ctx.font = '12px system-ui, sans-serif';
    ctx.fillText(ch.title, L, 13);
    ctx.textAlign = 'right';
    ctx.fillStyle = COLOR.mpc; ctx.fillText('MPC', w - 120, 13);
    ctx.fillStyle = COLOR.zv; ctx.fillText('ZV (dashed)', w - 44, 13);
    if (ch.ref) { ctx.fillStyle = COLOR.ref; ctx.fillText('w1', w - 8, 13); }
  }

  // A trace with at most one vertical stroke per pixel column (its min to max), so a chattering
  // force is drawn as the band it is and not aliased.
  function series(ctx, hist, crane, col, sx, sy, pw) {
    const n = hist.n;
    if (!n) return;
    const per = Math.max(1, Math.ceil(n / pw));
    ctx.beginPath();
    ctx.moveTo(sx(hist.get(0, 0, T)), sy(hist.get(0, crane, col)));
    for (let i = 0; i < n; i += per) {
      let mn = Infinity, mx = -Infinity;
      for (let j = i; j < Math.min(n, i + per); ++j) {
        const v = hist.get(j, crane, col);
        if (v < mn) mn = v;
        if (v > mx) mx = v;
      }
      const x = sx(hist.get(i, 0, T));
      ctx.lineTo(x, sy(mn));
      if (mx !== mn) ctx.lineTo(x, sy(mx));
    }
    ctx.stroke();
  }

  function stepLine(ctx, hist, crane, col, sx, sy) {
    const n = hist.n;
    if (!n) return;
    let prev = hist.get(0, crane, col);
    ctx.beginPath();
    ctx.moveTo(sx(hist.get(0, 0, T)), sy(prev));
    for (let i = 1; i < n; ++i) {
      const v = hist.get(i, crane, col);
      if (v !== prev) { const x = sx(hist.get(i, 0, T)); ctx.lineTo(x, sy(prev)); ctx.lineTo(x, sy(v)); prev = v; }
    }
    ctx.lineTo(sx(hist.get(n - 1, 0, T)), sy(prev));
    ctx.stroke();
  }

  // ---- the automation API (tests, scripted demos) ---------------------------------------------

  const started = load();
  started.catch(die);
  window.empcc = {
    ready: started.then(() => { window.empcc.loadMs = performance.now(); }),  // ms since navigation start
    loadMs: null,
    pause: () => setPaused(true),
    resume: () => setPaused(false),
    reset: (options) => reset(options || {}),
    advance,
    time: () => sampleTime(run.k),
    trace: () => {
      const t = { mpc: run.rows[0].arrays(), zv: run.rows[1].arrays() };
      if (run.final) { t.mpc.push(run.final[0]); t.zv.push(run.final[1]); }
      return t;
    },
    finish,
    script,
    play,
    replaying: () => !!replay && !replay.done,
    status: () => ({ last: run.last, counts: run.counts.slice(), samples: run.k, names: D.status_names.slice() }),
    stepTiming,
  };
  window.empcc.ready.catch(() => {});  // reported on the page; a caller awaiting ready still sees the rejection
  wireInput();
})();
