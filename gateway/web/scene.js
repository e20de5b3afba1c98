// Vigil scene view: draws one snapshot (gateway/web/WEB.md, "scene") on a 2D canvas with a small
// perspective projection of its own (no libraries): the monitored volume and floor grid, the
// robot's primitives (orange), the fused unknown objects (blue, each the convex hull of its
// projected vertices, which is exact for a convex polytope), the closest fused piece outlined,
// and the minimum-distance line (red). Used by the live page (gateway/web/page.html) and the HTML
// report (toolchain/report/vigil_report.py), which inline this file.
"use strict";
var VigilScene = (function () {
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) {
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  }
  function norm(a) { var l = Math.sqrt(dot(a, a)) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }

  // A camera orbiting the volume's centre: yaw about world z, pitch above the floor.
  function makeCamera(scene, view, w, h) {
    var vol = scene.volume || {min: [-2, -2, 0], max: [2, 2, 3]};
    var c = [(vol.min[0] + vol.max[0]) / 2, (vol.min[1] + vol.max[1]) / 2,
             (vol.min[2] + vol.max[2]) / 3];
    var size = Math.max(vol.max[0] - vol.min[0], vol.max[1] - vol.min[1], vol.max[2] - vol.min[2]);
    var d = size * (view.zoom || 2.1);
    var eye = [c[0] + d * Math.cos(view.pitch) * Math.cos(view.yaw),
               c[1] + d * Math.cos(view.pitch) * Math.sin(view.yaw), c[2] + d * Math.sin(view.pitch)];
    var fwd = norm(sub(c, eye));
    var right = norm(cross(fwd, [0, 0, 1]));
    var up = cross(right, fwd);
    var f = 0.5 * Math.min(w, h) / Math.tan(0.5 * 50 * Math.PI / 180);
    return function (p) {
      var q = sub(p, eye);
      var z = Math.max(dot(q, fwd), 1e-3);
      return [w / 2 + f * dot(q, right) / z, h / 2 - f * dot(q, up) / z, z, f / z];
    };
  }

  // Andrew's monotone chain over projected points: the outline of a convex body's image.
  function hull2d(pts) {
    pts = pts.slice().sort(function (a, b) { return a[0] - b[0] || a[1] - b[1]; });
    if (pts.length < 3) return pts;
    function turn(o, a, b) { return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]); }
    var lo = [], hi = [], i;
    for (i = 0; i < pts.length; i++) {
      while (lo.length >= 2 && turn(lo[lo.length - 2], lo[lo.length - 1], pts[i]) <= 0) lo.pop();
      lo.push(pts[i]);
    }
    for (i = pts.length - 1; i >= 0; i--) {
      while (hi.length >= 2 && turn(hi[hi.length - 2], hi[hi.length - 1], pts[i]) <= 0) hi.pop();
      hi.push(pts[i]);
    }
    lo.pop(); hi.pop();
    return lo.concat(hi);
  }

  function polygon(ctx, pts) {
    ctx.beginPath();
    for (var i = 0; i < pts.length; i++) {
      if (i) ctx.lineTo(pts[i][0], pts[i][1]); else ctx.moveTo(pts[i][0], pts[i][1]);
    }
    ctx.closePath();
  }

  function draw(canvas, scene, view) {
    var ctx = canvas.getContext("2d");
    var w = canvas.width, h = canvas.height;
    ctx.fillStyle = "#f7f7f4";
    ctx.fillRect(0, 0, w, h);
    if (!scene) return;
    var P = makeCamera(scene, view, w, h);
    var vol = scene.volume || {min: [-2, -2, 0], max: [2, 2, 3]};
    // Floor grid every 0.5 m and the volume's box.
    ctx.strokeStyle = "#d8d8d0";
    ctx.lineWidth = 1;
    var x, y, a, b;
    for (x = Math.ceil(vol.min[0] * 2) / 2; x <= vol.max[0] + 1e-9; x += 0.5) {
      a = P([x, vol.min[1], vol.min[2]]); b = P([x, vol.max[1], vol.min[2]]);
      ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
    }
    for (y = Math.ceil(vol.min[1] * 2) / 2; y <= vol.max[1] + 1e-9; y += 0.5) {
      a = P([vol.min[0], y, vol.min[2]]); b = P([vol.max[0], y, vol.min[2]]);
      ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
    }
    ctx.strokeStyle = "#b0b0a8";
    var corners = [];
    for (var k = 0; k < 8; k++) {
      corners.push(P([k & 1 ? vol.max[0] : vol.min[0], k & 2 ? vol.max[1] : vol.min[1],
                      k & 4 ? vol.max[2] : vol.min[2]]));
    }
    [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7], [0, 4], [1, 5], [2, 6], [3, 7]]
        .forEach(function (e) {
          ctx.beginPath(); ctx.moveTo(corners[e[0]][0], corners[e[0]][1]);
          ctx.lineTo(corners[e[1]][0], corners[e[1]][1]); ctx.stroke();
        });
    // Guarded volumes (FUSION.md): green boxes under everything else, since they hold no one.
    (scene.guards || []).forEach(function (g) {
      var q = [];
      for (var k = 0; k < 8; k++) {
        q.push(P([k & 1 ? g.max[0] : g.min[0], k & 2 ? g.max[1] : g.min[1],
                  k & 4 ? g.max[2] : g.min[2]]));
      }
      polygon(ctx, hull2d(q));
      ctx.fillStyle = "rgba(60,150,70,0.18)"; ctx.fill();
      ctx.strokeStyle = "rgba(40,120,50,0.8)"; ctx.lineWidth = 1;
      [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7], [0, 4], [1, 5], [2, 6],
       [3, 7]].forEach(function (e) {
        ctx.beginPath(); ctx.moveTo(q[e[0]][0], q[e[0]][1]); ctx.lineTo(q[e[1]][0], q[e[1]][1]);
        ctx.stroke();
      });
    });
    // Items drawn far to near (painter's order by the depth of their centre).
    var items = [];
    (scene.objects || []).forEach(function (o) {
      if (!o.length) return;
      var q = o.map(P), z = 0;
      q.forEach(function (p) { z += p[2]; });
      items.push({z: z / q.length, kind: "object", pts: hull2d(q)});
    });
    (scene.robot || []).forEach(function (r) {
      if (r.kind === "capsule") {
        var pa = P(r.a), pb = P(r.b);
        items.push({z: (pa[2] + pb[2]) / 2, kind: "capsule", a: pa, b: pb, r: r.r});
      } else if (r.kind === "sphere") {
        var pc = P(r.c);
        items.push({z: pc[2], kind: "sphere", c: pc, r: r.r});
      } else if (r.kind === "box") {
        var qb = r.corners.map(P), zb = 0;
        qb.forEach(function (p) { zb += p[2]; });
        items.push({z: zb / 8, kind: "box", pts: hull2d(qb)});
      }
    });
    items.sort(function (u, v) { return v.z - u.z; });
    items.forEach(function (it) {
      if (it.kind === "object") {
        polygon(ctx, it.pts);
        ctx.fillStyle = "rgba(40,90,220,0.35)"; ctx.fill();
        ctx.strokeStyle = "rgba(20,50,160,0.9)"; ctx.lineWidth = 1; ctx.stroke();
      } else if (it.kind === "capsule") {
        ctx.strokeStyle = "rgba(240,140,20,0.85)";
        ctx.lineCap = "round";
        ctx.lineWidth = Math.max(2, it.r * (it.a[3] + it.b[3]));
        ctx.beginPath(); ctx.moveTo(it.a[0], it.a[1]); ctx.lineTo(it.b[0], it.b[1]); ctx.stroke();
      } else if (it.kind === "sphere") {
        ctx.fillStyle = "rgba(240,140,20,0.85)";
        ctx.beginPath(); ctx.arc(it.c[0], it.c[1], Math.max(2, it.r * it.c[3]), 0, 2 * Math.PI);
        ctx.fill();
      } else {
        polygon(ctx, it.pts);
        ctx.fillStyle = "rgba(240,140,20,0.7)"; ctx.fill();
      }
    });
    if (scene.closest && scene.closest.length) {
      polygon(ctx, hull2d(scene.closest.map(P)));
      ctx.setLineDash([4, 3]);
      ctx.strokeStyle = "#1030a0"; ctx.lineWidth = 1.5; ctx.stroke();
      ctx.setLineDash([]);
    }
    if (scene.line) {
      var r0 = P(scene.line.robot), o0 = P(scene.line.object);
      ctx.strokeStyle = "#e01010"; ctx.lineWidth = 3; ctx.lineCap = "round";
      ctx.beginPath(); ctx.moveTo(r0[0], r0[1]); ctx.lineTo(o0[0], o0[1]); ctx.stroke();
      ctx.fillStyle = "#e01010";
      [r0, o0].forEach(function (p) {
        ctx.beginPath(); ctx.arc(p[0], p[1], 4, 0, 2 * Math.PI); ctx.fill();
      });
    }
    ctx.fillStyle = "#333";
    ctx.font = "12px sans-serif";
    var d = scene.distance_m;
    ctx.fillText("cycle " + scene.cycle + "  t " + Number(scene.t).toFixed(2) + " s  d " +
                 (d === null || d === undefined ? "none" : d.toFixed(3) + " m") + "  " + scene.state +
                 ((scene.objects_complete === false) ? "  (objects incomplete)" : ""), 8, h - 8);
  }

  // Drag to orbit, wheel to zoom; redraw() is called after each change.
  function attach(canvas, view, redraw) {
    var last = null;
    canvas.addEventListener("mousedown", function (e) { last = [e.clientX, e.clientY]; });
    window.addEventListener("mouseup", function () { last = null; });
    window.addEventListener("mousemove", function (e) {
      if (!last) return;
      view.yaw -= (e.clientX - last[0]) * 0.01;
      view.pitch = Math.max(0.05, Math.min(1.5, view.pitch + (e.clientY - last[1]) * 0.01));
      last = [e.clientX, e.clientY];
      redraw();
    });
    canvas.addEventListener("wheel", function (e) {
      view.zoom = Math.max(0.6, Math.min(5, (view.zoom || 2.1) * (e.deltaY > 0 ? 1.1 : 0.9)));
      e.preventDefault();
      redraw();
    });
  }

  return {draw: draw, attach: attach, hull2d: hull2d,
          defaultView: function () { return {yaw: -0.9, pitch: 0.5, zoom: 2.1}; }};
})();
