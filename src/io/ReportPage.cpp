#include "io/ReportPage.hpp"

namespace hemoloop::io::report_page {

const char* const kStyle = R"CSS(
:root { --ink:#1f2933; --muted:#5f6b7a; --line:#e3e8ee; --bg:#f4f6f9; --accent:#0d5c8a; --artery:#c62828;
        --vein:#1e56a0; --portal:#7b3fa0; }
* { box-sizing: border-box; }
html { scroll-behavior: smooth; }
body { margin:0; background:var(--bg); color:var(--ink);
       font: 14px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", "Liberation Sans", "DejaVu Sans", Arial, sans-serif; }
.wrap { max-width: 1200px; margin: 0 auto; padding: 0 24px; }
header.top { background: linear-gradient(135deg, #0a2740 0%, #0f4a72 60%, #13618f 100%); color:#fff; padding: 26px 0 22px; }
header.top .eyebrow { font-size: 12px; letter-spacing: .12em; text-transform: uppercase; color:#9cc3e0; font-weight:600; }
header.top h1 { font-size: 28px; line-height:1.2; margin: 4px 0 6px; font-weight: 650; }
header.top .sub { color:#c9dcec; font-size: 13px; word-break: break-all; }
.chips { margin: 10px 0 0; display:flex; flex-wrap:wrap; gap:6px; }
.chip { display:inline-block; padding: 2px 10px; border-radius: 999px; font-size: 12px; font-weight: 600;
        background: rgba(255,255,255,.14); border:1px solid rgba(255,255,255,.2); }
.chip.ok { background:#2e7d32; border-color:#43a047; } .chip.bad { background:#b71c1c; border-color:#e53935; }
.chip.warn { background:#9a6a00; border-color:#c99a2e; }
.cards { display:grid; grid-template-columns: repeat(auto-fill, minmax(200px, 1fr)); gap: 10px; margin-top: 18px; }
.card { background: rgba(255,255,255,.07); border:1px solid rgba(255,255,255,.16); border-radius: 8px; padding: 9px 12px; }
.card .k { font-size: 11px; text-transform: uppercase; letter-spacing: .07em; color:#a9c8df; }
.card .v { font-size: 18px; white-space: nowrap; font-weight: 650; margin-top: 1px; }
.card .d { font-size: 12px; color:#c9dcec; }
.errorbox { margin-top: 14px; background:#fff1f1; color:#7f1d1d; border:1px solid #f5b5b5; border-radius:8px; padding:10px 12px; }
.notes { margin: 12px 0 0; padding-left: 18px; color:#c9dcec; font-size: 12.5px; }
nav.toc { position: sticky; top: 0; z-index: 5; background: rgba(255,255,255,.96); border-bottom:1px solid var(--line);
          backdrop-filter: blur(4px); }
nav.toc .wrap { display:flex; gap: 4px 18px; flex-wrap: wrap; padding-top: 8px; padding-bottom: 8px; font-size: 13px; }
nav.toc a { color: var(--accent); text-decoration: none; white-space: nowrap; }
nav.toc a:hover { text-decoration: underline; }
nav.toc a.off { color:#9aa5b1; }
section.figure { background:#fff; border:1px solid var(--line); border-radius: 10px; padding: 18px 20px 14px; margin: 18px 0;
                 box-shadow: 0 1px 2px rgba(16,42,67,.05); scroll-margin-top: 48px; }
section.figure h2 { font-size: 17px; margin: 0 0 8px; font-weight: 650; }
section.figure h2 .figno { color: var(--accent); }
section.figure h2 .paper { color: var(--muted); font-size: 12.5px; font-weight: 500; margin-left: 6px; }
.caption { color: var(--muted); font-size: 13px; margin: 10px 0 0; max-width: 110ch; }
.caption b { color: var(--ink); font-weight: 600; }
.na { border: 1px dashed #c5ced8; border-radius: 8px; padding: 22px; color: var(--muted); text-align:center; background:#fafbfc; }
.notice { font-size: 12.5px; color:#7a5200; background:#fff8e6; border:1px solid #f3dfa6; border-radius:6px; padding:6px 10px; margin: 4px 0 8px; }
.grid2 { display:grid; grid-template-columns: 1fr 1fr; gap: 10px; }
.grid3 { display:grid; grid-template-columns: repeat(3, 1fr); gap: 10px; }
@media (max-width: 900px) { .grid2, .grid3 { grid-template-columns: 1fr; } }
.plot { height: 300px; min-width: 0; }
.plot.tall { height: 340px; }
.plot.wide { height: 420px; }
.plot.square { height: 600px; }
.heartgrid { display:grid; grid-template-columns: 2fr 1fr; gap: 14px; }
@media (max-width: 900px) { .heartgrid { grid-template-columns: 1fr; } }
.plot.short { height: 200px; }
.plot.map { height: 540px; margin-top: 6px; }
.controls { display:flex; flex-wrap: wrap; align-items: center; gap: 8px 14px; margin: 0 0 8px; font-size: 13px; }
.controls label { color: var(--muted); }
select, button { font: inherit; font-size: 13px; }
select { padding: 4px 8px; border:1px solid #c5ced8; border-radius: 6px; background:#fff; max-width: 420px; }
button { padding: 4px 12px; border:1px solid #0d5c8a; border-radius: 6px; background:#0d5c8a; color:#fff; cursor:pointer; }
button.secondary { background:#fff; color:#0d5c8a; }
.vinfo { color: var(--muted); font-size: 12.5px; }
.bodymap { display:grid; grid-template-columns: minmax(300px, 380px) 1fr; gap: 20px; align-items: start; }
@media (max-width: 900px) { .bodymap { grid-template-columns: 1fr; } }
.mapbox { position: relative; background: radial-gradient(ellipse at 50% 40%, #fbfcfe 0%, #f1f4f8 100%); border:1px solid var(--line); border-radius: 8px; }
.mapbox svg { display:block; width:100%; height: auto; }
.mapbox polyline { fill: none; stroke-linecap: round; stroke-linejoin: round; cursor: pointer; }
.mapbox polyline:hover, .mapbox polyline.sel { filter: drop-shadow(0 0 1.5px rgba(0,0,0,.55)); }
.tooltip { position:absolute; pointer-events:none; background: rgba(20,33,46,.94); color:#fff; font-size: 12px; line-height:1.4;
           padding: 6px 9px; border-radius: 6px; white-space: nowrap; display:none; z-index: 3; }
.side h3 { font-size: 13px; margin: 0 0 6px; text-transform: uppercase; letter-spacing: .06em; color: var(--muted); }
.legend { display:flex; flex-wrap: wrap; gap: 6px 16px; font-size: 13px; margin-bottom: 12px; }
.legend span.sw { display:inline-block; width: 22px; height: 4px; border-radius: 2px; vertical-align: middle; margin-right: 6px; }
.legend span.dot { display:inline-block; width: 10px; height: 10px; border-radius: 50%; vertical-align: middle; margin-right: 6px; }
.timebar { display:flex; align-items:center; gap: 10px; margin: 8px 0 4px; }
.timebar input[type=range] { flex: 1; accent-color: #0d5c8a; }
.tlabel { font-variant-numeric: tabular-nums; min-width: 140px; font-size: 13px; }
.cscale { margin: 2px 0 12px; max-width: 360px; }
.cbar { height: 12px; border-radius: 3px; border: 1px solid #c5ced8; }
.cticks { display:flex; justify-content: space-between; font-size: 12px; color: var(--muted); font-variant-numeric: tabular-nums; }
table.ref { border-collapse: collapse; width: 100%; font-size: 12.5px; margin-top: 10px; }
table.ref th, table.ref td { border-bottom: 1px solid var(--line); padding: 5px 8px; text-align: left; vertical-align: top; }
table.ref th { color: var(--muted); font-weight: 600; background:#f8fafc; }
table.ref td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.st { font-size: 11px; font-weight: 700; padding: 1px 6px; border-radius: 4px; }
.st.VERIFIED { background:#e3f4e6; color:#1b5e20; } .st.TEXTBOOK { background:#fff3d6; color:#7a5200; }
.st.NOT_FOUND { background:#eceff1; color:#546e7a; }
details.src summary { cursor: pointer; color: var(--accent); font-size: 12.5px; margin-top: 8px; }
footer { color: var(--muted); font-size: 12px; padding: 18px 0 36px; }
)CSS";

const char* const kScript = R"JS(
(function () {
  'use strict';
  var t0 = performance.now();
  var D = JSON.parse(document.getElementById('report-data').textContent);
  var S = D.summary || {};
  var C = D.cycle;
  var LAW = { artery: '#c62828', vein: '#1e56a0', portal: '#7b3fa0', unknown: '#7b8794' };
  var FONT = { family: 'system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", "Liberation Sans", "DejaVu Sans", Arial, sans-serif',
               size: 12, color: '#1f2933' };
  var CONFIG = { responsive: true, displaylogo: false, modeBarButtonsToRemove: ['select2d', 'lasso2d', 'autoScale2d'],
                 toImageButtonOptions: { format: 'png', scale: 2 } };
  var pending = [], states = {};

  // ------------------------------------------------------------ helpers
  function $(id) { return document.getElementById(id); }
  function el(tag, attrs, html) {
    var e = document.createElement(tag);
    for (var k in (attrs || {})) e.setAttribute(k, attrs[k]);
    if (html !== undefined) e.innerHTML = html;
    return e;
  }
  function esc(s) { return String(s === undefined || s === null ? '' : s).replace(/[&<>"]/g, function (c) {
    return { '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]; }); }
  function num(v, d) {
    if (v === null || v === undefined || !isFinite(v)) return '–';
    return Number(v).toLocaleString('en-US', { minimumFractionDigits: d, maximumFractionDigits: d });
  }
  function sig(v, n) {
    if (v === null || v === undefined || !isFinite(v)) return '–';
    if (v === 0) return '0';
    var d = Math.max(0, n - 1 - Math.floor(Math.log10(Math.abs(v))));
    return num(v, Math.min(d, 6));
  }
  function short(v) { return v === null || v === undefined || !isFinite(v) ? '–' : String(Number(Number(v).toPrecision(3))); }
  function logTicks(vals) {  // 1, 2, 5 x 10^k across the data, labelled as plain numbers
    vals = vals.filter(function (v) { return v > 0 && isFinite(v); });
    if (!vals.length) return {};
    var lo = Math.min.apply(null, vals), hi = Math.max.apply(null, vals), tv = [], tt = [];
    for (var k = Math.floor(Math.log10(lo)) - 1; k <= Math.ceil(Math.log10(hi)); k++)
      [1, 2, 5].forEach(function (m) { var x = m * Math.pow(10, k); if (x >= lo / 2.2 && x <= hi * 2.2) { tv.push(x); tt.push(k < -3 || k > 4 ? x.toExponential(0) : String(Number(x.toPrecision(1)))); } });
    return { tickvals: tv, ticktext: tt };
  }
  function axis(title, extra) {
    return Object.assign({ title: { text: title, standoff: 8 }, hoverformat: /^t /.test(title) ? '.3f' : undefined, gridcolor: '#e9edf2', zeroline: false, showline: true,
                           linecolor: '#9aa5b1', ticks: 'outside', tickcolor: '#9aa5b1', ticklen: 4 }, extra || {});
  }
  function layout(extra) {
    return Object.assign({ font: FONT, margin: { l: 64, r: 16, t: 34, b: 48 }, paper_bgcolor: '#fff', plot_bgcolor: '#fff',
                           hovermode: 'x unified', hoverlabel: { font: { family: FONT.family, size: 12 } },
                           legend: { orientation: 'h', x: 0, y: -0.22, font: { size: 11 } } }, extra || {});
  }
  function title(t) { return { text: t, x: 0.01, xanchor: 'left', font: { size: 13, color: '#1f2933' } }; }
  function plot(id, traces, lay) {
    var p = Plotly.newPlot($(id), traces, lay, CONFIG);
    pending.push(p);
    return p;
  }
  // Several panels in one Plotly figure (cheaper to draw than one figure each): panels are
  // {traces, x, y, title, xaxis, yaxis} laid out in `cols` columns.
  function subplots(panels, cols, extra) {
    var rows = Math.ceil(panels.length / cols), gx = cols > 1 ? 0.085 : 0, gy = rows > 1 ? 0.2 : 0;
    var w = (1 - gx * (cols - 1)) / cols, h = (1 - gy * (rows - 1)) / rows;
    var lay = layout(extra), traces = [], ann = [];
    panels.forEach(function (p, i) {
      var r = Math.floor(i / cols), c = i % cols, sfx = i ? String(i + 1) : '';
      var x0 = c * (w + gx), y1 = 1 - r * (h + gy);
      lay['xaxis' + sfx] = axis(p.x, Object.assign({ domain: [x0, x0 + w], anchor: 'y' + sfx }, p.xaxis || {}));
      lay['yaxis' + sfx] = axis(p.y, Object.assign({ domain: [y1 - h, y1], anchor: 'x' + sfx }, p.yaxis || {}));
      if (p.title) ann.push({ text: p.title, xref: 'paper', yref: 'paper', x: x0, y: y1, xanchor: 'left', yanchor: 'bottom', yshift: 8,
                              showarrow: false, font: { size: 13, color: '#1f2933' } });
      p.traces.forEach(function (t) { t.xaxis = 'x' + sfx; t.yaxis = 'y' + sfx; traces.push(t); });
    });
    lay.annotations = (lay.annotations || []).concat(ann);
    return { traces: traces, layout: lay };
  }
  function state(fig, s, msg) {
    var sec = $('fig-' + fig);
    if (!sec) return;
    states[fig] = s;
    sec.setAttribute('data-state', s);
    var a = document.querySelector('nav.toc a[href="#fig-' + fig + '"]');
    if (s !== 'rendered') {
      var body = sec.querySelector('.figbody');
      if (body) body.style.display = 'none';
      sec.insertBefore(el('div', { 'class': 'na' }, esc(msg)), sec.querySelector('.caption'));
      if (a) a.classList.add('off');
    }
  }
  function notice(fig, msg) {
    var sec = $('fig-' + fig), body = sec && sec.querySelector('.figbody');
    if (body) body.parentNode.insertBefore(el('div', { 'class': 'notice' }, msg), body);
  }
  function captionAdd(fig, html) {
    var c = $('fig-' + fig) && $('fig-' + fig).querySelector('.caption');
    if (c) c.insertAdjacentHTML('beforeend', ' ' + html);
  }
  function vesselById() {
    var m = {};
    ((C && C.vessels) || []).forEach(function (v, i) { v.index = i; m[v.id] = v; });
    return m;
  }
  var V = vesselById();
  // Whether the model has a vessel / a heart, from the run's cycle or else the model file
  // (undefined when neither says).
  var M = D.model;
  function inModel(id) { return C ? !!V[id] : (M ? M.vessels.indexOf(id) >= 0 : undefined); }
  var hasHeart = C ? !!D.heart : (M ? M.heart : undefined);
  var T = C ? C.t : [];
  var period = S.period_s || (T.length ? T[T.length - 1] : 1);
  function label(v) { return v.id + ' ' + v.name; }
  function palette(n) {  // a sequential palette, heart (dark red) to periphery (gold)
    var stops = [[103, 0, 31], [178, 24, 43], [214, 96, 77], [244, 165, 130], [191, 129, 45], [140, 81, 10], [53, 151, 143], [1, 102, 94], [0, 60, 48]];
    var out = [];
    for (var i = 0; i < n; i++) {
      var x = n === 1 ? 0 : i / (n - 1) * (stops.length - 1), k = Math.min(Math.floor(x), stops.length - 2), f = x - k;
      var c = stops[k].map(function (a, j) { return Math.round(a + f * (stops[k + 1][j] - a)); });
      out.push('rgb(' + c.join(',') + ')');
    }
    return out;
  }
  function mean(a) {  // trapezoid mean over one cycle
    if (!a || a.length < 2) return a && a.length ? a[0] : NaN;
    var s = 0; for (var i = 0; i < a.length - 1; i++) s += 0.5 * (a[i] + a[i + 1]) * (T[i + 1] - T[i]);
    return s / (T[T.length - 1] - T[0]);
  }
  var timings = {};
  function guard(fig, f) {
    var t = performance.now();
    try { f(); timings[fig] = Math.round(performance.now() - t); } catch (e) { console.error('report figure ' + fig + ': ' + (e && e.stack || e)); state(fig, 'error', 'This figure failed to draw: ' + e); }
  }
  var noCycle = D.scaling_only ? 'Not in a scaling run\'s output: the waveforms of a cycle come from `hemoloop run` (results.h5).' :
                S.cycles === undefined ? 'Not available for a fixed-length run: the waveforms of a cycle come from a periodic run (results.h5).'
                                       : 'Not available: this run wrote no results.h5 (the last cycle of a periodic run).';

  // ------------------------------------------------------------ header
  function header() {
    var h = $('summary');
    var done = S.status === 'completed', conv = S.converged === true;
    var chips = '<span class="chip ' + (done ? 'ok' : S.status === 'failed' ? 'bad' : '') + '">' + esc(S.status || 'unknown status') + '</span>';
    if (S.cycles !== undefined)
      chips += '<span class="chip ' + (conv ? 'ok' : 'warn') + '">' + (conv ? 'converged' : 'not converged') + '</span>';
    if (S.coupling) chips += '<span class="chip">' + esc(S.coupling) + ' coupling</span>';
    if (S.cycles === undefined && !D.scaling_only) chips += '<span class="chip">fixed-length run</span>';
    var J = D.J || [], cards = [];
    function card(k, v, d) { cards.push('<div class="card"><div class="k">' + k + '</div><div class="v">' + v + '</div><div class="d">' + (d || '') + '</div></div>'); }
    if (S.cycles !== undefined)
      card('Cycles', esc(S.cycles), J.length ? 'last J<sub>' + (J.length + 1) + '</sub> = ' + sig(J[J.length - 1], 3) +
           (S.tolerance !== undefined ? (conv ? ' &lt; ' : ' ≥ ') + 'tolerance ' + short(S.tolerance) : '') : 'no J (one cycle)');
    if (S.simulated_seconds !== undefined) card('Simulated', num(S.simulated_seconds, 3) + ' s', S.period_s ? 'period ' + num(S.period_s, 3) + ' s' : '');
    if (S.wall_seconds !== undefined) card('Wall time', num(S.wall_seconds, 1) + ' s', S.wall_seconds_per_cycle ? num(S.wall_seconds_per_cycle, 2) + ' s per cycle' : '');
    if (S.grid_nodes !== undefined) card('Grid', num(S.grid_nodes, 0) + ' nodes', S.time_step_s ? 'Δt = ' + sig(S.time_step_s * 1e6, 3) + ' µs · ' + num(S.time_steps, 0) + ' steps' : '');
    if (S.threads !== undefined) card('Threads', esc(S.threads), S.coupling_dt_s ? 'Δt<sub>c</sub> = ' + short(S.coupling_dt_s * 1e3) + ' ms' : '');
    if (D.scaling && D.scaling.meta && D.scaling.meta.cores_measured)
      card('Scaling', D.scaling.schedulers.length + ' schedulers', 'measured on ' + D.scaling.meta.cores_measured + ' cores' +
           (D.scaling.meta.p_max ? ', predicted to ' + D.scaling.meta.p_max : ''));
    if (S.blood_volume_ml) {
      var v0 = S.blood_volume_ml.start, v1 = S.blood_volume_ml.end;
      card('Blood volume', num(v1, 1) + ' ml', 'start ' + num(v0, 1) + ' ml · change ' + (v1 - v0 >= 0 ? '+' : '−') + short(Math.abs(v1 - v0)) +
           ' ml (' + (v1 - v0 >= 0 ? '+' : '−') + short(Math.abs((v1 - v0) / v0 * 100)) + ' %)');
    }
    if (S.cardiac_output_l_min !== undefined)
      card('Cardiac output', num(S.cardiac_output_l_min, 2) + ' L/min', 'stroke volume ' + num(S.stroke_volume_ml, 1) + ' ml');
    if (S.heart && S.heart.lv)
      card('LV pressure', num(S.heart.lv.P_max_mmHg, 0) + ' / ' + num(S.heart.lv.P_min_mmHg, 0) + ' mmHg',
           'EDV ' + num(S.heart.lv.V_max_ml, 0) + ' ml · ESV ' + num(S.heart.lv.V_min_ml, 0) + ' ml');
    if (S.vessels && S.vessels['1'])
      card('Aortic pressure', num(S.vessels['1'].P_max_mmHg, 0) + ' / ' + num(S.vessels['1'].P_min_mmHg, 0) + ' mmHg',
           'mean ' + num(S.vessels['1'].P_mean_mmHg, 0) + ' mmHg (vessel 1, midpoint)');
    if (S.pwv_mean_cm_s)
      card('Pulse wave', num(S.pwv_mean_cm_s / 100, 2) + ' m/s', 'mean PWV · max transit ' + num(S.pwtt_max_s * 1000, 0) + ' ms');
    var html = '<div class="eyebrow">hemoloop run report</div><h1>' + esc(S.model || 'model') + '</h1>' +
      '<div class="sub">' + esc(S.model_file || '') + '<br>results: ' + esc(D.dir) + ' · report built ' + esc(D.generated || '') + '</div>' +
      '<div class="chips">' + chips + '</div><div class="cards">' + cards.join('') + '</div>';
    if (S.error) html += '<div class="errorbox"><b>The run failed:</b> ' + esc(S.error) + '</div>';
    // What this run changed in its model file (--scenario, --set, --scale): summary.json's overrides.
    var ov = S.overrides || [], scen = S.scenarios || [];
    if (ov.length) {
      var ovRows = ov.map(function (o) {
        return '<tr><td>' + esc(o.path) + '</td><td>' + esc(JSON.stringify(o.old)) + '</td><td>' + esc(JSON.stringify(o['new'])) +
               '</td><td>' + esc(o.unit || '') + '</td><td>' + esc(o.override) + '</td><td>' + esc(o.origin) + '</td></tr>';
      }).join('');
      html += '<details class="src" id="overrides"' + (ov.length <= 20 ? ' open' : '') + '><summary>The model file with ' + ov.length +
              ' value' + (ov.length === 1 ? '' : 's') + ' changed (--scenario, --set, --scale)</summary>' +
              (scen.length ? '<ul class="notes">' + scen.map(function (c) { return '<li>scenario ' + esc(c.file) + ': ' + esc(c.description) +
                                                                             ' Source: ' + esc(c.source) + '</li>'; }).join('') + '</ul>' : '') +
              '<table><tr><th>path</th><th>in the file</th><th>in this run</th><th>unit</th><th>override</th><th>from</th></tr>' + ovRows +
              '</table></details>';
    }
    // The clinician's measures (summary.json "clinical", docs/physiology.md): each at its named site.
    var C = S.clinical;
    if (C && !C.error) {
      var rows = [];
      function row(k, v, where) { rows.push('<tr><td>' + k + '</td><td>' + v + '</td><td>' + esc(where || '') + '</td></tr>'); }
      function at(x) { return x ? x.name + ' (vessel ' + x.vessel + ', ' + x.site + ')' : ''; }
      function sd(x) { return num(x.P_sys_mmHg, 0) + ' / ' + num(x.P_dia_mmHg, 0) + ' mmHg'; }
      if (C.aortic_root) row('Aortic root pressure', sd(C.aortic_root), 'vessel ' + C.aortic_root.vessel + ', inlet');
      if (C.brachial) row('Brachial pressure', sd(C.brachial) + ' (systolic ' + (C.brachial_minus_aortic_systolic_mmHg >= 0 ? '+' : '−') +
                          num(Math.abs(C.brachial_minus_aortic_systolic_mmHg), 0) + ' against the aorta)', at(C.brachial));
      if (C.radial) row('Radial pressure', sd(C.radial), at(C.radial));
      if (C.carotid_femoral) row('Carotid–femoral PWV', num(C.carotid_femoral.pwv_m_s, 2) + ' m/s',
                                 'foot to foot, ' + num(C.carotid_femoral.transit_s * 1000, 0) + ' ms over ' +
                                 num(C.carotid_femoral.path_length_difference_cm, 1) + ' cm: ' + at(C.carotid_femoral.carotid) + ' → ' + at(C.carotid_femoral.femoral));
      if (C.aortic_root && C.aortic_root.augmentation_index !== null && C.aortic_root.augmentation_index !== undefined)
        row('Augmentation index', num(C.aortic_root.augmentation_index * 100, 0) + ' %', 'aortic root, type ' + C.aortic_root.augmentation_type);
      if (C.lv_ejection_time_s !== undefined) row('LV ejection time', num(C.lv_ejection_time_s * 1000, 0) + ' ms', 'aortic valve flow above 1 % of its peak');
      if (C.lv_ejection_fraction !== undefined) row('LV ejection fraction', num(C.lv_ejection_fraction * 100, 0) + ' %', '(EDV − ESV) / EDV');
      if (C.ascending_aorta_peak_flow_ml_s !== undefined) row('Ascending aorta peak flow', num(C.ascending_aorta_peak_flow_ml_s, 0) + ' ml/s', 'aortic root');
      if (C.supraceliac_aorta) row('Supraceliac aortic mean flow', num(C.supraceliac_aorta.Q_mean_ml_s, 1) + ' ml/s', at(C.supraceliac_aorta));
      if (C.infrarenal_aorta) row('Infrarenal aortic mean flow', num(C.infrarenal_aorta.Q_mean_ml_s, 1) + ' ml/s', at(C.infrarenal_aorta));
      if (C.hepatic_venous_pressure_gradient) {
        var g = C.hepatic_venous_pressure_gradient;
        row('Hepatic venous pressure gradient', num(g.hvpg_mmHg, 1) + ' mmHg', 'portal ' + num(g.P_portal_mean_mmHg, 1) + ' − hepatic vein ' +
            num(g.P_hepatic_mean_mmHg, 1) + ' mmHg: ' + at(g.portal_vein) + ', ' + at(g.hepatic_vein));
      }
      if (rows.length)
        html += '<details class="src" id="clinical" open><summary>Clinical measures of the last cycle</summary><table>' +
                '<tr><th>measure</th><th>value</th><th>where</th></tr>' + rows.join('') + '</table></details>';
    }
    if (D.notes && D.notes.length) html += '<ul class="notes">' + D.notes.map(function (n) { return '<li>' + esc(n) + '</li>'; }).join('') + '</ul>';
    h.innerHTML = html;
  }

  // ------------------------------------------------------------ Fig. 4: convergence
  function convergence() {
    var J = D.J || [];
    if (D.scaling_only) return state('convergence', 'not-applicable', 'Not in a scaling run\'s output: convergence is that of `hemoloop run`.');
    if (S.cycles === undefined) return state('convergence', 'not-applicable', 'Not in this run: a fixed-length run has no cycles to converge.');
    if (!J.length) return state('convergence', 'not-applicable', 'Only one cycle ran: J_k compares two consecutive cycles.');
    var k = J.map(function (_, i) { return i + 2; });
    var tr = [{ x: k, y: J, mode: 'lines+markers', name: 'J<sub>k</sub>', line: { color: '#0d5c8a', width: 2 }, marker: { size: 7 },
                hovertemplate: 'k = %{x}<br>J<sub>k</sub> = %{y:.3e}<extra></extra>' }];
    var shapes = [];
    if (S.tolerance) {
      tr.push({ x: [1.5, k[k.length - 1] + 0.5], y: [S.tolerance, S.tolerance], mode: 'lines', name: 'tolerance ' + short(S.tolerance),
                line: { color: '#c62828', dash: 'dash', width: 1.5 }, hoverinfo: 'skip' });
    }
    plot('plot-convergence', tr, layout({ hovermode: 'closest', xaxis: axis('cycle k', { dtick: 1 }),
      yaxis: axis('J<sub>k</sub> (eq. 26)', Object.assign({ type: 'log' }, logTicks(J.concat(S.tolerance ? [S.tolerance] : [])))), shapes: shapes,
      legend: { x: 0.99, xanchor: 'right', y: 0.98, bgcolor: 'rgba(255,255,255,.8)' } }));
    captionAdd('convergence', S.converged ? '<b>Converged after ' + S.cycles + ' cycles</b> (J<sub>' + (J.length + 1) + '</sub> = ' + sig(J[J.length - 1], 3) + ').'
                                          : '<b>Not converged</b> within ' + S.cycles + ' cycles.');
    state('convergence', 'rendered');
  }

  // ------------------------------------------------------------ Fig. 6: heart
  function heart() {
    var H = D.heart;
    if (hasHeart === false) return state('heart', 'not-applicable', 'Not in this model: it has no heart.');
    if (!C || !H) return state('heart', 'unavailable', noCycle);
    var col = { ra: '#6fa8dc', rv: '#1e56a0', la: '#e89a9a', lv: '#c62828' };
    var trP = [], trV = [];
    H.chambers.forEach(function (c, i) {
      trP.push({ x: T, y: H.P[i], mode: 'lines', name: c.toUpperCase(), line: { color: col[c], width: 2 },
                 hovertemplate: '%{y:.1f} mmHg', legendgroup: c });
      trV.push({ x: T, y: H.V[i], mode: 'lines', name: c.toUpperCase(), line: { color: col[c], width: 2 },
                 hovertemplate: '%{y:.1f} ml', legendgroup: c, showlegend: false });
    });
    var f = subplots([{ traces: trP, x: 't in cycle [s]', y: 'P [mmHg]', title: 'Chamber pressure' },
                      { traces: trV, x: 't in cycle [s]', y: 'V [ml]', title: 'Chamber volume' }], 2, { margin: { l: 60, r: 10, t: 34, b: 48 } });
    plot('plot-heart', f.traces, f.layout);
    var lv = H.chambers.indexOf('lv'), rv = H.chambers.indexOf('rv');
    var loops = [{ x: H.V[lv], y: H.P[lv], mode: 'lines', name: 'LV', line: { color: col.lv, width: 2.5 }, text: T,
                   hovertemplate: 'V %{x:.1f} ml<br>P %{y:.1f} mmHg<br>t %{text:.3f} s<extra>LV</extra>' },
                 { x: H.V[rv], y: H.P[rv], mode: 'lines', name: 'RV', line: { color: col.rv, width: 1.5, dash: 'dot' }, text: T,
                   hovertemplate: 'V %{x:.1f} ml<br>P %{y:.1f} mmHg<br>t %{text:.3f} s<extra>RV</extra>' }];
    plot('plot-heart-PV', loops, layout({ title: title('Pressure–volume loops'), hovermode: 'closest', xaxis: axis('V [ml]'), yaxis: axis('P [mmHg]') }));
    if (S.heart && S.heart.lv)
      captionAdd('heart', 'This run: LV ' + num(S.heart.lv.P_max_mmHg, 0) + '/' + num(S.heart.lv.P_min_mmHg, 0) + ' mmHg, EDV ' +
        num(S.heart.lv.V_max_ml, 0) + ' ml, ESV ' + num(S.heart.lv.V_min_ml, 0) + ' ml' +
        (S.stroke_volume_ml ? ', stroke volume ' + num(S.stroke_volume_ml, 1) + ' ml, cardiac output ' + num(S.cardiac_output_l_min, 2) + ' L/min.' : '.'));
    state('heart', 'rendered');
  }

  // ------------------------------------------------------------ Figs. 7, 8: waveforms along a path
  function along(fig, ids, what) {
    if (!C && !ids.some(function (id) { return inModel(id) !== false; })) return state(fig, 'not-applicable',
      'Not in this model: it has none of the ' + what + ' vessels ' + ids.join(', ') + ' of the whole-body model.');
    if (!C) return state(fig, 'unavailable', noCycle);
    var have = ids.filter(function (id) { return V[id]; }), missing = ids.filter(function (id) { return !V[id]; });
    if (!have.length) return state(fig, 'not-applicable', 'Not in this model: it has none of the ' + what + ' vessels ' + ids.join(', ') + ' of the whole-body model.');
    var cols = palette(have.length), trQ = [], trP = [];
    have.forEach(function (id, i) {
      var v = V[id];
      trQ.push({ x: T, y: v.Q[1], mode: 'lines', name: label(v), legendgroup: id, line: { color: cols[i], width: 1.8 }, hovertemplate: '%{y:.4~r} ml/s' });
      trP.push({ x: T, y: v.P[1], mode: 'lines', name: label(v), legendgroup: id, showlegend: false, line: { color: cols[i], width: 1.8 }, hovertemplate: '%{y:.1f} mmHg' });
    });
    var f = subplots([{ traces: trQ, x: 't in cycle [s]', y: 'Q [ml/s]', title: 'Flow at the midpoints' },
                      { traces: trP, x: 't in cycle [s]', y: 'P [mmHg]', title: 'Pressure at the midpoints' }], 2,
                     { margin: { l: 60, r: 10, t: 34, b: 48 }, legend: { orientation: 'h', x: 0, y: -0.2, font: { size: 11 } } });
    plot('plot-' + fig, f.traces, f.layout);
    if (missing.length) notice(fig, 'Not in this model: vessel' + (missing.length > 1 ? 's ' : ' ') + esc(missing.join(', ')) + '.');
    state(fig, 'rendered');
  }

  // ------------------------------------------------------------ any vessel
  var selectVessel = function () {};
  function probes() {  // a fixed-length run: the probes of probes.csv over the whole run
    var PR = D.probes, sel = $('vessel-select'), byName = {};
    $('vessel-select-label').textContent = 'probe';
    PR.series.forEach(function (p) {
      byName[p.name] = p;
      var o = el('option', { value: p.name });
      o.textContent = p.name + (p.vessel ? ' (vessel ' + p.vessel + (p.x_cm !== undefined ? ', x = ' + sig(p.x_cm, 3) + ' cm' : '') + ')' : '');
      sel.appendChild(o);
    });
    function draw(name) {
      var p = byName[name];
      var f = subplots([{ traces: [{ x: PR.t, y: p.P, mode: 'lines', name: 'P', line: { color: '#0d5c8a', width: 2 }, hovertemplate: '%{y:.2f} mmHg' }],
                         x: 't [s]', y: 'P [mmHg]', title: 'Pressure' },
                        { traces: [{ x: PR.t, y: p.Q, mode: 'lines', name: 'Q', line: { color: '#c62828', width: 2 }, hovertemplate: '%{y:.4~r} ml/s' }],
                         x: 't [s]', y: 'Q [ml/s]', title: 'Flow (positive inlet → outlet)' }], 2, { margin: { l: 60, r: 10, t: 34, b: 48 }, showlegend: false });
      pending.push(Plotly.react($('plot-vessel'), f.traces, f.layout, CONFIG));
      $('vessel-info').textContent = PR.series.length + ' probes, ' + PR.t.length + ' of ' + PR.samples_full + ' output times shown';
    }
    sel.addEventListener('change', function () { draw(sel.value); });
    sel.value = PR.series[0].name;
    draw(PR.series[0].name);
    $('fig-vessel').querySelector('.caption').innerHTML = '<b>A fixed-length run:</b> pressure and flow at each probe of the model ' +
      '(probes.csv) over the whole run; the figures of a cycle need a periodic run. Flow is positive from inlet to outlet.';
    state('vessel', 'rendered');
  }
  function vessel() {
    if (!C && D.probes && D.probes.series && D.probes.series.length) return probes();
    if (!C || !C.vessels.length) return state('vessel', 'unavailable', noCycle);
    var sel = $('vessel-select');
    var groups = { artery: 'Arteries', vein: 'Veins', portal: 'Portal veins', unknown: 'Other' };
    Object.keys(groups).forEach(function (law) {
      var vs = C.vessels.filter(function (v) { return (LAW[v.law] ? v.law : 'unknown') === law; });
      if (!vs.length) return;
      var g = el('optgroup', { label: groups[law] + ' (' + vs.length + ')' });
      vs.forEach(function (v) { var o = el('option', { value: v.id }); o.textContent = label(v); g.appendChild(o); });
      sel.appendChild(g);
    });
    var siteCol = ['#9aa5b1', '#0d5c8a', '#e07b39'], siteName = ['inlet', 'midpoint', 'outlet'];
    function draw(id) {
      var v = V[id];
      var trP = [], trQ = [];
      for (var s = 0; s < 3; s++) {
        var w = s === 1 ? 2.2 : 1.4;
        trP.push({ x: T, y: v.P[s], mode: 'lines', name: siteName[s], legendgroup: siteName[s], line: { color: siteCol[s], width: w }, hovertemplate: '%{y:.2f} mmHg' });
        trQ.push({ x: T, y: v.Q[s], mode: 'lines', name: siteName[s], legendgroup: siteName[s], line: { color: siteCol[s], width: w }, hovertemplate: '%{y:.4~r} ml/s', showlegend: false });
      }
      var color = LAW[v.law] || LAW.unknown;
      var f = subplots([{ traces: trP, x: 't in cycle [s]', y: 'P [mmHg]', title: 'Pressure' },
                        { traces: trQ, x: 't in cycle [s]', y: 'Q [ml/s]', title: 'Flow (positive inlet → outlet)' }], 2,
                       { margin: { l: 60, r: 10, t: 34, b: 48 } });
      pending.push(Plotly.react($('plot-vessel'), f.traces, f.layout, CONFIG));
      var st = (S.vessels || {})[id] || {};
      $('vessel-info').innerHTML = '<span style="color:' + color + ';font-weight:700">●</span> ' + esc(v.law) +
        ' · mean Q ' + sig(st.Q_mean_ml_s !== undefined ? st.Q_mean_ml_s : mean(v.Q[1]), 3) + ' ml/s · P ' +
        num(st.P_min_mmHg, 1) + '–' + num(st.P_max_mmHg, 1) + ' mmHg (midpoint)' +
        ((S.pulse_wave || {})[id] ? ' · pulse transit ' + num(S.pulse_wave[id].pwtt_s * 1000, 0) + ' ms, PWV ' + num(S.pulse_wave[id].pwv_cm_s / 100, 2) + ' m/s' : '');
    }
    selectVessel = function (id) { if (V[id]) { sel.value = id; draw(id); } };
    sel.addEventListener('change', function () { draw(sel.value); });
    var first = V['1'] ? '1' : C.vessels[0].id;
    sel.value = first;
    draw(first);
    state('vessel', 'rendered');
  }

  // ------------------------------------------------------------ Fig. 9: mean flows
  function meanflow() {
    var ids = (D.figures && D.figures.fig9) || [];
    var ref = D.reference || {}, rows = ref.rows || [];
    var sv = S.vessels || {};
    var simOf = function (id) { return sv[id] ? sv[id].Q_mean_ml_s : (V[id] ? mean(V[id].Q[1]) : undefined); };
    var have = ids.filter(function (id) { return simOf(id) !== undefined; });
    if (!Object.keys(sv).length && !C)
      return ids.some(function (id) { return inModel(id) !== false; }) ? state('meanflow', 'unavailable', noCycle)
        : state('meanflow', 'not-applicable', 'Not in this model: it has none of the Fig. 9 vessels (' + ids.join(', ') + ') of the whole-body model.');
    if (!have.length) return state('meanflow', 'not-applicable', 'Not in this model: it has none of the Fig. 9 vessels (' + ids.join(', ') + ') of the whole-body model.');
    var rank = { VERIFIED: 0, TEXTBOOK: 1 };
    function best(id) {
      var c = rows.filter(function (r) { return r.ids.indexOf(id) >= 0 && r.value_ml_s !== null; });
      c.sort(function (a, b) { return (rank[a.status] !== undefined ? rank[a.status] : 9) - (rank[b.status] !== undefined ? rank[b.status] : 9); });
      return c[0];
    }
    var names = have.map(function (id) { var n = sv[id] ? sv[id].name : V[id].name; return id + ' ' + n; });
    var sim = have.map(simOf);
    var simCol = have.map(function (id) { return LAW[(V[id] || {}).law] || '#52606d'; });
    var traces = [{ type: 'bar', name: 'hemoloop (cycle mean at the midpoint)', x: names, y: sim, marker: { color: simCol, opacity: 0.9 },
                    hovertemplate: '%{x}<br>hemoloop: %{y:.1f} ml/s<extra></extra>' }];
    if (ref.available) {
      var rv = [], lo = [], hi = [], txt = [];
      have.forEach(function (id) {
        var r = best(id);
        if (!r) { rv.push(null); lo.push(0); hi.push(0); txt.push(''); return; }
        rv.push(r.value_ml_s);
        var up = 0, dn = 0;
        if (r.high_ml_s !== undefined) { up = r.high_ml_s - r.value_ml_s; dn = r.value_ml_s - r.low_ml_s; }
        else if (r.sd_ml_s !== null) { up = dn = r.sd_ml_s; }
        hi.push(up); lo.push(dn);
        txt.push(r.status + (r.approximate ? ', approximate' : '') + '<br>' + esc(r.source).slice(0, 90));
      });
      traces.push({ type: 'bar', name: 'literature (± SD or range)', x: names, y: rv, text: txt, textposition: 'none',
                    marker: { color: '#d9c27a', line: { color: '#8a6d1f', width: 1 } },
                    error_y: { type: 'data', symmetric: false, array: hi, arrayminus: lo, color: '#6b5417', thickness: 1.2, width: 4 },
                    hovertemplate: '%{x}<br>literature: %{y:.1f} ml/s<br>%{text}<extra></extra>' });
    }
    var ann = [];
    if (ref.available) traces[1].y.forEach(function (y, i) {
      if (y === null) ann.push({ x: names[i], y: sim[i], yanchor: 'bottom', xshift: 14, text: 'no literature<br>value', showarrow: false,
                                 font: { size: 10, color: '#7b8794' } });
    });
    plot('plot-meanflow', traces, layout({ annotations: ann, barmode: 'group', bargap: 0.25, hovermode: 'closest', xaxis: axis('', { tickangle: -30 }),
      yaxis: axis('mean flow [ml/s]', { type: $('meanflow-log') && $('meanflow-log').checked ? 'log' : 'linear' }),
      legend: { orientation: 'h', x: 0, y: 1.12 }, margin: { l: 64, r: 16, t: 40, b: 120 } }));
    $('meanflow-log').addEventListener('change', function (e) {
      Plotly.relayout($('plot-meanflow'), { 'yaxis.type': e.target.checked ? 'log' : 'linear' });
    });
    if (!ref.available) notice('meanflow', 'Literature values not shown: ' + esc(ref.note || ('no file at ' + ref.path)) + '.');
    else {
      var t = '<table class="ref"><thead><tr><th>vessel</th><th>quantity</th><th class="num">hemoloop [ml/s]</th><th class="num">literature [ml/s]</th><th>status</th><th>source</th></tr></thead><tbody>';
      rows.forEach(function (r) {
        var s = r.ids.map(function (id) { var x = simOf(id); return x === undefined ? '–' : sig(x, 3); }).join(' / ');
        t += '<tr><td>' + esc(r.ids.join('/')) + ' ' + esc(r.vessel) + '</td><td>' + esc(r.quantity) + '</td><td class="num">' + s +
             '</td><td class="num">' + (r.value_text ? esc(r.value_text) : (r.value_ml_s !== null ? sig(r.value_ml_s, 3) : '–')) +
             (r.sd_ml_s !== null ? ' ± ' + sig(r.sd_ml_s, 2) : '') + '</td><td><span class="st ' + esc(r.status) + '">' + esc(r.status) +
             '</span></td><td title="' + esc(r.notes) + '">' + esc(r.source) + '</td></tr>';
      });
      t += '</tbody></table>';
      $('meanflow-table').innerHTML = '<details class="src"><summary>All literature rows (' + rows.length + ') and their sources: ' + esc(ref.path) + '</summary>' + t + '</details>';
    }
    state('meanflow', 'rendered');
  }

  // The layout's frame: its canvas, else the vessels' extent with a 5 % margin.
  function viewBoxOf(L) {
    if (L.canvas) return [0, 0, L.canvas[0], L.canvas[1]];
    var pts = [];
    Object.keys(L.vessels).forEach(function (id) { L.vessels[id].forEach(function (p) { pts.push(p); }); });
    var xs = pts.map(function (p) { return p[0]; }), ys = pts.map(function (p) { return p[1]; });
    var x0 = Math.min.apply(null, xs), y0 = Math.min.apply(null, ys), w = Math.max.apply(null, xs) - x0, h = Math.max.apply(null, ys) - y0;
    var m = 0.05 * Math.max(w, h);
    return [x0 - m, y0 - m, w + 2 * m, h + 2 * m];
  }

  // ------------------------------------------------------------ Figs. 5, 15: body map
  function bodymap() {
    var L = D.layout;
    if (!L) return state('bodymap', 'not-applicable', 'Not in this model: its model file has no "layout" block (2D coordinates of the vessels).');
    var svgNS = 'http://www.w3.org/2000/svg';
    var svg = document.createElementNS(svgNS, 'svg');
    svg.setAttribute('viewBox', viewBoxOf(L).join(' '));
    svg.setAttribute('id', 'bodymap-svg');
    svg.setAttribute('role', 'img');
    svg.setAttribute('aria-label', 'schematic body map of the vessel network');
    var box = $('bodymap-box');
    box.appendChild(svg);
    var tip = el('div', { 'class': 'tooltip' });
    box.appendChild(tip);
    var order = { vein: 0, portal: 1, unknown: 2, artery: 3 };
    var lines = [];
    var ids = Object.keys(L.vessels);
    ids.sort(function (a, b) { return (order[(V[a] || {}).law] || 0) - (order[(V[b] || {}).law] || 0); });
    var qmaxAll = 0;
    ids.forEach(function (id) {
      var v = V[id];
      var pl = document.createElementNS(svgNS, 'polyline');
      pl.setAttribute('points', L.vessels[id].map(function (p) { return p[0] + ',' + p[1]; }).join(' '));
      pl.setAttribute('vector-effect', 'non-scaling-stroke');
      pl.setAttribute('data-id', id);
      var law = v ? (LAW[v.law] ? v.law : 'unknown') : 'unknown';
      pl.setAttribute('stroke', LAW[law]);
      pl.setAttribute('stroke-width', '2');
      svg.appendChild(pl);
      var q = v ? v.Q[1] : null, qm = 0;
      if (q) q.forEach(function (x) { qm = Math.max(qm, Math.abs(x)); });
      qmaxAll = Math.max(qmaxAll, qm);
      lines.push({ id: id, el: pl, v: v, q: q, qmax: qm });
    });
    var beds = [];
    var bedQ = {};
    ((C && C.beds) || []).forEach(function (b) { bedQ[b.id] = b.Q; });
    var bedMax = 0;
    Object.keys(bedQ).forEach(function (k) { bedQ[k].forEach(function (x) { bedMax = Math.max(bedMax, Math.abs(x)); }); });
    Object.keys(L.beds || {}).forEach(function (id) {
      var c = document.createElementNS(svgNS, 'circle'), p = L.beds[id];
      c.setAttribute('cx', p[0]); c.setAttribute('cy', p[1]); c.setAttribute('r', 1.2);
      c.setAttribute('fill', '#8d99a6'); c.setAttribute('fill-opacity', '0.55'); c.setAttribute('stroke', '#52606d'); c.setAttribute('stroke-width', '0.25');
      c.setAttribute('data-bed', id);
      var b = (S.beds || {})[id];
      var t = document.createElementNS(svgNS, 'title');
      t.textContent = 'bed ' + id + (b ? ' ' + b.name + ': mean ' + sig(b.Q_mean_ml_s, 3) + ' ml/s' : '');
      c.appendChild(t);
      svg.appendChild(c);
      beds.push({ id: id, el: c, q: bedQ[id] });
    });
    var heartEl = null, H = D.heart;
    if (L.heart) {
      heartEl = document.createElementNS(svgNS, 'path');
      heartEl.setAttribute('d', 'M0,1.6 C-3.2,-0.8 -1.8,-3.4 0,-1.8 C1.8,-3.4 3.2,-0.8 0,1.6 Z');
      heartEl.setAttribute('fill', '#b71c1c'); heartEl.setAttribute('stroke', '#5f0f0f'); heartEl.setAttribute('stroke-width', '0.2');
      heartEl.setAttribute('transform', 'translate(' + L.heart[0] + ',' + L.heart[1] + ') scale(1.5)');
      heartEl.setAttribute('id', 'bodymap-heart');
      var ht = document.createElementNS(svgNS, 'title'); ht.textContent = 'heart'; heartEl.appendChild(ht);
      svg.appendChild(heartEl);
    }
    var nF = T.length, frame = 0, mode = 'relative', hovered = null;
    var slider = $('bodymap-slider'), tl = $('bodymap-time');
    function widthOf(ln, k) {
      if (!ln.q) return 1.5;
      var a = Math.abs(ln.q[k]);
      if (mode === 'relative') return 0.8 + 5.2 * (ln.qmax > 0 ? a / ln.qmax : 0);
      return 0.6 + 13 * Math.sqrt(qmaxAll > 0 ? a / qmaxAll : 0);
    }
    function tipHtml(ln, k) {
      var v = ln.v;
      if (!v) return '<b>' + esc(ln.id) + '</b> (no results)';
      return '<b>' + esc(label(v)) + '</b> · ' + esc(v.law) + '<br>Q = ' + sig(v.Q[1][k], 3) + ' ml/s · P = ' + num(v.P[1][k], 1) +
             ' mmHg<br>at t = ' + num(T[k], 3) + ' s (midpoint) · mean Q ' + sig(((S.vessels || {})[v.id] || {}).Q_mean_ml_s, 3) + ' ml/s';
    }
    function setFrame(k) {
      frame = k;
      lines.forEach(function (ln) {
        ln.el.setAttribute('stroke-width', widthOf(ln, k).toFixed(2));
        var rev = ln.q && ln.q[k] < -0.02 * ln.qmax;
        if (rev) ln.el.setAttribute('stroke-dasharray', '3 2'); else ln.el.removeAttribute('stroke-dasharray');
      });
      beds.forEach(function (b) {
        if (b.q && bedMax > 0) b.el.setAttribute('r', (0.5 + 2.2 * Math.sqrt(Math.abs(b.q[k]) / bedMax)).toFixed(2));
      });
      if (heartEl && H) {
        var lv = H.chambers.indexOf('lv'), rv = H.chambers.indexOf('rv');
        var vol = H.V[lv][k] + H.V[rv][k], vmax = 0;
        for (var i = 0; i < nF; i++) vmax = Math.max(vmax, H.V[lv][i] + H.V[rv][i]);
        heartEl.setAttribute('transform', 'translate(' + L.heart[0] + ',' + L.heart[1] + ') scale(' + (1.1 + 0.8 * vol / vmax).toFixed(3) + ')');
      }
      if (nF) tl.textContent = 't = ' + num(T[k], 3) + ' s of ' + num(period, 3) + ' s';
      slider.value = k;
      if (hovered) tip.innerHTML = tipHtml(hovered, k);
      if (traceReady) Plotly.relayout($('plot-bodymap-trace'), { 'shapes[0].x0': T[k], 'shapes[0].x1': T[k] });
    }
    lines.forEach(function (ln) {
      ln.el.addEventListener('mousemove', function (e) {
        hovered = ln;
        var r = box.getBoundingClientRect();
        tip.style.display = 'block';
        tip.innerHTML = tipHtml(ln, frame);
        // Beside the cursor, over the side panel if need be; to its left only at the window's edge.
        var x = e.clientX - r.left + 14, y = e.clientY - r.top + 12;
        if (e.clientX + 14 + tip.offsetWidth > document.documentElement.clientWidth - 8) x = Math.max(4, e.clientX - r.left - tip.offsetWidth - 10);
        tip.style.left = x + 'px'; tip.style.top = y + 'px';
      });
      ln.el.addEventListener('mouseleave', function () { hovered = null; tip.style.display = 'none'; });
      ln.el.addEventListener('click', function () { if (ln.v) { showTrace(ln.v); selectVessel(ln.v.id); } });
    });
    var traceReady = false, selEl = null;
    function showTrace(v) {
      if (selEl) selEl.classList.remove('sel');
      lines.forEach(function (ln) { if (ln.v === v) { selEl = ln.el; ln.el.classList.add('sel'); } });
      var c = LAW[v.law] || LAW.unknown;
      var p = Plotly.react($('plot-bodymap-trace'), [
        { x: T, y: v.Q[1], mode: 'lines', name: 'flow', line: { color: c, width: 2 }, hovertemplate: '%{y:.4~r} ml/s' },
        { x: T, y: v.P[1], mode: 'lines', name: 'pressure', xaxis: 'x2', yaxis: 'y2', line: { color: '#52606d', width: 1.6 }, hovertemplate: '%{y:.1f} mmHg' }],
        layout({ title: title(esc(label(v)) + ' · midpoint (click another vessel)'), hovermode: 'x', margin: { l: 60, r: 12, t: 30, b: 40 }, showlegend: false,
          xaxis: axis('', { anchor: 'y', matches: 'x2', showticklabels: false }), yaxis: axis('Q [ml/s]', { anchor: 'x', domain: [0.53, 1] }),
          xaxis2: axis('t in cycle [s]', { anchor: 'y2' }), yaxis2: axis('P [mmHg]', { anchor: 'x2', domain: [0, 0.45] }),
          shapes: [{ type: 'line', xref: 'x', yref: 'paper', x0: T[frame], x1: T[frame], y0: 0, y1: 1, line: { color: '#0d5c8a', width: 1.5, dash: 'dot' } }] }), CONFIG);
      p.then(function () { traceReady = true; });
      return p;
    }
    if (!C) {
      $('bodymap-controls').style.display = 'none';
      $('plot-bodymap-trace').style.display = 'none';
      notice('bodymap', 'No cycle in this run (no results.h5): the map is drawn without flow.');
      state('bodymap', 'rendered');
      return;
    }
    slider.max = nF - 1;
    slider.addEventListener('input', function () { stop(); setFrame(+slider.value); });
    $('bodymap-mode').addEventListener('change', function (e) { mode = e.target.value; setFrame(frame); });
    var playing = false, last = 0, tsim = 0, btn = $('bodymap-play');
    function stop() { playing = false; btn.textContent = '▶ Play'; }
    function step(ts) {
      if (!playing) return;
      var speed = +$('bodymap-speed').value;
      if (last) tsim = (tsim + (ts - last) / 1000 * speed) % period;
      last = ts;
      var k = 0;
      while (k < nF - 1 && T[k + 1] <= tsim) k++;
      if (k !== frame) setFrame(k);
      requestAnimationFrame(step);
    }
    btn.addEventListener('click', function () {
      if (playing) return stop();
      playing = true; last = 0; tsim = T[frame]; btn.textContent = '❚❚ Pause';
      requestAnimationFrame(step);
    });
    var root = V[D.aorta] || V['1'] || C.vessels[0];
    pending.push(showTrace(root));
    setFrame(0);
    state('bodymap', 'rendered');
  }

  // ------------------------------------------------------------ solutes (issue 15)
  // Concentration against the run's time at chosen sites, and the body map coloured by it, with
  // its own slider over the whole run (the flow map's covers one cycle).
  function solutes() {
    if (!$('fig-solutes')) return;
    var SD = D.solutes;
    if (!SD || !SD.list.length)
      return state('solutes', 'unavailable', S.cycles === undefined
        ? 'Not available for a fixed-length run: its concentrations are in solutes.csv; this figure reads results.h5 (a periodic run).'
        : 'Not available: this run wrote no results.h5 with solutes (no complete cycle).');
    var ST = SD.t, nS = ST.length, tEnd = ST[nS - 1];
    var sel = $('solute-select'), add = $('solute-add');
    SD.list.forEach(function (s, i) { var o = el('option', { value: String(i) }); o.textContent = s.id + ' [' + s.unit + ']'; sel.appendChild(o); });
    var none = el('option', { value: '' }); none.textContent = '(choose a site)'; add.appendChild(none);
    function group(title, kind, names, text) {
      if (!names.length) return;
      var g = el('optgroup', { label: title });
      names.forEach(function (nm, i) { var o = el('option', { value: kind + ':' + i }); o.textContent = text(nm); g.appendChild(o); });
      add.appendChild(g);
    }
    group('vessels (midpoint)', 'vessels', SD.vessels, function (id) { return V[id] ? label(V[id]) : id; });
    group('beds (capillaries)', 'beds', SD.beds, function (id) { var b = (S.beds || {})[id]; return 'bed ' + id + (b && b.name ? ' ' + b.name : ''); });
    group('heart chambers', 'chambers', SD.chambers, function (c) { return c.toUpperCase(); });
    group('pulmonary compartments', 'pulmonary', SD.pulmonary, function (c) { return c; });
    var cur = 0, frame = 0, added = [], curvesReady = false;
    function seriesOf(s, key) { var p = key.split(':'); return (s[p[0]] || [])[+p[1]]; }
    function nameOf(key) { var o = add.querySelector('option[value="' + key + '"]'); return o ? o.textContent : key; }
    var cols = ['#0d5c8a', '#c62828', '#2e7d32', '#9a6a00', '#7b3fa0', '#00838f', '#5d4037', '#d81b60', '#546e7a', '#1b9e77'];
    function drawCurves() {
      var s = SD.list[cur], tr = [];
      // A source site's concentration is orders above the rest: on its own axis, on the right.
      var anySource = false;
      s.curves.forEach(function (c) {
        var src = c.label === 'source';
        anySource = anySource || src;
        tr.push({ x: ST, y: c.c, name: c.label + ' · ' + c.where + (src ? ' (right axis)' : ''), yaxis: src ? 'y2' : 'y', dash: src });
      });
      added.forEach(function (k) { var y = seriesOf(s, k); if (y) tr.push({ x: ST, y: y, name: nameOf(k) }); });
      tr.forEach(function (t, i) {
        t.mode = 'lines'; t.line = { color: cols[i % cols.length], width: 1.8, dash: t.dash ? 'dot' : 'solid' }; delete t.dash;
        t.hovertemplate = '%{y:.4~g} ' + esc(s.unit);
      });
      var log = $('solute-log').checked, yt = log ? { type: 'log' } : {};
      var shapes = [{ type: 'line', xref: 'x', yref: 'paper', x0: ST[frame], x1: ST[frame], y0: 0, y1: 1, line: { color: '#0d5c8a', width: 1.5, dash: 'dot' } }];
      var ann = [];
      if (SD.replay_start_s !== null && SD.replay_start_s !== undefined) {
        shapes.push({ type: 'rect', xref: 'x', yref: 'paper', x0: SD.replay_start_s, x1: tEnd, y0: 0, y1: 1, fillcolor: 'rgba(13,92,138,0.07)', line: { width: 0 }, layer: 'below' });
        ann.push({ text: 'long-time replay', xref: 'x', yref: 'paper', x: SD.replay_start_s, y: 1, xanchor: 'left', yanchor: 'bottom', showarrow: false, font: { size: 11, color: '#5f6b7a' } });
      }
      curvesReady = false;
      var lay = layout({ hovermode: 'x unified', margin: { l: 64, r: 64, t: 30, b: 48 },
        xaxis: axis('t [s] from the start of the run'), yaxis: axis(esc(s.id) + ' [' + esc(s.unit) + ']', yt),
        shapes: shapes, annotations: ann,
        legend: { orientation: 'h', x: 0, y: -0.25, font: { size: 11 } } });
      // Plotly cannot take an axis key whose value is undefined (a solute without a source site).
      if (anySource) lay.yaxis2 = axis('at the source [' + esc(s.unit) + ']', Object.assign({ overlaying: 'y', side: 'right', showgrid: false }, yt));
      var p = Plotly.react($('plot-solute-curves'), tr, lay, CONFIG);
      p.then(function () { curvesReady = true; });
      return p;
    }
    sel.addEventListener('change', function () { cur = +sel.value; scaleOf(); drawCurves(); setFrame(frame); });
    $('solute-log').addEventListener('change', function () { drawCurves(); });
    add.addEventListener('change', function () { if (add.value && added.indexOf(add.value) < 0) { added.push(add.value); drawCurves(); } });

    // -- the map
    var L = D.layout, svgNS = 'http://www.w3.org/2000/svg', lines = [], beds = [], heartEl = null;
    var STOPS = [[176, 186, 199], [254, 227, 145], [254, 153, 41], [217, 72, 1], [127, 39, 4]];
    function colour(f) {
      f = Math.max(0, Math.min(1, isFinite(f) ? f : 0));
      var x = f * (STOPS.length - 1), k = Math.min(Math.floor(x), STOPS.length - 2), u = x - k;
      return 'rgb(' + STOPS[k].map(function (a, j) { return Math.round(a + u * (STOPS[k + 1][j] - a)); }).join(',') + ')';
    }
    var lo = 0, hi = 1, scales = {};
    function scaleOf() {  // per solute: the smallest value and the 99th percentile of the map's values
      if (!scales[cur]) {
        var s = SD.list[cur], all = [];
        s.vessels.concat(s.beds).forEach(function (y) { y.forEach(function (v) { if (v !== null && isFinite(v)) all.push(v); }); });
        all.sort(function (a, b) { return a - b; });
        var a = all.length ? all[0] : 0, b = all.length ? all[Math.min(all.length - 1, Math.floor(0.99 * all.length))] : 1;
        if (!(b > a)) b = all.length ? all[all.length - 1] : 1;
        if (!(b > a)) b = a + 1;
        scales[cur] = [a, b];
      }
      lo = scales[cur][0]; hi = scales[cur][1];
    }
    function frac(c) {
      if (c === null || c === undefined || !isFinite(c)) return 0;
      if ($('solutemap-scale').value === 'log') return c > 0 && hi > 0 ? (Math.log10(c / hi) + 3) / 3 : 0;
      return (c - lo) / (hi - lo);
    }
    function legend() {
      var g = [];
      for (var i = 0; i <= 10; i++) g.push(colour(i / 10));
      $('solutemap-bar').style.background = 'linear-gradient(to right, ' + g.join(', ') + ')';
      var u = esc(SD.list[cur].unit), log = $('solutemap-scale').value === 'log';
      var a = log ? hi / 1000 : lo, m = log ? hi / 31.6 : (lo + hi) / 2;
      $('solutemap-ticks').innerHTML = '<span>' + (log ? '≤ ' : '') + sig(a, 3) + '</span><span>' + sig(m, 3) + '</span><span>≥ ' + sig(hi, 3) + ' ' + u + '</span>';
    }
    var idxOf = {};
    SD.vessels.forEach(function (id, i) { idxOf[id] = i; });
    var bedIdx = {};
    SD.beds.forEach(function (id, i) { bedIdx[id] = i; });
    var slider = $('solutemap-slider'), tl = $('solutemap-time'), info = $('solutemap-info'), hovered = null;
    function hoverText(ln, k) {
      var s = SD.list[cur], y = ln.bed ? s.beds[ln.i] : s.vessels[ln.i];
      return (ln.bed ? 'bed ' + esc(ln.id) + ' capillaries' : esc(V[ln.id] ? label(V[ln.id]) : ln.id) + ' midpoint') + ': ' +
             sig(y ? y[k] : NaN, 4) + ' ' + esc(s.unit) + ' at t = ' + num(ST[k], 2) + ' s';
    }
    function setFrame(k) {
      frame = k;
      var s = SD.list[cur];
      lines.forEach(function (ln) { ln.el.setAttribute('stroke', colour(frac(s.vessels[ln.i][k]))); });
      beds.forEach(function (b) { b.el.setAttribute('fill', colour(frac(s.beds[b.i][k]))); });
      if (heartEl && s.chambers.length) heartEl.setAttribute('fill', colour(frac(s.chambers[3][k])));
      tl.textContent = 't = ' + num(ST[k], 2) + ' s of ' + num(tEnd, 2) + ' s';
      slider.value = k;
      if (hovered) info.innerHTML = hoverText(hovered, k);
      if (curvesReady) Plotly.relayout($('plot-solute-curves'), { 'shapes[0].x0': ST[k], 'shapes[0].x1': ST[k] });
    }
    if (L) {
      var vb = viewBoxOf(L);
      var svg = document.createElementNS(svgNS, 'svg');
      svg.setAttribute('viewBox', vb.join(' '));
      svg.setAttribute('id', 'solutemap-svg');
      svg.setAttribute('role', 'img');
      svg.setAttribute('aria-label', 'body map coloured by concentration');
      $('solutemap-box').appendChild(svg);
      Object.keys(L.vessels).forEach(function (id) {
        if (idxOf[id] === undefined) return;
        var pl = document.createElementNS(svgNS, 'polyline');
        pl.setAttribute('points', L.vessels[id].map(function (p) { return p[0] + ',' + p[1]; }).join(' '));
        pl.setAttribute('vector-effect', 'non-scaling-stroke');
        pl.setAttribute('stroke-width', '2.6');
        pl.setAttribute('data-id', id);
        svg.appendChild(pl);
        lines.push({ id: id, i: idxOf[id], el: pl });
      });
      Object.keys(L.beds || {}).forEach(function (id) {
        if (bedIdx[id] === undefined) return;
        var c = document.createElementNS(svgNS, 'circle'), p = L.beds[id];
        c.setAttribute('cx', p[0]); c.setAttribute('cy', p[1]); c.setAttribute('r', 1.6);
        c.setAttribute('stroke', '#52606d'); c.setAttribute('stroke-width', '0.25'); c.setAttribute('data-bed', id);
        svg.appendChild(c);
        beds.push({ id: id, i: bedIdx[id], el: c, bed: true });
      });
      if (L.heart) {
        heartEl = document.createElementNS(svgNS, 'path');
        heartEl.setAttribute('d', 'M0,1.6 C-3.2,-0.8 -1.8,-3.4 0,-1.8 C1.8,-3.4 3.2,-0.8 0,1.6 Z');
        heartEl.setAttribute('stroke', '#5f0f0f'); heartEl.setAttribute('stroke-width', '0.2');
        heartEl.setAttribute('transform', 'translate(' + L.heart[0] + ',' + L.heart[1] + ') scale(1.8)');
        svg.appendChild(heartEl);
      }
      lines.concat(beds).forEach(function (ln) {
        ln.el.style.cursor = 'pointer';
        ln.el.addEventListener('mousemove', function () { hovered = ln; info.innerHTML = hoverText(ln, frame); });
        ln.el.addEventListener('mouseleave', function () { hovered = null; info.innerHTML = ''; });
        ln.el.addEventListener('click', function () {
          var key = (ln.bed ? 'beds:' : 'vessels:') + ln.i;
          if (added.indexOf(key) < 0) { added.push(key); drawCurves(); }
        });
      });
    } else {
      $('solutemap-box').parentNode.style.display = 'none';
      notice('solutes', 'No body map: the model file has no "layout" block.');
    }
    // -- time: slider and play, in simulated seconds per second
    var speeds = [0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000], want = (tEnd - ST[0]) / 20, best = speeds[0];
    speeds.forEach(function (v) { if (Math.abs(Math.log(v / want)) < Math.abs(Math.log(best / want))) best = v; });
    speeds.forEach(function (v) { var o = el('option', { value: String(v) }); o.textContent = v + ' s/s'; if (v === best) o.selected = true; $('solutemap-speed').appendChild(o); });
    slider.max = nS - 1;
    slider.addEventListener('input', function () { stop(); setFrame(+slider.value); });
    $('solutemap-scale').addEventListener('change', function () { legend(); setFrame(frame); });
    var playing = false, last = 0, tsim = 0, btn = $('solutemap-play');
    function stop() { playing = false; btn.textContent = '▶ Play'; }
    function frameAt(t) { var a = 0, b = nS - 1; while (a < b) { var m = (a + b + 1) >> 1; if (ST[m] <= t) a = m; else b = m - 1; } return a; }
    function step(ts) {
      if (!playing) return;
      if (last) tsim += (ts - last) / 1000 * +$('solutemap-speed').value;
      last = ts;
      if (tsim > tEnd) tsim = ST[0];
      var k = frameAt(tsim);
      if (k !== frame) setFrame(k);
      requestAnimationFrame(step);
    }
    btn.addEventListener('click', function () {
      if (playing) return stop();
      playing = true; last = 0; tsim = frame >= nS - 1 ? ST[0] : ST[frame]; btn.textContent = '❚❚ Pause';
      requestAnimationFrame(step);
    });
    scaleOf();
    legend();
    pending.push(drawCurves());
    setFrame(0);
    var units = SD.list.map(function (s) { return esc(s.id) + ' in ' + esc(s.unit); }).join(', ');
    captionAdd('solutes', 'This run: ' + units + '; ' + num(SD.samples_full, 0) + ' samples' + (SD.stride > 1 ? ', every ' + SD.stride + 'th shown' : '') +
      (SD.replay_start_s !== null && SD.replay_start_s !== undefined ? '; the replay starts at ' + num(SD.replay_start_s, 2) + ' s' : '') + '.');
    state('solutes', 'rendered');
  }

  // ------------------------------------------------------------ Figs. 10, 13, 14: scaling
  // One figure per scaling.json: fig = 'scaling' (the run directory's own, measured or a replay)
  // or 'replay' (a replay shown beside it, `hemoloop report DIR --replay RDIR`).
  function scaling(fig, sc) {
    if (!$('fig-' + fig)) return;
    if (!sc || !sc.schedulers.length) return state(fig, 'unavailable', 'scaling.json holds no per-scheduler arrays of p.');
    var cols = ['#0d5c8a', '#c62828', '#2e7d32', '#9a6a00', '#7b3fa0', '#00838f', '#5d4037'];
    var pmax = 1;
    sc.schedulers.forEach(function (s) { s.p.forEach(function (p) { if (p > pmax) pmax = p; }); });
    var panels = [], anyPredicted = false;
    function panel(key, ytitle, ideal, fmt) {
      var tr = [];
      sc.schedulers.forEach(function (s, i) {
        if (!s[key]) return;
        // A replay measures nothing, and it predicts every point the same way: one solid line each.
        var c = cols[i % cols.length], m = (!sc.replay && s.measured) || s.p.map(function () { return true; });
        // Measured points: solid line, filled markers; predicted ones (schedule simulator): dashed, open.
        var pick = function (want) { var x = [], y = [];
          s.p.forEach(function (p, j) { if (!!m[j] === want || (!want && j + 1 < s.p.length && m[j] && !m[j + 1])) { x.push(p); y.push(s[key][j]); } });
          return { x: x, y: y }; };
        var a = pick(true), b = pick(false);
        if (a.x.length) tr.push({ x: a.x, y: a.y, mode: 'lines+markers', name: s.name + (b.x.length ? ' (measured)' : ''), legendgroup: s.name + 'm',
          showlegend: !panels.length, line: { color: c, width: 2 }, marker: { size: 7 }, hovertemplate: s.name + ': %{y:' + fmt + '}<extra></extra>' });
        if (b.x.length > 1 || (b.x.length && !a.x.length)) {
          anyPredicted = true;
          tr.push({ x: b.x, y: b.y, mode: 'lines+markers', name: s.name + ' (predicted)', legendgroup: s.name + 'p', showlegend: !panels.length,
            line: { color: c, width: 1.6, dash: 'dash' }, marker: { size: 6, symbol: 'circle-open' },
            hovertemplate: s.name + ' predicted: %{y:' + fmt + '}<extra></extra>' });
        }
      });
      if (ideal) tr.push({ x: [1, pmax], y: ideal, mode: 'lines', name: 'ideal', legendgroup: 'ideal', showlegend: key === 'S',
                           line: { color: '#9aa5b1', dash: 'dot', width: 1.2 }, hoverinfo: 'skip' });
      panels.push({ traces: tr, x: 'cores p', y: ytitle, title: ytitle, xaxis: { dtick: pmax <= 16 ? 1 : undefined } });
    }
    panel('S', 'speed-up S', [1, pmax], '.2f');
    panel('E', 'efficiency E = S/p', [1, 1], '.3f');
    panel('C_Loss', 'C<sub>Loss</sub> [%]', null, '.2f');
    panel('C_Var', 'C<sub>Var</sub> [%]', null, '.2f');
    var f = subplots(panels, 2, { margin: { l: 60, r: 10, t: 34, b: 48 }, legend: { orientation: 'h', x: 0, y: -0.12 } });
    plot('plot-' + fig, f.traces, f.layout);
    var meta = Object.keys(sc.meta || {}).filter(function (k) { return k !== 'model_file'; })
      .map(function (k) { return esc(k) + ': ' + esc(sc.meta[k]); }).join(' · ');
    if (sc.replay) {
      var R = sc.replay, kinds = (R.tasks || []).map(function (t) { return esc(t.count) + ' ' + esc(t.kind) + ' × ' + esc(t.cost_s) + ' s'; }).join(', ');
      captionAdd(fig, '<b>A replay: nothing was measured.</b> ' + (R.source ? esc(R.source) + '. ' : '') + 'Tasks: ' + kinds +
        '; per-task overhead ' + sig(R.overhead_s, 3) + ' s; a split task\'s parts repeat ' + sig(100 * R.split_repeated_fraction, 3) +
        ' % of its cost. T<sub>1</sub> = ' + sig(R.serial_s, 6) + ' s (30 iterations: ' + sig(30 * R.serial_s / 3600, 4) + ' h).');
    }
    if (anyPredicted) captionAdd(fig, 'Dashed, open markers: predicted by the schedule simulator from the measured task times, beyond the cores measured.');
    if (sc.p2_check) captionAdd(fig, 'Simulator check at p = 2 (predicted ÷ measured makespan): ' + Object.keys(sc.p2_check).map(function (k) {
      return esc(k) + ' ' + sig(sc.p2_check[k].ratio, 3); }).join(', ') + '.');
    captionAdd(fig, 'From ' + esc(sc.file) + (meta ? ' (' + meta + ')' : '') + '.' +
      (sc.schedulers.some(function (s) { return s.E_derived; }) ? ' E computed as S/p where the file gives none.' : ''));
    state(fig, 'rendered');
  }

  // ------------------------------------------------------------ issue 19: time to the periodic state
  // `hemoloop scaling --time-to-periodic`: the cycle iteration against the monolithic marcher,
  // log-log, measured points solid and simulated ones dashed (as the scaling figure).
  function periodicTime() {
    if (!$('fig-periodic')) return;
    var T = D.scaling && D.scaling.time_to_periodic;
    if (!T || !T.curves || !T.curves.p) return state('periodic', 'unavailable', 'scaling.json holds no time_to_periodic curves.');
    var C = T.curves, tr = [], all = [];
    function curve(key, name, color) {
      if (!C[key]) return;
      var pick = function (want) { var x = [], y = [];
        C.p.forEach(function (p, j) {
          var v = C[key][j];
          if (v === null || v === undefined || !isFinite(v)) return;
          // the last measured point starts the simulated line, so that the two join
          if (!!C.measured[j] === want || (!want && j + 1 < C.p.length && C.measured[j] && !C.measured[j + 1])) { x.push(p); y.push(v); all.push(v); }
        });
        return { x: x, y: y }; };
      var a = pick(true), b = pick(false);
      if (a.x.length) tr.push({ x: a.x, y: a.y, mode: 'lines+markers', name: name + ' (measured)', line: { color: color, width: 2 }, marker: { size: 7 },
                                hovertemplate: name + ', p = %{x}: %{y:.3g} s<extra></extra>' });
      if (b.x.length > 1) tr.push({ x: b.x, y: b.y, mode: 'lines+markers', name: name + ' (simulated)', line: { color: color, width: 1.6, dash: 'dash' },
                                    marker: { size: 6, symbol: 'circle-open' }, hovertemplate: name + ' simulated, p = %{x}: %{y:.3g} s<extra></extra>' });
    }
    curve('iteration_s', 'cycle iteration', '#c62828');
    curve('monolithic_s', 'monolithic', '#0d5c8a');
    curve('monolithic_coarse_start_s', 'monolithic from the coarse start', '#2e7d32');
    if (!tr.length) return state('periodic', 'unavailable', 'Neither marcher reached the closeness in the iterations and cycles traced: no times.');
    plot('plot-periodic', tr, layout({ hovermode: 'closest', xaxis: axis('cores p', Object.assign({ type: 'log' }, logTicks(C.p))),
      yaxis: axis('time to the periodic state [s]', Object.assign({ type: 'log' }, logTicks(all))) }));
    var I = T.iteration || {}, M = T.monolithic || {}, A = T.answer || {};
    var counts = function (v) { return v === null || v === undefined ? 'not reached' : esc(v); };
    captionAdd('periodic', 'Within ' + sig(100 * T.closeness, 3) + ' %: the iteration (' + esc(I.acceleration) + ', ' + esc(I.ordering) + ', ' + esc(I.scheduler) +
      (T.coarse_start ? ', coarse start at ' + sig(1e3 * T.coarse_start.dx, 3) + ' mm, ' + esc(T.coarse_start.cycles) + ' coarse cycles' : '') + ') in ' +
      counts(I.iterations_to_closeness) + ' iterations; the marcher in ' + counts(M.cycles_to_closeness) + ' cycles' +
      (T.coarse_start ? ' (' + counts(M.cycles_to_closeness_from_coarse_start) + ' from the coarse start)' : '') + '. <b>' +
      (A.iteration_beats_monolithic_from_p === null || A.iteration_beats_monolithic_from_p === undefined
        ? 'The iteration is not faster at any p up to ' + esc(C.p[C.p.length - 1]) + '.'
        : 'The iteration is faster from p = ' + esc(A.iteration_beats_monolithic_from_p) + (A.stays_ahead_to_p_max ? ' on.' : ' (not at every p after).')) + '</b>' +
      (M.fork_join_s ? ' Fork&ndash;join round measured: ' + M.fork_join_s.map(function (b, i) { return 'p = ' + (i + 1) + ' ' + sig(1e6 * b, 3) + ' µs'; }).join(', ') + '.' : ''));
    state('periodic', 'rendered');
  }

  // ------------------------------------------------------------ glucose and insulin (issue 16)
  function metabolism() {
    if (!$('fig-metabolism')) return;
    var M = D.metabolism;
    if (!M) return state('metabolism', 'unavailable', 'Not available: this run wrote no metabolism.csv (its long-time phase did not run).');
    var t = M.t_min, line = function (y, name, color, dash) {
      return { x: t, y: y, mode: 'lines', name: name, line: { color: color, width: 2, dash: dash || 'solid' } };
    };
    var ratio = M.insulin_portal.map(function (v, i) { return v / M.insulin_arterial[i]; });
    var p = subplots([
      { title: 'Glucose', x: 't [min]', y: 'mg/dL', traces: [line(M.glucose_arterial, 'glucose, arterial', '#c62828'),
          line(M.glucose_portal, 'glucose, portal vein', '#6a1b9a'), line(M.glucose_peripheral, 'glucose, peripheral artery', '#ef6c00', 'dot')] },
      { title: 'Plasma insulin (logarithmic axis)', x: 't [min]', y: 'pmol/L', yaxis: Object.assign({ type: 'log' }, logTicks(M.insulin_arterial.concat(M.insulin_portal))),
        traces: [line(M.insulin_arterial, 'insulin, arterial', '#0d5c8a'),
          line(M.insulin_portal, 'insulin, portal vein', '#6a1b9a'), line(M.insulin_hepatic_vein, 'insulin, hepatic vein', '#2e7d32'),
          line(M.insulin_peripheral, 'insulin, peripheral artery', '#ef6c00', 'dot')] },
      { title: 'Portal-to-arterial insulin', x: 't [min]', y: 'ratio', traces: [line(ratio, 'portal / arterial', '#6a1b9a')] },
      { title: 'Glucose fluxes', x: 't [min]', y: 'mg/kg/min', traces: [line(M.egp, 'production (liver)', '#2e7d32'),
          line(M.ra, 'absorption (gut)', '#8d6e63'), line(M.uptake_brain, 'uptake, brain', '#455a64'),
          line(M.uptake_peripheral, 'uptake, insulin-dependent tissues', '#ef6c00'), line(M.renal_excretion, 'renal excretion', '#0097a7', 'dot')] }
    ], 2, { hovermode: 'x', legend: { orientation: 'h', x: 0, y: -0.12, font: { size: 11 } } });
    plot('plot-metabolism', p.traces, p.layout);
    var m = S.metabolism || {};
    var cap = '';
    if (m.basal) cap += 'Basal: arterial glucose ' + sig(m.basal.glucose_arterial_mg_dl, 3) + ' mg/dL, insulin ' + sig(m.basal.insulin_arterial_pmol_l, 3) + ' pmol/L. ';
    if (m.peak_glucose) cap += 'Peak glucose ' + sig(m.peak_glucose.mg_dl, 3) + ' mg/dL at ' + num(m.peak_glucose.t_min, 0) + ' min';
    if (m.glucose_120_min_mg_dl !== undefined) cap += '; at 120 min ' + sig(m.glucose_120_min_mg_dl, 3) + ' mg/dL (' + esc(m.ada_2h_class) + ')';
    if (cap) captionAdd('metabolism', '<b>This run:</b> ' + cap + '.');
    state('metabolism', 'rendered');
  }

  // ------------------------------------------------------------ go
  if (D.scaling_only && $('fig-scaling')) {  // a scaling run's own output: its figure first
    var main = $('fig-convergence').parentNode;
    main.insertBefore($('fig-scaling'), $('fig-convergence'));
    var nav = document.querySelector('nav.toc .wrap'), link = nav.querySelector('a[href="#fig-scaling"]');
    if (link) nav.insertBefore(link, nav.firstChild);
    Array.prototype.forEach.call(document.querySelectorAll('section.figure'), function (sec, i) {  // renumber
      sec.querySelector('.figno').textContent = 'Figure ' + (i + 1) + '.';
      var a = nav.querySelector('a[href="#' + sec.id + '"]');
      if (a) a.textContent = (i + 1) + a.textContent.replace(/^\d+/, '');
    });
  }
  header();
  guard('convergence', convergence);
  guard('bodymap', bodymap);
  guard('heart', heart);
  guard('aorta', function () { along('aorta', D.figures.aorta, 'aortic'); });
  guard('portal', function () { along('portal', D.figures.portal, 'portal'); });
  guard('vessel', vessel);
  guard('meanflow', meanflow);
  guard('solutes', solutes);
  guard('metabolism', metabolism);
  guard('scaling', function () { scaling('scaling', D.scaling); });
  guard('replay', function () { scaling('replay', D.scaling_replay); });
  guard('periodic', periodicTime);
  Promise.all(pending).then(function () {
    // openMs: from the start of navigation to every figure drawn; scriptMs: this script's share.
    window.hemoloopReport = { ready: true, openMs: performance.now(), scriptStartMs: t0, scriptMs: performance.now() - t0, states: states, timings: timings };
    document.body.setAttribute('data-ready', 'true');
  }, function (e) { console.error('report: a plot failed: ' + e); });
})();
)JS";

}  // namespace hemoloop::io::report_page
