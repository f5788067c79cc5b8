// The explorer page: reads data.js (window.SILENTBLOCK_DATA), draws the parallel coordinates,
// the scatter, the Sobol indices and the table of a view of the rows (views.js, scatter.js,
// table.js; src/report/explore.rs puts these scripts into index.html).
(function (SB) {
  'use strict';
  var STATUS_MAX = 1000, CONFIG = { displaylogo: false };
  // The lines' opacity: 1 up to LINES_OPAQUE lines in focus, then (LINES_OPAQUE / n)^0.7
  // (0.12 at 832 lines, 0.015 at 16,384), no less than 2/255 (the palette is 8-bit), so a
  // dense bundle shows its density instead of a solid mass. plotly.js 2.35 draws parcoords' lines opaque: the page's copy reads this
  // alpha from window.SILENTBLOCK_LINE_ALPHA (src/report/explore.rs, PARCOORDS_ALPHA).
  var LINES_OPAQUE = 40, LINE_ALPHA_MIN = 2 / 255;
  var status = { rows: 0, drawn: 0, brushed: 0, errors: window.__sbErrors, brushed_indices: [],
                 ready: false, script_ms: Math.round(performance.now()), first_draw_ms: null, ready_ms: null, stride: 1,
                 restyle_events: 0, claim: '', view: 'all', view_rows: 0, focus_lines: 0, line_alpha: 1, labels: [] };
  function $(id) { return document.getElementById(id); }
  function publish() { $('sb-status').textContent = JSON.stringify(status); }
  function fail(message) { window.__sbErrors.push(message); $('sb-counts').textContent = message; publish(); }
  SB.lineAlpha = function (n) { return n <= LINES_OPAQUE ? 1 : Math.max(LINE_ALPHA_MIN, Math.pow(LINES_OPAQUE / n, 0.7)); };

  var D = window.SILENTBLOCK_DATA;
  if (!D) { fail('data.js did not load: open index.html from its _explore folder'); return; }
  if (!window.Plotly) { fail('plotly.min.js did not load'); return; }
  var MAX_DRAWN = D.max_drawn || 20000;
  status.rows = D.rows;
  var fmtTick = SB.fmtTick;
  function unitOf(c) { return c.unit ? ' (' + c.unit + ')' : ''; }
  // An axis' label: its key over its unit (and log), on two lines so that many axes fit, or
  // on one line where the plot's labels are tilted.
  function axisLabel(c) { return c.key + (tilt ? ' ' : '<br>') + (c.unit ? '(' + c.unit + ')' : '') + (c.scale.log ? ' (log)' : ''); }
  // What a brush is kept by across views: the column and its scale.
  function axisId(c) { return c.key + (c.scale.log ? ' (log)' : ''); }
  function toCoord(c, v) { return c.scale.log ? Math.log10(Math.max(v, c.scale.floor)) : v; }

  // ---- header ---------------------------------------------------------------------------
  $('sb-title').textContent = 'silentblock explorer: ' + D.title;
  document.title = 'explore ' + D.title;
  $('sb-meta').textContent = D.source + ' · ' + D.rows_note + ' · silentblock ' + D.version +
    ', plotly.js ' + D.plotly + ' · ' + D.non_dominated_note;
  if (D.rows === 0) {
    // Nothing to draw (a sweep whose parts are not written yet): say so, and finish.
    $('sb-counts').textContent = 'no rows: the results directory holds none yet';
    status.ready = true;
    status.ready_ms = Math.round(performance.now());
    publish();
    return;
  }

  // ---- the view: its rows, columns, axes and menus ----------------------------------------
  var V, N, byKey, axes, held = [], numeric, stride, T, brushes = [], order = [], tilt = false;
  var gdPc = $('sb-parcoords'), gdSc = $('sb-scatter');
  function fill(select, chosen) {
    select.innerHTML = '';
    numeric.forEach(function (c) {
      var o = document.createElement('option');
      o.value = c.key; o.textContent = c.key + unitOf(c) + (c.scale.log ? ' (log)' : '');
      o.title = c.what;
      if (c.key === chosen) o.selected = true;
      select.appendChild(o);
    });
  }
  function has(k) { return byKey[k] && !byKey[k].scale.empty; }
  function renderNotes() {
    var notes = (D.notes || []).slice();
    if (V.what) notes.unshift('shown: ' + V.what);
    if (held.length) {
      notes.push('held at one value, so not drawn as axes (in the table): ' + held.map(function (c) {
        return c.key + ' = ' + String(Number(c.values.filter(function (v) { return v != null && isFinite(v); })[0].toPrecision(4))) + (c.unit ? ' ' + c.unit : '');
      }).join(', '));
    }
    axes.concat(numeric).forEach(function (c) {
      if (c.scale.log && c.scale.clamped > 0) {
        notes.push(c.key + ': ' + c.scale.clamped + ' values below ' + fmtTick(c.scale.floor) +
          ' (zeros included) are drawn at ' + fmtTick(c.scale.floor) + ' on its log axis');
      }
    });
    notes = notes.filter(function (n, i) { return notes.indexOf(n) === i; });
    $('sb-notes').innerHTML = '';
    notes.forEach(function (n) { var d = document.createElement('div'); d.textContent = n; $('sb-notes').appendChild(d); });
  }
  // Shows view `key`; the brushes of the axes it keeps (same column, same scale) stay.
  function setView(key) {
    var next = SB.view(D, key);
    if (!next) return false;
    var kept = {};
    (axes || []).forEach(function (c, i) { if (brushes[i]) kept[axisId(c)] = brushes[i]; });
    var q = new URLSearchParams(window.location.search);
    var chosen = V ? { x: $('sb-x').value, y: $('sb-y').value, c: $('sb-color').value }
      : { x: q.get('x'), y: q.get('y'), c: q.get('color') };
    V = next; N = V.rows; byKey = {};
    V.columns.forEach(function (c) { SB.scale(c); byKey[c.key] = c; });
    // A design variable the rows hold at one value (k of a sweep that varies factors alone,
    // `vary = []`) says nothing as an axis: it is named in the notes and kept in the table.
    held = V.columns.filter(function (c) { return (c.role === 'k' || c.role === 'factor') && c.scale.constant; });
    axes = V.columns.filter(function (c) { return (c.role === 'k' || c.role === 'factor' || c.role === 'criterion') && !c.scale.empty && held.indexOf(c) < 0; });
    status.axes = axes.map(function (c) { return c.key; });
    status.held = held.map(function (c) { return c.key; });
    numeric = V.columns.filter(function (c) { return !c.scale.empty; });
    brushes = axes.map(function (c) { return kept[axisId(c)] || null; });
    if (order.length !== axes.length) order = axes.map(function (c, i) { return i; });
    stride = N > MAX_DRAWN ? Math.ceil(N / MAX_DRAWN) : 1;
    T = SB.table(D, V);
    inBrush = new Uint8Array(N);
    status.view = V.key; status.view_rows = N; status.stride = stride;
    var firstCriterion = axes.filter(function (c) { return c.role === 'criterion'; })[0];
    // The compliance against r4 where C0 and C1 have both (an optimization's report has no
    // compliance), else the first criterion.
    var refsHave = function (k) { return (V.references || []).every(function (r) { return typeof r.values[k] === 'number'; }); };
    var keep = function (k, fallback) { return k && has(k) ? k : fallback; };
    fill($('sb-x'), keep(chosen.x, has('compliance') && refsHave('compliance') ? 'compliance' : (firstCriterion ? firstCriterion.key : numeric[0].key)));
    fill($('sb-y'), keep(chosen.y, has('r4') ? 'r4' : numeric[Math.min(1, numeric.length - 1)].key));
    fill($('sb-color'), keep(chosen.c, has('r1') ? 'r1' : numeric[0].key));
    renderNotes();
    return true;
  }
  var choices = SB.viewChoices(D);
  var asked = new URLSearchParams(window.location.search).get('event');
  if (choices.length) {
    $('sb-event-box').style.display = '';
    choices.forEach(function (v) {
      var o = document.createElement('option'); o.value = v.key; o.textContent = v.text;
      $('sb-event').appendChild(o);
    });
  }
  var first = choices.length ? (asked != null ? asked : 'worst') : 'all';
  if (!setView(first)) {
    window.__sbErrors.push('?event=' + asked + ': expected worst, all or one of ' + choices.slice(1, -1).map(function (v) { return v.key; }).join(', '));
    setView(choices.length ? 'worst' : 'all');
  }
  if (choices.length) $('sb-event').value = V.key;

  // ---- brushes: ranges in axis coordinates, per parcoords dimension ----------------------
  function normalize(cr) {
    if (cr == null || !cr.length) return null;
    if (typeof cr[0] === 'number') return [cr];
    return cr.filter(function (x) { return x && x.length === 2; });
  }
  // The user may drag the axes into another order: dimensions are found by their label.
  function dimsNow() { return (gdPc.data && gdPc.data[0] && gdPc.data[0].dimensions) || []; }
  function axisOfLabel(text) { for (var i = 0; i < axes.length; i++) if (axisLabel(axes[i]) === text) return i; return -1; }
  function dimIndex(i) {
    var dims = dimsNow();
    for (var j = 0; j < dims.length; j++) if (dims[j].label === axisLabel(axes[i])) return j;
    return i;
  }
  function readBrushes() {
    var dims = dimsNow(), seen = [];
    if (!dims.length) return;
    brushes = axes.map(function () { return null; });
    dims.forEach(function (d) {
      var i = axisOfLabel(d.label); if (i < 0) return;
      seen.push(i);
      var r = normalize(d.constraintrange);
      brushes[i] = r && r.length ? r : null;
    });
    if (seen.length === axes.length) order = seen;
  }

  // ---- drawn rows: an evenly strided sample with every axis finite ------------------------
  var drawn = [];
  function chooseDrawn() {
    var ndOnly = $('sb-nd').checked;
    drawn = [];
    for (var r = 0; r < N; r += stride) {
      if (ndOnly && !V.nd[r]) continue;
      var ok = true;
      for (var i = 0; i < axes.length; i++) if (isNaN(axes[i].coord[r])) { ok = false; break; }
      if (ok) drawn.push(r);
    }
    status.drawn = drawn.length;
  }

  // ---- brushed rows: every row (not only the drawn) inside every brush ---------------------
  var brushed = [], inBrush = new Uint8Array(N);
  function filterRows() {
    var ndOnly = $('sb-nd').checked, active = [];
    brushes.forEach(function (b, i) { if (b) active.push([axes[i].coord, b]); });
    brushed = [];
    for (var r = 0; r < N; r++) {
      var keep = !(ndOnly && !V.nd[r]);
      for (var a = 0; keep && a < active.length; a++) {
        var x = active[a][0][r], ranges = active[a][1], hit = false;
        if (!isNaN(x)) for (var j = 0; j < ranges.length; j++) if (ranges[j][0] <= x && x <= ranges[j][1]) { hit = true; break; }
        keep = hit;
      }
      inBrush[r] = keep ? 1 : 0;
      if (keep) brushed.push(r);
    }
    status.brushed = brushed.length;
    status.brushed_indices = brushed.slice(0, STATUS_MAX).map(function (r) { return V.index[r]; });
  }
  // The lines' alpha for the drawn lines inside the brushes; true where it changed.
  function setAlpha() {
    var n = 0;
    drawn.forEach(function (r) { if (inBrush[r]) n++; });
    var a = SB.lineAlpha(n), changed = a !== window.SILENTBLOCK_LINE_ALPHA;
    status.focus_lines = n;
    status.line_alpha = window.SILENTBLOCK_LINE_ALPHA = a;
    return changed;
  }

  // ---- ticks of a log axis: real values ---------------------------------------------------
  function logTicks(c) {
    var lo = c.scale.lo, hi = c.scale.hi, vals = [], text = [];
    var steps = hi - lo > 4 ? [1] : (hi - lo > 2 ? [1, 3] : [1, 2, 5]);
    for (var e = Math.floor(lo) - 1; e <= Math.ceil(hi); e++) {
      steps.forEach(function (m) {
        var v = m * Math.pow(10, e), x = Math.log10(v);
        if (x >= lo - 1e-9 && x <= hi + 1e-9) { vals.push(x); text.push(fmtTick(v)); }
      });
    }
    return { tickvals: vals, ticktext: text };
  }
  // Parcoords axes with tickvals snap every brush to a tick, so log axes keep plotly's own
  // ticks (in log10 units) and have their labels rewritten to the values after each draw.
  function relabelParcoords() {
    // A two-line label grows downwards into the axis' top value: raise it by its second line.
    gdPc.querySelectorAll('text.axis-title').forEach(function (t) {
      var m = /translate\(0,\s*(-?[\d.]+)\)/.exec(t.getAttribute('transform') || '');
      if (m && t.__sbRaised !== t.getAttribute('transform') && t.querySelectorAll('tspan.line').length > 1) {
        t.setAttribute('transform', 'translate(0,' + (Number(m[1]) - 16) + ')');
        t.__sbRaised = t.getAttribute('transform');
      }
    });
    gdPc.querySelectorAll('g.y-axis').forEach(function (g) {
      var d = g.__data__; if (!d) return;
      var c = axes[axisOfLabel(d.label)];
      if (!c || !c.scale.log) return;
      g.querySelectorAll('g.tick').forEach(function (t) {
        var text = t.querySelector('text');
        if (text && typeof t.__data__ === 'number') text.textContent = fmtTick(Math.pow(10, t.__data__));
      });
      var dom = d.domainScale && d.domainScale.domain();
      if (dom && dom.length) {
        var lo = Math.min(dom[0], dom[dom.length - 1]), hi = Math.max(dom[0], dom[dom.length - 1]);
        g.querySelectorAll('.axis-extent-top text').forEach(function (t) { t.textContent = fmtTick(Math.pow(10, hi)); });
        g.querySelectorAll('.axis-extent-bottom text').forEach(function (t) { t.textContent = fmtTick(Math.pow(10, lo)); });
      }
    });
  }

  // ---- colour -----------------------------------------------------------------------------
  function colourOf() { return byKey[$('sb-color').value]; }
  var colour = {
    colorbar: function (c) {
      var bar = { title: { text: c.key + unitOf(c) + (c.scale.log ? ' (log)' : ''), side: 'right' }, thickness: 14, len: 0.9 };
      if (c.scale.log) { var t = logTicks(c); bar.tickvals = t.tickvals; bar.ticktext = t.ticktext; }
      return bar;
    },
    cmin: function (c) { return c.scale.lo; },
    cmax: function (c) { return c.scale.hi === c.scale.lo ? c.scale.lo + 1 : c.scale.hi; },
    coordOf: function (c, r) { return isNaN(c.coord[r]) ? c.scale.lo : c.coord[r]; }
  };

  // ---- parallel coordinates ---------------------------------------------------------------
  function parcoordsTrace() {
    // Decided once per drawing: the labels drawn and those the brushes are matched by agree.
    tilt = tilted();
    var col = colourOf();
    return {
      type: 'parcoords',
      // A change of alpha alone must redraw the lines: react sees it here.
      meta: { line_alpha: window.SILENTBLOCK_LINE_ALPHA },
      line: { color: drawn.map(function (r) { return colour.coordOf(col, r); }), colorscale: 'Viridis',
              cmin: colour.cmin(col), cmax: colour.cmax(col), showscale: true, colorbar: colour.colorbar(col) },
      labelangle: tilt ? LABEL_TILT : 0, labelfont: { size: 12 }, tickfont: { size: 10 }, rangefont: { size: 9 },
      dimensions: order.map(function (i) {
        var c = axes[i];
        var d = { label: axisLabel(c), values: drawn.map(function (r) { return c.coord[r]; }),
                  range: [c.scale.lo, c.scale.hi === c.scale.lo ? c.scale.lo + 1 : c.scale.hi], multiselect: true };
        if (brushes[i]) d.constraintrange = brushes[i].length === 1 ? brushes[i][0] : brushes[i];
        // Axes this close have room for three digits (and an SI prefix) in their ticks and extents.
        if (tilt) d.tickformat = '.3~s';
        return d;
      })
    };
  }
  var pcLayout = { margin: { l: 60, r: 90, t: 66, b: 24 }, font: { size: 11 } };
  // Axes closer than a label's width (a factor study has dozens) get their labels tilted,
  // which the top margin then makes room for (`tilt`, set by the trace, which is built first).
  var LABEL_TILT = -35, MIN_LABEL_GAP = 72;
  function tilted() { return axes.length > 1 && (gdPc.clientWidth || 1200) / axes.length < MIN_LABEL_GAP; }
  function layoutPc() { pcLayout.margin.t = tilt ? 150 : 66; status.labels_tilted = tilt; return pcLayout; }

  // ---- scatter, table, counts ---------------------------------------------------------------
  function rowText(r) {
    var ev = T.label('event_name', r);
    return 'index ' + V.index[r] + (ev ? ' · ' + ev : '') + '<br>k = ' +
      [1, 2, 3, 4, 5].map(function (i) { return SB.fmt(byKey['k' + i].values[r]); }).join(', ');
  }
  var scatterDrawn = Promise.resolve();
  function drawScatter() {
    var cx = byKey[$('sb-x').value], cy = byKey[$('sb-y').value];
    var s = SB.scatter({ view: V, cx: cx, cy: cy, col: colourOf(), drawn: drawn, inBrush: inBrush, colour: colour, rowText: rowText });
    status.legend = s.traces.map(function (t) { return t.name; });
    scatterDrawn = Plotly.react(gdSc, s.traces, s.layout, CONFIG).then(function () {
      return SB.labelReferences(gdSc, s, cx, cy);
    }).then(function (boxes) { status.labels = boxes; publish(); });
    return scatterDrawn;
  }
  function renderCounts() {
    var claim = N + ' rows, ' + drawn.length + ' drawn, ' + brushed.length + ' brushed';
    status.claim = claim;
    var extra = stride > 1 ? ' (drawn: every ' + stride + '-th of ' + N + ' rows; counts, table and CSV over all rows)' : '';
    $('sb-counts').textContent = claim + extra;
  }
  if (D.simulate.note) $('sb-sim-note').textContent = 'simulate lines: ' + D.simulate.note;
  $('sb-copy').onclick = function () {
    var text = T.csv(brushed);
    var done = function () { $('sb-table-note').textContent = 'copied ' + brushed.length + ' rows as CSV'; };
    var fallback = function () {
      var a = document.createElement('textarea'); a.value = text; document.body.appendChild(a); a.select();
      try { document.execCommand('copy'); done(); } catch (e) { $('sb-table-note').textContent = 'copy failed: ' + e; }
      document.body.removeChild(a);
    };
    if (navigator.clipboard && navigator.clipboard.writeText) navigator.clipboard.writeText(text).then(done, fallback);
    else fallback();
  };
  $('sb-download').onclick = function () {
    var url = URL.createObjectURL(new Blob([T.csv(brushed)], { type: 'text/csv' }));
    var a = document.createElement('a'); a.href = url; a.download = 'brushed.csv';
    document.body.appendChild(a); a.click(); document.body.removeChild(a);
    setTimeout(function () { URL.revokeObjectURL(url); }, 1000);
  };

  // ---- sensitivity ------------------------------------------------------------------------
  function renderSensitivity() {
    var s = D.sensitivity; if (!s || !s.entries.length) return Promise.resolve();
    var e = s.entries.filter(function (x) { return x.name === $('sb-sens').value; })[0] || s.entries[0];
    function bars(name, v, ci, color) {
      return { type: 'bar', name: name, x: e.vary, y: v, marker: { color: color },
               error_y: { type: 'data', symmetric: false, visible: true, color: '#333', thickness: 1.2, width: 5,
                          array: v.map(function (x, i) { return ci[i][1] == null || x == null ? 0 : ci[i][1] - x; }),
                          arrayminus: v.map(function (x, i) { return ci[i][0] == null || x == null ? 0 : x - ci[i][0]; }) } };
    }
    $('sb-sens-note').textContent = s.note + '; N = ' + s.base + ' base points (' + s.evaluations + ' evaluations), ' + e.n + ' used for ' + e.name;
    return Plotly.react($('sb-sens-plot'), [bars('first order S_i', e.first, e.first_ci, '#4c78a8'),
                                            bars('total S_Ti', e.total, e.total_ci, '#f58518')],
      { barmode: 'group', margin: { l: 50, r: 10, t: 10, b: 60 }, font: { size: 11 },
        yaxis: { title: { text: 'index of ' + e.name }, zeroline: true }, legend: { orientation: 'h', y: -0.15 } },
      CONFIG);
  }
  if (D.sensitivity && D.sensitivity.entries.length) {
    $('sb-sens-box').style.display = '';
    D.sensitivity.entries.forEach(function (e, i) {
      var o = document.createElement('option'); o.value = e.name; o.textContent = e.name;
      if (i === 0) o.selected = true;
      $('sb-sens').appendChild(o);
    });
    var log = D.sensitivity.entries.filter(function (e) { return /_log$/.test(e.name); })[0];
    if (log) $('sb-sens').value = log.name;
    $('sb-sens').onchange = function () { renderSensitivity(); };
  }

  // ---- updates ------------------------------------------------------------------------------
  function afterFilter() {
    renderCounts();
    T.render(brushed, $('sb-table'), $('sb-table-note'));
    publish();
    return drawScatter();
  }
  function drawParcoords() {
    return Plotly.react(gdPc, [parcoordsTrace()], layoutPc(), CONFIG).then(relabelParcoords);
  }
  function redrawParcoords() {
    readBrushes();
    chooseDrawn();
    filterRows();
    setAlpha();
    return drawParcoords().then(afterFilter);
  }
  $('sb-x').onchange = $('sb-y').onchange = drawScatter;
  $('sb-color').onchange = redrawParcoords;
  $('sb-nd').onchange = redrawParcoords;
  $('sb-event').onchange = function () {
    readBrushes();
    if (setView($('sb-event').value)) {
      chooseDrawn();
      filterRows();
      setAlpha();
      drawParcoords().then(afterFilter);
    }
  };
  $('sb-reset').onclick = function () {
    var update = {};
    axes.forEach(function (c, i) { update['dimensions[' + dimIndex(i) + '].constraintrange'] = [null]; });
    Plotly.restyle(gdPc, update, [0]);
  };
  // A brush drawn or cleared: the rows, then the lines' alpha for the lines now in focus.
  function onRestyle() {
    status.restyle_events++;
    readBrushes();
    filterRows();
    var redraw = setAlpha() ? drawParcoords() : Promise.resolve();
    return redraw.then(afterFilter);
  }

  // ---- the first draw, then ?brush=COLUMN:LO:HI as a user's brush ---------------------------
  chooseDrawn();
  filterRows();
  setAlpha();
  renderCounts();
  status.plot_start_ms = Math.round(performance.now());
  publish();
  var restyled = Promise.resolve();
  Plotly.newPlot(gdPc, [parcoordsTrace()], layoutPc(), CONFIG).then(function () {
    status.first_draw_ms = Math.round(performance.now());
    relabelParcoords();
    gdPc.on('plotly_restyle', function () { restyled = onRestyle(); });
    gdPc.on('plotly_afterplot', relabelParcoords);
    T.render(brushed, $('sb-table'), $('sb-table-note'));
    return drawScatter();
  }).then(renderSensitivity).then(function () {
    var asked = new URLSearchParams(window.location.search).getAll('brush');
    var update = {}, any = false;
    asked.forEach(function (b) {
      var p = b.split(':');
      var i = axes.findIndex(function (c) { return c.key === p[0]; });
      var lo = Number(p[1]), hi = Number(p[2]);
      if (p.length !== 3 || i < 0 || !isFinite(lo) || !isFinite(hi)) {
        window.__sbErrors.push('?brush=' + b + ': expected COLUMN:LO:HI with COLUMN one of ' +
          axes.map(function (c) { return c.key; }).join(', ') + ' and LO, HI numbers in its units');
        return;
      }
      var c = axes[i];
      update['dimensions[' + dimIndex(i) + '].constraintrange'] = [[toCoord(c, Math.min(lo, hi)), toCoord(c, Math.max(lo, hi))]];
      any = true;
    });
    if (!any) return null;
    var before = status.restyle_events;
    return Plotly.restyle(gdPc, update, [0]).then(function () {
      if (status.restyle_events === before) window.__sbErrors.push('the brush did not reach the plotly_restyle handler');
      return restyled;
    });
  }).then(function () {
    return scatterDrawn;
  }).then(function () {
    // The lines' last batch may still be drawing: wait two frames, then read what they drew.
    return SB.nextFrame().then(SB.nextFrame);
  }).then(function () {
    status.focus_pixels = SB.focusPixels(gdPc);
    status.labels = SB.labelBoxes(gdSc);
    status.ready = true;
    status.ready_ms = Math.round(performance.now());
    publish();
  }).catch(function (e) {
    fail('drawing failed: ' + (e && (e.stack || e)));
  });

  // The alpha of the parallel coordinates' drawn lines, for tests: of the focus layer's
  // pixels with any ink, how many, how many opaque (alpha 255), and the median alpha.
  SB.focusPixels = function (gd) {
    var canvas = gd.querySelector('canvas.gl-canvas-focus');
    if (!canvas || !canvas.width) return null;
    var copy = document.createElement('canvas');
    copy.width = canvas.width; copy.height = canvas.height;
    var ctx = copy.getContext('2d');
    ctx.drawImage(canvas, 0, 0);
    var px = ctx.getImageData(0, 0, copy.width, copy.height).data, hist = new Uint32Array(256), inked = 0;
    for (var i = 3; i < px.length; i += 4) if (px[i] > 0) { hist[px[i]]++; inked++; }
    var median = 0, seen = 0;
    for (var a = 1; a < 256; a++) { seen += hist[a]; if (seen * 2 >= inked) { median = a; break; } }
    return { inked: inked, opaque: hist[255], median_alpha: median };
  };
})(window.SB = window.SB || {});
