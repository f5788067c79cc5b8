// The explorer's scatter: the drawn rows (grey outside the brushes), the non-dominated ones,
// and the references (C0 per event, C1, a basins run's runner-ups) each with a label placed
// where it overlaps no other (src/report/explore.rs puts this script into index.html).
(function (SB) {
  'use strict';
  var BASIN_COLOURS = ['#ff7f0e', '#2ca02c', '#9467bd', '#8c564b', '#e377c2', '#17becf', '#bcbd22', '#d62728'];
  var LABEL_FONT = 12, LABEL_PAD = 3, LABEL_GAP = 3;

  function markOf(ref, basin) {
    if (ref.mark === 'c1') return { symbol: 'x', color: '#1f77b4', size: 16 };
    if (ref.mark === 'basin') return { symbol: 'triangle-up', color: BASIN_COLOURS[basin % BASIN_COLOURS.length], size: 15 };
    return { symbol: 'star', color: '#000', size: 17 };
  }
  // A legend entry: the name, with its gamma where it has one (a basin's hover says how far
  // off C1's it is).
  function legendName(ref) {
    return ref.gamma != null && ref.mark !== 'c0' ? ref.name + ': gamma ' + ref.gamma.toFixed(5) : ref.name;
  }

  // The references' traces: the C0s in one, C1 in one, each runner-up basin in its own (a
  // legend entry with its gamma). WebGL traces draw above SVG ones, so these are WebGL too.
  function referenceTraces(refs, x, y) {
    var basin = 0, out = [];
    var c0 = refs.filter(function (r) { return r.mark === 'c0'; });
    var groups = (c0.length ? [{ name: c0.length > 1 ? 'C0 (per event)' : 'C0', refs: c0 }] : [])
      .concat(refs.filter(function (r) { return r.mark !== 'c0'; }).map(function (r) { return { name: legendName(r), refs: [r] }; }));
    groups.forEach(function (g) {
      var m = markOf(g.refs[0], g.refs[0].mark === 'basin' ? basin++ : 0);
      out.push({ type: 'scattergl', mode: 'markers', name: g.name, hoverinfo: 'text',
        x: g.refs.map(x), y: g.refs.map(y),
        hovertext: g.refs.map(function (ref) { return ref.name + ': ' + ref.note + '<br>k = ' + ref.k.map(SB.fmt).join(', '); }),
        marker: { symbol: m.symbol, color: m.color, size: m.size, line: { color: '#fff', width: 1.5 } } });
    });
    return out;
  }

  // The scatter of the page's state P: { view, cx, cy, col, drawn, inBrush, colour (cmin, cmax,
  // colorbar, coordOf), rowText }, as traces and layout; `shown` are the references drawn.
  SB.scatter = function (P) {
    var V = P.view, cx = P.cx, cy = P.cy, col = P.col;
    function xv(c, r) { var v = c.values[r]; return (v == null || !isFinite(v)) ? null : (c.scale.log ? Math.max(v, c.scale.floor) : v); }
    var outX = [], outY = [], inX = [], inY = [], inC = [], inT = [], ndX = [], ndY = [], ndT = [];
    P.drawn.forEach(function (r) {
      var x = xv(cx, r), y = xv(cy, r);
      if (x == null || y == null) return;
      if (P.inBrush[r]) { inX.push(x); inY.push(y); inC.push(P.colour.coordOf(col, r)); inT.push(P.rowText(r)); }
      else { outX.push(x); outY.push(y); }
      if (V.nd[r]) { ndX.push(x); ndY.push(y); ndT.push(P.rowText(r)); }
    });
    var shown = (V.references || []).filter(function (ref) {
      var a = ref.values[cx.key], b = ref.values[cy.key];
      return typeof a === 'number' && typeof b === 'number';
    });
    var clampRef = function (c, v) { return c.scale.log ? Math.max(v, c.scale.floor) : v; };
    var traces = [
      { type: 'scattergl', mode: 'markers', name: 'outside the brushes', x: outX, y: outY, hoverinfo: 'skip',
        marker: { color: '#c8c8c8', size: 4, opacity: 0.5 } },
      { type: 'scattergl', mode: 'markers', name: 'brushed', x: inX, y: inY, text: inT, hoverinfo: 'text',
        marker: { color: inC, colorscale: 'Viridis', cmin: P.colour.cmin(col), cmax: P.colour.cmax(col), size: 5, opacity: 0.85,
                  showscale: true, colorbar: P.colour.colorbar(col) } },
      { type: 'scattergl', mode: 'markers', name: 'non-dominated', x: ndX, y: ndY, text: ndT, hoverinfo: 'text',
        marker: { symbol: 'diamond-open', color: '#d62728', size: 9, line: { width: 1.5 } } }
    ].concat(referenceTraces(shown, function (ref) { return clampRef(cx, ref.values[cx.key]); },
                             function (ref) { return clampRef(cy, ref.values[cy.key]); }));
    var unitOf = function (c) { return c.unit ? ' (' + c.unit + ')' : ''; };
    var layout = {
      margin: { l: 70, r: 20, t: 10, b: 50 }, font: { size: 11 }, showlegend: true,
      legend: { orientation: 'h', y: -0.18 }, hovermode: 'closest', annotations: [],
      xaxis: { title: { text: cx.key + unitOf(cx) }, type: cx.scale.log ? 'log' : 'linear', exponentformat: cx.scale.log ? 'power' : 'SI' },
      yaxis: { title: { text: cy.key + unitOf(cy) }, type: cy.scale.log ? 'log' : 'linear', exponentformat: cy.scale.log ? 'power' : 'SI' }
    };
    return { traces: traces, layout: layout, shown: shown, clampRef: clampRef };
  };

  // ---- the references' labels: each beside its mark, overlapping no other label -------------
  var measure = document.createElement('canvas').getContext('2d');
  function textWidth(text) {
    measure.font = LABEL_FONT + 'px "Open Sans", verdana, arial, sans-serif';
    return measure.measureText(text).width;
  }
  function overlaps(a, b) {
    return a.x0 < b.x1 + LABEL_GAP && b.x0 < a.x1 + LABEL_GAP && a.y0 < b.y1 + LABEL_GAP && b.y0 < a.y1 + LABEL_GAP;
  }
  // The offsets (ax, ay: pixels from the point to the label's centre) of labels `texts` at
  // pixels `points` ([x, y]), placed in turn at the first spot free of the labels before, of
  // the other points' marks, and inside width x height: beside the point, then farther up
  // or down in steps of a label's height.
  SB.placeLabels = function (points, texts, width, height) {
    var h = LABEL_FONT + 2 * LABEL_PAD + 4, placed = [], marks = points.map(function (p) {
      return { x0: p[0] - 8, x1: p[0] + 8, y0: p[1] - 8, y1: p[1] + 8 };
    });
    return points.map(function (p, i) {
      var w = textWidth(texts[i]) + 2 * LABEL_PAD + 4, best = null;
      for (var step = 0; step < 60 && !best; step++) {
        for (var s = 0; s < 4 && !best; s++) {
          var sx = s % 2 === 0 ? 1 : -1, sy = s < 2 ? -1 : 1;
          var cx = p[0] + sx * (w / 2 + 12), cy = p[1] + sy * (h / 2 + 4 + step * h);
          var box = { x0: cx - w / 2, x1: cx + w / 2, y0: cy - h / 2, y1: cy + h / 2 };
          if (box.x0 < 0 || box.x1 > width || box.y0 < 0 || box.y1 > height) continue;
          var free = placed.every(function (b) { return !overlaps(box, b); }) &&
            marks.every(function (m, j) { return j === i || !overlaps(box, m); });
          if (free) best = { box: box, ax: cx - p[0], ay: cy - p[1] };
        }
      }
      if (!best) {
        // No free spot inside the plot: stack below the labels so far.
        var low = placed.reduce(function (y, b) { return Math.max(y, b.y1); }, p[1]);
        var cy2 = low + h / 2 + LABEL_GAP + 1;
        best = { box: { x0: p[0] + 12, x1: p[0] + 12 + w, y0: cy2 - h / 2, y1: cy2 + h / 2 }, ax: 12 + w / 2, ay: cy2 - p[1] };
      }
      placed.push(best.box);
      return { ax: best.ax, ay: best.ay };
    });
  };

  // Labels the references `s.shown` of the drawn scatter gd as annotations, then returns the
  // labels' boxes on the page ({text, left, top, right, bottom}) once they are drawn.
  SB.labelReferences = function (gd, s, cx, cy) {
    var xa = gd._fullLayout.xaxis, ya = gd._fullLayout.yaxis;
    var at = function (c, a, v) { return c.scale.log ? Math.log10(v) : v; };
    var xs = s.shown.map(function (ref) { return at(cx, xa, s.clampRef(cx, ref.values[cx.key])); });
    var ys = s.shown.map(function (ref) { return at(cy, ya, s.clampRef(cy, ref.values[cy.key])); });
    var points = s.shown.map(function (ref, i) { return [xa.l2p(xs[i]), ya.l2p(ys[i])]; });
    var texts = s.shown.map(function (ref) { return ref.name; });
    var offsets = SB.placeLabels(points, texts, xa._length, ya._length);
    var annotations = s.shown.map(function (ref, i) {
      return { x: xs[i], y: ys[i], xref: 'x', yref: 'y', text: texts[i], showarrow: true, arrowhead: 0,
               arrowwidth: 1, arrowcolor: '#555', ax: offsets[i].ax, ay: offsets[i].ay, standoff: 6,
               font: { size: LABEL_FONT, color: '#000' }, bgcolor: 'rgba(255,255,255,0.85)', borderpad: LABEL_PAD };
    });
    // Labels widen an autoranged axis, which would move the points under them: the ranges
    // stay as drawn.
    var update = { annotations: annotations, 'xaxis.range': xa.range.slice(), 'yaxis.range': ya.range.slice() };
    return Plotly.relayout(gd, update).then(function () {
      // Plotly moves the labels into place after the relayout: measure them a frame later.
      return SB.nextFrame().then(function () { return SB.labelBoxes(gd); });
    });
  };
  // The next frame, or 250 ms where none comes (a headless browser draws no frame for a page
  // whose DOM has not changed).
  SB.nextFrame = function () {
    return new Promise(function (resolve) {
      var done = false, go = function () { if (!done) { done = true; resolve(); } };
      requestAnimationFrame(go);
      setTimeout(go, 250);
    });
  };
  // The boxes on the page of the scatter's labels: {text, left, top, right, bottom}.
  SB.labelBoxes = function (gd) {
    var boxes = [];
    gd.querySelectorAll('g.annotation').forEach(function (g) {
      var bg = g.querySelector('rect.bg'), t = g.querySelector('text'); if (!bg || !t) return;
      var b = bg.getBoundingClientRect();
      boxes.push({ text: t.textContent, left: b.left, top: b.top, right: b.right, bottom: b.bottom });
    });
    return boxes;
  };
})(window.SB = window.SB || {});
