// The replay viewer: draws the scene of <script id="scene"> (freefloat/view/page.py) with
// three.js (the global THREE of the inlined bundle). Every frame places each body from the
// recorded base pose and joint angles through the robot's placements (the plant's own
// parameters, DESIGN §18's tree): oM_0 = (base.r, base.quat), oM_i = oM_parent(i) · P_i ·
// Rot(axis_i, q_i), oM_ee = oM_eeJoint · P_ee (the serial chain: parent(i) = i - 1, the ee on n); the target rides on the end-effector, or, where the run recorded the
// target FMU's handle pose (the capture, DESIGN §17), stands at that pose: flying free until the
// grasp, then the handle the plant holds. Nothing is integrated here. window.replay is the
// page's small API (used by the tests, handy from the browser's console).
"use strict";
(function () {
  const S = JSON.parse(document.getElementById("scene").textContent);
  const R = S.robot;
  const COLORS = [0x2f6fd0, 0xd0702f, 0x2f9a5a, 0x9b4fc4, 0xc43f5a, 0x3fa6b4];
  const LINK_RADIUS = 0.04;
  // m per N, m per N·m: 20 N is a 0.8 m arrow, out of the base box (half sides about 0.5 m)
  const WRENCH_SCALE = [0.04, 0.1];

  const M4 = (a) => new THREE.Matrix4().fromArray(a);
  const V3 = (a, k = 0) => new THREE.Vector3(a[3 * k], a[3 * k + 1], a[3 * k + 2]);
  // a recorded (w, x, y, z) quaternion, frame k
  const Q4 = (a, k) => new THREE.Quaternion(a[4 * k + 1], a[4 * k + 2], a[4 * k + 3], a[4 * k]);
  const ONE = new THREE.Vector3(1, 1, 1);
  const links = R.links.map((l, i) => ({
    P: M4(l.placement), axis: V3(l.axis).normalize(), com: V3(l.com), to: V3(l.to),
    parent: l.parent === undefined ? i : l.parent,
  }));
  const EE = M4(R.ee);
  const n = links.length;
  const EE_JOINT = R.ee_joint || n;

  // ---- kinematics ---------------------------------------------------------------------------
  // oM of the base, joints 1..n and the end-effector at frame k of run (Matrix4, doubles).
  function chain(run, k) {
    let M = new THREE.Matrix4().compose(V3(run.base_r, k), Q4(run.base_quat, k).normalize(),
                                        ONE);
    const out = [M];
    const J = new THREE.Matrix4();
    for (let i = 0; i < n; i++) {
      J.makeRotationAxis(links[i].axis, run.q[n * k + i]);
      M = out[links[i].parent].clone().multiply(links[i].P).multiply(J);
      out.push(M);
    }
    out.push(out[EE_JOINT].clone().multiply(EE));
    return out;
  }

  // ---- geometry -----------------------------------------------------------------------------
  const UP = new THREE.Vector3(0, 1, 0); // the axis of three's capsules and cylinders
  function along(mesh, a, b) {            // places a y-axis mesh from a to b
    mesh.position.copy(a).add(b).multiplyScalar(0.5);
    const d = new THREE.Vector3().subVectors(b, a);
    if (d.length() > 0) mesh.quaternion.setFromUnitVectors(UP, d.normalize());
    return mesh;
  }
  function segment(a, b, radius, mat) {
    const len = a.distanceTo(b);
    if (len < 1e-9) return new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 12), mat);
    return along(new THREE.Mesh(new THREE.CapsuleGeometry(radius, len, 6, 16), mat), a, b);
  }
  function box(spec, mat) {
    const s = spec.sides;
    const mesh = new THREE.Mesh(new THREE.BoxGeometry(s[0], s[1], s[2]), mat);
    mesh.matrixAutoUpdate = false;
    mesh.matrix.copy(M4(spec.placement));
    return mesh;
  }
  // A URDF visual primitive in its link's frame (a mesh has no primitive: the capsule stays).
  function visual(vis, linkMat) {
    const z = vis.size;
    let g;
    if (vis.kind === "box") g = new THREE.BoxGeometry(z[0], z[1], z[2]);
    else if (vis.kind === "sphere") g = new THREE.SphereGeometry(z[0], 20, 14);
    else if (vis.kind === "cylinder") g = new THREE.CylinderGeometry(z[0], z[0], z[1], 24)
      .rotateX(Math.PI / 2); // URDF cylinders lie along z, three's along y
    else return null;
    const mat = vis.color ? linkMat.clone() : linkMat;
    // URDF rgba as shown on screen (sRGB), as ROS viewers show it
    if (vis.color) {
      mat.color.setRGB(vis.color[0], vis.color[1], vis.color[2], THREE.SRGBColorSpace);
    }
    const mesh = new THREE.Mesh(g, mat);
    mesh.matrixAutoUpdate = false;
    mesh.matrix.copy(M4(vis.origin));
    return mesh;
  }
  // A polyline `width` pixels wide (WebGL's own lines are one pixel), drawn over the bodies:
  // the paths run inside the see-through target box.
  function line(points, color, width) {
    const g = new THREE.LineGeometry();
    g.setPositions(points.length >= 6 ? points : [...points, ...points]);
    const m = new THREE.LineMaterial({ color, linewidth: width, transparent: true,
                                       depthTest: false });
    const l = new THREE.Line2(g, m);
    l.renderOrder = 1;
    return l;
  }
  function axes(size) {                // plain red, green, blue (three's fade to orange)
    return new THREE.AxesHelper(size).setColors(0xe02020, 0x20a020, 0x2050e0);
  }
  function placed(parent) {             // a body frame whose matrix the chain sets
    const o = new THREE.Object3D();
    o.matrixAutoUpdate = false;
    parent.add(o);
    return o;
  }

  // One run: its world frame (a group, offset when side by side) and every body in it.
  function buildRun(run, index) {
    const color = COLORS[index % COLORS.length];
    // The base and the target are see-through: their equivalent boxes (about 1 m each for the
    // chapter's robot) would hide the arm. userData.opacity: the material's own opacity.
    const mat = (c, opacity) => Object.assign(new THREE.MeshPhongMaterial({ color: c }),
                                              { userData: { opacity } });
    const mats = { base: mat(0xb8bec9, 0.55), link: mat(color, 1), joint: mat(0x39404d, 1),
                   target: mat(0xe0b040, 0.4), frozen: mat(0x7d8799, 1) };
    const world = new THREE.Group();
    world.name = "run:" + run.name;
    world.add(axes(0.9)); // longer than the base box's half sides
    const base = placed(world);
    base.add(box(R.base.box, mats.base));
    base.add(segment(V3(R.base.com), V3(R.base.mount), LINK_RADIUS, mats.link));
    const bodies = links.map((l, i) => {
      const o = placed(world);
      const shapes = R.links[i].visuals.map((vis) => visual(vis, mats.link)).filter(Boolean);
      if (shapes.length) o.add(...shapes);
      else o.add(segment(new THREE.Vector3(), l.to, LINK_RADIUS, mats.link));
      const a = l.axis.clone().multiplyScalar(0.07);
      o.add(along(new THREE.Mesh(new THREE.CylinderGeometry(0.055, 0.055, 0.14, 20), mats.joint),
                  a.clone().negate(), a));
      const c = new THREE.Mesh(new THREE.SphereGeometry(0.02, 10, 8), mats.joint);
      c.position.copy(l.com);
      o.add(c);
      return o;
    });
    // The whole robot (drawing.json): each URDF link on the body it rides on (frozen branches,
    // locked joints' loads, the base's links), its primitives or its inertia's box; in the
    // run's colour on a moving link, in grey on the base.
    const attached = (R.attached || []).map((a) => {
      const o = new THREE.Object3D();
      o.matrixAutoUpdate = false;
      o.matrix.copy(M4(a.placement));
      o.name = "attached:" + a.name;
      const m = a.body === 0 ? mats.frozen : mats.link;
      const shapes = a.visuals.map((vis) => visual(vis, m)).filter(Boolean);
      if (shapes.length) o.add(...shapes);
      else if (a.box) o.add(box(a.box, m));
      (a.body === 0 ? base : bodies[a.body - 1]).add(o);
      return o;
    }).filter((o) => o.children.length);
    const ee = placed(world);
    ee.name = "ee:" + run.name;
    ee.add(axes(0.15));
    // The target's box is given in the frame that holds it (the end-effector's, the handle's).
    let target = null, targetBox = null;
    if (R.target) {
      targetBox = box(R.target.box, mats.target);
      if (run.target_r) {
        target = placed(world);
        target.name = "target:" + run.name;
      }
      (target || ee).add(targetBox);
    }
    const frames = run.t.length;
    const trail = new Float32Array(3 * frames);
    const oMee = [];
    for (let k = 0; k < frames; k++) {
      const p = new THREE.Vector3().setFromMatrixPosition(chain(run, k)[n + 1]);
      oMee.push(p);
      trail.set([p.x, p.y, p.z], 3 * k);
    }
    const trailLine = line(trail, color, 3);
    world.add(trailLine);
    if (run.ref_r) world.add(line(run.ref_r, 0x6b7280, 1.5));
    const force = new THREE.ArrowHelper(UP, new THREE.Vector3(), 0.1, 0xf08c00, 0.08, 0.05);
    const torque = new THREE.ArrowHelper(UP, new THREE.Vector3(), 0.1, 0x8b3fd9, 0.08, 0.05);
    for (const a of [force, torque]) {
      a.position.copy(V3(R.base.com));
      a.visible = false;
      for (const part of [a.line, a.cone]) {
        part.material.depthTest = false;
        part.renderOrder = 2;
      }
    }
    base.add(force, torque);
    return { run, color, world, base, bodies, attached, ee, target, targetBox, trailLine, oMee,
             force, torque, mat: Object.values(mats), k: 0 };
  }

  function setArrow(arrow, w, k, o, scale) {
    const v = new THREE.Vector3(w[6 * k + o], w[6 * k + o + 1], w[6 * k + o + 2]);
    const len = v.length();
    arrow.visible = len > 0; // only while the wrench acts
    if (len > 0) {
      arrow.setDirection(v.divideScalar(len));
      arrow.setLength(Math.max(len * scale, 0.15), 0.12, 0.07);
    }
  }

  function show(v, k) {               // places every body of run view v at its frame k
    v.k = k;
    const M = chain(v.run, k);
    v.base.matrix.copy(M[0]);
    v.bodies.forEach((b, i) => b.matrix.copy(M[i + 1]));
    v.ee.matrix.copy(M[n + 1]);
    if (v.target) v.target.matrix.compose(V3(v.run.target_r, k), Q4(v.run.target_quat, k), ONE);
    v.trailLine.geometry.instanceCount = k; // the segments up to frame k
    v.trailLine.visible = k > 0;
    if (v.run.wrench) {
      setArrow(v.force, v.run.wrench, k, 0, WRENCH_SCALE[0]);
      setArrow(v.torque, v.run.wrench, k, 3, WRENCH_SCALE[1]);
    }
  }

  // ---- page ---------------------------------------------------------------------------------
  const host = document.getElementById("view");
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) { // say so on the page too, not only in the console
    host.textContent = "This replay needs WebGL, which this browser does not offer: " + e.message;
    throw e;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  host.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f5f7);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(3, -4, 6);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 500);
  camera.up.set(0, 0, 1); // the world z is up on screen
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;

  const views = S.runs.map(buildRun);
  views.forEach((v) => scene.add(v.world));
  // The run with the most frames sets the slider's instants.
  const timeline = views.reduce((a, v) => (v.run.t.length > a.length ? v.run.t : a), []);
  const t0 = timeline[0], t1 = timeline[timeline.length - 1];

  function nearest(t, ts) {           // index of the instant of ts nearest to t
    let lo = 0, hi = ts.length - 1;
    if (t <= ts[0]) return 0;
    if (t >= ts[hi]) return hi;
    while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (ts[mid] <= t) lo = mid; else hi = mid; }
    return t - ts[lo] <= ts[hi] - t ? lo : hi;
  }

  // The camera looks from a three-quarter view above, turned towards broadside to the first
  // run's end-effector motion (start to farthest point) so that the motion shows; the runs
  // stand side by side along the screen's horizontal, in their order from left to right.
  function viewDirection() {
    const e = views[0].oMee;
    const far = e.reduce((a, p) => (p.distanceTo(e[0]) > a.distanceTo(e[0]) ? p : a), e[0]);
    const d = new THREE.Vector3().subVectors(far, e[0]);
    const f = new THREE.Vector3(0.2, -1, 0.5).normalize();
    if (d.length() < 1e-6) return f;
    d.normalize();
    const turned = f.clone().addScaledVector(d, -0.7 * f.dot(d));
    return turned.length() > 0.3 ? turned.normalize() : f;
  }
  const viewDir = viewDirection();
  // screen right for a camera looking along -viewDir with z up: (-viewDir) x z
  const sideAxis = new THREE.Vector3(-viewDir.y, viewDir.x, 0);
  if (sideAxis.length() < 1e-6) sideAxis.set(1, 0, 0); else sideAxis.normalize();
  // Side by side: each run's world frame shifted along sideAxis by the widest run's motion.
  function spacing() {
    let lo = Infinity, hi = -Infinity;
    for (const v of views) for (const p of v.oMee) {
      lo = Math.min(lo, p.dot(sideAxis)); hi = Math.max(hi, p.dot(sideAxis));
    }
    const s = new THREE.Vector3(...R.base.box.sides).length();
    return hi - lo + s + 0.6;
  }
  const gap = spacing();
  function layout(mode) {
    views.forEach((v, i) => {
      v.world.position.copy(sideAxis).multiplyScalar(mode === "side" ?
        (i - (views.length - 1) / 2) * gap : 0);
      const ghost = mode === "ghost" && i > 0;
      for (const m of v.mat) {
        m.opacity = m.userData.opacity * (ghost ? 0.3 : 1);
        m.transparent = m.opacity < 1;
        m.depthWrite = !m.transparent;
        m.needsUpdate = true;
      }
    });
    fit();
  }
  // What the camera frames of each run, in its world frame: the bodies at the first frame,
  // the end-effector's whole path and the base's, widened by the base box. Fixed at load, so
  // that a fit gives the same view at any time.
  function frameBox(v) {
    v.world.updateMatrixWorld(true);
    const b = new THREE.Box3().expandByObject(v.world);
    b.translate(v.world.position.clone().negate());
    for (const p of v.oMee) b.expandByPoint(p);
    const half = new THREE.Vector3(...R.base.box.sides).length() / 2;
    const base = new THREE.Box3();
    for (let k = 0; k < v.run.t.length; k++) base.expandByPoint(V3(v.run.base_r, k));
    if (v.target) {                 // the target's flight, widened by its box
      const free = new THREE.Box3();
      for (let k = 0; k < v.run.t.length; k++) free.expandByPoint(V3(v.run.target_r, k));
      b.union(free.expandByScalar(new THREE.Vector3(...R.target.box.sides).length() / 2));
    }
    return b.union(base.expandByScalar(half));
  }
  function fit() {
    const b = new THREE.Box3();
    for (const v of views) b.union(v.box.clone().translate(v.world.position));
    // From a fixed direction, the camera backs off until all 8 corners of the box are inside
    // the view: a corner at (x, y, z) in camera axes (z < 0 ahead) needs a distance
    // |x| / tan(hfov / 2) and |y| / tan(vfov / 2) in front of it.
    const c = b.getCenter(new THREE.Vector3());
    camera.position.copy(c).add(viewDir);
    camera.lookAt(c);
    camera.updateMatrixWorld(true);
    const tanV = Math.tan(THREE.MathUtils.degToRad(camera.fov / 2)), tanH = tanV * camera.aspect;
    let back = 0;
    for (let i = 0; i < 8; i++) {
      const p = new THREE.Vector3(i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y,
                                  i & 4 ? b.max.z : b.min.z);
      p.applyMatrix4(camera.matrixWorldInverse);
      back = Math.max(back, Math.max(Math.abs(p.x) / tanH, Math.abs(p.y) / tanV) + p.z);
    }
    const dir = new THREE.Vector3().subVectors(camera.position, c).normalize();
    camera.position.addScaledVector(dir, back * 1.04); // a margin of 4 %
    controls.target.copy(c);
    controls.update();
  }

  const el = (id) => document.getElementById(id);
  const slider = el("slider"), play = el("play"), speed = el("speed");
  slider.max = String(timeline.length - 1);
  el("title").textContent = S.title;
  el("source").textContent = "robot: " + R.source + (R.target ? " · target " +
    R.target.mass + " kg (box of its inertia" + (views.some((v) => v.target) ?
      ", free until the grasp)" : ")") : "") + " · " + timeline.length +
    " frames of " + views[0].run.rows + " recorded rows";
  const rows = views.map((v) => {
    const tr = document.createElement("tr");
    const hex = v.color.toString(16).padStart(6, "0");
    const sw = `<span class="swatch" style="background:#${hex}"></span>`;
    tr.innerHTML = `<td class="name">${sw}</td><td class="ep"></td><td class="mass"></td>`;
    tr.querySelector(".name").append(v.run.label);
    return tr;
  });
  el("runs").innerHTML = "<tr><th></th><th>|e_p| [mm]</th><th>m̂ [kg]</th></tr>";
  rows.forEach((tr) => el("runs").appendChild(tr));

  let time = t0, playing = false, last = null;
  function resize() {
    const w = host.clientWidth, h = host.clientHeight;
    renderer.setSize(w, h, true);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
  }
  function update() {
    views.forEach((v, i) => {
      const k = nearest(time, v.run.t);
      show(v, k);
      const ep = v.run.e_p ? (v.run.e_p[k] * 1e3).toFixed(3) : "–";
      rows[i].querySelector(".ep").textContent = ep;
      rows[i].querySelector(".mass").textContent = v.run.mass ? v.run.mass[k].toFixed(2) : "–";
    });
    el("time").textContent = "t = " + time.toFixed(3) + " s";
    slider.value = String(nearest(time, timeline));
  }
  function render() { renderer.render(scene, camera); }
  function setTime(t) {
    time = Math.min(Math.max(t, t0), t1);
    time = timeline[nearest(time, timeline)];
    update();
    render();
    return time;
  }
  function loop(now) {
    if (playing && last !== null) {
      let t = time + (now - last) / 1000 * Number(speed.value);
      if (t >= t1) { t = t1; playing = false; play.textContent = "Play"; }
      time = t;
      update();
    }
    last = now;
    render();
    requestAnimationFrame(loop);
  }
  play.addEventListener("click", () => {
    if (!playing && time >= t1) time = t0;
    playing = !playing;
    play.textContent = playing ? "Pause" : "Play";
  });
  slider.addEventListener("input", () => { playing = false; play.textContent = "Play";
    setTime(timeline[Number(slider.value)]); });
  el("layout").addEventListener("change", (e) => { layout(e.target.value); render(); });
  el("fit").addEventListener("click", () => { fit(); render(); });
  window.addEventListener("resize", () => { resize(); render(); });

  resize();
  update(); // the bodies at t0 before the camera is fitted to them
  for (const v of views) v.box = frameBox(v);
  layout(views.length > 1 ? "side" : "ghost");
  el("layout").value = views.length > 1 ? "side" : "ghost";
  setTime(t0);
  requestAnimationFrame(loop);

  window.replay = {
    runs: views.map((v) => v.run.name),
    times: timeline,
    setTime,
    time: () => time,
    layout: (mode) => { layout(mode); el("layout").value = mode; render(); },
    frame: (r) => views[r].k,
    // The end-effector as drawn: its scene object's placement in its run's world frame.
    eePosition(r) {
      const v = views[r];
      scene.updateMatrixWorld(true);
      const M = new THREE.Matrix4().copy(v.world.matrixWorld).invert().multiply(v.ee.matrixWorld);
      return new THREE.Vector3().setFromMatrixPosition(M).toArray();
    },
    // The target as drawn: its frame's position and (w, x, y, z) attitude in its run's world
    // frame (null where it rides on the end-effector); shown or hidden; and where a point of
    // a run's world frame is on the canvas (pixels from its top left).
    targetPose(r) {
      const v = views[r];
      if (!v.target) return null;
      scene.updateMatrixWorld(true);
      const M = new THREE.Matrix4().copy(v.world.matrixWorld).invert()
        .multiply(v.target.matrixWorld);
      const p = new THREE.Vector3(), q = new THREE.Quaternion(), s = new THREE.Vector3();
      M.decompose(p, q, s);
      return [...p.toArray(), q.w, q.x, q.y, q.z];
    },
    showTarget(r, visible) {
      if (views[r].targetBox) views[r].targetBox.visible = visible;
      render();
    },
    pixelOfPoint(r, point) {
      scene.updateMatrixWorld(true);
      const p = new THREE.Vector3(...point).applyMatrix4(views[r].world.matrixWorld)
        .project(camera);
      const c = renderer.domElement;
      return [(p.x + 1) / 2 * c.width, (1 - p.y) / 2 * c.height];
    },
    readout: () => el("readout").innerText,
    // The links drawn beyond the chain, their visibility, and where one is on the canvas
    // (pixels from its top left, the centre of its first shape).
    attached: (r) => views[r].attached.map((o) => o.name.slice("attached:".length)),
    showAttached(r, visible) {
      views[r].attached.forEach((o) => { o.visible = visible; });
      render();
    },
    pixelOf(r, name) {
      scene.updateMatrixWorld(true);
      const o = views[r].attached.find((a) => a.name === "attached:" + name);
      const p = new THREE.Vector3().setFromMatrixPosition(o.children[0].matrixWorld)
        .project(camera);
      const c = renderer.domElement;
      return [(p.x + 1) / 2 * c.width, (1 - p.y) / 2 * c.height];
    },
    // A drawn link's frame as drawn: its 4x4 in its run's world frame (column-major), so a
    // test can hold every branch's motion against the forward kinematics.
    linkPose(r, name) {
      const v = views[r];
      scene.updateMatrixWorld(true);
      const o = v.attached.find((a) => a.name === "attached:" + name);
      return new THREE.Matrix4().copy(v.world.matrixWorld).invert().multiply(o.matrixWorld)
        .toArray();
    },
    // The base wrench arrows as drawn: [force, torque] lengths in m, 0 when hidden.
    arrows: (r) => [views[r].force, views[r].torque].map((a) => (a.visible ? a.line.scale.y +
                                                                   a.cone.scale.y : 0)),
    three: { scene, camera, controls, renderer, views }, // for a look from the console
    ready: true,
  };
})();
