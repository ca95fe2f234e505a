// The playground page in headless Chromium (`cargo xtask web --test` runs this; see
// xtask/src/web.rs). Environment:
//
//   SAC_URL             the served page, e.g. http://127.0.0.1:8000/
//   SAC_NATIVE_METRICS  metrics.json of the native harness on the paper scenario
//   SAC_OUT             a directory for playground.png and browser-timing.json
//   SAC_CHROMIUM        optional: the browser (default /usr/bin/chromium)
//
// The checks, in order: the page loads and runs the paper scenario; its metrics table equals the
// native metrics to the printed digits; a slider re-runs and changes the dsac row and the path
// plot; a scenario with a bad value and one with a TOML syntax error each show the right line;
// a fault switch re-runs with the fault; the animation plays; selecting `paper` again runs it and
// clears the error (then a screenshot); the CSV download equals the native `dsac.csv` and the
// TOML download the scenario shown; warm timings of whole runs and of slider moves. It prints
// `browser test: N passed, 0 failed` and exits 0, or names the failing check and exits 1.

import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

/** The whole test's limit: past it the test fails (and the browser is killed). */
const OVERALL_MS = 180_000;
/** The limit of the first run (the paper scenario, three controllers, computed on open). */
const FIRST_RUN_MS = 60_000;
/** The limit of any later wait. */
const WAIT_MS = 30_000;
/** The largest relative difference allowed between a shown value and the native one. */
const MAX_REL_DIFF = 1e-9;
/** Repetitions of the warm timings (their median is reported). */
const REPEATS = 7;
/** The controllers and metrics the table must show. */
const CONTROLLERS = ['dsac', 'dmsac', 'fuzzy'];
const MIN_METRICS_PER_CONTROLLER = 6;

const ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

/** The environment variable `name`, or exit naming it. */
function required(name) {
  const v = process.env[name];
  if (!v) {
    console.error(`browser test: FAILED: the environment variable ${name} is not set`);
    process.exit(1);
  }
  return v;
}

const url = required('SAC_URL');
const nativePath = required('SAC_NATIVE_METRICS');
const out = required('SAC_OUT');
const executablePath = process.env.SAC_CHROMIUM || '/usr/bin/chromium';

let passed = 0;
let current = 'start-up';
let context = null;
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'sac-browser-test-'));

/** Removes the browser profile; never throws. */
function removeProfile() {
  try {
    fs.rmSync(userDataDir, { recursive: true, force: true });
  } catch (e) {
    console.error(`browser test: could not remove ${userDataDir}: ${e.message}`);
  }
}

/** Prints the failure line and the count, removes the profile and exits 1. */
function fail(message) {
  console.error(`browser test: FAILED check ${passed + 1} (${current}): ${message}`);
  console.log(`browser test: ${passed} passed, 1 failed`);
  removeProfile();
  // Playwright kills the browser it launched when the process exits.
  process.exit(1);
}

const watchdog = setTimeout(
  () => fail(`timed out: the whole test took more than ${OVERALL_MS / 1000} s`),
  OVERALL_MS,
);

/** Runs one check: `body` throws (or rejects) to fail it. */
async function check(name, body) {
  current = name;
  try {
    await body();
  } catch (e) {
    fail(e && e.message ? e.message.split('\n')[0] : String(e));
  }
  passed += 1;
  console.log(`ok ${passed} - ${name}`);
}

/** `cond` or throw `message`. */
function require_(cond, message) {
  if (!cond) {
    throw new Error(message);
  }
}

/** Waits until `window.sac.runs` exceeds `before`; the error says what was awaited. */
async function nextRun(page, before, what) {
  try {
    await page.waitForFunction((n) => window.sac && window.sac.runs > n, before, {
      timeout: WAIT_MS,
    });
  } catch {
    const runs = await page.evaluate(() => window.sac && window.sac.runs);
    throw new Error(`${what}: no new run within ${WAIT_MS / 1000} s (window.sac.runs stayed ${runs})`);
  }
}

/** The text of the dsac row's metric cells, in order. */
function dsacRowText(page) {
  return page.$$eval('#metrics td[data-controller="dsac"]', (cells) =>
    cells.map((c) => c.textContent.trim()).join(' | '),
  );
}

/** `window.sac.timing` as numbers, or throw. */
async function timing(page) {
  const t = await page.evaluate(() => window.sac.timing);
  for (const k of ['run_ms', 'redraw_ms', 'frame_ms']) {
    require_(t && typeof t[k] === 'number' && Number.isFinite(t[k]), `window.sac.timing.${k} is ${t ? t[k] : t}, not a number`);
  }
  return { run_ms: t.run_ms, redraw_ms: t.redraw_ms, frame_ms: t.frame_ms };
}

/**
 * Waits for `#error` to be visible with a text other than `previous`, then requires it to match
 * `pattern`; returns the text. The errors say what was shown instead.
 */
async function errorShown(page, previous, pattern, what) {
  const state = () =>
    page.evaluate(() => {
      const e = document.querySelector('#error');
      if (!e) return { visible: false, text: 'no #error element' };
      const visible = e.checkVisibility ? e.checkVisibility() : e.offsetParent !== null;
      return { visible, text: e.textContent.trim() };
    });
  try {
    await page.waitForFunction(
      (prev) => {
        const e = document.querySelector('#error');
        if (!e) return false;
        const visible = e.checkVisibility ? e.checkVisibility() : e.offsetParent !== null;
        const text = e.textContent.trim();
        return visible && text !== '' && text !== prev;
      },
      previous,
      { timeout: WAIT_MS },
    );
  } catch {
    const s = await state();
    throw new Error(`${what}: no new error shown within ${WAIT_MS / 1000} s (#error is ${s.visible ? 'visible' : 'hidden'}, text ${JSON.stringify(s.text)})`);
  }
  const { text } = await state();
  require_(pattern.test(text), `${what}: the error does not match ${pattern}: ${text}`);
  return text;
}

/** The 1-based line of `text` where `needle` starts. */
function lineOf(text, needle) {
  const at = text.indexOf(needle);
  return at < 0 ? -1 : text.slice(0, at).split('\n').length;
}

/**
 * Compares every `#metrics td[data-controller][data-metric]` cell with `native`: the text must be
 * the page's own format of the native value. Returns the cell count and the largest relative
 * difference of `data-value` from native.
 */
async function compareMetrics(page, native) {
  const cells = await page.evaluate((nat) => {
    const lookup = (controller, metric) =>
      metric.split('.').reduce((v, k) => (v == null ? undefined : v[k]), nat[controller]);
    return [...document.querySelectorAll('#metrics td[data-controller][data-metric]')].map((td) => {
      const controller = td.dataset.controller;
      const metric = td.dataset.metric;
      const n = lookup(controller, metric);
      return {
        controller,
        metric,
        text: td.textContent.trim(),
        value: td.dataset.value,
        native: n,
        formatted: typeof n === 'number' ? window.sac.format(n) : null,
      };
    });
  }, native);
  for (const c of CONTROLLERS) {
    const n = cells.filter((x) => x.controller === c).length;
    require_(n >= MIN_METRICS_PER_CONTROLLER, `the table has ${n} metric cells for ${c}, expected at least ${MIN_METRICS_PER_CONTROLLER}`);
  }
  let maxRel = 0;
  let worst = '';
  for (const x of cells) {
    const where = `${x.controller} ${x.metric}`;
    require_(typeof x.native === 'number', `${where}: the native metrics.json has no number there (${JSON.stringify(x.native)})`);
    require_(x.text === x.formatted, `${where}: the page shows "${x.text}", native ${x.native} formats as "${x.formatted}"`);
    const v = Number(x.value);
    require_(x.value !== undefined && Number.isFinite(v), `${where}: data-value is ${JSON.stringify(x.value)}, not a number`);
    const rel = Math.abs(v - x.native) / Math.max(Math.abs(x.native), Number.MIN_VALUE);
    if (rel > maxRel) {
      maxRel = rel;
      worst = `${where}: page ${x.value}, native ${x.native}`;
    }
  }
  require_(maxRel <= MAX_REL_DIFF, `relative difference ${maxRel.toExponential(3)} > ${MAX_REL_DIFF} (${worst})`);
  return { count: cells.length, maxRel, worst };
}

/** The median of numbers. */
function median(xs) {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
}

/** The file a click on `selector` downloads, as text. */
async function downloaded(page, selector) {
  const [download] = await Promise.all([
    page.waitForEvent('download', { timeout: WAIT_MS }),
    page.click(selector),
  ]);
  const file = await download.path();
  require_(file, `${selector}: the download failed (${await download.failure()})`);
  return { name: download.suggestedFilename(), text: fs.readFileSync(file, 'utf8') };
}

/**
 * Compares two CSV texts: the same header and rows, every value within MAX_REL_DIFF relative
 * (or 1e-12 absolute near zero). Returns the rows compared and the largest relative difference.
 */
function compareCsv(page, native) {
  const a = page.trimEnd().split('\n');
  const b = native.trimEnd().split('\n');
  require_(a[0] === b[0], `the CSV header is "${a[0]}", native "${b[0]}"`);
  require_(a.length === b.length, `the CSV has ${a.length - 1} rows, native ${b.length - 1}`);
  let maxRel = 0;
  for (let i = 1; i < a.length; i += 1) {
    const x = a[i].split(',');
    const y = b[i].split(',');
    require_(x.length === y.length, `CSV row ${i} has ${x.length} values, native ${y.length}`);
    for (let k = 0; k < x.length; k += 1) {
      const u = Number(x[k]);
      const v = Number(y[k]);
      const diff = Math.abs(u - v);
      if (diff <= 1e-12) continue;
      const rel = diff / Math.abs(v);
      require_(rel <= MAX_REL_DIFF, `CSV row ${i}, column ${b[0].split(',')[k]}: ${x[k]} against native ${y[k]}`);
      maxRel = Math.max(maxRel, rel);
    }
  }
  return { rows: a.length - 1, maxRel };
}

async function main() {
  const native = JSON.parse(fs.readFileSync(nativePath, 'utf8'));
  fs.mkdirSync(out, { recursive: true });
  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath,
    headless: true,
    args: ARGS,
    viewport: { width: 1600, height: 1200 },
  });
  const page = context.pages()[0] || (await context.newPage());
  page.on('console', (msg) => {
    if (msg.type() === 'error' || msg.type() === 'warning') {
      const at = msg.location() && msg.location().url ? ` (${msg.location().url})` : '';
      if (at.endsWith('/favicon.ico)')) return; // the page need not have one
      console.error(`page console ${msg.type()}: ${msg.text()}${at}`);
    }
  });
  page.on('pageerror', (e) => console.error(`page error: ${e.message}`));
  page.on('requestfailed', (r) => console.error(`request failed: ${r.url()} (${r.failure()?.errorText})`));
  page.on('response', (r) => {
    if (r.status() >= 400) console.error(`HTTP ${r.status()}: ${r.url()}`);
  });

  const report = { url };
  /** The paper scenario's text, as `#toml` shows it on open. */
  let paperText = '';
  /** The text of the last error shown. */
  let previousError = '';

  await check('the page loads and runs the paper scenario', async () => {
    const response = await page.goto(url, { timeout: WAIT_MS });
    require_(response && response.ok(), `GET ${url}: HTTP ${response ? response.status() : 'no response'}`);
    try {
      await page.waitForFunction(() => window.sac && window.sac.runs >= 1, null, { timeout: FIRST_RUN_MS });
    } catch {
      const state = await page.evaluate(() => (window.sac ? `window.sac.runs is ${window.sac.runs}` : 'window.sac is not defined'));
      throw new Error(`no completed run within ${FIRST_RUN_MS / 1000} s (${state})`);
    }
    require_((await page.evaluate(() => typeof window.sac.format)) === 'function', 'window.sac.format is not a function');
    paperText = await page.inputValue('#toml');
    report.cold = await timing(page);
    console.log(`cold paper run (three controllers): run ${report.cold.run_ms.toFixed(1)} ms, redraw ${report.cold.redraw_ms.toFixed(1)} ms, frame ${report.cold.frame_ms.toFixed(1)} ms`);
  });

  await check('the metrics table equals the native metrics.json', async () => {
    const r = await compareMetrics(page, native);
    report.metric_cells = r.count;
    report.max_rel_diff = r.maxRel;
    console.log(`${r.count} metric cells match native; largest relative difference ${r.maxRel.toExponential(3)}${r.worst ? ` (${r.worst})` : ''}`);
  });

  await check('a dsac slider re-runs and changes the dsac row and the path plot', async () => {
    const slider = await page.$('input[type=range][data-param^="dsac."]');
    require_(slider, 'no input[type=range][data-param^="dsac."] on the page');
    const param = await slider.getAttribute('data-param');
    const rowBefore = await dsacRowText(page);
    const plotBefore = await page.evaluate(() => document.querySelector('#path-plot').toDataURL());
    const runs = await page.evaluate(() => window.sac.runs);
    const [from, to] = await slider.evaluate((el) => {
      const from = el.value;
      el.value = el.value === el.max ? el.min : el.max;
      el.dispatchEvent(new Event('input', { bubbles: true }));
      return [from, el.value];
    });
    await nextRun(page, runs, `${param} ${from} -> ${to}`);
    const rowAfter = await dsacRowText(page);
    require_(rowAfter !== rowBefore, `${param} ${from} -> ${to}: the dsac metrics did not change (${rowAfter})`);
    const plotAfter = await page.evaluate(() => document.querySelector('#path-plot').toDataURL());
    require_(plotAfter !== plotBefore, `${param} ${from} -> ${to}: #path-plot did not change`);
    report.slider = { param, from: Number(from), to: Number(to), ...(await timing(page)) };
    const t = report.slider;
    console.log(`${param} ${from} -> ${to}: run ${t.run_ms.toFixed(1)} ms, redraw ${t.redraw_ms.toFixed(1)} ms, frame ${t.frame_ms.toFixed(1)} ms`);
  });

  await check('a bad value shows its line', async () => {
    const needle = 'dt = 0.001';
    const line = lineOf(paperText, needle);
    require_(line > 0, `#toml does not contain "${needle}"`);
    await page.fill('#toml', paperText.replace(needle, 'dt = -1.0'));
    await page.click('#apply');
    const text = await errorShown(page, '', new RegExp(`\\bline ${line}\\b`), `dt = -1.0 on line ${line}`);
    require_(text.includes('dt'), `the error does not name dt: ${text}`);
    previousError = text;
    console.log(`dt = -1.0 on line ${line}: ${text}`);
  });

  await check('a TOML syntax error shows its line', async () => {
    const base = paperText.replace(/\n+$/, '');
    const line = base.split('\n').length + 1;
    await page.fill('#toml', `${base}\n[sim`);
    await page.click('#apply');
    const text = await errorShown(page, previousError, new RegExp(`\\bline ${line}\\b`), `[sim on line ${line}`);
    console.log(`[sim on line ${line}: ${text}`);
  });

  await check('a fault switch re-runs the scenario with that fault', async () => {
    const box = await page.$('input[type=checkbox][data-fault="sensor noise"]');
    require_(box, 'no input[data-fault="sensor noise"] on the page');
    const rowBefore = await dsacRowText(page);
    const runs = await page.evaluate(() => window.sac.runs);
    await box.check();
    await nextRun(page, runs, 'sensor noise on');
    const text = await page.inputValue('#toml');
    require_(/^noise_std\s*=/m.test(text), 'the scenario that ran has no noise_std');
    const rowAfter = await dsacRowText(page);
    require_(rowAfter !== rowBefore, `sensor noise on: the dsac metrics did not change (${rowAfter})`);
    const again = await page.evaluate(() => window.sac.runs);
    await box.uncheck();
    await nextRun(page, again, 'sensor noise off');
    require_(!/^noise_std\s*=/m.test(await page.inputValue('#toml')), 'noise_std is still in the scenario after the switch went off');
  });

  await check('the arm animation plays and pauses', async () => {
    const before = await page.evaluate(() => document.querySelector('#arm-plot').toDataURL());
    await page.click('#play');
    await page.waitForTimeout(1500);
    await page.click('#play');
    const after = await page.evaluate(() => document.querySelector('#arm-plot').toDataURL());
    require_(after !== before, '#arm-plot did not change while playing');
    const label = await page.textContent('#play');
    require_(label.trim() === 'play', `after the second click #play reads "${label}", not "play"`);
    report.animation = { frame_ms: (await timing(page)).frame_ms };
    console.log(`animation: ${report.animation.frame_ms.toFixed(2)} ms per frame (mean of the last 60)`);
  });

  await check('selecting paper runs it again and clears the error', async () => {
    const runs = await page.evaluate(() => window.sac.runs);
    const options = await page.$$eval('#scenario option', (os) => os.map((o) => o.value));
    require_(options.includes('paper'), `#scenario has no paper option (${options.join(', ')})`);
    await page.selectOption('#scenario', 'paper');
    await nextRun(page, runs, 'selecting paper');
    const error = await page.evaluate(() => {
      const e = document.querySelector('#error');
      const visible = e.checkVisibility ? e.checkVisibility() : e.offsetParent !== null;
      return visible ? e.textContent.trim() : '';
    });
    require_(error === '', `#error still shows: ${error}`);
    const restored = await page.inputValue('#toml');
    require_(restored === paperText, '#toml is not the paper scenario as shown on open');
    try {
      await compareMetrics(page, native);
    } catch (e) {
      throw new Error(`after selecting paper again: ${e.message}`);
    }
    await page.evaluate(() => window.scrollTo(0, 0));
    const shot = path.join(out, 'playground.png');
    await page.screenshot({ path: shot });
    console.log(`screenshot: ${shot}`);
  });

  await check('the CSV and TOML downloads equal the native log and the scenario shown', async () => {
    await page.selectOption('#view-controller', 'dsac');
    const csv = await downloaded(page, '#download-csv');
    require_(csv.name === 'dsac.csv', `the CSV download is named ${csv.name}`);
    const nativeCsv = fs.readFileSync(path.join(path.dirname(nativePath), 'dsac.csv'), 'utf8');
    const r = compareCsv(csv.text, nativeCsv);
    report.csv = r;
    console.log(`dsac.csv: ${r.rows} rows equal the native log; largest relative difference ${r.maxRel.toExponential(3)}`);
    const toml = await downloaded(page, '#download-toml');
    require_(toml.text === (await page.inputValue('#toml')), 'the TOML download is not the scenario shown');
  });

  await check('warm timings: whole runs and slider moves', async () => {
    /** Moves slider `param` REPEATS times; each move's run and redraw times. */
    const moveTimes = async (param) => {
      const slider = await page.$(`input[type=range][data-param="${param}"]`);
      require_(slider, `no ${param} slider`);
      const run = [];
      const redraw = [];
      for (let i = 0; i < REPEATS; i += 1) {
        const n = await page.evaluate(() => window.sac.runs);
        await slider.evaluate((el, k) => {
          el.value = String(450 + 10 * k);
          el.dispatchEvent(new Event('input', { bubbles: true }));
        }, i);
        await nextRun(page, n, `${param} move ${i}`);
        const t = await timing(page);
        run.push(t.run_ms);
        redraw.push(t.redraw_ms);
      }
      return { run, redraw };
    };
    // ω_n: every controller runs again. A DSAC gain: DSAC runs, the other two keep their runs.
    const omega = await moveTimes('reference_model.omega_n');
    const gain = await moveTimes('dsac.gamma_pe');
    report.warm = {
      repeats: REPEATS,
      omega_n: {
        run_ms_median: median(omega.run),
        redraw_ms_median: median(omega.redraw),
        redraw_ms_max: Math.max(...omega.redraw),
      },
      dsac_gain: {
        run_ms_median: median(gain.run),
        redraw_ms_median: median(gain.redraw),
        redraw_ms_max: Math.max(...gain.redraw),
      },
      figures_ms_last: await page.evaluate(() => window.sac.timing.draw_ms),
    };
    const w = report.warm;
    for (const [what, t] of [['omega_n (three controllers run)', w.omega_n], ['a DSAC gain (DSAC runs, two kept)', w.dsac_gain]]) {
      console.log(`${what}, median of ${REPEATS}: run ${t.run_ms_median.toFixed(1)} ms; move to redrawn page ${t.redraw_ms_median.toFixed(1)} ms, worst ${t.redraw_ms_max.toFixed(1)} ms`);
    }
    const figures = Object.entries(w.figures_ms_last || {}).map(([k, v]) => `${k} ${v.toFixed(1)}`).join(', ');
    console.log(`drawing the figures of the last move [ms]: ${figures}`);
  });

  clearTimeout(watchdog);
  const timingFile = path.join(out, 'browser-timing.json');
  fs.writeFileSync(timingFile, `${JSON.stringify(report, null, 2)}\n`);
  console.log(`timings: ${timingFile}`);
  await context.close();
  removeProfile();
  console.log(`browser test: ${passed} passed, 0 failed`);
}

main().catch((e) => fail(e && e.message ? e.message.split('\n')[0] : String(e)));
