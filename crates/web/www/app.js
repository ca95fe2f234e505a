// The playground page: controls → settings → a run in WebAssembly → metrics and figures.
// The module `sac_web` (crates/web) does the work; this file only wires the page to it.
import init, { Session, scenarios } from './pkg/sac_web.js';

const $ = (id) => document.getElementById(id);

/** A metric as the table prints it: 4 significant digits (and what the browser test compares). */
function format(x) {
  if (x === null || x === undefined) return '—';
  return Number(x).toPrecision(4);
}

// What the page tells a test (crates/web/test/browser.mjs) and the curious: completed runs, the
// table's formatter, the last timings [ms]; `rerun()` runs the current settings again.
const sac = { runs: 0, format, timing: { run_ms: null, redraw_ms: null, frame_ms: null, draw_ms: null }, rerun: null };
window.sac = sac;

await init();
const session = new Session();
const shipped = JSON.parse(scenarios());

let controls = null;      // the loaded scenario's sliders and switches
let last = null;          // the last successful run's answer
let pending = null;       // the time of the first change not yet run
const STEPS = 1000;       // slider positions

// --- the scenario picker ----------------------------------------------------------------
for (const s of shipped) {
  const o = document.createElement('option');
  o.value = s.name;
  o.textContent = s.name;
  $('scenario').append(o);
}

function showError(failure) {
  const box = $('error');
  if (!failure) {
    box.hidden = true;
    box.textContent = '';
    return;
  }
  box.hidden = false;
  box.textContent = failure.text;
  document.body.dataset.state = 'error';
  if (failure.line) selectLine($('toml'), failure.line);
}

/** Puts the caret on line `n` (1-based) of a textarea and scrolls to it. */
function selectLine(area, n) {
  const lines = area.value.split('\n');
  const start = lines.slice(0, n - 1).reduce((a, l) => a + l.length + 1, 0);
  const end = start + (lines[n - 1] || '').length;
  area.setSelectionRange(start, end);
  const lineHeight = area.scrollHeight / Math.max(lines.length, 1);
  area.scrollTop = Math.max(0, (n - 3) * lineHeight);
}

/** Loads scenario text; on success builds its controls and runs it. */
function load(file, text) {
  const answer = JSON.parse(session.load(file, text));
  if (!answer.ok) {
    showError(answer.error);
    return false;
  }
  controls = answer.value;
  buildControls();
  rerun(performance.now());
  return true;
}

// --- sliders and switches -----------------------------------------------------------------
const factorAt = (s, v) => s.min * Math.pow(s.max / s.min, v / STEPS);
const positionOf = (s, f) => Math.round(STEPS * Math.log(f / s.min) / Math.log(s.max / s.min));
const number = (x) => (Math.abs(x) >= 1e4 || (Math.abs(x) < 1e-3 && x !== 0)) ? x.toExponential(2) : String(Number(x.toPrecision(4)));

function describe(s, f) {
  const values = s.base.map((v) => number(v * f));
  return `×${number(f)} → ${values.length === 1 ? values[0] : '[' + values.join(', ') + ']'}`;
}

function buildControls() {
  const sliders = $('sliders');
  sliders.replaceChildren(Object.assign(document.createElement('h2'), { textContent: 'Gains and model' }));
  let group = null;
  for (const s of controls.sliders) {
    if (s.group !== group) {
      group = s.group;
      sliders.append(Object.assign(document.createElement('h3'), { textContent: group }));
    }
    const row = document.createElement('div');
    row.className = 'slider';
    const label = Object.assign(document.createElement('label'), { textContent: s.key });
    const input = Object.assign(document.createElement('input'), {
      type: 'range', min: 0, max: STEPS, step: 1, value: positionOf(s, 1),
    });
    input.dataset.param = s.id;
    input.id = 'slider-' + s.id.replace('.', '-');
    label.htmlFor = input.id;
    const out = document.createElement('output');
    out.textContent = describe(s, 1);
    input.addEventListener('input', () => {
      out.textContent = describe(s, factorAt(s, Number(input.value)));
      schedule();
    });
    row.append(label, input, out);
    sliders.append(row);
  }
  const switches = $('switches');
  switches.replaceChildren(Object.assign(document.createElement('h2'), { textContent: 'Faults' }));
  if (controls.switches.length === 0) {
    switches.append(Object.assign(document.createElement('p'), { className: 'hint', textContent: 'none apply to this scenario' }));
  }
  for (const w of controls.switches) {
    const label = document.createElement('label');
    label.className = 'switch';
    const box = Object.assign(document.createElement('input'), { type: 'checkbox', checked: w.on });
    box.dataset.fault = w.name;
    box.addEventListener('change', schedule);
    label.append(box, ' ' + w.name);
    switches.append(label);
  }
}

function settings() {
  const factors = {};
  for (const input of document.querySelectorAll('input[data-param]')) {
    const s = controls.sliders.find((x) => x.id === input.dataset.param);
    const f = factorAt(s, Number(input.value));
    if (Number(input.value) !== positionOf(s, 1)) factors[s.id] = f;
  }
  const faults = {};
  for (const box of document.querySelectorAll('input[data-fault]')) {
    const w = controls.switches.find((x) => x.name === box.dataset.fault);
    if (box.checked !== w.on) faults[w.name] = box.checked;
  }
  return { factors, faults };
}

/** Coalesces changes: at most one run per animation frame, timed from the first change. */
function schedule() {
  if (pending !== null) return;
  pending = performance.now();
  requestAnimationFrame(() => {
    const since = pending;
    pending = null;
    rerun(since);
  });
}

// --- a run and its redraw -----------------------------------------------------------------
function rerun(since) {
  const t0 = performance.now();
  const answer = JSON.parse(session.run(JSON.stringify(settings())));
  const t1 = performance.now();
  if (!answer.ok) {
    showError(answer.error);
    return;
  }
  showError(null);
  last = answer.value;
  $('toml').value = last.text;
  fillMetrics(last);
  fillControllers(last);
  drawAll();
  const t2 = performance.now();
  sac.timing.run_ms = t1 - t0;
  sac.timing.redraw_ms = t2 - since;
  const ran = last.runs.length - last.reused.length;
  const kept = last.reused.length ? `, ${last.reused.length} unchanged` : '';
  $('timing').textContent = `last run ${(t1 - t0).toFixed(0)} ms (${ran} controller${ran === 1 ? '' : 's'} ran${kept}), redrawn ${(t2 - since).toFixed(0)} ms after the change`;
  sac.runs += 1;
  document.body.dataset.state = 'ready';
  document.body.dataset.runs = String(sac.runs);
}

function fillMetrics(r) {
  const table = $('metrics');
  const joints = Math.max(...r.runs.map((x) => r.metrics[x.controller].peak_torque_nm.length));
  const head = ['controller', 'overshoot 1 [m]', 'overshoot 2 [m]', 'overshoot 3 [m]', 'RMS error [m]', 'max error [m]']
    .concat(Array.from({ length: joints }, (_, i) => `peak |τ${i + 1}| [N·m]`)).concat(['note']);
  const rows = [`<tr>${head.map((h) => `<th>${h}</th>`).join('')}</tr>`];
  const cell = (c, key, v) => `<td data-controller="${c}" data-metric="${key}" data-value="${v === null ? '' : String(v)}">${format(v)}</td>`;
  for (const run of r.runs) {
    const m = r.metrics[run.controller];
    const o = m.overshoot_m || [null, null, null];
    const note = [];
    if (m.diverged_at_s !== null) note.push(`diverged at ${m.diverged_at_s.toFixed(3)} s`);
    if (run.fault_steps) note.push(`${run.fault_steps} fault steps`);
    if (run.saturated_steps) note.push(`${run.saturated_steps} saturated steps`);
    rows.push(`<tr data-controller="${run.controller}"><td>${run.label}</td>${o.map((v, i) => cell(run.controller, `overshoot_m.${i}`, v)).join('')}`
      + cell(run.controller, 'rms_error_m', m.rms_error_m) + cell(run.controller, 'max_error_m', m.max_error_m)
      + Array.from({ length: joints }, (_, i) => cell(run.controller, `peak_torque_nm.${i}`, m.peak_torque_nm[i] ?? null)).join('')
      + `<td>${note.join(', ')}</td></tr>`);
    if (r.is_paper) {
      rows.push(`<tr class="paper"><td>${run.label}, paper</td>${run.paper_overshoot_m.map((v) => `<td>${v.toFixed(3)}</td>`).join('')}`
        + `<td></td><td></td>${'<td></td>'.repeat(joints)}<td>reported in the paper</td></tr>`);
    }
  }
  table.innerHTML = rows.join('');
}

function fillControllers(r) {
  const select = $('view-controller');
  const keep = select.value;
  select.replaceChildren(...r.runs.map((x) => Object.assign(document.createElement('option'), { value: x.controller, textContent: x.label })));
  if (r.runs.some((x) => x.controller === keep)) select.value = keep;
}

/** Draws every figure, timing each (`sac.timing.draw_ms`). */
function drawAll() {
  const c = $('view-controller').value;
  sizeFigures();
  const took = {};
  const timed = (name, draw) => {
    const t0 = performance.now();
    draw();
    took[name] = performance.now() - t0;
  };
  timed('path', () => session.draw(`path:${c}`, 'path-plot'));
  timed('errors', () => session.draw('errors', 'errors-plot'));
  timed('torques', () => session.draw('torques', 'torques-plot'));
  timed('gains', () => session.draw('gains', 'gains-plot'));
  timed('arm', drawArm);
  sac.timing.draw_ms = took;
}

/**
 * Gives a canvas of `panels` panels about 350 px per row of them: one column up to three panels,
 * else two (the layout of the figures' grid).
 */
function sizeFor(id, panels) {
  const rows = panels <= 3 ? panels : Math.ceil(panels / 2);
  const h = Math.max(2, rows) * 350;
  const canvas = $(id);
  if (canvas.height !== h) canvas.height = h;
}

/** The torque and gain figures' heights: one panel per joint, one per gain of each controller. */
function sizeFigures() {
  sizeFor('gains-plot', last.runs.reduce((a, r) => a + r.gain_groups, 0));
  sizeFor('torques-plot', last.joints);
}

// --- the arm animation ----------------------------------------------------------------------
let playing = false;
let fraction = 0;
let lastFrame = null;
const frameTimes = [];

function drawArm() {
  if (!last || last.runs.length === 0) return;
  const t0 = performance.now();
  session.draw_arm('arm-plot', $('view-controller').value, fraction);
  frameTimes.push(performance.now() - t0);
  if (frameTimes.length > 60) frameTimes.shift();
  sac.timing.frame_ms = frameTimes.reduce((a, b) => a + b, 0) / frameTimes.length;
  $('scrub').value = String(Math.round(fraction * 1000));
}

function tick(now) {
  if (!playing) return;
  const run = last && last.runs.find((x) => x.controller === $('view-controller').value);
  if (run && lastFrame !== null && run.t_end_s > 0) {
    fraction += ((now - lastFrame) / 1000) * Number($('speed').value) / run.t_end_s;
    if (fraction >= 1) fraction = 0;
  }
  lastFrame = now;
  drawArm();
  requestAnimationFrame(tick);
}

$('play').addEventListener('click', () => {
  playing = !playing;
  $('play').textContent = playing ? 'pause' : 'play';
  lastFrame = null;
  if (playing) requestAnimationFrame(tick);
});
$('scrub').addEventListener('input', () => {
  fraction = Number($('scrub').value) / 1000;
  drawArm();
});
$('view-controller').addEventListener('change', () => {
  session.draw(`path:${$('view-controller').value}`, 'path-plot');
  drawArm();
});

// --- files ----------------------------------------------------------------------------------
function download(name, text, type) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = Object.assign(document.createElement('a'), { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  // Released once the browser has surely read it (a long log takes a while).
  setTimeout(() => URL.revokeObjectURL(url), 60_000);
}

$('download-csv').addEventListener('click', () => {
  const c = $('view-controller').value;
  download(`${c}.csv`, session.csv(c), 'text/csv');
});
$('download-toml').addEventListener('click', () => {
  download(`${$('scenario').value || 'scenario'}.toml`, $('toml').value, 'text/plain');
});
$('reset').addEventListener('click', () => {
  buildControls();
  rerun(performance.now());
});
$('apply').addEventListener('click', () => {
  load('pasted.toml', $('toml').value);
});
$('scenario').addEventListener('change', () => {
  const s = shipped.find((x) => x.name === $('scenario').value);
  $('toml').value = s.text;
  fraction = 0;
  load(`${s.name}.toml`, s.text);
});

sac.rerun = () => rerun(performance.now());

// Open on the paper's scenario, already computed.
$('scenario').value = shipped[0].name;
$('toml').value = shipped[0].text;
load(`${shipped[0].name}.toml`, shipped[0].text);
