// The report page: header, summary table, curves (uPlot) and the 3D scene (three.js), all driven
// by one animation time. Data: the JSON block #report-data written by `aiauv run`.
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("report-data").textContent);
  const S = D.samples;
  const N = S.t.length;
  const T0 = N ? S.t[0] : 0;
  const T1 = N ? S.t[N - 1] : 0;
  const api = { ready: false, error: null, data: D, time: T0 };
  window.aiauvReport = api;
  const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
    "#e377c2", "#17becf", "#4d4d4d", "#393b79", "#637939", "#843c39"];

  function fail(e) {
    api.error = String(e && e.stack ? e.stack : e);
    console.error("report:", e);
    const box = document.getElementById("stop");
    box.hidden = false;
    box.textContent = "This page failed to draw: " + e;
  }

  // ---- header, summary, TOML ------------------------------------------------------------
  function fmt(v) {
    if (v === null || v === undefined) return "—";
    if (typeof v === "boolean") return v ? "yes" : "no";
    if (typeof v === "number") {
      if (Number.isInteger(v)) return String(v);
      const a = Math.abs(v);
      if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(5);
      return String(Number(v.toPrecision(6)));
    }
    if (Array.isArray(v)) return v.map(fmt).join(", ");
    return String(v);
  }

  function header() {
    const m = D.meta;
    document.getElementById("title").textContent = m.scenario + " — " + m.status;
    document.getElementById("description").textContent = m.description + " (" +
      m.samples_kept + " of " + m.samples_total + " samples shown, t = " + fmt(T0) + "–" +
      fmt(m.t_final) + " s)";
    if (m.stop_reason) {
      const box = document.getElementById("stop");
      box.hidden = false;
      box.textContent = "The run stopped early: " + m.stop_reason +
        (D.contact ? " — the contact is marked in red in the scene and on the curves." : "");
    }
    const body = document.querySelector("#summary tbody");
    for (const r of D.summary) {
      const tr = document.createElement("tr");
      tr.dataset.key = r.key;
      tr.dataset.value = JSON.stringify(r.value);
      const k = document.createElement("td");
      k.textContent = r.key;
      const v = document.createElement("td");
      v.textContent = fmt(r.value);
      if (typeof r.value === "number" || Array.isArray(r.value)) v.className = "num";
      const u = document.createElement("td");
      u.textContent = r.unit;
      const n = document.createElement("td");
      n.className = "note";
      n.textContent = r.note;
      tr.append(k, v, u, n);
      body.append(tr);
    }
    document.getElementById("toml").textContent = D.toml;
  }

  // ---- curves ------------------------------------------------------------------------------
  const charts = [];
  // Reference lines, each labelled where no curve runs (and never over another label), and the
  // marked point (the closest approach) with its label.
  function refLines(refs, marker) {
    return {
      hooks: {
        draw: [(u) => {
          const ctx = u.ctx;
          const b = u.bbox;
          ctx.save();
          ctx.lineWidth = 1;
          ctx.textAlign = "left";
          ctx.textBaseline = "top";
          const px = Math.round(11 * devicePixelRatio);
          ctx.font = px + "px sans-serif";
          // Every curve's pixels (a sample), for the labels to keep clear of.
          const ink = [];
          for (let s = 1; s < u.data.length; s++) {
            const d = u.data[s];
            const step = Math.max(1, Math.ceil(d.length / 1500));
            for (let k = 0; k < d.length; k += step) {
              if (d[k] == null) continue;
              ink.push([u.valToPos(u.data[0][k], "x", true), u.valToPos(d[k], "y", true)]);
            }
          }
          const placed = [];
          const spot = (y, w, h, left, width) => {
            let best = null;
            const free = Math.max(0, width - w - 8);
            for (let k = 39; k >= 0; k--) {
              const x = left + 4 + (free * k) / 39;
              for (const top of [y - 3 - h, y + 3]) {
                let cost = 0;
                for (const [a, c] of ink) if (a >= x && a <= x + w && c >= top && c <= top + h) cost++;
                for (const p of placed) {
                  if (x < p[0] + p[2] && p[0] < x + w && top < p[1] + p[3] && p[1] < top + h) cost += 1e6;
                }
                if (best === null || cost < best[0]) best = [cost, x, top];
              }
            }
            const r = [best[1], best[2], w, h];
            placed.push(r);
            return r;
          };
          for (const r of refs) {
            const y = u.valToPos(u.tr ? u.tr(r.value) : r.value, "y", true);
            if (!(y >= b.top && y <= b.top + b.height)) continue;
            ctx.strokeStyle = r.value === 0 ? "#555" : "#c62828";
            ctx.setLineDash(r.value === 0 ? [] : [6, 4]);
            ctx.beginPath();
            ctx.moveTo(b.left, y);
            ctx.lineTo(b.left + b.width, y);
            ctx.stroke();
            ctx.fillStyle = ctx.strokeStyle;
            const at = spot(y, ctx.measureText(r.label).width + 4, px + 2, b.left, b.width);
            ctx.fillText(r.label, at[0] + 2, at[1] + 1);
          }
          if (marker) {
            const x = u.valToPos(marker[0], "x", true);
            const y = u.valToPos(marker[1], "y", true);
            if (y >= b.top && y <= b.top + b.height) {
              ctx.setLineDash([]);
              ctx.strokeStyle = "#000";
              ctx.lineWidth = 2;
              ctx.beginPath();
              ctx.arc(x, y, 4 * devicePixelRatio, 0, 2 * Math.PI);
              ctx.stroke();
              ctx.fillStyle = "#000";
              const w = ctx.measureText(marker[2]).width + 4;
              const left = Math.max(b.left, x - w - 30);
              const right = Math.min(b.left + b.width, x + w + 30);
              const at = spot(y, w, px + 2, left, right - left);
              ctx.fillText(marker[2], at[0] + 2, at[1] + 1);
            }
          }
          ctx.restore();
        }],
      },
    };
  }

  function curves() {
    const host = document.getElementById("curves");
    const width = Math.max(380, host.clientWidth - 10);
    const sync = uPlot.sync("aiauv");
    for (const p of D.panels) {
      const div = document.createElement("div");
      div.className = "panel";
      div.id = "panel-" + p.id;
      const h = document.createElement("h3");
      h.textContent = p.title;
      div.append(h);
      if (p.note) {
        const n = document.createElement("p");
        n.className = "note";
        n.textContent = p.note;
        div.append(n);
      }
      host.append(div);
      // The symmetric log axis: y ↦ sign(y)·log10(1 + |y|/c), ticks labelled with the values.
      const c = p.symlog_scale;
      const sym = p.scale === "symlog";
      const tr = (v) => (v == null ? v : Math.sign(v) * Math.log10(1 + Math.abs(v) / c));
      const inv = (y) => Math.sign(y) * c * (Math.pow(10, Math.abs(y)) - 1);
      const data = [S.t].concat(p.series.map((s) => (sym ? s.values.map(tr) : s.values)));
      // A zoomed band keeps its range (curves are cut at its edges).
      const y = p.y_range ? { auto: false, range: () => p.y_range } : {};
      const yAxis = { label: p.ylabel, size: 62 };
      if (sym) {
        yAxis.splits = (u, i, lo, hi) => {
          const step = Math.max(1, Math.ceil((hi - lo) / 6));
          const out = [];
          for (let k = Math.ceil(lo / step) * step; k <= hi; k += step) out.push(k);
          return out;
        };
        yAxis.values = (u, splits) => splits.map((k) => {
          const v = inv(k);
          if (Math.abs(v) < c / 2) return "0";
          return (v < 0 ? "−" : "") + "1e" + Math.round(Math.log10(Math.abs(v)));
        });
      }
      const opts = {
        width: width,
        height: 210,
        cursor: { sync: { key: sync.key } },
        scales: { x: { time: false }, y: y },
        axes: [{ label: "t [s]" }, yAxis],
        series: [{ label: "t [s]", value: (u, v) => (v == null ? "—" : v.toFixed(3)) }].concat(
          p.series.map((s, k) => ({
            label: s.label,
            stroke: PALETTE[k % PALETTE.length],
            width: 1.5,
            dash: s.dash ? [7, 4] : undefined,
            spanGaps: false,
            value: (u, v) => (v == null ? "—" : fmt(sym ? inv(v) : v)),
          }))),
        plugins: [refLines(p.refs, p.marker)],
      };
      const u = new uPlot(opts, data, div);
      u.tr = sym ? tr : null;
      const cur = document.createElement("div");
      cur.className = "cursor-t";
      u.over.append(cur);
      let contact = null;
      if (D.contact) {
        contact = document.createElement("div");
        contact.className = "contact-t";
        contact.title = D.contact.label;
        u.over.append(contact);
      }
      charts.push({ u: u, cursor: cur, contact: contact });
    }
  }

  // The contact as the samples see it: a run ends at its last sample, at or just before it.
  function contactTime() {
    return D.contact ? Math.min(D.contact.t, T1) : null;
  }

  function moveCursors(t) {
    for (const c of charts) {
      c.cursor.style.left = c.u.valToPos(t, "x") + "px";
      if (c.contact) c.contact.style.left = c.u.valToPos(contactTime(), "x") + "px";
    }
  }

  // ---- 3D scene ------------------------------------------------------------------------------
  async function loadThree() {
    const text = (id) => document.getElementById(id).textContent;
    const url = (src) => URL.createObjectURL(new Blob([src], { type: "text/javascript" }));
    const core = url(text("three-core"));
    const mod = url(text("three-module").split("\"./three.core.min.js\"").join(JSON.stringify(core)));
    const orbit = url(text("orbit-controls").replace(/from\s*['"]three['"]/g, "from " + JSON.stringify(mod)));
    const THREE = await import(mod);
    const { OrbitControls } = await import(orbit);
    return { THREE, OrbitControls };
  }

  function sampleAt(t) {
    if (N <= 1 || t <= T0) return [0, 0, 0];
    if (t >= T1) return [N - 1, N - 1, 0];
    let lo = 0, hi = N - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (S.t[mid] <= t) lo = mid; else hi = mid;
    }
    const a = (t - S.t[lo]) / (S.t[hi] - S.t[lo]);
    return [lo, hi, a];
  }

  function scene(THREE, OrbitControls) {
    const V = D.vehicle;
    const L = V.lengths.length;
    const host = document.getElementById("scene");
    const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(host.clientWidth, host.clientHeight);
    host.append(renderer.domElement);
    const sc = new THREE.Scene();
    sc.background = new THREE.Color(0xeef2f5);
    const camera = new THREE.PerspectiveCamera(45, host.clientWidth / host.clientHeight, 0.01, 200);
    camera.up.set(0, 0, 1);
    sc.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(2, -3, 5);
    sc.add(sun);
    sc.add(new THREE.AxesHelper(0.25));

    // Forward kinematics (eq. 48): frame i+1 = frame i, moved L_i along x_i, turned q_i about
    // the joint axis; frame 1 is the base pose of the run (the origin on the double integrator).
    const q4 = new THREE.Quaternion();
    const tmpQ = new THREE.Quaternion();
    function baseAt(lo, hi, a, out) {
      if (!S.base) { out.p.set(0, 0, 0); out.r.identity(); return; }
      const b0 = S.base[lo], b1 = S.base[hi];
      out.p.set(b0[0] + a * (b1[0] - b0[0]), b0[1] + a * (b1[1] - b0[1]), b0[2] + a * (b1[2] - b0[2]));
      q4.set(b0[4], b0[5], b0[6], b0[3]).normalize();
      tmpQ.set(b1[4], b1[5], b1[6], b1[3]).normalize();
      q4.slerp(tmpQ, a);
      out.r.copy(q4);
    }
    function chain(q, p, r, mats) {
      const m = new THREE.Matrix4().makeRotationFromQuaternion(r).setPosition(p);
      const step = new THREE.Matrix4();
      const rot = new THREE.Matrix4();
      for (let i = 0; i < L; i++) {
        mats[i].copy(m);
        step.makeTranslation(V.lengths[i], 0, 0);
        m.multiply(step);
        if (i < L - 1) {
          if (V.axes[i] === "y") rot.makeRotationY(q[i]); else rot.makeRotationZ(q[i]);
          m.multiply(rot);
        }
      }
      mats[L].copy(m);
    }
    const lerpRow = (rows, lo, hi, a) => rows[lo].map((v, k) => v + a * (rows[hi][k] - v));
    const mats = Array.from({ length: L + 1 }, () => new THREE.Matrix4());
    const ghostMats = Array.from({ length: L + 1 }, () => new THREE.Matrix4());
    const pose = { p: new THREE.Vector3(), r: new THREE.Quaternion() };

    // Link groups: the link cylinder, its barrier shape, its joint frame and thrusters.
    const linkColor = (i) => (i % 2 === 0 ? 0x2f5d8a : 0x8aa6c1);
    const groups = [], ghosts = [], bodies = [];
    const barrierMat = new THREE.MeshStandardMaterial({ color: 0x4caf50, transparent: true,
      opacity: 0.18, depthWrite: false });
    for (let i = 0; i < L; i++) {
      const g = new THREE.Group();
      g.matrixAutoUpdate = false;
      const len = V.lengths[i], r = V.radii[i];
      const cyl = new THREE.Mesh(new THREE.CylinderGeometry(r, r, len, 24),
        new THREE.MeshStandardMaterial({ color: linkColor(i), roughness: 0.6 }));
      cyl.rotation.z = -Math.PI / 2;
      cyl.position.x = len / 2;
      g.add(cyl);
      bodies.push(cyl);
      let barrier;
      if (V.shape === "sphere") {
        barrier = new THREE.Mesh(new THREE.SphereGeometry(len / 2, 24, 16), barrierMat);
      } else {
        barrier = new THREE.Mesh(new THREE.CapsuleGeometry(r * 1.03, len, 8, 24), barrierMat);
        barrier.rotation.z = -Math.PI / 2;
      }
      barrier.position.x = len / 2;
      g.add(barrier);
      const axes = new THREE.AxesHelper(Math.max(0.08, 1.6 * r));
      g.add(axes);
      sc.add(g);
      groups.push(g);
      const gh = new THREE.Group();
      gh.matrixAutoUpdate = false;
      const wire = new THREE.LineSegments(
        new THREE.EdgesGeometry(new THREE.CylinderGeometry(r, r, len, 10, 1, false), 1),
        new THREE.LineBasicMaterial({ color: 0x7b1fa2, transparent: true, opacity: 0.45 }));
      wire.rotation.z = -Math.PI / 2;
      wire.position.x = len / 2;
      gh.add(wire);
      sc.add(gh);
      ghosts.push(gh);
    }
    for (const th of V.thrusters) {
      const dir = new THREE.Vector3().fromArray(th.direction).normalize();
      const pos = new THREE.Vector3().fromArray(th.position);
      const arrow = new THREE.ArrowHelper(dir, pos, 0.16, 0xe65100, 0.05, 0.03);
      groups[th.link].add(arrow);
    }

    // Obstacles and half-spaces.
    const obstacleMeshes = [];
    const obstacleMat = new THREE.MeshStandardMaterial({ color: 0xa0522d, roughness: 0.8 });
    const up = new THREE.Vector3(0, 1, 0);
    for (const o of D.obstacles) {
      let mesh = null;
      if (o.kind === "sphere") {
        mesh = new THREE.Mesh(new THREE.SphereGeometry(o.radius, 32, 20), obstacleMat);
      } else if (o.kind === "capsule") {
        const axis = new THREE.Vector3().fromArray(o.axis);
        const len = axis.length();
        const geo = new THREE.CapsuleGeometry(o.radius, len, 8, 32);
        geo.translate(0, len / 2, 0);
        mesh = new THREE.Mesh(geo, obstacleMat);
        if (len > 0) mesh.quaternion.setFromUnitVectors(up, axis.clone().normalize());
      } else {
        const n = new THREE.Vector3().fromArray(o.axis).normalize();
        const geo = new THREE.PlaneGeometry(6, 6);
        const mat = new THREE.MeshStandardMaterial({ color: 0xc2b280, transparent: true, opacity: 0.55,
          side: THREE.DoubleSide, depthWrite: false });
        mesh = new THREE.Mesh(geo, mat);
        mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), n);
        const grid = new THREE.GridHelper(6, 24, 0x8d7b50, 0xa8966a);
        grid.rotation.x = Math.PI / 2;
        mesh.add(grid);
      }
      mesh.userData.obstacle = o;
      sc.add(mesh);
      obstacleMeshes.push(mesh);
    }

    // Contact marker.
    let marker = null;
    if (D.contact && D.contact.point) {
      marker = new THREE.Mesh(new THREE.SphereGeometry(0.035, 20, 14),
        new THREE.MeshBasicMaterial({ color: 0xff0000 }));
      marker.position.fromArray(D.contact.point);
      marker.add(new THREE.Mesh(new THREE.SphereGeometry(0.07, 20, 14),
        new THREE.MeshBasicMaterial({ color: 0xff0000, transparent: true, opacity: 0.25, depthWrite: false })));
      sc.add(marker);
    }
    const red = new THREE.MeshStandardMaterial({ color: 0xd50000, roughness: 0.5 });
    const normalMats = bodies.map((b) => b.material);

    // Base trail.
    if (S.base) {
      const pts = S.base.map((b) => new THREE.Vector3(b[0], b[1], b[2]));
      sc.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts),
        new THREE.LineBasicMaterial({ color: 0x546e7a })));
    }

    // Station-keeping's hold position and the tip task's path, goal and moving target.
    let targetMarker = null;
    const I = D.intervention;
    if (I) {
      if (I.hold) {
        const hold = new THREE.Mesh(new THREE.OctahedronGeometry(0.03),
          new THREE.MeshBasicMaterial({ color: 0x00897b, wireframe: true }));
        hold.position.fromArray(I.hold);
        sc.add(hold);
      }
      if (I.path) {
        const pts = I.path.map((p) => new THREE.Vector3(...p));
        sc.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts),
          new THREE.LineDashedMaterial({ color: 0x2e7d32, dashSize: 0.03, gapSize: 0.02 }))
          .computeLineDistances());
        const goal = new THREE.Mesh(new THREE.SphereGeometry(0.02, 20, 14),
          new THREE.MeshBasicMaterial({ color: 0x2e7d32 }));
        goal.position.copy(pts[pts.length - 1]);
        goal.add(new THREE.Mesh(new THREE.SphereGeometry(0.04, 20, 14),
          new THREE.MeshBasicMaterial({ color: 0x2e7d32, transparent: true, opacity: 0.2, depthWrite: false })));
        sc.add(goal);
      }
      if (I.target && I.target.length) {
        targetMarker = new THREE.Mesh(new THREE.SphereGeometry(0.012, 16, 10),
          new THREE.MeshBasicMaterial({ color: 0x66bb6a }));
        targetMarker.position.fromArray(I.target[0]);
        sc.add(targetMarker);
      }
    }
    api.tipTarget = () => (targetMarker ? targetMarker.position.toArray() : null);

    // Camera: fit every frame position of the run (and the obstacles of finite size).
    const box = new THREE.Box3();
    const v = new THREE.Vector3();
    const stride = Math.max(1, Math.floor(N / 200));
    for (let k = 0; k < N; k += stride) {
      baseAt(k, k, 0, pose);
      chain(S.q[k], pose.p, pose.r, mats);
      for (const m of mats) box.expandByPoint(v.setFromMatrixPosition(m));
    }
    for (const mesh of obstacleMeshes) {
      const o = mesh.userData.obstacle;
      if (o.kind !== "half-space") box.expandByPoint(v.fromArray(o.positions[0]));
    }
    const centre = box.getCenter(new THREE.Vector3());
    const size = Math.max(0.5, box.getSize(new THREE.Vector3()).length());
    camera.position.copy(centre).add(new THREE.Vector3(0.5, -0.7, 0.45).multiplyScalar(size));
    const controls = new OrbitControls(camera, renderer.domElement);
    controls.target.copy(centre);
    controls.update();
    // Half-spaces: centred under the vehicle.
    for (const mesh of obstacleMeshes) {
      const o = mesh.userData.obstacle;
      if (o.kind !== "half-space") continue;
      const n = new THREE.Vector3().fromArray(o.axis).normalize();
      const p = new THREE.Vector3().fromArray(o.positions[0]);
      const d = centre.clone().sub(p).dot(n);
      mesh.position.copy(centre).addScaledVector(n, -d);
      mesh.scale.setScalar(Math.max(1, size / 3));
    }

    function setPose(t) {
      const [lo, hi, a] = sampleAt(t);
      baseAt(lo, hi, a, pose);
      chain(lerpRow(S.q, lo, hi, a), pose.p, pose.r, mats);
      const qd = S.q_desired ? lerpRow(S.q_desired, lo, hi, a) : D.goal;
      chain(qd, pose.p, pose.r, ghostMats);
      for (let i = 0; i < L; i++) {
        groups[i].matrix.copy(mats[i]);
        groups[i].matrixWorldNeedsUpdate = true;
        ghosts[i].matrix.copy(ghostMats[i]);
        ghosts[i].matrixWorldNeedsUpdate = true;
      }
      for (const mesh of obstacleMeshes) {
        const o = mesh.userData.obstacle;
        if (o.kind === "half-space") continue;
        const ps = o.positions;
        if (!o.moving || ps.length < N) { mesh.position.fromArray(ps[0]); continue; }
        mesh.position.set(...ps[lo].map((x, k) => x + a * (ps[hi][k] - x)));
      }
      const hit = D.contact && t >= contactTime() - 1e-9;
      bodies.forEach((b, i) => {
        b.material = hit && D.contact.links.includes(i) ? red : normalMats[i];
      });
      if (marker) marker.visible = !!hit;
      if (targetMarker) {
        const ps = I.target;
        targetMarker.position.set(...ps[lo].map((x, k) => x + a * (ps[hi][k] - x)));
      }
    }

    // What the scene shows of the contact now: the marker and the links drawn red.
    api.contactShown = () => ({
      marker: !!(marker && marker.visible),
      red: bodies.map((b, i) => (b.material === red ? i : -1)).filter((i) => i >= 0),
    });
    // World positions of the frame origins (and the tip) at kept sample k, for checks.
    api.framesAtSample = (k) => {
      baseAt(k, k, 0, pose);
      const ms = Array.from({ length: L + 1 }, () => new THREE.Matrix4());
      chain(S.q[k], pose.p, pose.r, ms);
      return { t: S.t[k], origins: ms.map((m) => v.setFromMatrixPosition(m).toArray()) };
    };
    return { renderer, sc, camera, controls, setPose };
  }

  function legend3d() {
    const items = [["#2f5d8a", "links"], ["#4caf50", "barrier shapes (" + D.vehicle.shape + "s)"],
      ["#e65100", "thrusters"], ["#7b1fa2", "goal (ghost)"], ["#a0522d", "obstacles"],
      ["#c2b280", "half-spaces"], ["#d50000", "contact"]];
    if (D.intervention && D.intervention.hold) items.push(["#00897b", "hold position"]);
    if (D.intervention && D.intervention.path) items.push(["#2e7d32", "tip path and goal (target: light green)"]);
    const el = document.getElementById("legend3d");
    for (const [c, label] of items) {
      const s = document.createElement("span");
      const i = document.createElement("i");
      i.style.background = c;
      s.append(i, label);
      el.append(s);
    }
    const ax = document.createElement("span");
    ax.textContent = "joint frames: x red, y green, z blue";
    el.append(ax);
  }

  async function main() {
    header();
    curves();
    legend3d();
    const { THREE, OrbitControls } = await loadThree();
    const view = scene(THREE, OrbitControls);
    const slider = document.getElementById("slider");
    const clock = document.getElementById("clock");
    const play = document.getElementById("play");
    const speed = document.getElementById("speed");
    let playing = false, last = null;
    function setTime(t) {
      api.time = Math.min(Math.max(t, T0), T1);
      view.setPose(api.time);
      moveCursors(api.time);
      clock.textContent = "t = " + api.time.toFixed(2) + " s";
      if (T1 > T0) slider.value = String(Math.round(1000 * (api.time - T0) / (T1 - T0)));
      view.renderer.render(view.sc, view.camera);
    }
    api.setTime = setTime;
    slider.addEventListener("input", () => {
      playing = false;
      play.textContent = "Play";
      setTime(T0 + (T1 - T0) * Number(slider.value) / 1000);
    });
    play.addEventListener("click", () => {
      playing = !playing;
      if (playing && api.time >= T1) setTime(T0);
      play.textContent = playing ? "Pause" : "Play";
      last = null;
    });
    view.controls.addEventListener("change", () => view.renderer.render(view.sc, view.camera));
    function frame(now) {
      if (playing) {
        if (last !== null) setTime(api.time + (now - last) / 1000 * Number(speed.value));
        last = now;
        if (api.time >= T1) { playing = false; play.textContent = "Play"; }
      }
      requestAnimationFrame(frame);
    }
    setTime(D.contact && D.meta.stop_reason ? contactTime() : T0);
    requestAnimationFrame(frame);
    api.ready = true;
  }
  main().catch(fail);
})();
