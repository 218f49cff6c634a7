/*
 * player.js - the 3D stick-figure player of an amcik report, inlined into
 * the page by tools/embed.c.  Plain ES2017 and a 2D canvas: no library, no
 * network.
 *
 * Data: the JSON block #amcik-data written by src/report.c: per figure the
 * bone ends of every frame, quantised (q length units) and coded as zigzag
 * LEB128 varints of their second differences over frames, base64; the
 * same coding for the frame numbers and the effectors' rows.
 *
 * Camera: perspective, looking at `target` from `dist` away, at yaw and
 * pitch (degrees); eye = target + dist (cos p sin y, sin p, cos p cos y);
 * focal length (H / 2) / tan(fov / 2) with fov 40 degrees vertical.  The
 * views: front (yaw 0, pitch 0: seen from +z, x to the right), side
 * (yaw -90, pitch 0: seen from -x, z to the right), top (pitch 89), orbit
 * (yaw 30, pitch 12, draggable).  The target follows the source's root
 * (its x and z, y at floor + size / 2) unless `follow` is off; dist is 2.2
 * times the figure's size.
 *
 * URL hash (amcik(1), REPORT): frame=N (an AMC frame number; the player
 * starts paused there), view=front|side|top|orbit, target=x,y,z, dist=D,
 * fov=DEG, layout=overlay|side, play=1, speed=S, `player` alone to
 * show the player over the whole window, and `bench` to draw every frame
 * once first and put the mean milliseconds a frame took in
 * #amcik-status's data-draw-ms.  Once the first frame is drawn,
 * #amcik-status gets data-state="ready" and data-frame; an error anywhere
 * sets data-state="error" and data-error to its message.
 */
(function () {
  "use strict";

  var status = document.getElementById("amcik-status");
  function fail(msg) {
    if (status) {
      status.setAttribute("data-state", "error");
      status.setAttribute("data-error", String(msg));
      status.hidden = false;
      status.textContent = "The player failed: " + msg;
    }
  }
  window.addEventListener("error", function (e) { fail(e.message); });

  function bytes(b64) {
    var s = atob(b64), out = new Uint8Array(s.length);
    for (var i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out;
  }

  /* Decodes nSeries series of n values each (the coding of report.c). */
  function decode(b64, nSeries, n) {
    var b = bytes(b64), out = new Float64Array(nSeries * n), p = 0;
    for (var s = 0; s < nSeries; s++) {
      var prev = 0, prevD = 0;
      for (var i = 0; i < n; i++) {
        var z = 0, mul = 1, c;
        do {
          if (p >= b.length) throw new Error("position data ends early");
          c = b[p++];
          z += (c & 127) * mul;
          mul *= 128;
        } while (c & 128);
        var dd = z % 2 ? -(z + 1) / 2 : z / 2;
        if (i === 0) {
          prev = dd;
        } else {
          prevD += dd;
          prev += prevD;
        }
        out[s * n + i] = prev;
      }
    }
    return out;
  }

  function ranges(list, nFeet, n) {
    var m = new Uint8Array(n * Math.max(nFeet, 1));
    (list || []).forEach(function (r) {
      for (var f = r[1]; f <= r[2]; f++) m[f * nFeet + r[0]] = 1;
    });
    return m;
  }

  var data = JSON.parse(document.getElementById("amcik-data").textContent);
  var n = data.n, q = data.q;
  var frameNumbers = decode(data.frames, 1, n);

  var figures = data.figures.map(function (fig) {
    var nb = fig.parents.length, raw = decode(fig.pos, nb * 3, n);
    /* Frame-major floats: pos[(f * nb + b) * 3 + k]. */
    var pos = new Float32Array(n * nb * 3);
    for (var b = 0; b < nb; b++)
      for (var k = 0; k < 3; k++)
        for (var f = 0; f < n; f++) pos[(f * nb + b) * 3 + k] = raw[(b * 3 + k) * n + f] * q;
    return {
      name: fig.name, colour: fig.colour, nb: nb, parents: fig.parents, pos: pos, feet: fig.feet,
      contact: ranges(fig.contacts, fig.feet.length, n),
      held: fig.held ? ranges(fig.held, fig.feet.length, n) : null
    };
  });

  var effectors = data.effectors.map(function (e) {
    var frames = decode(e.frames, 1, e.count);
    var byFrame = {};
    var t = decode(e.target, 3, e.count), a = decode(e.achieved, 3, e.count);
    for (var i = 0; i < e.count; i++)
      byFrame[frames[i]] = [t[i] * q, t[e.count + i] * q, t[2 * e.count + i] * q,
                            a[i] * q, a[e.count + i] * q, a[2 * e.count + i] * q];
    return { name: e.name, byFrame: byFrame };
  });

  /* ---- state ---------------------------------------------------------- */
  var VIEWS = { front: [0, 0], side: [-90, 0], top: [0, 89], orbit: [30, 12] };
  var st = {
    frame: 0, playing: false, speed: 1, yaw: 30, pitch: 12, dist: 2.2 * data.size, fov: 40,
    follow: true, target: null, layout: "overlay", acc: 0, last: null
  };

  function parseHash() {
    var h = location.hash.replace(/^#/, ""), out = {};
    h.split("&").forEach(function (kv) {
      if (!kv) return;
      var i = kv.indexOf("=");
      if (i < 0) out[decodeURIComponent(kv)] = "";
      else out[decodeURIComponent(kv.slice(0, i))] = decodeURIComponent(kv.slice(i + 1));
    });
    return out;
  }

  function indexOfFrame(num) {
    var lo = 0, hi = n - 1;
    while (lo < hi) {
      var mid = (lo + hi) >> 1;
      if (frameNumbers[mid] < num) lo = mid + 1; else hi = mid;
    }
    if (lo > 0 && Math.abs(frameNumbers[lo - 1] - num) <= Math.abs(frameNumbers[lo] - num)) lo--;
    return lo;
  }

  /* ---- drawing -------------------------------------------------------- */
  var canvas = document.getElementById("player"), ctx = canvas.getContext("2d");
  var W = 0, H = 0;

  function resize() {
    var r = canvas.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
    W = Math.max(1, Math.round(r.width));
    H = Math.max(1, Math.round(r.height));
    canvas.width = Math.round(W * dpr);
    canvas.height = Math.round(H * dpr);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  }

  function camera() {
    var f0 = figures[0], f = st.frame, t;
    if (st.target) t = st.target;
    else if (st.follow) t = [f0.pos[f * f0.nb * 3], data.floor + data.size / 2, f0.pos[f * f0.nb * 3 + 2]];
    else t = [0, data.floor + data.size / 2, 0];
    var y = st.yaw * Math.PI / 180, p = st.pitch * Math.PI / 180;
    var eye = [t[0] + st.dist * Math.cos(p) * Math.sin(y), t[1] + st.dist * Math.sin(p),
               t[2] + st.dist * Math.cos(p) * Math.cos(y)];
    var fw = norm([t[0] - eye[0], t[1] - eye[1], t[2] - eye[2]]);
    var rt = norm(cross(fw, [0, 1, 0]));
    if (!isFinite(rt[0])) rt = [1, 0, 0];
    var up = cross(rt, fw);
    return { eye: eye, fw: fw, rt: rt, up: up, target: t, F: (H / 2) / Math.tan(st.fov * Math.PI / 360) };
  }
  function norm(v) { var l = Math.hypot(v[0], v[1], v[2]); return [v[0] / l, v[1] / l, v[2] / l]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }

  /* Screen point of world (x, y, z), or null behind the camera. */
  function project(cam, x, y, z) {
    var dx = x - cam.eye[0], dy = y - cam.eye[1], dz = z - cam.eye[2];
    var zc = dx * cam.fw[0] + dy * cam.fw[1] + dz * cam.fw[2];
    if (zc < 1e-3 * data.size) return null;
    var xc = dx * cam.rt[0] + dy * cam.rt[1] + dz * cam.rt[2];
    var yc = dx * cam.up[0] + dy * cam.up[1] + dz * cam.up[2];
    return [W / 2 + cam.F * xc / zc, H / 2 - cam.F * yc / zc];
  }

  function line(cam, a, b) {
    var p = project(cam, a[0], a[1], a[2]), r = project(cam, b[0], b[1], b[2]);
    if (!p || !r) return;
    ctx.moveTo(p[0], p[1]);
    ctx.lineTo(r[0], r[1]);
  }

  function grid(cam) {
    var step = data.size / 4, reach = 12, cx = Math.round(cam.target[0] / step) * step,
        cz = Math.round(cam.target[2] / step) * step, y = data.floor;
    ctx.lineWidth = 1;
    ctx.strokeStyle = "#d0d4da";
    ctx.beginPath();
    for (var i = -reach; i <= reach; i++) {
      line(cam, [cx + i * step, y, cz - reach * step], [cx + i * step, y, cz + reach * step]);
      line(cam, [cx - reach * step, y, cz + i * step], [cx + reach * step, y, cz + i * step]);
    }
    ctx.stroke();
  }

  function shift(k) {
    return st.layout === "side" && k > 0 ? data.size * 0.8 : 0;
  }

  function drawFigure(cam, fig, k) {
    var f = st.frame, base = f * fig.nb * 3, pos = fig.pos, dx = shift(k);
    function at(b) { return [pos[base + 3 * b] + dx, pos[base + 3 * b + 1], pos[base + 3 * b + 2]]; }
    ctx.strokeStyle = fig.colour;
    ctx.fillStyle = fig.colour;
    ctx.lineWidth = 3;
    ctx.lineCap = "round";
    ctx.beginPath();
    for (var b = 1; b < fig.nb; b++) line(cam, at(fig.parents[b]), at(b));
    ctx.stroke();
    for (b = 0; b < fig.nb; b++) {
      var p = at(b), s = project(cam, p[0], p[1], p[2]);
      if (!s) continue;
      ctx.beginPath();
      ctx.arc(s[0], s[1], 2.5, 0, 2 * Math.PI);
      ctx.fill();
    }
    fig.feet.forEach(function (bone, i) {
      var p = at(bone), s = project(cam, p[0], p[1], p[2]);
      if (!s) return;
      if (fig.contact[f * fig.feet.length + i]) {
        ctx.beginPath();
        ctx.arc(s[0], s[1], 6, 0, 2 * Math.PI);
        ctx.fill();
        ctx.strokeStyle = "#222";
        ctx.lineWidth = 1;
        ctx.stroke();
      }
      if (fig.held && fig.held[f * fig.feet.length + i]) {
        ctx.beginPath();
        ctx.arc(s[0], s[1], 10, 0, 2 * Math.PI);
        ctx.strokeStyle = fig.colour;
        ctx.lineWidth = 2;
        ctx.stroke();
      }
    });
  }

  function drawEffectors(cam) {
    var dx = shift(1);
    effectors.forEach(function (e) {
      var r = e.byFrame[st.frame];
      if (!r) return;
      var t = project(cam, r[0] + dx, r[1], r[2]), a = project(cam, r[3] + dx, r[4], r[5]);
      if (!t || !a) return;
      ctx.strokeStyle = "#2ca02c";
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.moveTo(a[0], a[1]);
      ctx.lineTo(t[0], t[1]);
      ctx.moveTo(t[0] - 5, t[1] - 5); ctx.lineTo(t[0] + 5, t[1] + 5);
      ctx.moveTo(t[0] - 5, t[1] + 5); ctx.lineTo(t[0] + 5, t[1] - 5);
      ctx.stroke();
    });
  }

  function draw() {
    ctx.clearRect(0, 0, W, H);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, W, H);
    var cam = camera();
    grid(cam);
    figures.forEach(function (fig, k) { drawFigure(cam, fig, k); });
    drawEffectors(cam);
    ctx.fillStyle = "#222";
    ctx.font = "13px sans-serif";
    ctx.fillText("frame " + frameNumbers[st.frame] + "  (" + (st.frame + 1) + " of " + n + ")", 10, 20);
  }

  /* ---- plots: the shared cursor and click to seek --------------------- */
  var cursors = [];
  Array.prototype.forEach.call(document.querySelectorAll("svg g.panel"), function (g) {
    var m = {};
    ["f0", "f1", "x0", "x1", "y0", "y1"].forEach(function (k) { m[k] = parseFloat(g.getAttribute("data-" + k)); });
    var l = document.createElementNS("http://www.w3.org/2000/svg", "line");
    l.setAttribute("class", "cursor");
    l.setAttribute("y1", m.y1);
    l.setAttribute("y2", m.y0);
    g.appendChild(l);
    cursors.push({ line: l, m: m });
    g.addEventListener("click", function (ev) {
      var svg = g.ownerSVGElement, pt = svg.createSVGPoint();
      pt.x = ev.clientX;
      pt.y = ev.clientY;
      var loc = pt.matrixTransform(svg.getScreenCTM().inverse());
      var num = m.f0 + (loc.x - m.x0) / (m.x1 - m.x0) * (m.f1 - m.f0);
      seek(indexOfFrame(num));
    });
  });

  function moveCursors() {
    var num = frameNumbers[st.frame];
    cursors.forEach(function (c) {
      var x = c.m.x0 + (num - c.m.f0) / (c.m.f1 - c.m.f0) * (c.m.x1 - c.m.x0);
      c.line.setAttribute("x1", x);
      c.line.setAttribute("x2", x);
    });
  }

  /* ---- controls ------------------------------------------------------- */
  var playBtn = document.getElementById("play"), scrub = document.getElementById("scrub"),
      label = document.getElementById("frame-label"), speedSel = document.getElementById("speed"),
      viewSel = document.getElementById("view"), followBox = document.getElementById("follow"),
      layoutSel = document.getElementById("layout");
  scrub.max = String(Math.max(0, n - 1));

  function show() {
    draw();
    moveCursors();
    scrub.value = String(st.frame);
    label.textContent = "frame " + frameNumbers[st.frame] + " / " + frameNumbers[n - 1];
    status.setAttribute("data-frame", String(frameNumbers[st.frame]));
  }

  function seek(i) {
    st.frame = Math.max(0, Math.min(n - 1, i | 0));
    st.acc = 0;
    show();
  }

  function setPlaying(on) {
    st.playing = on && n > 1;
    playBtn.textContent = st.playing ? "Pause" : "Play";
    st.last = null;
    if (st.playing) requestAnimationFrame(tick);
  }

  /* Time-based stepping: the clip plays at its own frame rate whatever the
   * display's refresh rate; frames are skipped, never slowed. */
  function tick(now) {
    if (!st.playing) return;
    if (st.last !== null) {
      st.acc += (now - st.last) / 1000 * data.fps * st.speed;
      var step = Math.floor(st.acc);
      if (step > 0) {
        st.acc -= step;
        st.frame = (st.frame + step) % n;
        show();
      }
    }
    st.last = now;
    requestAnimationFrame(tick);
  }

  function setView(v) {
    var a = VIEWS[v] || VIEWS.orbit;
    st.yaw = a[0];
    st.pitch = a[1];
    viewSel.value = VIEWS[v] ? v : "orbit";
  }

  playBtn.addEventListener("click", function () { setPlaying(!st.playing); });
  scrub.addEventListener("input", function () { seek(parseInt(scrub.value, 10)); });
  speedSel.addEventListener("change", function () { st.speed = parseFloat(speedSel.value); });
  viewSel.addEventListener("change", function () { setView(viewSel.value); show(); });
  followBox.addEventListener("change", function () { st.follow = followBox.checked; st.target = null; show(); });
  if (layoutSel) layoutSel.addEventListener("change", function () { st.layout = layoutSel.value; show(); });
  Array.prototype.forEach.call(document.querySelectorAll("[data-seek]"), function (a) {
    a.addEventListener("click", function (ev) { ev.preventDefault(); seek(parseInt(a.getAttribute("data-seek"), 10)); });
  });
  document.addEventListener("keydown", function (ev) {
    if (ev.target && (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT")) return;
    if (ev.key === " ") { ev.preventDefault(); setPlaying(!st.playing); }
    else if (ev.key === "ArrowRight") seek(st.frame + 1);
    else if (ev.key === "ArrowLeft") seek(st.frame - 1);
  });

  var drag = null;
  canvas.addEventListener("pointerdown", function (ev) {
    drag = [ev.clientX, ev.clientY, st.yaw, st.pitch];
    canvas.setPointerCapture(ev.pointerId);
  });
  canvas.addEventListener("pointermove", function (ev) {
    if (!drag) return;
    st.yaw = drag[2] - (ev.clientX - drag[0]) * 0.4;
    st.pitch = Math.max(-89, Math.min(89, drag[3] + (ev.clientY - drag[1]) * 0.4));
    viewSel.value = "orbit";
    show();
  });
  canvas.addEventListener("pointerup", function () { drag = null; });
  canvas.addEventListener("wheel", function (ev) {
    ev.preventDefault();
    st.dist *= Math.exp(ev.deltaY * 0.001);
    show();
  }, { passive: false });
  window.addEventListener("resize", function () { resize(); show(); });

  /* ---- start ---------------------------------------------------------- */
  var h = parseHash();
  if ("player" in h) document.body.classList.add("player-only");
  resize();
  setView(h.view || "orbit");
  if (h.target) {
    var t = h.target.split(",").map(parseFloat);
    if (t.length === 3 && t.every(isFinite)) { st.target = t; st.follow = false; followBox.checked = false; }
  }
  if (h.dist && isFinite(parseFloat(h.dist))) st.dist = parseFloat(h.dist);
  if (h.fov && isFinite(parseFloat(h.fov))) st.fov = parseFloat(h.fov);
  if (h.speed && isFinite(parseFloat(h.speed))) st.speed = parseFloat(h.speed);
  if (h.layout === "side" && figures.length > 1) { st.layout = "side"; if (layoutSel) layoutSel.value = "side"; }
  if (n === 0) {
    status.setAttribute("data-state", "ready");
    return;
  }
  if ("bench" in h) {
    /* Draw every frame once and say what one costs: the player keeps the
     * clip's frame rate while this stays well below 1000 / fps ms. */
    var t0 = performance.now();
    for (var i = 0; i < n; i++) { st.frame = i; draw(); }
    status.setAttribute("data-draw-ms", ((performance.now() - t0) / n).toFixed(3));
  }
  seek(h.frame !== undefined ? indexOfFrame(parseFloat(h.frame)) : 0);
  status.setAttribute("data-state", "ready");
  if (h.play === "1" || h.frame === undefined) setPlaying(true);
  window.addEventListener("hashchange", function () {
    var g = parseHash();
    if (g.frame !== undefined) { setPlaying(false); seek(indexOfFrame(parseFloat(g.frame))); }
    if (g.view) { setView(g.view); show(); }
  });
})();
