// The explorer's table of brushed rows, its CSV and each row's `silentblock simulate` line, over
// a view of the rows (views.js; src/report/explore.rs puts this script into index.html).
(function (SB) {
  'use strict';
  var TABLE_MAX = 500;

  function esc(s) { return String(s).replace(/[&<>"]/g, function (ch) { return { '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[ch]; }); }
  function shq(s) { return /^[A-Za-z0-9_.\/,:=+-]+$/.test(s) ? s : "'" + String(s).replace(/'/g, "'\\''") + "'"; }
  function csvField(s) { return /[",\n']/.test(s) ? '"' + s.replace(/"/g, '""') + '"' : s; }

  // The table of view V of data D: its header, cells, CSV and HTML.
  SB.table = function (D, V) {
    var byRole = function (role) { return V.columns.filter(function (c) { return c.role === role; }); };
    var kCols = byRole('k'), factorCols = byRole('factor'), critCols = byRole('criterion');
    var extraCols = byRole('extra').filter(function (c) { return c.key !== 'event'; });
    var labels = {};
    V.labels.forEach(function (l) { labels[l.key] = l; });
    function label(key, r) {
      var l = labels[key]; if (!l) return null;
      var c = l.codes[r]; return c == null ? null : l.levels[c];
    }
    function simulateLine(r) {
      var k = kCols.map(function (c) { return c.values[r]; });
      if (k.some(function (v) { return v == null; })) return '';
      var line = 'silentblock simulate';
      if (D.simulate.scenario) line += ' --scenario ' + shq(D.simulate.scenario);
      line += ' --k ' + k.map(String).join(',');
      factorCols.forEach(function (c) { if (c.values[r] != null) line += ' --factor ' + c.key + '=' + c.values[r]; });
      // A design's worst over the events is of no one event: its line runs the scenario's own.
      var ev = label('event_name', r);
      if (D.simulate.event && ev && !V.worst) line += ' --event ' + shq(ev);
      return line;
    }
    var otherLabels = V.labels.map(function (l) { return l.key; }).filter(function (k) { return k !== 'event_name' && k !== 'status'; });
    var header = ['index'].concat(extraCols.map(function (c) { return c.key; }), ['event_name', 'status'], otherLabels, ['non_dominated'],
      kCols.map(function (c) { return c.key + '_kN_per_mm'; }), factorCols.map(function (c) { return 'factor_' + c.key; }),
      critCols.map(function (c) { return c.key; }), ['simulate']);
    function rowCells(r, full) {
      var num = full ? function (v) { return v == null ? '' : String(v); } : SB.fmt;
      return [V.index[r] == null ? '' : String(V.index[r])]
        .concat(extraCols.map(function (c) { return num(c.values[r]); }),
          [label('event_name', r) || '', label('status', r) || ''],
          otherLabels.map(function (k) { return label(k, r) || ''; }), [V.nd[r] ? 'yes' : ''],
          kCols.map(function (c) { return num(c.values[r]); }), factorCols.map(function (c) { return num(c.values[r]); }),
          critCols.map(function (c) { return num(c.values[r]); }),
          [simulateLine(r)]);
    }
    return {
      label: label,
      csv: function (rows) {
        var lines = [header.join(',')];
        rows.forEach(function (r) { lines.push(rowCells(r, true).map(csvField).join(',')); });
        return lines.join('\n') + '\n';
      },
      // Writes the first TABLE_MAX of `rows` into table element t, and what it shows into note.
      render: function (rows, t, note) {
        var html = ['<thead><tr>'];
        var textCols = { event_name: 1, status: 1, non_dominated: 1, simulate: 1 };
        otherLabels.forEach(function (k) { textCols[k] = 1; });
        header.forEach(function (h) { html.push('<th' + (textCols[h] ? ' class="text"' : '') + '>' + esc(h) + '</th>'); });
        html.push('</tr></thead><tbody>');
        rows.slice(0, TABLE_MAX).forEach(function (r) {
          html.push('<tr' + (V.nd[r] ? ' class="nd"' : '') + '>');
          rowCells(r, false).forEach(function (v, i) {
            var h = header[i], cls = h === 'simulate' ? ' class="cmd"' : (textCols[h] ? ' class="text"' : '');
            html.push('<td' + cls + '>' + esc(v) + '</td>');
          });
          html.push('</tr>');
        });
        html.push('</tbody>');
        t.innerHTML = html.join('');
        note.textContent = rows.length > TABLE_MAX
          ? 'the first ' + TABLE_MAX + ' of ' + rows.length + ' brushed rows are shown; the CSV has all of them'
          : rows.length + ' brushed rows; k in kN/mm, criteria in their units';
      }
    };
  };
})(window.SB = window.SB || {});
