#include "awquad/report/html.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "awquad/io/escape.hpp"
#include "awquad/io/input_file.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/math/error.hpp"
#include "awquad/plot/palette.hpp"
#include "awquad/report/geometry.hpp"
#include "awquad/report/number_format.hpp"
#include "awquad/report/playback.hpp"
#include "awquad/version.hpp"

namespace awquad::report {

namespace {

/// A figure file to inline, "" when there is none; a FIFO, device or a file over
/// kMaxFigureFileBytes is an InputError (io::read_input_file).
std::string read_file(const std::string& path) {
  return io::read_input_file_if_present(path, "figure", kMaxFigureFileBytes)
      .value_or(std::string());
}

std::string jstr(const std::string& s) { return io::json_string(s); }

std::string jnum(double v) { return json_number(v, kJsonDigits); }

template <class F>
std::string jarray(std::size_t n, F f) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) {
    if (i) s += ',';
    s += f(i);
  }
  return s + "]";
}

/// Playback numbers (number_format.hpp).
std::string jnum5(double v) { return json_number(v, kPlaybackDigits); }

std::string jvec(const Vec3& v) { return fmt::format("[{},{},{}]", jnum(v.x()), jnum(v.y()), jnum(v.z())); }

/// The data the page's script draws: cases (paths), obstacles (meshes), start, goal, view box,
/// and the distances for the Table I chart. Altitude (-z) is computed here.
std::string data_json(const HtmlInput& in) {
  const sim::Scenario& sc = *in.scenario;
  const auto& runs = *in.runs;
  const bool paper = io::compares_with_paper(runs);  // the paper's bars only beside its controller
  const Box3 vb = view_box(sc, runs);
  const double tol = 2e-3 * (vb.hi - vb.lo).norm();
  std::string s = "{";
  s += "\"scenario\":" + jstr(sc.name);
  s += ",\"view\":{\"lo\":" + jvec(vb.lo) + ",\"hi\":" + jvec(vb.hi) + "}";
  s += ",\"start\":" + jvec(sc.start_W) + ",\"goal\":" + jvec(sc.goal_W);
  s += ",\"rotorColours\":" + jarray(plot::kRotorColours.size(),
                                     [](std::size_t m) { return jstr(plot::kRotorColours[m]); });
  s += ",\"cases\":" + jarray(runs.size(), [&](std::size_t i) {
         const auto& r = runs[i];
         const auto rows = path_rows(r.trace, tol);
         std::string c = "{\"name\":" + jstr(r.case_spec.name);
         c += ",\"colour\":" + jstr(plot::case_colour(i));
         c += fmt::format(",\"saturation\":{},\"awc\":{}", r.case_spec.saturation,
                          io::antiwindup_applied(r) != control::AntiWindup::None);
         c += ",\"outcome\":" + jstr(sim::to_string(r.metrics.outcome));
         c += ",\"distance\":" + jnum(r.metrics.distance_m);
         c += ",\"paper\":" + (paper && r.case_spec.paper_distance_m
                                     ? jnum(*r.case_spec.paper_distance_m)
                                     : std::string("null"));
         const auto& t = r.trace;
         c += ",\"t\":" + jarray(rows.size(), [&](std::size_t k) { return jnum(t[rows[k]].t); });
         c += ",\"x\":" + jarray(rows.size(), [&](std::size_t k) { return jnum(t[rows[k]].x); });
         c += ",\"y\":" + jarray(rows.size(), [&](std::size_t k) { return jnum(t[rows[k]].y); });
         c += ",\"z\":" + jarray(rows.size(), [&](std::size_t k) { return jnum(t[rows[k]].z); });
         return c + "}";
       });
  // The playback: frames at 25 per second of flight (at most 1500), per case the position,
  // the rotor offsets (X frame turned by the attitude), rotor speeds and clearance.
  {
    const PlaybackFrames pf = playback_frames(runs, sc, 0.04, 1500);
    const double l = std::max(sc.vehicle.arm_length_m, 1e-3);
    s += fmt::format(",\"playback\":{{\"dt\":{},\"n\":{},\"wmax\":{},\"glyph_scale\":{}", jnum(pf.frame_dt_s),
                     pf.t.size(), jnum(sc.vehicle.rotor_speed_max),
                     jnum(std::max(1.0, 0.045 * (vb.hi - vb.lo).norm() / l)));
    s += ",\"cases\":" + jarray(pf.cases.size(), [&](std::size_t i) {
           const auto& c = pf.cases[i];
           const std::size_t n = c.p_W.size();
           std::string o = "{\"p\":" + jarray(n, [&](std::size_t k) {
             return fmt::format("[{},{},{}]", jnum5(c.p_W[k].x()), jnum5(c.p_W[k].y()), jnum5(c.p_W[k].z()));
           });
           o += ",\"r\":" + jarray(n, [&](std::size_t k) {
             std::string q = "[";
             for (int m = 0; m < 4; ++m)
               q += fmt::format("{}{},{},{}", m ? "," : "", jnum5(c.rotors_W[k][m].x()),
                                jnum5(c.rotors_W[k][m].y()), jnum5(c.rotors_W[k][m].z()));
             return q + "]";
           });
           o += ",\"w\":" + jarray(n, [&](std::size_t k) {
             return fmt::format("[{},{},{},{}]", jnum5(c.w[k][0]), jnum5(c.w[k][1]), jnum5(c.w[k][2]),
                                jnum5(c.w[k][3]));
           });
           o += ",\"clearance\":" + jarray(n, [&](std::size_t k) { return jnum5(c.clearance_m[k]); });
           // Sensed points per frame, flattened x, y, z.
           o += ",\"s\":" + jarray(n, [&](std::size_t k) {
             std::string q = "[";
             for (std::size_t m = 0; m < c.sensed_W[k].size(); ++m) {
               const Vec3& v = c.sensed_W[k][m];
               q += fmt::format("{}{},{},{}", m ? "," : "", jnum5(v.x()), jnum5(v.y()), jnum5(v.z()));
             }
             return q + "]";
           });
           return o + "}";
         });
    s += "}";
  }
  s += ",\"obstacles\":" + jarray(sc.obstacles.size(), [&](std::size_t i) {
         const Mesh m = mesh(sc.obstacles[i], vb);
         std::string o = "{\"label\":" + jstr(world::describe(sc.obstacles[i]));
         o += ",\"x\":" + jarray(m.vertices.size(), [&](std::size_t k) { return jnum(m.vertices[k].x()); });
         o += ",\"y\":" + jarray(m.vertices.size(), [&](std::size_t k) { return jnum(m.vertices[k].y()); });
         o += ",\"z\":" + jarray(m.vertices.size(), [&](std::size_t k) { return jnum(m.vertices[k].z()); });
         for (int c = 0; c < 3; ++c)
           o += fmt::format(",\"{}\":", "ijk"[c]) +
                jarray(m.triangles.size(), [&](std::size_t k) { return std::to_string(m.triangles[k][c]); });
         return o + "}";
       });
  return s + "}";
}

const char* kStyle = R"CSS(
:root { --fg: #1d2330; --muted: #5b6475; --line: #d9dde5; --accent: #1f5fa8; --bg-alt: #f5f7fa; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.5 system-ui, -apple-system, "Segoe UI", "DejaVu Sans", sans-serif; color: var(--fg); background: #fff; }
header { padding: 20px 32px 8px; border-bottom: 1px solid var(--line); }
header h1 { margin: 0 0 4px; font-size: 24px; }
header p { margin: 4px 0; color: var(--muted); }
nav { position: sticky; top: 0; z-index: 10; background: #fff; border-bottom: 1px solid var(--line); padding: 6px 32px; }
nav a { margin-right: 18px; color: var(--accent); text-decoration: none; font-weight: 500; }
main { padding: 8px 32px 40px; max-width: 1500px; }
section { margin: 28px 0; }
h2 { font-size: 20px; border-bottom: 2px solid var(--line); padding-bottom: 4px; }
h3 { font-size: 16px; }
table { border-collapse: collapse; margin: 8px 0 12px; font-variant-numeric: tabular-nums; }
th, td { border: 1px solid var(--line); padding: 4px 9px; }
th { background: var(--bg-alt); text-align: left; }
td.num, th.num { text-align: right; }
tr:nth-child(even) td { background: #fbfcfd; }
.scroll { overflow-x: auto; }
.note { color: var(--muted); font-size: 14px; }
.warn { color: #8a4b00; background: #fff6e5; border: 1px solid #f0d49c; padding: 6px 10px; border-radius: 4px; }
#report-status.error { display: block; color: #8b0000; background: #fdecec; border: 1px solid #f2b8b8; padding: 6px 10px; }
#report-status { display: none; }
.plot3d { width: 100%; height: 720px; border: 1px solid var(--line); border-radius: 4px; }
.plotbar { width: 100%; max-width: 900px; height: 360px; }
.figures { display: grid; grid-template-columns: repeat(auto-fill, minmax(620px, 1fr)); gap: 22px; }
figure { margin: 0; border: 1px solid var(--line); border-radius: 4px; padding: 10px; background: #fff; }
figure img { width: 100%; height: auto; display: block; }
figcaption { font-size: 14px; color: var(--muted); margin-top: 6px; }
figcaption .links a { margin-right: 10px; }
pre { background: var(--bg-alt); border: 1px solid var(--line); padding: 10px; overflow-x: auto; font-size: 13px; }
details summary { cursor: pointer; color: var(--accent); }
dl.kv { display: grid; grid-template-columns: max-content 1fr; gap: 2px 16px; }
dl.kv dt { color: var(--muted); }
dl.kv dd { margin: 0; }
.pb-controls { display: flex; flex-wrap: wrap; align-items: center; gap: 10px; margin: 8px 0; }
.pb-controls input[type=range] { flex: 1 1 360px; }
.pb-controls button { min-width: 5em; }
#pb-time { font-variant-numeric: tabular-nums; min-width: 7em; }
.pb-grid { display: grid; grid-template-columns: minmax(0, 2fr) minmax(260px, 1fr); gap: 16px; }
.pb-scene { width: 100%; height: 560px; border: 1px solid var(--line); border-radius: 4px; }
.pb-rotors { width: 100%; height: 300px; }
)CSS";

// Runs before anything else: collects errors so the page (and the browser test) can tell.
const char* kErrorCollector = R"JS(
window.awquadErrors = [];
window.addEventListener('error', function (e) {
  window.awquadErrors.push('error: ' + (e && e.message ? e.message : String(e)));
});
window.addEventListener('unhandledrejection', function (e) {
  window.awquadErrors.push('unhandled rejection: ' + (e && e.reason && e.reason.message ? e.reason.message : String(e && e.reason)));
});
)JS";

const char* kPageScript = R"JS(
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('awquad-data').textContent);
  var status = document.getElementById('report-status');
  function finish() {
    var errs = window.awquadErrors;
    document.documentElement.setAttribute('data-report', errs.length ? 'error' : 'ready');
    if (errs.length) {
      status.className = 'error';
      status.textContent = 'The interactive parts of this page failed: ' + errs.join('; ');
    }
  }
  function webgl() {
    try {
      var c = document.createElement('canvas');
      return !!(window.WebGLRenderingContext && (c.getContext('webgl') || c.getContext('experimental-webgl')));
    } catch (e) { return false; }
  }
  function alt(zs) { return zs.map(function (z) { return z === null ? null : -z; }); }
  var jobs = [];
  if (typeof Plotly === 'undefined') {
    window.awquadErrors.push('plotly.js did not load');
  } else {
    // ---- 3D view ----
    var el3 = document.getElementById('plot3d');
    if (!webgl()) {
      el3.innerHTML = '<p class="warn">This browser has no WebGL, which the interactive 3D view needs. ' +
        'Fig. 2 below shows the same trajectories.</p>';
      el3.style.height = 'auto';
    } else {
      var traces = [];
      data.obstacles.forEach(function (o, n) {
        traces.push({ type: 'mesh3d', x: o.y, y: o.x, z: alt(o.z), i: o.i, j: o.j, k: o.k,
          color: '#8a9099', opacity: 0.35, flatshading: true, name: n === 0 ? 'obstacles' : o.label,
          showlegend: n === 0, legendgroup: 'obstacles', hovertext: o.label, hoverinfo: 'text',
          lighting: { ambient: 0.7, diffuse: 0.6, specular: 0.1 } });
      });
      data.cases.forEach(function (c) {
        if (!c.t.length) return;
        traces.push({ type: 'scatter3d', mode: 'lines', name: c.name, x: c.y, y: c.x, z: alt(c.z),
          customdata: c.t, line: { color: c.colour, width: 5 },
          hovertemplate: c.name + '<br>t = %{customdata:.2f} s<br>x = %{y:.3f} m<br>y = %{x:.3f} m<br>altitude = %{z:.3f} m<extra></extra>' });
      });
      traces.push({ type: 'scatter3d', mode: 'markers+text', name: 'start', x: [data.start[1]], y: [data.start[0]],
        z: [-data.start[2]], text: ['start'], textposition: 'top center',
        marker: { size: 6, color: 'black', symbol: 'circle' } });
      traces.push({ type: 'scatter3d', mode: 'markers+text', name: 'goal', x: [data.goal[1]], y: [data.goal[0]],
        z: [-data.goal[2]], text: ['goal'], textposition: 'top center',
        marker: { size: 6, color: 'black', symbol: 'diamond' } });
      var lo = data.view.lo, hi = data.view.hi;
      var layout = {
        margin: { l: 0, r: 0, t: 30, b: 0 },
        title: { text: 'Trajectories and obstacles (drag to rotate, scroll to zoom)', font: { size: 14 } },
        legend: { x: 0.01, y: 0.98, bgcolor: 'rgba(255,255,255,0.8)' },
        scene: {
          aspectmode: 'data',
          // As Fig. 2: the axes are (y, x, altitude -z), which is right-handed for z down.
          xaxis: { title: { text: 'y [m]' }, range: [lo[1], hi[1]] },
          yaxis: { title: { text: 'x [m]' }, range: [lo[0], hi[0]] },
          zaxis: { title: { text: 'altitude -z [m]' }, range: [-hi[2], -lo[2]] },
          camera: { eye: { x: 1.45, y: -1.45, z: 0.95 } }
        }
      };
      jobs.push(Plotly.newPlot(el3, traces, layout, { responsive: true, displaylogo: false }));
    }
    // ---- Table I chart ----
    var elb = document.getElementById('plotbar');
    var names = data.cases.map(function (c) { return c.name; });
    var bars = [{ type: 'bar', name: 'awquad', x: names, y: data.cases.map(function (c) { return c.distance; }),
      marker: { color: data.cases.map(function (c) { return c.colour; }) } }];
    if (data.cases.some(function (c) { return c.paper !== null; }))
      bars.push({ type: 'bar', name: 'paper (Table I)', x: names, y: data.cases.map(function (c) { return c.paper; }),
        marker: { color: '#bbbbbb' } });
    jobs.push(Plotly.newPlot(elb, bars, { barmode: 'group', margin: { t: 30, r: 10 },
      title: { text: 'Distance travelled [m]', font: { size: 14 } }, yaxis: { title: { text: 'm' } } },
      { responsive: true, displaylogo: false }));
  }
  // ---- Playback ----
  (function () {
    var pb = data.playback, sel = document.getElementById('pb-case');
    var slider = document.getElementById('pb-slider'), play = document.getElementById('pb-play');
    var speed = document.getElementById('pb-speed'), timeEl = document.getElementById('pb-time');
    var info = document.getElementById('pb-info'), scene = document.getElementById('pb-scene');
    var bars = document.getElementById('pb-rotors');
    if (!pb || !pb.n || !sel) return;
    var usable = [];
    data.cases.forEach(function (c, i) {
      if (pb.cases[i] && pb.cases[i].p.length) {
        usable.push(i);
        var o = document.createElement('option');
        o.value = String(i);
        o.textContent = c.name;  // textContent: the name is never parsed as HTML
        sel.appendChild(o);
      }
    });
    if (!usable.length) return;
    slider.max = String(pb.n - 1);
    var ci = usable[usable.length - 1], frame = 0, playing = false, last = null, simT = 0;
    sel.value = String(ci);
    var hasScene = webgl() && typeof Plotly !== 'undefined';
    var iTrail = 0, iArms = 0, iRotors = 0, iSensed = 0;
    function glyph(k) {
      var c = pb.cases[ci], f = Math.min(k, c.p.length - 1), p = c.p[f], r = c.r[f], g = pb.glyph_scale;
      var pt = function (m) { return [p[0] + g * r[3 * m], p[1] + g * r[3 * m + 1], p[2] + g * r[3 * m + 2]]; };
      var q = [pt(0), pt(1), pt(2), pt(3)];
      // Arms: rotor 1 to 3 and 2 to 4 through the centre. Plot axes: (y, x, -z).
      var seq = [q[0], p, q[2], null, q[1], p, q[3]];
      return {
        arms: { x: seq.map(function (v) { return v ? v[1] : null; }), y: seq.map(function (v) { return v ? v[0] : null; }),
          z: seq.map(function (v) { return v ? -v[2] : null; }) },
        rotors: { x: q.map(function (v) { return v[1]; }), y: q.map(function (v) { return v[0]; }), z: q.map(function (v) { return -v[2]; }) },
        p: p, w: c.w[f], clearance: c.clearance[f], sensed: sensedAt(c.s[f])
      };
    }
    // The range sensor's hits at a frame, flattened x, y, z in W, as plot axes (y, x, -z).
    function sensedAt(s) {
      var o = { x: [], y: [], z: [] };
      for (var m = 0; m + 2 < s.length; m += 3) { o.x.push(s[m + 1]); o.y.push(s[m]); o.z.push(-s[m + 2]); }
      return o;
    }
    function trail(k) {
      var c = pb.cases[ci], f = Math.min(k, c.p.length - 1), xs = [], ys = [], zs = [];
      for (var i = 0; i <= f; ++i) { xs.push(c.p[i][1]); ys.push(c.p[i][0]); zs.push(-c.p[i][2]); }
      return { x: xs, y: ys, z: zs };
    }
    function render() {
      var g = glyph(frame), tr = trail(frame);
      timeEl.textContent = 't = ' + (frame * pb.dt).toFixed(2) + ' s';
      scene.setAttribute('data-vehicle', g.p.map(function (v) { return v.toFixed(4); }).join(','));
      scene.setAttribute('data-frame', String(frame));
      scene.setAttribute('data-sensed', String(g.sensed.x.length));
      info.textContent = 'position (x, y, z) = (' + g.p.map(function (v) { return v.toFixed(3); }).join(', ') +
        ') m; clearance to the nearest obstacle ' + (g.clearance === null ? '–' : g.clearance.toFixed(3) + ' m') +
        '; ' + g.sensed.x.length + ' sensed point' + (g.sensed.x.length === 1 ? '' : 's') +
        '; rotor speeds ' + g.w.map(function (v) { return v.toFixed(0); }).join(', ') + ' rad/s.';
      if (hasScene && scene.data) {
        Plotly.restyle(scene, { x: [tr.x, g.arms.x, g.rotors.x, g.sensed.x], y: [tr.y, g.arms.y, g.rotors.y, g.sensed.y],
          z: [tr.z, g.arms.z, g.rotors.z, g.sensed.z] }, [iTrail, iArms, iRotors, iSensed]);
      }
      if (bars.data) Plotly.restyle(bars, { y: [g.w] }, [0]);
    }
    function setFrame(k) {
      frame = Math.max(0, Math.min(pb.n - 1, k | 0));
      slider.value = String(frame);
      simT = frame * pb.dt;
      render();
    }
    function tick(now) {
      if (!playing) return;
      if (last !== null) simT += (now - last) / 1000 * Number(speed.value);
      last = now;
      var k = Math.floor(simT / pb.dt + 1e-9);
      if (k >= pb.n - 1) { setFrame(pb.n - 1); setPlaying(false); return; }
      if (k !== frame) setFrame(k);
      requestAnimationFrame(tick);
    }
    function setPlaying(on) {
      playing = on;
      play.textContent = on ? 'Pause' : 'Play';
      last = null;
      if (on) {
        if (frame >= pb.n - 1) setFrame(0);
        simT = frame * pb.dt;
        requestAnimationFrame(tick);
      }
    }
    slider.addEventListener('input', function () { setPlaying(false); setFrame(Number(slider.value)); });
    play.addEventListener('click', function () { setPlaying(!playing); });
    sel.addEventListener('change', function () {
      ci = Number(sel.value);
      if (hasScene) Plotly.restyle(scene, { 'line.color': [data.cases[ci].colour] }, [iTrail]);
      render();
    });
    window.awquadPlayback = { setFrame: setFrame, frame: function () { return frame; } };
    if (typeof Plotly === 'undefined') return;
    var rotorColours = data.rotorColours;
    var g0 = glyph(0), t0 = trail(0);
    if (hasScene) {
      var traces = [];
      data.obstacles.forEach(function (o, n) {
        traces.push({ type: 'mesh3d', x: o.y, y: o.x, z: alt(o.z), i: o.i, j: o.j, k: o.k, color: '#8a9099',
          opacity: 0.3, flatshading: true, name: 'obstacles', showlegend: n === 0, hoverinfo: 'skip' });
      });
      data.cases.forEach(function (c) {
        if (!c.t.length) return;
        traces.push({ type: 'scatter3d', mode: 'lines', name: c.name, x: c.y, y: c.x, z: alt(c.z),
          line: { color: '#c8c8c8', width: 2 }, hoverinfo: 'skip', showlegend: false });
      });
      iTrail = traces.length;
      traces.push({ type: 'scatter3d', mode: 'lines', name: 'flown so far', x: t0.x, y: t0.y, z: t0.z,
        line: { color: data.cases[ci].colour, width: 5 }, hoverinfo: 'skip' });
      iArms = traces.length;
      traces.push({ type: 'scatter3d', mode: 'lines', name: 'vehicle', x: g0.arms.x, y: g0.arms.y, z: g0.arms.z,
        line: { color: 'black', width: 6 }, hoverinfo: 'skip' });
      iRotors = traces.length;
      traces.push({ type: 'scatter3d', mode: 'markers', name: 'rotors 1-4', x: g0.rotors.x, y: g0.rotors.y,
        z: g0.rotors.z, marker: { size: 5, color: rotorColours }, hoverinfo: 'skip', showlegend: false });
      iSensed = traces.length;
      traces.push({ type: 'scatter3d', mode: 'markers', name: 'sensed points', x: g0.sensed.x, y: g0.sensed.y,
        z: g0.sensed.z, marker: { size: 3, color: '#d35400' }, hoverinfo: 'skip' });
      var lo = data.view.lo, hi = data.view.hi;
      jobs.push(Plotly.newPlot(scene, traces, {
        margin: { l: 0, r: 0, t: 10, b: 0 }, uirevision: 'keep', showlegend: true,
        legend: { x: 0.01, y: 0.98, bgcolor: 'rgba(255,255,255,0.8)' },
        scene: { aspectmode: 'data', uirevision: 'keep',
          xaxis: { title: { text: 'y [m]' }, range: [lo[1], hi[1]] },
          yaxis: { title: { text: 'x [m]' }, range: [lo[0], hi[0]] },
          zaxis: { title: { text: 'altitude -z [m]' }, range: [-hi[2], -lo[2]] },
          camera: { eye: { x: 1.45, y: -1.45, z: 0.95 } } }
      }, { responsive: true, displaylogo: false }));
    } else {
      scene.innerHTML = '<p class="warn">This browser has no WebGL: the playback shows the rotor speeds and the numbers only.</p>';
      scene.style.height = 'auto';
    }
    jobs.push(Plotly.newPlot(bars, [{ type: 'bar', x: ['ω1', 'ω2', 'ω3', 'ω4'], y: g0.w, marker: { color: rotorColours } }], {
      margin: { l: 50, r: 10, t: 30, b: 30 }, title: { text: 'Rotor speeds [rad/s]', font: { size: 14 } },
      yaxis: { range: [0, 1.15 * pb.wmax], title: { text: 'rad/s' } },
      shapes: [{ type: 'line', xref: 'paper', x0: 0, x1: 1, y0: pb.wmax, y1: pb.wmax, line: { dash: 'dash', color: 'black', width: 1 } }],
      annotations: [{ xref: 'paper', x: 1, y: pb.wmax, text: 'ω_max', showarrow: false, xanchor: 'right', yanchor: 'bottom' }]
    }, { responsive: true, displaylogo: false }));
    Promise.all(jobs.slice()).then(function () { render(); });
  })();
  Promise.all(jobs).then(finish, function (e) {
    window.awquadErrors.push('plot failed: ' + (e && e.message ? e.message : String(e)));
    finish();
  });
})();
)JS";

std::string safe_script(const std::string& js) {
  // A literal "</script" would end the element early.
  std::string out;
  out.reserve(js.size());
  for (std::size_t i = 0; i < js.size(); ++i) {
    if (js[i] == '<' && js.compare(i + 1, 7, "/script") == 0) {
      out += "<\\/";
      ++i;
      continue;
    }
    out += js[i];
  }
  return out;
}

std::string dl_row(const std::string& k, const std::string& v) {
  return "<dt>" + html_escape(k) + "</dt><dd>" + html_escape(v) + "</dd>\n";
}

std::string fmt3(const Vec3& v) { return fmt::format("({}, {}, {})", v.x(), v.y(), v.z()); }

std::string comparison_table(const std::vector<sim::RunResult>& runs) {
  std::string s =
      "<table class=\"compare\"><thead><tr><th>case</th><th class=\"num\">awquad [m]</th>"
      "<th class=\"num\">paper [m]</th><th class=\"num\">awquad − paper [m]</th>"
      "<th class=\"num\">awquad / paper</th><th>outcome</th></tr></thead><tbody>\n";
  for (const auto& r : runs) {
    const auto& p = r.case_spec.paper_distance_m;
    const double d = r.metrics.distance_m;
    s += fmt::format(
        "<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>"
        "<td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>\n",
        html_escape(r.case_spec.name), table_fixed(d, 4), p ? table_fixed(*p, 4) : "–",
        p ? table_fixed(d - *p, 4, true) : "–", p && *p != 0.0 ? table_fixed(d / *p, 3) : "–",
        html_escape(sim::to_string(r.metrics.outcome)));
  }
  return s + "</tbody></table>\n";
}

std::vector<std::string> split_row(const std::string& line) {
  std::vector<std::string> cells;
  std::string l = line;
  auto trim = [](std::string x) {
    const auto a = x.find_first_not_of(" \t");
    const auto b = x.find_last_not_of(" \t\r");
    return a == std::string::npos ? std::string() : x.substr(a, b - a + 1);
  };
  l = trim(l);
  if (!l.empty() && l.front() == '|') l.erase(0, 1);
  if (!l.empty() && l.back() == '|') l.pop_back();
  std::stringstream ss(l);
  for (std::string c; std::getline(ss, c, '|');) cells.push_back(trim(c));
  return cells;
}

}  // namespace

std::string html_escape(const std::string& s) { return io::html_text(s); }

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                       (static_cast<unsigned char>(in[i + 1]) << 8) | static_cast<unsigned char>(in[i + 2]);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string markdown_to_html(const std::string& md) {
  std::istringstream in(md);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::string out;
  for (std::size_t i = 0; i < lines.size();) {
    const std::string& l = lines[i];
    if (l.find_first_not_of(" \t\r") == std::string::npos) {
      ++i;
      continue;
    }
    if (l.rfind("#", 0) == 0) {
      const auto n = l.find_first_not_of('#');
      const std::size_t level = std::min<std::size_t>(6, std::max<std::size_t>(3, n + 1));
      out += fmt::format("<h{0}>{1}</h{0}>\n", level,
                         html_escape(l.substr(l.find_first_not_of("# ") == std::string::npos ? l.size() : l.find_first_not_of("# "))));
      ++i;
      continue;
    }
    if (l.find_first_not_of(" \t") != std::string::npos && l[l.find_first_not_of(" \t")] == '|') {
      std::vector<std::vector<std::string>> rows;
      while (i < lines.size() && !lines[i].empty() && lines[i][lines[i].find_first_not_of(" \t")] == '|')
        rows.push_back(split_row(lines[i++]));
      std::vector<bool> right;
      std::size_t body = 1;
      if (rows.size() >= 2 && !rows[1].empty() && rows[1][0].find("---") != std::string::npos) {
        for (const auto& c : rows[1]) right.push_back(!c.empty() && c.back() == ':');
        body = 2;
      }
      auto cls = [&](std::size_t c) { return c < right.size() && right[c] ? " class=\"num\"" : ""; };
      out += "<div class=\"scroll\"><table class=\"tableI\"><thead><tr>";
      for (std::size_t c = 0; c < rows[0].size(); ++c)
        out += fmt::format("<th{}>{}</th>", cls(c), html_escape(rows[0][c]));
      out += "</tr></thead><tbody>\n";
      for (std::size_t r = body; r < rows.size(); ++r) {
        out += "<tr>";
        for (std::size_t c = 0; c < rows[r].size(); ++c)
          out += fmt::format("<td{}>{}</td>", cls(c), html_escape(rows[r][c]));
        out += "</tr>\n";
      }
      out += "</tbody></table></div>\n";
      continue;
    }
    std::string para;
    while (i < lines.size() && lines[i].find_first_not_of(" \t\r") != std::string::npos &&
           lines[i][0] != '|' && lines[i][0] != '#')
      para += (para.empty() ? "" : " ") + lines[i++];
    out += "<p class=\"note\">" + html_escape(para) + "</p>\n";
  }
  return out;
}

std::string build_html(const HtmlInput& in) {
  const sim::Scenario& sc = *in.scenario;
  const auto& runs = *in.runs;
  std::string h;
  h.reserve(in.plotly_js.size() + (1 << 22));
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  h += "<meta name=\"generator\" content=\"awquad " AWQUAD_VERSION "\">\n";
  h += "<title>awquad report: " + html_escape(sc.name) + "</title>\n";
  h += std::string("<script>") + kErrorCollector + "</script>\n";
  h += std::string("<style>") + kStyle + "</style>\n</head>\n<body>\n";

  h += "<header><h1>awquad report: scenario " + html_escape(sc.name) + "</h1>\n";
  if (!sc.description.empty()) h += "<p>" + html_escape(sc.description) + "</p>\n";
  h += "<p>Anti-windup guidance and control of quadrotors (Shahbazzadeh &amp; Richards), "
       "simulated by awquad " AWQUAD_VERSION ". This file is self-contained and works offline.</p>\n";
  for (const auto& n : in.notes) h += "<p class=\"warn\">" + html_escape(n) + "</p>\n";
  h += "<p id=\"report-status\"></p>\n</header>\n";
  const bool paper = io::compares_with_paper(runs);  // else no "Table I", no paper column
  h += std::string("<nav><a href=\"#table\">") + (paper ? "Table I" : "Results") +
       "</a><a href=\"#settings\">Settings</a>"
       "<a href=\"#view3d\">3D view</a><a href=\"#playback\">Playback</a><a href=\"#figures\">Figures</a></nav>\n<main>\n";

  // Table I
  h += "<section id=\"table\"><h2>Results</h2>\n";
  h += markdown_to_html(in.table_md);
  if (paper) h += "<h3>awquad beside the paper</h3>\n" + comparison_table(runs);
  h += "<div id=\"plotbar\" class=\"plotbar\"></div>\n</section>\n";

  // Settings
  h += "<section id=\"settings\"><h2>Run settings</h2>\n<dl class=\"kv\">\n";
  h += dl_row("controller", io::settings_line(sc));
  h += dl_row("vehicle", fmt::format("m = {} kg, ω_max = {} rad/s, k = {}, b = {}, l = {} m",
                                     sc.vehicle.mass_kg, sc.vehicle.rotor_speed_max,
                                     sc.vehicle.thrust_coeff, sc.vehicle.drag_coeff,
                                     sc.vehicle.arm_length_m));
  h += dl_row("wind", sc.wind.enabled
                          ? fmt::format("{} N at azimuth {}°, elevation {}°, for {} s ≤ t < {} s",
                                        sc.wind.magnitude_N, sc.wind.azimuth_deg,
                                        sc.wind.elevation_deg, sc.wind.t_start_s, sc.wind.t_end_s)
                          : std::string("off"));
  h += dl_row("mission", "start " + fmt3(sc.start_W) + " m, goal " + fmt3(sc.goal_W) +
                             " m (W, z down)");
  h += dl_row("simulation", fmt::format("duration {} s, dt {} s, control {} Hz, arrival radius {} m, "
                                        "collision radius {} m",
                                        sc.simulation.duration_s, sc.simulation.dt_s,
                                        sc.simulation.control_rate_hz, sc.simulation.arrival_radius_m,
                                        sc.simulation.collision_radius_m));
  std::string obs;
  for (const auto& o : sc.obstacles) obs += (obs.empty() ? "" : "; ") + world::describe(o);
  h += dl_row("obstacles", obs.empty() ? "none" : obs);
  std::string cases;
  for (const auto& r : runs)
    cases += (cases.empty() ? "" : "; ") +
             fmt::format("{} (saturation {}, AWC {})", r.case_spec.name,
                         r.case_spec.saturation ? "on" : "off", io::awc_applied_text(r));
  h += dl_row("cases", cases);
  h += "</dl>\n";
  if (!in.scenario_toml.empty())
    h += "<details><summary>The resolved scenario (scenario.toml)</summary><pre>" +
         html_escape(in.scenario_toml) + "</pre></details>\n";
  h += "</section>\n";

  // 3D
  h += "<section id=\"view3d\"><h2>Trajectories and obstacles (interactive)</h2>\n"
       "<p class=\"note\">Altitude is −z (the world frame is z down). As in Fig. 2 the horizontal "
       "axes are y and x, so that the scene is not mirrored (seen from above, x points up and y "
       "right). Drag to rotate, scroll to zoom, click a legend entry to hide a case; hover a path "
       "for the time.</p>\n"
       "<div id=\"plot3d\" class=\"plot3d\"></div>\n</section>\n";

  // Playback
  h += "<section id=\"playback\"><h2>Playback</h2>\n"
       "<p class=\"note\">The flight replayed: drag the slider or press Play. The black cross is the "
       "vehicle (its arms turned by the attitude, drawn larger than life; rotors 1-4 coloured as "
       "the bars), the coloured line the path flown so far, the orange dots the points the range "
       "sensor senses at that time (its rays cast again from the traced pose against the "
       "obstacles; the trace holds the pose, not the points). The line below the bars gives their "
       "number and the distance to the nearest obstacle (the clearance).</p>\n"
       "<div class=\"pb-controls\"><label>case <select id=\"pb-case\"></select></label>"
       "<button id=\"pb-play\" type=\"button\">Play</button>"
       "<input id=\"pb-slider\" type=\"range\" min=\"0\" max=\"0\" step=\"1\" value=\"0\" "
       "aria-label=\"time\"><span id=\"pb-time\">t = 0.00 s</span>"
       "<label>speed <select id=\"pb-speed\"><option value=\"0.5\">0.5×</option>"
       "<option value=\"1\" selected>1×</option><option value=\"2\">2×</option>"
       "<option value=\"5\">5×</option></select></label></div>\n"
       "<div class=\"pb-grid\"><div id=\"pb-scene\" class=\"pb-scene\"></div>"
       "<div><div id=\"pb-rotors\" class=\"pb-rotors\"></div><p id=\"pb-info\" class=\"note\"></p></div></div>\n"
       "</section>\n";

  // Figures
  h += "<section id=\"figures\"><h2>Figures</h2>\n";
  if (in.figures.empty())
    h += "<p class=\"warn\">No figures: they were not rendered (run with gnuplot installed, or "
         "<code>awquad report DIR --figures</code>).</p>\n";
  h += "<p class=\"note\">Each figure is also in " + html_escape(in.fig_href) +
       "/ as PNG, SVG and PDF, with the gnuplot script (.gp) and data (.dat) that made it "
       "(docs/report.md).</p>\n<div class=\"figures\">\n";
  std::uint64_t inlined_bytes = 0;  // bounds report.html (kMaxReportHtmlBytes)
  for (const auto& f : in.figures) {
    const std::string base = in.fig_dir + "/" + f.stem;
    std::string img;
    if (std::string svg = read_file(base + ".svg"); !svg.empty())
      img = "data:image/svg+xml;base64," + base64(svg);
    else if (std::string png = read_file(base + ".png"); !png.empty())
      img = "data:image/png;base64," + base64(png);
    else
      continue;
    inlined_bytes += img.size();
    if (inlined_bytes + in.plotly_js.size() > kMaxReportHtmlBytes)
      throw io::OutputError(fmt::format(
          "report.html would be larger than {} MiB with the figures of {}: remove figures from "
          "{}/index.tsv, or rerun `awquad report DIR --figures`",
          kMaxReportHtmlBytes >> 20, in.fig_dir, in.fig_dir));
    std::string links;
    for (const char* ext : {"png", "svg", "pdf", "gp"})
      if (std::filesystem::exists(base + "." + ext))
        links += fmt::format("<a href=\"{}/{}.{}\">{}</a>", html_escape(in.fig_href),
                             html_escape(f.stem), ext, ext == std::string("gp") ? "script" : ext);
    h += fmt::format(
        "<figure id=\"fig-{0}\"><img alt=\"{1}\" src=\"{2}\"><figcaption><strong>{1}</strong>. {3}"
        "<br><span class=\"links\">{4}</span></figcaption></figure>\n",
        html_escape(f.stem), html_escape(f.title), img, html_escape(f.caption), links);
  }
  h += "</div>\n</section>\n";
  h += "<footer class=\"note\">Interactive plots: plotly.js (MIT licence), inlined.</footer>\n</main>\n";

  h += "<script type=\"application/json\" id=\"awquad-data\">" + data_json(in) + "</script>\n";
  h += "<script>\n" + safe_script(in.plotly_js) + "\n</script>\n";
  h += std::string("<script>") + kPageScript + "</script>\n</body>\n</html>\n";
  if (h.size() > kMaxReportHtmlBytes)
    throw io::OutputError(
        fmt::format("report.html would be {} bytes, more than the limit of {} MiB", h.size(),
                    kMaxReportHtmlBytes >> 20));
  return h;
}

}  // namespace awquad::report
