(function () {
"use strict";
var T0 = performance.now(), D = window.MSC_DATA, ARGS = {};
/* the fragment: #selftest, #up=x|y|z, #select=K,V, joined by & */
location.hash.slice(1).split("&").forEach(function (kv) {
  var i = kv.indexOf("=");
  if (kv) ARGS[i < 0 ? kv : kv.slice(0, i)] = i < 0 ? "" : kv.slice(i + 1);
});
var SELFTEST = "selftest" in ARGS;
var BG = [0.97, 0.97, 0.97];
var statusEl = document.getElementById("status");
window.onerror = function (msg) {
  if (SELFTEST && document.title.indexOf("SELFTEST") !== 0)
    document.title = "SELFTEST FAIL exception: " + msg;
};

function say(text, bad) {
  statusEl.textContent = text;
  statusEl.className = bad ? "bad" : "";
}
function stop(why) {
  say(why, true);
  if (SELFTEST)
    document.title = "SELFTEST FAIL " + why;
  throw new Error(why);
}

/* An embedded array {t: "u8"|"u16"|"u32", n: count, b: base64 little-endian}
 * as a typed array of n values, each checked to be below limit (if given). */
function arr(a, n, limit) {
  if (!a || a.n !== n)
    stop("embedded data: an array of the wrong length");
  var bin = atob(a.b), w = a.t === "u8" ? 1 : a.t === "u16" ? 2 : 4;
  if (bin.length !== n * w)
    stop("embedded data: an array of the wrong size");
  var out = w === 1 ? new Uint8Array(n) : w === 2 ? new Uint16Array(n) : new Uint32Array(n);
  for (var i = 0, j = 0; i < n; i++, j += w) {
    var v = bin.charCodeAt(j);
    if (w > 1) v |= bin.charCodeAt(j + 1) << 8;
    if (w > 2) v = (v | bin.charCodeAt(j + 2) << 16 | bin.charCodeAt(j + 3) << 24) >>> 0;
    if (limit !== undefined && v >= limit)
      stop("embedded data: an index out of range");
    out[i] = v;
  }
  return out;
}

var M = D.shapes.length, NU = D.nu;
var shapes = D.shapes.map(function (s) {
  var nd = s.shown, q = arr(s.pos, 3 * nd), tri = arr(s.tri, 3 * s.triangles, nd);
  var sh = {
    name: s.name, nv: s.vertices, nf: s.faces, nd: nd, nt: s.triangles,
    rgb: arr(s.rgb, 3 * nd), tri: tri,
    orig: s.orig ? arr(s.orig, nd, s.vertices) : null,
    cluster: s.cluster ? arr(s.cluster, s.vertices, nd) : null,
    to0: arr(s.to0, nd, NU), img: arr(s.img, NU, s.vertices),
    p: new Float32Array(3 * nd), n: new Float32Array(3 * nd)
  };
  if (!sh.orig && nd !== s.vertices)
    stop("embedded data: shape without its vertex ids");
  var c = [], r = 0, k, i;
  for (k = 0; k < 3; k++) {
    c[k] = (s.lo[k] + s.hi[k]) / 2;
    r += (s.hi[k] - s.lo[k]) * (s.hi[k] - s.lo[k]);
  }
  for (i = 0; i < 3 * nd; i++) {
    k = i % 3;
    sh.p[i] = s.lo[k] + (s.hi[k] - s.lo[k]) * q[i] / 65535 - c[k];
  }
  for (r = 0, i = 0; i < 3 * nd; i += 3) /* fits the cell whatever the rotation */
    r = Math.max(r, Math.hypot(sh.p[i], sh.p[i + 1], sh.p[i + 2]));
  for (r = r || 1, i = 0; i < 3 * nd; i++)
    sh.p[i] /= r;
  var P = sh.p, N = sh.n;
  for (i = 0; i < tri.length; i += 3) {
    var a = 3 * tri[i], b = 3 * tri[i + 1], e = 3 * tri[i + 2];
    var ux = P[b] - P[a], uy = P[b + 1] - P[a + 1], uz = P[b + 2] - P[a + 2];
    var vx = P[e] - P[a], vy = P[e + 1] - P[a + 1], vz = P[e + 2] - P[a + 2];
    var nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    [a, b, e].forEach(function (o) { N[o] += nx; N[o + 1] += ny; N[o + 2] += nz; });
  }
  for (i = 0; i < 3 * nd; i += 3) {
    var l = Math.hypot(N[i], N[i + 1], N[i + 2]);
    if (l > 0) { N[i] /= l; N[i + 1] /= l; N[i + 2] /= l; } else N[i + 2] = 1;
  }
  return sh;
});
function origOf(k, d) { return shapes[k].orig ? shapes[k].orig[d] : d; }
function shownOf(l, w) { return shapes[l].cluster ? shapes[l].cluster[w] : w; }
function pairIndex(a, b) {
  if (a > b) { var t = a; a = b; b = t; }
  return a * (2 * M - a - 1) / 2 + (b - a - 1);
}

/* ---- the header ---- */
function text(id, s) { document.getElementById(id).textContent = s; }
text("job", "msc view \u2014 job " + D.job + (D.name ? " \u201c" + D.name + "\u201d" : "") +
     " \u2014 " + M + " shapes");
text("params", "variant " + D.params.variant + ", method " + D.params.method +
     ", " + D.params.extremities + " extremities, " + D.params.samples +
     " samples; D = " + D.distortion.toPrecision(4) + ". Shape 0 is coloured by position, " +
     "every other shape through its per-vertex map to shape 0.");
var flips = [], flipsOf = shapes.map(function () { return []; });
for (var a = 0; a < M; a++)
  for (var b = a + 1; b < M; b++) {
    var pi = pairIndex(a, b);
    if (D.pairs.flip[pi]) {
      var po = D.pairs.orientation[pi];
      flips.push(a + "\u2013" + b + " (" + (po === null ? "?" : po.toFixed(3)) + ")");
      flipsOf[a].push(b);
      flipsOf[b].push(a);
    }
  }
var fl = document.getElementById("flips");
fl.textContent = flips.length ? "Suspected flips (orientation < 0.5), " + flips.length +
    " pairs: " + flips.join(", ") : "Suspected flips (orientation < 0.5): none";
fl.className = flips.length ? "bad" : "";

/* ---- WebGL ---- */
var canvas = document.getElementById("gl"), grid = document.getElementById("grid");
var gl = canvas.getContext("webgl", {antialias: true, preserveDrawingBuffer: true});
if (!gl)
  stop("this browser gives no WebGL context, so the shapes cannot be drawn");
var bigIndex = shapes.some(function (s) { return s.nd > 65535; });
if (bigIndex && !gl.getExtension("OES_element_index_uint"))
  stop("WebGL without 32-bit indices (OES_element_index_uint); use --max-triangles");

function program(vs, fs) {
  function sh(type, src) {
    var s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS))
      stop("shader: " + gl.getShaderInfoLog(s));
    return s;
  }
  var p = gl.createProgram();
  gl.attachShader(p, sh(gl.VERTEX_SHADER, vs));
  gl.attachShader(p, sh(gl.FRAGMENT_SHADER, fs));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS))
    stop("shader link: " + gl.getProgramInfoLog(p));
  return p;
}
var meshProg = program(
  "attribute vec3 p; attribute vec3 n; attribute vec3 c;\n" +
  "uniform mat3 R; uniform float zoom; varying vec3 vc;\n" +
  "void main() {\n" +
  "  vec3 q = R * p; vec3 m = R * n;\n" +
  "  vc = c * (0.3 + 0.7 * abs(m.z));\n" +
  "  gl_Position = vec4(0.9 * zoom * q.xy, -0.5 * q.z, 1.0);\n" +
  "}\n",
  "precision mediump float; varying vec3 vc;\n" +
  "void main() { gl_FragColor = vec4(vc, 1.0); }\n");
var markProg = program(
  "attribute vec3 p; uniform mat3 R; uniform float zoom; uniform vec3 at; uniform float size;\n" +
  "void main() {\n" +
  "  vec3 q = R * (at + p);\n" +
  "  gl_Position = vec4(0.9 * zoom * q.xy, -0.5 * q.z - 0.03, 1.0); gl_PointSize = size;\n" +
  "}\n",
  /* hollow: a ring, drawn over everything; filled: drawn where visible */
  "precision mediump float; uniform float hollow;\n" +
  "void main() {\n" +
  "  vec2 d = 2.0 * gl_PointCoord - 1.0; float r = dot(d, d);\n" +
  "  if (r > 1.0 || (hollow > 0.5 && r < 0.25)) discard;\n" +
  "  gl_FragColor = r < (hollow > 0.5 ? 0.55 : 0.45) ? vec4(1.0, 0.0, 1.0, 1.0) : vec4(0.0, 0.0, 0.0, 1.0);\n" +
  "}\n");
function loc(p, names) {
  var o = {};
  names.forEach(function (n) {
    o[n] = gl.getAttribLocation(p, n);
    if (o[n] < 0) o[n] = gl.getUniformLocation(p, n);
  });
  return o;
}
var ML = loc(meshProg, ["p", "n", "c", "R", "zoom"]);
var KL = loc(markProg, ["p", "R", "zoom", "at", "size", "hollow"]);
function buffer(target, data) {
  var b = gl.createBuffer();
  gl.bindBuffer(target, b);
  gl.bufferData(target, data, gl.STATIC_DRAW);
  return b;
}
shapes.forEach(function (s) {
  s.bp = buffer(gl.ARRAY_BUFFER, s.p);
  s.bn = buffer(gl.ARRAY_BUFFER, s.n);
  s.bc = buffer(gl.ARRAY_BUFFER, s.rgb);
  s.bi = buffer(gl.ELEMENT_ARRAY_BUFFER, bigIndex ? new Uint32Array(s.tri) : new Uint16Array(s.tri));
});
var pointBuf = buffer(gl.ARRAY_BUFFER, new Float32Array([0, 0, 0]));

/* ---- camera: one rotation and zoom for every shape ---- */
var R, zoom = 1; /* R row-major: view = R model; the view looks along -z */
var UP = {x: [0, -1, 0, 1, 0, 0, 0, 0, 1], y: [1, 0, 0, 0, 1, 0, 0, 0, 1],
          z: [-1, 0, 0, 0, 0, 1, 0, 1, 0]}; /* that axis up, facing +z, +z, +y */
var up = UP[ARGS.up] ? ARGS.up : "y";
function mul(A, B) {
  var C = [];
  for (var i = 0; i < 3; i++)
    for (var j = 0; j < 3; j++)
      C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
  return C;
}
function orthonormalize(A) {
  var x = A.slice(0, 3), y = A.slice(3, 6), l = Math.hypot(x[0], x[1], x[2]), d, k;
  for (k = 0; k < 3; k++) x[k] /= l;
  d = x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
  for (k = 0; k < 3; k++) y[k] -= d * x[k];
  l = Math.hypot(y[0], y[1], y[2]);
  for (k = 0; k < 3; k++) y[k] /= l;
  return x.concat(y, [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]]);
}
function rotateBy(dx, dy) {
  var a = dx * 0.01, b = dy * 0.01, ca = Math.cos(a), sa = Math.sin(a), cb = Math.cos(b), sb = Math.sin(b);
  var Ry = [ca, 0, sa, 0, 1, 0, -sa, 0, ca], Rx = [1, 0, 0, 0, cb, -sb, 0, sb, cb];
  R = orthonormalize(mul(Rx, mul(Ry, R)));
  redraw();
}
function zoomBy(wheel) {
  zoom = Math.min(20, Math.max(0.2, zoom * Math.exp(-wheel * 0.0015)));
  redraw();
}
/* the front view with `axis` up, turned a little to show depth */
function resetView(axis) {
  up = axis;
  zoom = 1;
  R = UP[axis];
  rotateBy(-35, 18);
  document.querySelectorAll("#views button").forEach(function (b) {
    b.className = b.textContent === axis + " up" ? "on" : "";
  });
}
function Rgl() { return new Float32Array([R[0], R[3], R[6], R[1], R[4], R[7], R[2], R[5], R[8]]); }

/* ---- layout: square cells in a grid, a label over each ---- */
var cols = 1, rows = 1, cell = 100, dpr = 1, cellDev = 100, labels = [];
shapes.forEach(function (s, k) {
  var el = document.createElement("div"), name = document.createElement("span");
  var info = document.createElement("span"), flip = document.createElement("span");
  el.className = "lab";
  name.textContent = "#" + k + " " + s.name;
  name.title = s.nv + " vertices, " + s.nf + " faces; shown: " + s.nd + " vertices, " +
               s.nt + " triangles";
  el.appendChild(name);
  el.appendChild(document.createElement("br"));
  el.appendChild(info);
  if (flipsOf[k].length) {
    flip.className = "bad";
    flip.textContent = "flip? with " + flipsOf[k].join(", ");
    el.appendChild(document.createElement("br"));
    el.appendChild(flip);
  }
  info.style.display = "none";
  grid.appendChild(el);
  labels.push({el: el, info: info});
});
function layout() {
  var W = Math.max(200, document.documentElement.clientWidth);
  var H = Math.max(200, window.innerHeight - document.getElementById("hdr").offsetHeight - 2);
  var best = 0, bc = 1;
  for (var c = 1; c <= M; c++) {
    var s = Math.min(W / c, H / Math.ceil(M / c));
    if (s > best) { best = s; bc = c; }
  }
  if (best < 150) { bc = Math.max(1, Math.floor(W / 150)); best = W / bc; } /* scroll */
  cols = bc;
  rows = Math.ceil(M / cols);
  cell = Math.floor(best);
  grid.className = cell < 240 ? "small" : "";
  dpr = window.devicePixelRatio || 1;
  cellDev = Math.floor(cell * dpr);
  canvas.style.width = cols * cell + "px";
  canvas.style.height = rows * cell + "px";
  canvas.width = cols * cellDev;
  canvas.height = rows * cellDev;
  labels.forEach(function (lb, k) {
    var st = lb.el.style;
    st.left = (k % cols) * cell + "px";
    st.top = Math.floor(k / cols) * cell + "px";
    st.width = st.height = cell + "px";
  });
}

/* ---- drawing ---- */
var sel = null, pending = false;
function draw() {
  pending = false;
  gl.disable(gl.SCISSOR_TEST);
  gl.viewport(0, 0, canvas.width, canvas.height);
  gl.clearColor(BG[0], BG[1], BG[2], 1);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.SCISSOR_TEST);
  var Rm = Rgl();
  shapes.forEach(function (s, k) {
    var x = (k % cols) * cellDev, y = canvas.height - (Math.floor(k / cols) + 1) * cellDev;
    gl.viewport(x, y, cellDev, cellDev);
    gl.scissor(x, y, cellDev, cellDev);
    gl.enable(gl.DEPTH_TEST);
    gl.useProgram(meshProg);
    gl.uniformMatrix3fv(ML.R, false, Rm);
    gl.uniform1f(ML.zoom, zoom);
    [[s.bp, ML.p, 3, gl.FLOAT, false], [s.bn, ML.n, 3, gl.FLOAT, false],
     [s.bc, ML.c, 3, gl.UNSIGNED_BYTE, true]].forEach(function (a) {
      gl.bindBuffer(gl.ARRAY_BUFFER, a[0]);
      gl.enableVertexAttribArray(a[1]);
      gl.vertexAttribPointer(a[1], a[2], a[3], a[4], 0, 0);
    });
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, s.bi);
    gl.drawElements(gl.TRIANGLES, s.tri.length, bigIndex ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT, 0);
    [ML.p, ML.n, ML.c].forEach(function (a) { gl.disableVertexAttribArray(a); });
    if (sel && sel.marks[k] !== undefined) {
      var d = sel.marks[k];
      gl.useProgram(markProg);
      gl.uniformMatrix3fv(KL.R, false, Rm);
      gl.uniform1f(KL.zoom, zoom);
      gl.uniform3f(KL.at, s.p[3 * d], s.p[3 * d + 1], s.p[3 * d + 2]);
      gl.uniform1f(KL.size, (k === sel.k ? 18 : 14) * dpr);
      gl.bindBuffer(gl.ARRAY_BUFFER, pointBuf);
      gl.enableVertexAttribArray(KL.p);
      gl.vertexAttribPointer(KL.p, 3, gl.FLOAT, false, 0, 0);
      [0, 1].forEach(function (pass) { /* a ring even when hidden, a disc where seen */
        if (pass) gl.enable(gl.DEPTH_TEST); else gl.disable(gl.DEPTH_TEST);
        gl.uniform1f(KL.hollow, 1 - pass);
        gl.drawArrays(gl.POINTS, 0, 1);
      });
      gl.disableVertexAttribArray(KL.p);
    }
  });
}
function redraw() {
  if (!pending) {
    pending = true;
    requestAnimationFrame(draw);
  }
}

/* ---- picking: a ray through the clicked pixel, the nearest triangle it
 * hits, the vertex of that triangle nearest the hit ---- */
function pick(x, y) { /* CSS pixels from the canvas' top left */
  var col = Math.floor(x / cell), row = Math.floor(y / cell), k = row * cols + col;
  if (col < 0 || col >= cols || row < 0 || k >= M)
    return null;
  var vx = ((x - col * cell) / cell * 2 - 1) / (0.9 * zoom);
  var vy = (1 - (y - row * cell) / cell * 2) / (0.9 * zoom);
  /* view -> model is R transposed; the ray runs along -z of the view */
  var o = [R[0] * vx + R[3] * vy + R[6] * 2, R[1] * vx + R[4] * vy + R[7] * 2,
           R[2] * vx + R[5] * vy + R[8] * 2];
  var dir = [-R[6], -R[7], -R[8]];
  var s = shapes[k], P = s.p, T = s.tri, best = Infinity, bt = -1;
  for (var i = 0; i < T.length; i += 3) {
    var a = 3 * T[i], b = 3 * T[i + 1], c = 3 * T[i + 2];
    var e1 = [P[b] - P[a], P[b + 1] - P[a + 1], P[b + 2] - P[a + 2]];
    var e2 = [P[c] - P[a], P[c + 1] - P[a + 1], P[c + 2] - P[a + 2]];
    var h = [dir[1] * e2[2] - dir[2] * e2[1], dir[2] * e2[0] - dir[0] * e2[2], dir[0] * e2[1] - dir[1] * e2[0]];
    var det = e1[0] * h[0] + e1[1] * h[1] + e1[2] * h[2];
    if (Math.abs(det) < 1e-12) continue;
    var f = 1 / det, sv = [o[0] - P[a], o[1] - P[a + 1], o[2] - P[a + 2]];
    var u = f * (sv[0] * h[0] + sv[1] * h[1] + sv[2] * h[2]);
    if (u < 0 || u > 1) continue;
    var qv = [sv[1] * e1[2] - sv[2] * e1[1], sv[2] * e1[0] - sv[0] * e1[2], sv[0] * e1[1] - sv[1] * e1[0]];
    var v = f * (dir[0] * qv[0] + dir[1] * qv[1] + dir[2] * qv[2]);
    if (v < 0 || u + v > 1) continue;
    var t = f * (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]);
    if (t > 0 && t < best) { best = t; bt = i; }
  }
  if (bt < 0)
    return null;
  var hit = [o[0] + best * dir[0], o[1] + best * dir[1], o[2] + best * dir[2]], dmin = Infinity, dv = -1;
  for (var j = 0; j < 3; j++) {
    var w = 3 * T[bt + j];
    var dd = Math.hypot(P[w] - hit[0], P[w + 1] - hit[1], P[w + 2] - hit[2]);
    if (dd < dmin) { dmin = dd; dv = T[bt + j]; }
  }
  return {k: k, d: dv};
}

/* Shown vertex d of shape k: itself on k, and on every other shape l its
 * image through shape 0 (k -> 0 -> l; exact per-vertex maps when k or l is 0).
 * v: the uploaded vertex asked for (#select), which d stands for on a
 * simplified display; by default d's own. */
function select(k, d, v) {
  var s = shapes[k], i = s.to0[d], marks = [], ids = [];
  for (var l = 0; l < M; l++) {
    var w = l === k ? (v === undefined ? origOf(k, d) : v) : shapes[l].img[i];
    ids[l] = w;
    marks[l] = l === k ? d : shownOf(l, w);
  }
  sel = {k: k, d: d, v: ids[k], marks: marks, ids: ids};
  labels.forEach(function (lb, l) {
    var t;
    if (l === k) {
      t = "clicked: vertex " + ids[l];
    } else {
      var p = pairIndex(k, l), o = D.pairs.orientation[p];
      t = "vertex " + ids[l] + " \u00b7 D " + D.pairs.distortion[p].toFixed(3) +
          " \u00b7 orient. " + (o === null ? "off" : o.toFixed(3));
    }
    lb.info.textContent = t;
    lb.info.style.display = "";
    lb.el.className = "lab" + (l === k ? " sel" : "") +
                      (l !== k && D.pairs.flip[pairIndex(k, l)] ? " flip" : "");
  });
  say("Vertex " + sel.v + " of #" + k + " " + s.name + " and its images on the other " +
      (M - 1) + " shapes" + (k === 0 ? "" : " (through shape 0)") +
      ". A red border: that pair is a suspected flip.");
  redraw();
}
function unselect() {
  sel = null;
  labels.forEach(function (lb) { lb.info.style.display = "none"; lb.el.className = "lab"; });
  say(defaultStatus);
  redraw();
}
function clickAt(x, y) {
  var p = pick(x, y);
  if (p)
    select(p.k, p.d);
  return p;
}

/* ---- input ---- */
var drag = null;
function canvasXY(e) {
  var r = canvas.getBoundingClientRect();
  return [e.clientX - r.left, e.clientY - r.top];
}
canvas.addEventListener("mousedown", function (e) {
  drag = {x: e.clientX, y: e.clientY, moved: 0};
  e.preventDefault();
});
window.addEventListener("mousemove", function (e) {
  if (!drag) return;
  var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  drag.x = e.clientX;
  drag.y = e.clientY;
  drag.moved += Math.abs(dx) + Math.abs(dy);
  rotateBy(dx, dy);
});
window.addEventListener("mouseup", function (e) {
  if (drag && drag.moved < 4 && e.target === canvas) {
    var xy = canvasXY(e);
    clickAt(xy[0], xy[1]);
  }
  drag = null;
});
canvas.addEventListener("wheel", function (e) {
  e.preventDefault();
  zoomBy(e.deltaMode === 1 ? e.deltaY * 30 : e.deltaY);
}, {passive: false});
window.addEventListener("keydown", function (e) {
  if (e.key === "Escape") unselect();
  if (e.key === "r") resetView(up);
  if (UP[e.key]) resetView(e.key);
});
window.addEventListener("resize", function () { layout(); draw(); });

["x", "y", "z"].forEach(function (axis) {
  var b = document.createElement("button");
  b.textContent = axis + " up";
  b.addEventListener("click", function () { resetView(axis); });
  document.getElementById("views").appendChild(b);
});
var defaultStatus = "Drag: rotate all shapes \u00b7 wheel: zoom \u00b7 click a point: mark it " +
    "and its images on every other shape (a ring: hidden behind the surface) \u00b7 " +
    "Esc: clear \u00b7 x, y, z: front view with that axis up \u00b7 r: reset. " +
    "Hover a name for its vertex counts.";
say(defaultStatus);
layout();
resetView(up);
draw();
var loadMs = performance.now() - T0;
var m = /^(\d+),(\d+)$/.exec(ARGS.select || "");
if (m && +m[1] < M && +m[2] < shapes[+m[1]].nv)
  select(+m[1], shownOf(+m[1], +m[2]), +m[2]);

/* ---- #selftest: every shape drawn and coloured, a click on shape 0 marks
 * every other shape, rotation and zoom change the picture ---- */
function pixels() {
  draw();
  var px = new Uint8Array(canvas.width * canvas.height * 4);
  gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, px);
  return px;
}
function eachPixel(px, k, fn) { /* fn(r, g, b, x, y): device pixels, y from the top */
  var x0 = (k % cols) * cellDev, y0 = Math.floor(k / cols) * cellDev, W = canvas.width, H = canvas.height;
  for (var y = y0; y < y0 + cellDev; y++)
    for (var x = x0; x < x0 + cellDev; x++) {
      var o = 4 * ((H - 1 - y) * W + x);
      fn(px[o], px[o + 1], px[o + 2], x, y);
    }
}
function selftest() {
  var bg = BG.map(function (v) { return Math.round(v * 255); }), problems = [];
  var drawn = function (r, g, b) {
    return Math.abs(r - bg[0]) + Math.abs(g - bg[1]) + Math.abs(b - bg[2]) > 30;
  };
  var px = pixels(), coloured = 0, cand = [];
  shapes.forEach(function (s, k) {
    var n = 0, colours = {};
    var cx = (k % cols + 0.5) * cellDev, cy = (Math.floor(k / cols) + 0.5) * cellDev;
    eachPixel(px, k, function (r, g, b, x, y) {
      if (!drawn(r, g, b)) return;
      n++;
      colours[(r >> 3) << 10 | (g >> 3) << 5 | (b >> 3)] = 1;
      if (k === 0) cand.push([Math.hypot(x - cx, y - cy), x, y]);
    });
    var nc = Object.keys(colours).length;
    if (n >= 50 && nc >= 8) coloured++;
    else problems.push("shape " + k + ": " + n + " pixels in " + nc + " colours");
  });
  cand.sort(function (a, b) { return a[0] - b[0]; });
  var clicked = null;
  for (var i = 0; i < cand.length && i < 200 && !clicked; i++)
    clicked = clickAt((cand[i][1] + 0.5) / dpr, (cand[i][2] + 0.5) / dpr);
  var marked = 0, ids0 = sel ? sel.ids.slice() : [];
  if (!clicked || clicked.k !== 0) {
    problems.push("a click on a drawn pixel of shape 0 picked no vertex");
  } else {
    px = pixels();
    shapes.forEach(function (s, k) {
      var n = 0;
      eachPixel(px, k, function (r, g, b) { if (r > 240 && g < 15 && b > 240) n++; });
      if (k !== 0 && n >= 6 && sel.ids[k] < s.nv) marked++;
      else if (k !== 0) problems.push("shape " + k + ": " + n + " marker pixels");
    });
  }
  /* a click on the last shape: its images through shape 0 */
  var last = M - 1, cl = (last % cols + 0.5) * cellDev, rl = (Math.floor(last / cols) + 0.5) * cellDev;
  var candLast = [];
  eachPixel(px, last, function (r, g, b, x, y) {
    if (drawn(r, g, b) && !(r > 240 && g < 15 && b > 240)) candLast.push([Math.hypot(x - cl, y - rl), x, y]);
  });
  candLast.sort(function (a, b) { return a[0] - b[0]; });
  var clicked2 = null;
  for (i = 0; i < candLast.length && i < 200 && !clicked2; i++)
    clicked2 = clickAt((candLast[i][1] + 0.5) / dpr, (candLast[i][2] + 0.5) / dpr);
  if (!clicked2 || clicked2.k !== last)
    problems.push("a click on a drawn pixel of shape " + last + " picked no vertex");
  var idsLast = sel && clicked2 ? sel.ids.slice() : [];
  var R0 = R, z0 = zoom, before = pixels(), changed = 0;
  rotateBy(60, 35);
  zoomBy(-150);
  var after = pixels();
  for (i = 0; i < before.length; i += 4)
    if (before[i] !== after[i] || before[i + 1] !== after[i + 1] || before[i + 2] !== after[i + 2]) changed++;
  if (changed < before.length / 400) problems.push("rotate and zoom changed " + changed + " pixels");
  R = R0;
  zoom = z0;
  draw();
  var tmax = Math.max.apply(null, shapes.map(function (s) { return s.nt; }));
  var result = (problems.length ? "SELFTEST FAIL " : "SELFTEST PASS ") + "shapes=" + M +
      " coloured=" + coloured + " marked=" + marked + " click=0:" + (ids0.length ? ids0[0] : "none") +
      " ids=" + ids0.join(",") + " click=" + last + ":" + (idsLast.length ? idsLast[last] : "none") +
      " ids=" + idsLast.join(",") +
      " rotated=" + changed + " max_triangles=" + tmax + " load_ms=" + Math.round(loadMs) + (problems.length ? " problems: " + problems.join("; ") : "");
  document.title = result;
  document.getElementById("selftest").textContent = result;
}
if (SELFTEST) {
  try { selftest(); } catch (e) { document.title = "SELFTEST FAIL exception: " + e.message; }
}
})();
