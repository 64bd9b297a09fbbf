#!/usr/bin/env node
// Browser test of DIR/report.html (issue 7), run by ctest as `report_browser`.
//
// 1. `hemoloop run --cycles 2` of the built-in whole-body model (a short periodic run: results.h5
//    and one J_k), which writes DIR/report.html; then a scaling.json fixture is added, the paper's
//    Table 4 is replayed (`hemoloop scaling --costs`) and `hemoloop report DIR --replay` rebuilds
//    the page; 2. `hemoloop run` of the CCA benchmark (no heart,
//    no layout); 3. the indicator-dilution scenario (solutes: the concentration curves and the body
//    map coloured by concentration, its slider and play). Headless Chromium (Debian's /usr/bin/chromium, driven by playwright-core) opens
//    each report from a file:// URL with networking disabled (offline context, every non-file
//    request aborted, background networking switched off) and checks: every figure rendered with
//    data (or, for the CCA, "not in this model"), no console errors, no network request, moving
//    the time slider changes the body map, the page's size and open time. Screenshots go to the
//    output directory.
//
//   node tests/report/report_browser_test.js --hemoloop build/hemoloop --out DIR [--chromium PATH]
// Environment: HEMOLOOP_REPORT_SIZE_LIMIT_MB (10); HEMOLOOP_REPORT_OPEN_LIMIT_MS: the open-time
// budget. It is a performance budget, so `make bench` sets it (2000 ms); in the test suite the open
// time is printed, not asserted (a loaded machine doubles it: performance is measured in benchmarks).
'use strict';

const { chromium } = require('playwright-core');
const { spawnSync } = require('child_process');
const fs = require('fs');
const path = require('path');
const os = require('os');

function arg(name, def) {
  const i = process.argv.indexOf('--' + name);
  return i > 0 && i + 1 < process.argv.length ? process.argv[i + 1] : def;
}
const repo = path.resolve(__dirname, '..', '..');
const hemoloop = path.resolve(arg('hemoloop', path.join(repo, 'build', 'hemoloop')));
const out = path.resolve(arg('out', path.join(os.tmpdir(), 'hemoloop-report-browser')));
const chromiumPath = arg('chromium', '/usr/bin/chromium');
const openLimitMs = process.env.HEMOLOOP_REPORT_OPEN_LIMIT_MS ? Number(process.env.HEMOLOOP_REPORT_OPEN_LIMIT_MS) : null;
const sizeLimitMB = Number(process.env.HEMOLOOP_REPORT_SIZE_LIMIT_MB || 10);

let passed = 0, failed = 0;
function check(ok, what, detail) {
  if (ok) passed++; else failed++;
  console.log((ok ? 'ok     ' : 'FAILED ') + what + (detail !== undefined ? ': ' + detail : ''));
  return ok;
}

function hemo(args, what) {
  const t = Date.now();
  const r = spawnSync(hemoloop, args, { encoding: 'utf8', timeout: 240000 });
  const s = ((Date.now() - t) / 1000).toFixed(1);
  check(r.status === 0, what + ' exits 0', 'exit ' + r.status + ' in ' + s + ' s' + (r.status === 0 ? '' : '\n' + r.stdout + r.stderr));
  return r.status === 0;
}

// A scaling run's results in the shape `hemoloop scaling` writes them: per scheduler, arrays over
// p, measured on the first cores and predicted by the schedule simulator beyond.
const m = [true, true, false, false, false];
const scalingFixture = {
  model: 'whole_body', cores_measured: 2, p_max: 16, split: 1, iterations_per_measurement: 1,
  schedulers: {
    sjf: { p: [1, 2, 4, 8, 16], S: [1, 1.95, 3.8, 7.1, 12.9], E: [1, 0.975, 0.95, 0.8875, 0.806], C_Loss: [0, 1.2, 2.9, 6.1, 11.5], C_Var: [0, 0.8, 2.1, 4.4, 8.2], measured: m },
    lpt: { p: [1, 2, 4, 8, 16], S: [1, 1.97, 3.88, 7.4, 13.8], E: [1, 0.985, 0.97, 0.925, 0.8625], C_Loss: [0, 0.6, 1.7, 3.9, 7.6], C_Var: [0, 0.4, 1.2, 2.8, 5.3], measured: m },
  },
  p2_check: { sjf: { predicted_s: 0.51, measured_s: 0.5, ratio: 1.02 }, lpt: { predicted_s: 0.5, measured_s: 0.5, ratio: 1.0 } },
  // `--time-to-periodic`: the iteration against the monolithic marcher (null: not reached).
  time_to_periodic: {
    closeness: 0.01, cores_measured: 2,
    iteration: { scheduler: 'lpt', split: 1, acceleration: 'none', ordering: 'jacobi', iterations_to_closeness: 8 },
    monolithic: { cycles_to_closeness: 14, cycles_to_closeness_from_coarse_start: 2, fork_join_s: [1e-7, 2.5e-6] },
    coarse_start: { dx: 0.007, cycles: 12 },
    curves: { p: [1, 2, 4, 8, 16], measured: m, iteration_s: [50, 28, 15, 9, 7], monolithic_s: [60, 35, 22, 18, 20],
              monolithic_coarse_start_s: [15, 9, 6, 5, 6], iteration_simulated_s: [50, 27, 15, 9, 7],
              monolithic_simulated_s: [60, 33, 22, 18, 20], monolithic_coarse_start_simulated_s: [15, 8.5, 6, 5, 6] },
    answer: { iteration_beats_monolithic_from_p: null, stays_ahead_to_p_max: null },
  },
};

/// A figure's screenshot (the table of contents moved out of its way), then the page's own checks:
/// no console errors, no network requests; the page closed.
async function shootFigureAndClose(r, figure, png, label) {
  await r.page.addStyleTag({ content: 'nav.toc { position: static !important; }' });
  await r.page.locator(figure).screenshot({ path: path.join(out, png) });
  check(r.errors.length === 0, label + ': no console errors', r.errors.join('\n'));
  check(r.network.length === 0, label + ': no network requests', r.network.join(', '));
  await r.page.close();
}

async function openReport(context, file, name) {
  const page = await context.newPage();
  const network = [];
  await page.route('**/*', (route) => {
    const url = route.request().url();
    if (url.startsWith('file:') || url.startsWith('data:') || url.startsWith('blob:')) return route.continue();
    network.push(url);
    return route.abort();
  });
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push('console.error: ' + m.text()); });
  page.on('pageerror', (e) => errors.push('uncaught: ' + e.message));
  page.on('requestfailed', (r) => { if (!r.url().startsWith('file:')) network.push(r.url()); });
  await page.goto('file://' + file, { waitUntil: 'load' });
  let ready = null;
  try {
    await page.waitForFunction(() => window.hemoloopReport && window.hemoloopReport.ready, null, { timeout: 30000 });
    ready = await page.evaluate(() => window.hemoloopReport);
  } catch (e) {
    errors.push('the report never signalled that its figures were drawn: ' + e.message);
  }
  check(ready !== null, name + ': the page draws its figures', ready ? 'open ' + Math.round(ready.openMs) + ' ms, figures ' + JSON.stringify(ready.timings) : undefined);
  return { page, errors, network, ready };
}

// Every figure section: its state and how many data points each of its plots holds.
function figures(page) {
  return page.evaluate(() => Array.from(document.querySelectorAll('section.figure')).map((s) => ({
    id: s.getAttribute('data-figure'),
    state: s.getAttribute('data-state'),
    na: (s.querySelector('.na') || {}).textContent || '',
    plots: Array.from(s.querySelectorAll('.js-plotly-plot')).map((p) => ({
      id: p.id,
      points: (p.data || []).reduce((n, t) => n + ((t.y || []).filter((v) => v !== null && isFinite(v)).length), 0),
      svg: p.querySelectorAll('.main-svg').length,
    })),
  })));
}

async function main() {
  fs.rmSync(out, { recursive: true, force: true });
  fs.mkdirSync(out, { recursive: true });
  const wb = path.join(out, 'whole-body'), cca = path.join(out, 'cca'), ind = path.join(out, 'indicator');

  // ---- the runs
  if (!hemo(['run', '--cycles', '2', '--out', wb, '-q'], 'hemoloop run --cycles 2 (whole-body model)')) return;
  check(fs.existsSync(path.join(wb, 'report.html')), 'hemoloop run writes DIR/report.html');
  fs.writeFileSync(path.join(wb, 'scaling.json'), JSON.stringify(scalingFixture, null, 1));
  // The paper's Table 4 replayed (nothing measured), shown beside the fixture's curves.
  const replay = path.join(out, 'replay');
  if (!hemo(['scaling', '--costs', path.join(repo, 'bench', 'paper_table4.json'), '--out', replay, '-q'],
            'hemoloop scaling --costs bench/paper_table4.json')) return;
  if (!hemo(['report', wb, '--replay', replay, '-q'], 'hemoloop report DIR --replay RDIR (with a scaling.json)')) return;
  // With an override that changes nothing (factor 1), so that the summary's list of overrides shows.
  if (!hemo(['run', path.join(repo, 'models', 'benchmarks', 'cca.json'), '--scale', 'blood/density_kg_m3=1', '--out', cca, '-q'],
            'hemoloop run of the CCA benchmark')) return;

  // Solutes (issue 15): the indicator-dilution scenario on a 1 cm grid, 2 computed cycles, then
  // 30 s of long-time replay on 2 cm transport cells (the injection at 6 s falls in it, its first
  // pass by ~25 s).
  if (!hemo(['run', '--scenario', path.join(repo, 'models', 'scenarios', 'indicator_dilution.json'), '--dx', '0.01',
             '--cycles', '2', '--transport-duration', '30', '--transport-dx', '0.02', '--out', ind, '-q'],
            'hemoloop run of the indicator-dilution scenario (2 cycles, 30 s replayed)')) return;

  // Glucose and insulin (issue 16): the OGTT scenario shortened to a 5 min basal phase and 20 min of
  // test on a 1 cm grid.
  const met = path.join(out, 'metabolism');
  if (!hemo(['run', '--scenario', path.join(repo, 'models', 'scenarios', 'ogtt_75g.json'), '--dx', '0.01',
             '--set', 'metabolism/glucose_insulin/basal_phase_min=5', '--set', 'metabolism/glucose_insulin/duration_min=20',
             '--out', met, '-q'], 'hemoloop run of the OGTT scenario (5 + 20 min)')) return;

  const html = fs.readFileSync(path.join(wb, 'report.html'), 'utf8');
  const mb = html.length / 1e6;
  check(mb < sizeLimitMB, 'whole-body report.html under ' + sizeLimitMB + ' MB', mb.toFixed(2) + ' MB');
  check(!/<script[^>]*\bsrc\s*=/i.test(html) && !/<link\b/i.test(html), 'no external scripts or style sheets');

  // ---- the browser: a fresh profile, offline, with background networking off
  const userData = fs.mkdtempSync(path.join(os.tmpdir(), 'hemoloop-chromium-'));
  const context = await chromium.launchPersistentContext(userData, {
    executablePath: chromiumPath, headless: true, offline: true, viewport: { width: 1280, height: 900 }, deviceScaleFactor: 1,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
           '--disable-sync', '--no-first-run', '--disable-default-apps'],
  });
  try {
    // -- whole body
    const r = await openReport(context, path.join(wb, 'report.html'), 'whole-body');
    const figs = await figures(r.page);
    const expected = ['convergence', 'bodymap', 'heart', 'aorta', 'portal', 'vessel', 'meanflow', 'scaling', 'periodic', 'replay'];
    check(expected.every((id) => figs.some((f) => f.id === id)), 'whole-body: every figure section is present', figs.map((f) => f.id).join(', '));
    for (const f of figs) {
      const empty = f.plots.filter((p) => p.points === 0 || p.svg === 0).map((p) => p.id);
      check(f.state === 'rendered' && f.plots.length > 0 && empty.length === 0, 'whole-body: figure ' + f.id + ' rendered with data',
            f.state + ', ' + f.plots.length + ' plots, ' + f.plots.map((p) => p.points).join('/') + ' points' + (empty.length ? ', empty: ' + empty : '') + (f.na ? ' (' + f.na + ')' : ''));
    }
    // The replay: M1 … M16, lpt and steal, each one solid line over p = 1 … 24 in every panel.
    const rep = await r.page.evaluate(() => {
      const p = document.getElementById('plot-replay');
      const names = (p.data || []).filter((t) => t.showlegend && t.name !== 'ideal').map((t) => t.name);
      return { names, dashed: (p.data || []).filter((t) => t.line && t.line.dash === 'dash').length,
               caption: document.querySelector('#fig-replay .caption').textContent };
    });
    check(['M1', 'M2', 'M4', 'M8', 'M16', 'lpt', 'steal'].every((n) => rep.names.includes(n)) && rep.dashed === 0,
          'whole-body: the replay figure draws M1 ... M16, lpt and steal as replayed lines', rep.names.join(', ') + '; dashed ' + rep.dashed);
    check(/nothing was measured/.test(rep.caption) && /Table 4/.test(rep.caption), 'whole-body: the replay figure says it is a replay of Table 4');
    await r.page.locator('#fig-replay').screenshot({ path: path.join(out, 'replay.png') });
    // Time to the periodic state (issue 19): three curves, each measured (p = 1, 2, solid) and
    // simulated (dashed, from p = 2 on), on logarithmic axes, and the answer in the caption.
    const ttp = await r.page.evaluate(() => {
      const p = document.getElementById('plot-periodic');
      return { names: (p.data || []).map((t) => t.name), dashed: (p.data || []).filter((t) => t.line && t.line.dash === 'dash').map((t) => t.x.join(',')),
               log: p.layout.xaxis.type === 'log' && p.layout.yaxis.type === 'log',
               caption: document.querySelector('#fig-periodic .caption').textContent };
    });
    check(ttp.names.length === 6 && ttp.dashed.length === 3 && ttp.dashed.every((x) => x === '2,4,8,16') && ttp.log,
          'whole-body: the time-to-periodic figure draws iteration and monolithic, measured and simulated, log-log',
          ttp.names.join(', ') + '; dashed at ' + ttp.dashed.join(' | ') + '; log ' + ttp.log);
    check(/in 8 iterations/.test(ttp.caption) && /14 cycles/.test(ttp.caption) && /not faster at any p up to 16/.test(ttp.caption),
          'whole-body: the time-to-periodic caption gives the counts and the answer', ttp.caption);
    await r.page.locator('#fig-periodic').screenshot({ path: path.join(out, 'periodic.png') });
    const nVessels = await r.page.evaluate(() => JSON.parse(document.getElementById('report-data').textContent).cycle.vessels.length);
    const options = await r.page.$$eval('#vessel-select option', (o) => o.length);
    check(options === nVessels && nVessels > 100, 'whole-body: the vessel list holds every vessel', options + ' of ' + nVessels);
    const q1 = () => r.page.evaluate(() => document.getElementById('plot-vessel').data[4].y.slice(0, 50).join(','));
    const before63 = await q1();
    await r.page.selectOption('#vessel-select', '63');
    const after63 = await q1();
    const n63 = await r.page.evaluate(() => document.getElementById('plot-vessel').data[4].y.length);
    check(before63 !== after63 && n63 > 100, 'whole-body: choosing vessel 63 in the list redraws the vessel figure', n63 + ' samples');

    // the time slider moves the body map
    const lines = await r.page.$$eval('#bodymap-svg polyline', (p) => p.length);
    check(lines > 100, 'whole-body: the body map draws the vessels', lines + ' polylines');
    const before = await r.page.$$eval('#bodymap-svg polyline', (p) => p.map((e) => e.getAttribute('stroke-width')));
    const t0 = await r.page.textContent('#bodymap-time');
    await r.page.locator('#fig-bodymap').scrollIntoViewIfNeeded();
    const box = await r.page.locator('#bodymap-slider').boundingBox();
    await r.page.mouse.move(box.x + 4, box.y + box.height / 2);
    await r.page.mouse.down();
    await r.page.mouse.move(box.x + box.width * 0.18, box.y + box.height / 2, { steps: 8 });
    await r.page.mouse.up();
    const after = await r.page.$$eval('#bodymap-svg polyline', (p) => p.map((e) => e.getAttribute('stroke-width')));
    const t1 = await r.page.textContent('#bodymap-time');
    const changed = before.filter((w, i) => w !== after[i]).length;
    check(t1 !== t0 && changed > lines / 4, 'whole-body: moving the time slider changes the body map',
          t0 + ' -> ' + t1 + ', ' + changed + ' of ' + lines + ' vessels changed width');
    await r.page.addStyleTag({ content: 'nav.toc { position: static !important; }' });  // not over the element shot
    await r.page.locator('#fig-bodymap').screenshot({ path: path.join(out, 'bodymap.png') });
    await r.page.screenshot({ path: path.join(out, 'report-whole-body.png'), fullPage: true });

    // open time of a fresh load
    const p2 = await context.newPage();
    await p2.goto('file://' + path.join(wb, 'report.html'), { waitUntil: 'load' });
    await p2.waitForFunction(() => window.hemoloopReport && window.hemoloopReport.ready, null, { timeout: 30000 });
    const open2 = await p2.evaluate(() => window.hemoloopReport.openMs);
    const openMs = Math.min(r.ready ? r.ready.openMs : Infinity, open2);
    const openText = Math.round(openMs) + ' ms (best of 2 loads: ' + Math.round(r.ready ? r.ready.openMs : NaN) + ', ' + Math.round(open2) + ')';
    if (openLimitMs !== null)
      check(openMs < openLimitMs, 'whole-body: the report opens (every figure drawn) in under ' + openLimitMs + ' ms', openText);
    else
      console.log('info   whole-body: the report opens (every figure drawn) in ' + openText + '; the budget is checked by make bench');
    check(r.errors.length === 0, 'whole-body: no console errors', r.errors.join('\n'));
    check(r.network.length === 0, 'whole-body: no network requests', r.network.join(', '));
    await p2.close();
    await r.page.close();

    // -- solutes: the curves at the chosen sites, and the body map coloured by concentration
    const ihtml = fs.readFileSync(path.join(ind, 'report.html'), 'utf8');
    check(!/<script[^>]*\bsrc\s*=/i.test(ihtml) && !/<link\b/i.test(ihtml), 'indicator: no external scripts or style sheets',
          (ihtml.length / 1e6).toFixed(2) + ' MB');
    const s = await openReport(context, path.join(ind, 'report.html'), 'indicator');
    const sf = (await figures(s.page)).find((f) => f.id === 'solutes') || {};
    check(sf.state === 'rendered', 'indicator: the solutes figure is rendered', sf.state + (sf.na ? ' (' + sf.na + ')' : ''));
    const curves = await s.page.evaluate(() => (document.getElementById('plot-solute-curves').data || []).map((t) => ({
      name: t.name, n: t.y.filter((v) => v !== null && isFinite(v)).length, max: Math.max.apply(null, t.y) })));
    const wanted = ['aortic root', 'pulmonary artery', 'radial artery', 'femoral artery', 'internal jugular vein', 'source'];
    check(wanted.every((w) => curves.some((c) => c.name.startsWith(w + ' ') && c.n > 100 && c.max > 0)),
          'indicator: concentration curves with the indicator at the aortic root, pulmonary artery, radial and femoral arteries, jugular vein and the injection site',
          curves.map((c) => c.name + ' (' + c.n + ' samples, max ' + c.max + ')').join('; '));
    const smap = await s.page.$$eval('#solutemap-svg polyline', (p) => p.length);
    check(smap > 100, 'indicator: the solute body map draws the vessels', smap + ' polylines');
    const colours = () => s.page.$$eval('#solutemap-svg polyline', (p) => p.map((e) => e.getAttribute('stroke')));
    const c0 = await colours(), st0 = await s.page.textContent('#solutemap-time');
    await s.page.locator('#solutemap-slider').scrollIntoViewIfNeeded();
    const sb = await s.page.locator('#solutemap-slider').boundingBox();
    await s.page.mouse.move(sb.x + 4, sb.y + sb.height / 2);
    await s.page.mouse.down();
    await s.page.mouse.move(sb.x + sb.width * 0.85, sb.y + sb.height / 2, { steps: 8 });
    await s.page.mouse.up();
    const c1 = await colours(), st1 = await s.page.textContent('#solutemap-time');
    const moved = c0.filter((c, i) => c !== c1[i]).length;
    check(st0 !== st1 && moved > smap / 4, 'indicator: moving the time slider recolours the solute body map',
          st0 + ' -> ' + st1 + ', ' + moved + ' of ' + smap + ' vessels changed colour');
    // Play advances the time by itself.
    await s.page.click('#solutemap-play');
    await s.page.waitForTimeout(600);
    await s.page.click('#solutemap-play');
    const st2 = await s.page.textContent('#solutemap-time');
    check(st2 !== st1, 'indicator: play moves the solute map on', st1 + ' -> ' + st2);
    await shootFigureAndClose(s, '#fig-solutes', 'solutes.png', 'indicator');

    // -- glucose and insulin: the four panels from metabolism.csv
    const g = await openReport(context, path.join(met, 'report.html'), 'metabolism');
    const gf = (await figures(g.page)).find((f) => f.id === 'metabolism') || {};
    check(gf.state === 'rendered', 'metabolism: the glucose-insulin figure is rendered', gf.state + (gf.na ? ' (' + gf.na + ')' : ''));
    const gt = await g.page.evaluate(() => (document.getElementById('plot-metabolism').data || []).map((t) => ({
      name: t.name, n: t.y.filter((v) => v !== null && isFinite(v)).length, max: Math.max.apply(null, t.y) })));
    check(gt.length === 13 && gt.every((t) => t.n > 100), 'metabolism: 13 curves (glucose, insulin, their portal ratio, the fluxes) with data',
          gt.map((t) => t.name + ' (' + t.n + ', max ' + t.max + ')').join('; '));
    const ins = gt.filter((t) => /^(glucose|insulin), (arterial|portal vein)$/.test(t.name)).map((t) => t.max);
    check(ins.length === 4, 'metabolism: arterial and portal glucose and insulin', ins.join(', '));
    await shootFigureAndClose(g, '#fig-metabolism', 'metabolism.png', 'metabolism');

    // -- CCA: no heart, no layout, none of the whole-body figures' vessels
    const c = await openReport(context, path.join(cca, 'report.html'), 'cca');
    const cf = await figures(c.page);
    const want = { convergence: 'rendered', vessel: 'rendered', heart: 'not-applicable', bodymap: 'not-applicable',
                   aorta: 'not-applicable', portal: 'not-applicable', meanflow: 'not-applicable' };
    for (const [id, st] of Object.entries(want)) {
      const f = cf.find((x) => x.id === id) || {};
      check(f.state === st && (st !== 'not-applicable' || /not in this model/i.test(f.na)), 'cca: figure ' + id + ' is ' + st, f.state + (f.na ? ' (' + f.na + ')' : ''));
    }
    check(!cf.some((f) => f.id === 'scaling'), 'cca: no scaling section without scaling.json');
    check(!cf.some((f) => f.id === 'solutes'), 'cca: no solutes section without solutes');
    check(!cf.some((f) => f.id === 'metabolism'), 'cca: no glucose-insulin section without metabolism');
    const ov = await c.page.evaluate(() => Array.from(document.querySelectorAll('#overrides tr')).map((t) => t.textContent));
    check(ov.length === 2 && /blood\/density_kg_m3/.test(ov[1]) && /--scale blood\/density_kg_m3=1/.test(ov[1]) && /command line/.test(ov[1]),
          'cca: the summary lists the override', ov.join(' | '));
    await c.page.screenshot({ path: path.join(out, 'report-cca.png'), fullPage: true });
    check(c.errors.length === 0, 'cca: no console errors', c.errors.join('\n'));
    check(c.network.length === 0, 'cca: no network requests', c.network.join(', '));
    await c.page.close();
  } finally {
    await context.close();
    fs.rmSync(userData, { recursive: true, force: true });
  }
  console.log('screenshots: ' + path.join(out, 'report-whole-body.png') + ', ' + path.join(out, 'bodymap.png') + ', ' +
              path.join(out, 'replay.png') + ', ' + path.join(out, 'solutes.png') + ', ' + path.join(out, 'report-cca.png'));
}

main().catch((e) => { check(false, 'the browser test ran to its end', e && e.stack || e); }).finally(() => {
  console.log(passed + ' passed, ' + failed + ' failed');
  process.exit(failed === 0 && passed > 0 ? 0 : 1);
});
