// The explorer's rows as the page shows them (src/report/explore.rs puts this script into
// index.html): a view of the data (every row; one event's rows; each design's worst over the
// events), each column's scale, and the formats of numbers.
(function (SB) {
  'use strict';
  var LOG_DECADES = 1.5, MAX_LOG_DECADES = 10;

  SB.fmt = function (v) {
    if (v == null || !isFinite(v)) return '';
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(3);
    return String(Number(v.toPrecision(4)));
  };
  SB.fmtTick = function (v) {
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(1);
    return String(Number(v.toPrecision(2)));
  };

  // ---- scales: a column spanning more than LOG_DECADES decades is drawn as log10 ----------
  function fitScale(values) {
    var max = -Infinity, min = Infinity, minPos = Infinity, n = 0, i, v;
    for (i = 0; i < values.length; i++) {
      v = values[i];
      if (v == null || !isFinite(v)) continue;
      n++; if (v > max) max = v; if (v < min) min = v; if (v > 0 && v < minPos) minPos = v;
    }
    if (n === 0) return { log: false, lo: 0, hi: 1, empty: true };
    var log = max > 0 && minPos < Infinity && Math.log10(max / minPos) > LOG_DECADES;
    if (!log) {
      // A constant column gets an axis around its value.
      var pad = min === max ? (Math.abs(min) * 0.1 || 1) : 0;
      return { log: false, lo: min - pad, hi: max + pad, constant: min === max };
    }
    var lowest = Math.max(minPos, max * Math.pow(10, -MAX_LOG_DECADES));
    var floor = min < lowest ? Math.pow(10, Math.floor(Math.log10(lowest) - 1)) : lowest;
    var clamped = 0;
    for (i = 0; i < values.length; i++) { v = values[i]; if (v != null && isFinite(v) && v < floor) clamped++; }
    return { log: true, floor: floor, clamped: clamped, lo: Math.log10(floor), hi: Math.log10(max) };
  }
  // Column c's scale and the drawn coordinate of each row: the value, or log10 of it (raised
  // to the floor).
  SB.scale = function (c) {
    var s = fitScale(c.values), n = c.values.length, x = new Float64Array(n);
    for (var r = 0; r < n; r++) {
      var v = c.values[r];
      x[r] = (v == null || !isFinite(v)) ? NaN : (s.log ? Math.log10(Math.max(v, s.floor)) : v);
    }
    c.scale = s;
    c.coord = x;
  };

  // ---- events -----------------------------------------------------------------------------
  function columnOf(D, key) { return D.columns.filter(function (c) { return c.key === key; })[0]; }
  function labelsOf(D, key) { return (D.labels || []).filter(function (l) { return l.key === key; })[0]; }

  // The events of the rows, by position: [{position, name, rows}]; none for one event.
  SB.events = function (D) {
    var ev = columnOf(D, 'event'), names = labelsOf(D, 'event_name'), by = {}, list = [];
    if (!ev) return [];
    ev.values.forEach(function (p, r) {
      if (p == null) return;
      var e = by[p];
      if (!e) { e = by[p] = { position: p, name: null, rows: [] }; list.push(e); }
      e.rows.push(r);
      if (e.name == null && names && names.codes[r] != null) e.name = names.levels[names.codes[r]];
    });
    list.sort(function (a, b) { return a.position - b.position; });
    list.forEach(function (e) { if (e.name == null) e.name = 'event ' + e.position; });
    return list.length > 1 ? list : [];
  };

  // A design's key: its sample index (a sweep's), or generation and index (an optimization's).
  function designKey(D) {
    var g = columnOf(D, 'generation');
    return function (r) { return (g ? g.values[r] + ':' : '') + D.index[r]; };
  }

  // ---- views ------------------------------------------------------------------------------
  // A view: { key, what, rows, index, columns, labels, nd, references, worst }. Its columns
  // are copies (the page gives each a scale); `groups[i]` are the data rows of entry i.
  function view(D, key, what, groups, fold, references) {
    var one = function (values, g) { return values[g[0]]; };
    var columns = D.columns.filter(function (c) { return key === 'all' || c.key !== 'event'; }).map(function (c) {
      var f = fold && c.per_event ? worstOf : one;
      return { key: c.key, unit: c.unit, what: c.what, role: c.role, per_event: c.per_event,
               values: groups.map(function (g) { return f(c.values, g); }) };
    });
    function worstOf(values, g) {
      var w = -Infinity;
      for (var i = 0; i < g.length; i++) { var v = values[g[i]]; if (v == null || !isFinite(v)) return null; if (v > w) w = v; }
      return w;
    }
    var labels = (D.labels || []).map(function (l) {
      if (fold && l.key === 'event_name') {
        return { key: l.key, levels: ['worst of ' + fold + ' events'], codes: groups.map(function () { return 0; }) };
      }
      var pick = fold && l.key === 'status' ? function (g) {
        var ok = l.levels.indexOf('ok');
        for (var i = 0; i < g.length; i++) if (l.codes[g[i]] !== ok) return l.codes[g[i]];
        return l.codes[g[0]];
      } : function (g) { return l.codes[g[0]]; };
      return { key: l.key, levels: l.levels, codes: groups.map(pick) };
    });
    return {
      key: key, what: what, rows: groups.length, groups: groups, worst: !!fold,
      index: groups.map(function (g) { return D.index[g[0]]; }),
      columns: columns, labels: labels, references: references,
      nd: groups.map(function (g) { return g.some(function (r) { return D.non_dominated[r] === 1; }) ? 1 : 0; })
    };
  }

  // The keys of the per-event columns.
  function perEvent(D) {
    var out = {};
    D.columns.forEach(function (c) { if (c.per_event) out[c.key] = 1; });
    return out;
  }
  // A reference without its per-event values (they are not of one event).
  function withoutPerEvent(ref, per) {
    var values = {};
    Object.keys(ref.values).forEach(function (k) { if (!per[k]) values[k] = ref.values[k]; });
    return Object.assign({}, ref, { values: values });
  }
  // The baselines of the events (C0 per event) folded into one: an event criterion its worst.
  function worstC0(refs, per, events) {
    var c0 = refs.filter(function (r) { return r.mark === 'c0' && r.event != null; });
    if (!c0.length) return [];
    var values = {};
    c0.forEach(function (r) {
      Object.keys(r.values).forEach(function (k) {
        var v = r.values[k];
        if (!(k in values)) values[k] = v;
        else if (per[k] && v > values[k]) values[k] = v;
      });
    });
    var note = 'the baseline, an event criterion its worst over ' + (c0.length === events ? 'the ' + events : c0.length + ' of the ' + events) + ' events';
    return [Object.assign({}, c0[0], { name: 'C0', event: null, note: note, values: values })];
  }

  // The choices of the event menu: [{key, text}] (none for one event).
  SB.viewChoices = function (D) {
    var events = SB.events(D);
    if (!events.length) return [];
    return [{ key: 'worst', text: 'each design\u2019s worst over the ' + events.length + ' events' }]
      .concat(events.map(function (e) { return { key: e.name, text: e.name }; }),
              [{ key: 'all', text: 'every row (a design on one event)' }]);
  };

  // The view `key` of D: 'all' (every row), 'worst' (a design's worst over the events) or an
  // event's name; null for a name that is no event's.
  SB.view = function (D, key) {
    var events = SB.events(D), refs = D.references || [], per = perEvent(D);
    var every = function () { var g = []; for (var r = 0; r < D.rows; r++) g.push([r]); return g; };
    if (!events.length || key === 'all') {
      return view(D, 'all', events.length ? 'every row, a design on one event' : '', every(), 0, refs);
    }
    if (key === 'worst') {
      var by = {}, groups = [], of = designKey(D);
      for (var r = 0; r < D.rows; r++) {
        var k = of(r), g = by[k];
        if (!g) { g = by[k] = []; groups.push(g); }
        g.push(r);
      }
      var kept = refs.filter(function (x) { return x.event == null; });
      return view(D, 'worst', 'each design\u2019s worst over the ' + events.length + ' events (an event criterion its largest)',
        groups, events.length, worstC0(refs, per, events.length).concat(kept));
    }
    var e = events.filter(function (x) { return x.name === key; })[0];
    if (!e) return null;
    var mine = refs.filter(function (x) { return x.event === e.name; })
      .concat(refs.filter(function (x) { return x.event == null; }).map(function (x) { return withoutPerEvent(x, per); }));
    return view(D, e.name, 'the rows of event ' + e.name, e.rows.map(function (r) { return [r]; }), 0, mine);
  };
})(window.SB = window.SB || {});
