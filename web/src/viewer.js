// The 3D view: pieces in their colours, a gizmo for the selected cutting surface, picking.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { TransformControls } from 'three/examples/jsm/controls/TransformControls.js';

/** Whether WebGL runs on a software rasterizer. */
function softwareGL() {
  try {
    const gl = document.createElement('canvas').getContext('webgl2');
    const ext = gl && gl.getExtension('WEBGL_debug_renderer_info');
    const name = ext ? String(gl.getParameter(ext.UNMASKED_RENDERER_WEBGL)) : '';
    gl?.getExtension('WEBGL_lose_context')?.loseContext();
    return /swiftshader|llvmpipe|software/i.test(name);
  } catch {
    return false;
  }
}

export class Viewer {
  constructor(container) {
    this.container = container;
    // ?aa=0 turns multisampling off (software GL renders much faster without it).
    this.params = new URLSearchParams(location.search);
    // Software GL (SwiftShader, llvmpipe: headless Chromium, VMs) is fill-bound: no
    // multisampling there, and half resolution while dragging.
    this.software = softwareGL();
    const aa = this.params.get('aa') ? this.params.get('aa') !== '0' : !this.software;
    this.renderer = new THREE.WebGLRenderer({ antialias: aa, preserveDrawingBuffer: this.params.get('pdb') === '1' });
    this.renderer.setPixelRatio(Number(this.params.get('pr')) || Math.min(window.devicePixelRatio, 2));
    container.prepend(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xe9ecf0);
    // Z up, as in slicers.
    THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.1, 100000);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(200, -250, 180);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(1, -1.5, 2);
    this.scene.add(sun);
    this.sun = sun;
    this.grid = new THREE.GridHelper(220, 22, 0x99a3ad, 0xc5ccd3);
    this.grid.rotation.x = Math.PI / 2;
    this.scene.add(this.grid);
    this.orbit = new OrbitControls(this.camera, this.renderer.domElement);
    this.orbit.enableDamping = false;
    this.group = new THREE.Group();
    this.scene.add(this.group);
    this.meshes = [];
    this.caps = null;
    this.colors = [];
    this.vertStart = [0];
    this.triStart = [0];

    // The gizmo: a handle whose +Z is the selected plane's normal.
    this.handle = new THREE.Object3D();
    this.scene.add(this.handle);
    this.planeVis = new THREE.Mesh(
      new THREE.PlaneGeometry(1, 1),
      new THREE.MeshBasicMaterial({ color: 0x2f6fd6, transparent: true, opacity: 0.18, side: THREE.DoubleSide, depthWrite: false }));
    this.planeEdge = new THREE.LineSegments(
      new THREE.EdgesGeometry(new THREE.PlaneGeometry(1, 1)),
      new THREE.LineBasicMaterial({ color: 0x1b3a6b }));
    this.planeVis.add(this.planeEdge);
    this.handle.add(this.planeVis);
    // Cylinder / sphere sets: one wire shell per radius (children of the handle, so they
    // follow its centre and axis) and one radius handle per radius (world space, kept on the
    // silhouette, a constant size on screen).
    this.shellMat = new THREE.MeshBasicMaterial({ color: 0x2f6fd6, wireframe: true, transparent: true, opacity: 0.25 });
    this.sphereGeo = new THREE.SphereGeometry(1, 32, 16);
    this.cylGeo = new THREE.CylinderGeometry(1, 1, 1, 48, 1, true).rotateX(Math.PI / 2); // axis along +Z
    this.shells = [];
    this.radiusHandles = new THREE.Group();
    this.radiusHandles.renderOrder = 10;
    this.scene.add(this.radiusHandles);
    this.handleGeo = new THREE.SphereGeometry(1, 16, 12);
    this.handleMat = new THREE.MeshBasicMaterial({ color: 0xe8712c, depthTest: false, transparent: true });
    this.handleHotMat = new THREE.MeshBasicMaterial({ color: 0xffb020, depthTest: false, transparent: true });
    this.radii = [];
    this.shape = null;
    this.radiusDrag = null;
    this.handle.visible = false;

    this.gizmo = new TransformControls(this.camera, this.renderer.domElement);
    this.gizmo.setSpace('local');
    this.gizmo.setSize(1.1);
    this.gizmoHelper = this.gizmo.getHelper();
    this.scene.add(this.gizmoHelper);
    this.basePixelRatio = this.renderer.getPixelRatio();
    // While something moves (the camera, a gizmo, a new cut's first frame), software GL draws
    // at a lower resolution (?mpr=, default 0.5 of the pixel ratio) and the server's stand-in
    // of the pieces (at most ?lod= triangles, default 20,000; ?lod=0 never). The full mesh at
    // full resolution is back when still.
    this.lodOn = this.params.get('lod') === '0' ? false : (this.software || this.params.has('lod'));
    this.lodBudget = Number(this.params.get('lod')) || 20000;
    this.movingScale = Number(this.params.get('mpr')) || 0.5;
    this.motion = new Set();
    this.idleTimer = null;
    const lowRes = (on, why = 'gizmo') => this.setMotion(why, on);
    this.orbit.addEventListener('start', () => lowRes(true, 'camera'));
    this.orbit.addEventListener('end', () => lowRes(false, 'camera'));
    this.gizmo.addEventListener('dragging-changed', (e) => {
      lowRes(e.value);
      this.orbit.enabled = !e.value;
      if (e.value) this.onGizmoStart?.();
      else this.onGizmoEnd?.();
    });
    this.gizmo.addEventListener('objectChange', () => this.onGizmoChange?.(this.gizmoState()));
    this.gizmoKind = null;
    this.lowRes = lowRes;
    this.installRadiusDrag();

    // Plates: one outline and label per bed, the plates side by side.
    this.beds = new THREE.Group();
    this.scene.add(this.beds);
    this.plateOffsets = [];

    this.raycaster = new THREE.Raycaster();
    this.selected = -1;
    let down = null;
    const el = this.renderer.domElement;
    el.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    el.addEventListener('pointerup', (e) => {
      if (!down || this.gizmo.dragging) return;
      const moved = Math.hypot(e.clientX - down[0], e.clientY - down[1]);
      down = null;
      if (moved > 4 || this.gizmo.axis) return;
      this.onPick?.(this.pick(e.clientX, e.clientY));
    });

    // Render on demand (software GL is slow: a busy loop would starve the page), or
    // continuously while `continuous` is set (the fps measurement).
    this.frames = 0;
    this.continuous = false;
    this.dirty = true;
    this.drawWaiters = [];
    this.orbit.addEventListener('change', () => this.requestRender());
    this.gizmo.addEventListener('change', () => this.requestRender());
    new ResizeObserver(() => { this.resize(); this.requestRender(); }).observe(container);
    this.resize();
    // One frame on the GPU at a time: a frame is drawn only when the one before it has
    // finished (a fence), so a slow software rasterizer never builds a queue of stale frames
    // (gizmo moves) that the next cut's pieces would wait behind (see pacing()).
    this.fencePending = false;
    this.pace = this.params.get('pace') !== '0';
    const loop = () => {
      if (this.continuous !== this.motion.has('fps')) this.setMotion('fps', this.continuous);
      if ((this.dirty || this.continuous) && !(this.pacing() && this.fencePending)) this.draw();
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  /**
   * Whether frames wait for the one before: yes, except while the camera turns (nothing
   * waits for those frames, and two in flight draw more of them per second); ?pace=0 never.
   */
  pacing() {
    return this.pace && !this.motion.has('camera') && !this.motion.has('fps');
  }

  draw() {
    this.dirty = false;
    this.frames++;
    if (this.continuous) this.orbitStep();
    this.placeRadiusHandles();
    this.renderer.render(this.scene, this.camera);
    // a fence only when something waits for this frame (pacing, a caller, a new cut's first
    // frame): polling one costs the main thread a little every few ms
    if (this.pacing() || this.drawWaiters.length || this.freshGeometry) this.fence();
  }

  requestRender() { this.dirty = true; }

  /**
   * Calls `first(f)` for the next frame drawn and `full(f)` for the next one drawn at full
   * resolution (the same frame when it is), with f = { issued, done, res }: when the frame's
   * commands were issued and when the GPU finished them (a fence, polled without blocking).
   */
  whenDrawn(first, full = null) {
    this.drawWaiters.push({ first, full });
    this.requestRender();
  }

  fence() {
    const gl = this.renderer.getContext();
    const issued = performance.now();
    const res = `${gl.drawingBufferWidth}x${gl.drawingBufferHeight}`;
    const atFull = this.renderer.getPixelRatio() === this.basePixelRatio;
    const waiters = this.drawWaiters;
    this.drawWaiters = [];
    const fresh = this.freshGeometry && this.motion.has('fresh');
    this.freshGeometry = false;
    const finished = (f) => {
      this.fencePending = false;
      for (const w of waiters) {
        w.first?.(f);
        if (!w.full) continue;
        if (atFull) w.full(f); else this.drawWaiters.push({ first: null, full: w.full });
      }
      if (fresh) this.setMotion('fresh', false, 0);
      // the next frame goes now rather than at the next animation frame
      if (this.pacing() && this.dirty && !this.continuous) this.draw();
    };
    if (!gl.fenceSync) { finished({ issued, done: issued, res }); return; }
    this.fencePending = true;
    const sync = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
    gl.flush();
    const poll = () => {
      if (gl.isContextLost() || gl.getSyncParameter(sync, gl.SYNC_STATUS) === gl.SIGNALED) {
        gl.deleteSync(sync);
        finished({ issued, done: performance.now(), res });
      } else setTimeout(poll, 2);
    };
    setTimeout(poll, 0);
  }

  /**
   * Something starts or stops moving (`why`: 'camera', 'fps' — the camera turning —,
   * 'gizmo', 'fresh' — a new cut's first frame — or 'awaiting' — a drag's cut on its
   * way). Moving, on software GL: lower resolution and the stand-in. Still again (after
   * `still` ms, 150 by default, so a wheel's bursts do not flicker): full resolution and the
   * full mesh.
   */
  setMotion(why, on, still = 150) {
    if (on) this.motion.add(why); else this.motion.delete(why);
    clearTimeout(this.idleTimer);
    if (this.motion.size) this.applyMotion();
    else this.idleTimer = setTimeout(() => this.applyMotion(), still);
  }

  applyMotion() {
    const moving = this.motion.size > 0;
    const pr = moving && this.lodOn ? this.basePixelRatio * this.movingScale : this.basePixelRatio;
    if (pr !== this.renderer.getPixelRatio()) {
      this.renderer.setPixelRatio(pr);
      this.resize();
    }
    const mesh = this.meshes[0];
    if (mesh) {
      const proxy = moving && this.lodOn && !!this.proxy;
      mesh.visible = !proxy;
      if (this.proxy) this.proxy.visible = proxy;
    }
    this.requestRender();
  }

  /**
   * The stand-in for the pieces, from the server (crates/tessera-web/src/standin.rs: vertex
   * clustering per piece, at most about `lodBudget` triangles), drawn instead of the pieces
   * while something moves on software GL. None when the pieces are within the budget.
   */
  setProxy(standin, plateOf, stats) {
    if (this.proxy) { this.group.remove(this.proxy); this.proxy.geometry.dispose(); this.proxy = null; }
    this.proxyStats = null;
    const full = this.meshes[0];
    if (!standin || !full || standin.length !== this.vertStart.length - 1) return;
    let nv = 0, nt = 0;
    const vs = [], ts = [];
    for (const p of standin) { vs.push(nv); ts.push(nt); nv += p.positions.length / 3; nt += p.index.length / 3; }
    if (nt === 0) return;
    const pos = new Float32Array(nv * 3);
    const idx = new Uint32Array(nt * 3);
    this.proxyPiece = new Uint32Array(nv);
    standin.forEach((p, i) => {
      pos.set(p.positions, vs[i] * 3);
      this.proxyPiece.fill(i, vs[i], vs[i] + p.positions.length / 3);
      const o = plateOf && this.plateOffsets[plateOf[i]];
      if (o) for (let k = vs[i] * 3; k < (vs[i] + p.positions.length / 3) * 3; k += 3) { pos[k] += o[0]; pos[k + 1] += o[1]; }
      const off = vs[i], at = ts[i] * 3;
      for (let k = 0; k < p.index.length; k++) idx[at + k] = p.index[k] + off;
    });
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('color', this.colorAttribute(nv));
    g.setIndex(new THREE.BufferAttribute(idx, 1));
    g.boundingSphere = full.geometry.boundingSphere;
    this.proxy = new THREE.Mesh(g, full.material);
    this.proxy.visible = false;
    this.group.add(this.proxy);
    this.proxyStats = { triangles: nt, of: full.geometry.index.count / 3, ms: stats?.ms ?? 0 };
  }

  orbitStep() {
    const t = this.orbit.target;
    const v = this.camera.position.clone().sub(t);
    v.applyAxisAngle(new THREE.Vector3(0, 0, 1), 0.01);
    this.camera.position.copy(t).add(v);
    this.camera.lookAt(t);
  }

  resize() {
    const w = this.container.clientWidth, h = this.container.clientHeight;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / Math.max(h, 1);
    this.camera.updateProjectionMatrix();
  }

  /**
   * Replaces the pieces' geometry. All pieces go into one BufferGeometry drawn in one call,
   * with a per-vertex colour (a mesh per piece costs a draw call and a material each, which
   * dominates at hundreds of pieces); `triStart[i]` is piece i's first triangle, for picking.
   */
  setPieces(geo, colors, plateOf = null, standin = null, meta = null) {
    // the material stays: disposing it would free its shader program and compile it again
    for (const m of this.meshes) { m.geometry.dispose(); this.group.remove(m); }
    this.meshes = [];
    if (this.proxy) { this.group.remove(this.proxy); this.proxy.geometry.dispose(); this.proxy = null; }
    // the answer's own arrays, as they came (all pieces in one mesh, global indices)
    this.caps = geo.caps;
    this.vertStart = geo.vertStart;
    this.triStart = geo.triStart;
    const nv = geo.positions.length / 3;
    if (geo.index.length === 0) { this.requestRender(); return; }
    const pos = geo.positions;
    if (plateOf) {
      for (let i = 0; i < geo.count; i++) {
        const o = this.plateOffsets[plateOf[i]];
        if (!o) continue;
        for (let k = this.vertStart[i] * 3; k < this.vertStart[i + 1] * 3; k += 3) { pos[k] += o[0]; pos[k + 1] += o[1]; }
      }
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    // colours as floats (?c16=1: normalized 16-bit integers, half the upload, but slower to
    // draw in SwiftShader)
    g.setAttribute('color', this.colorAttribute(nv));
    g.setIndex(new THREE.BufferAttribute(geo.index, 1));
    // bounds from the pieces' boxes the answer lists (no pass over the vertices)
    const box = new THREE.Box3();
    const boxes = meta?.pieces?.map((p) => p.bbox).filter(Boolean) || [];
    if (!plateOf && boxes.length === geo.count) {
      for (const bb of boxes) { box.expandByPoint(new THREE.Vector3(...bb.min)); box.expandByPoint(new THREE.Vector3(...bb.max)); }
      g.boundingBox = box;
      g.boundingSphere = new THREE.Sphere(box.getCenter(new THREE.Vector3()), box.getSize(new THREE.Vector3()).length() / 2);
    } else {
      g.computeBoundingBox();
      g.computeBoundingSphere();
    }
    this.pieceMaterial ||= this.material();
    const mesh = new THREE.Mesh(g, this.pieceMaterial);
    this.group.add(mesh);
    this.meshes.push(mesh);
    this.setProxy(standin, plateOf, meta?.standin);
    this.colors = colors.slice();
    this.paint();
    // On software GL a new geometry is drawn first as it is drawn while moving (the stand-in,
    // at the moving resolution: sooner on screen), then in full as soon as that frame is
    // finished.
    if (this.lodOn && this.params.get('fresh') !== '0') {
      this.freshGeometry = true;
      this.setMotion('fresh', true);
    } else if (this.motion.size) this.applyMotion();
  }

  colorAttribute(nv) {
    return this.params.get('c16') === '1'
      ? new THREE.BufferAttribute(new Uint16Array(nv * 3), 3, true)
      : new THREE.BufferAttribute(new Float32Array(nv * 3), 3);
  }

  /** Lambert shading: per-pixel PBR is several times slower in software GL, for little gain here. */
  material() {
    const o = { color: '#ffffff', vertexColors: true, flatShading: true };
    return this.params.get('mat') === 'standard'
      ? new THREE.MeshStandardMaterial({ ...o, roughness: 0.65, metalness: 0 })
      : new THREE.MeshLambertMaterial(o);
  }

  /** Writes each piece's colour (the selected one lightened) into the colour attribute. */
  paint() {
    const mesh = this.meshes[0];
    if (!mesh) { this.requestRender(); return; }
    const attr = mesh.geometry.getAttribute('color');
    const a = attr.array;
    const c = this._color || (this._color = new THREE.Color());
    for (let i = 0; i + 1 < this.vertStart.length; i++) {
      c.set(this.colors[i] || '#cccccc');
      if (i === this.selected) { c.r = Math.min(1, c.r + 0.2); c.g = Math.min(1, c.g + 0.2); c.b = Math.min(1, c.b + 0.2); }
      const k = attr.normalized ? 65535 : 1;
      const r = c.r * k, g = c.g * k, b = c.b * k;
      for (let v = this.vertStart[i]; v < this.vertStart[i + 1]; v++) {
        a[v * 3] = r; a[v * 3 + 1] = g; a[v * 3 + 2] = b;
      }
    }
    attr.needsUpdate = true;
    if (this.proxy) {
      const pa = this.proxy.geometry.getAttribute('color');
      for (let v = 0; v < this.proxyPiece.length; v++) {
        const src = this.vertStart[this.proxyPiece[v]] * 3;
        pa.array[v * 3] = a[src]; pa.array[v * 3 + 1] = a[src + 1]; pa.array[v * 3 + 2] = a[src + 2];
      }
      pa.needsUpdate = true;
    }
    this.requestRender();
  }

  setColors(colors) {
    this.colors = colors.slice();
    this.paint();
  }

  setSelected(i) {
    this.selected = i;
    this.paint();
  }

  pick(x, y) {
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((x - r.left) / r.width) * 2 - 1, -((y - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    const hit = this.raycaster.intersectObjects(this.meshes, false)[0];
    if (!hit) return null;
    // the piece whose triangle range holds the face (binary search)
    let lo = 0, hi = this.triStart.length - 2;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (this.triStart[mid] <= hit.faceIndex) lo = mid; else hi = mid - 1;
    }
    const piece = lo;
    const cap = this.caps?.[hit.faceIndex] ?? -1;
    return { piece, cap };
  }

  bounds() {
    const b = new THREE.Box3();
    for (const m of this.meshes) b.expandByObject(m);
    if (this.beds.children.length) b.expandByObject(this.beds);
    return b;
  }

  frame(box) {
    const b = box || this.bounds();
    if (b.isEmpty()) return;
    const c = b.getCenter(new THREE.Vector3());
    const r = b.getSize(new THREE.Vector3()).length() / 2;
    const d = r / Math.sin((this.camera.fov * Math.PI) / 360) * 1.05;
    const dir = new THREE.Vector3(0.55, -0.7, 0.45).normalize();
    this.camera.position.copy(c).addScaledVector(dir, d);
    this.camera.near = d / 100; this.camera.far = d * 100;
    this.camera.updateProjectionMatrix();
    this.orbit.target.copy(c);
    this.orbit.update();
    const s = Math.max(b.max.x - b.min.x, b.max.y - b.min.y) * 1.6;
    this.grid.scale.setScalar(Math.max(s, 10) / 220);
    this.grid.position.set(c.x, c.y, b.min.z);
    this.requestRender();
  }

  /**
   * Shows the gizmo for a cutting surface: kind 'plane' (point + normal: move along it, rotate
   * it), 'point' (a centre: move freely), with a visual of the given size.
   */
  showGizmo(g) {
    if (!g) {
      this.gizmo.detach();
      this.handle.visible = false;
      this.gizmoKind = null;
      this.setShells(null, [], 0);
      this.requestRender();
      return;
    }
    this.gizmoKind = g.kind;
    this.handle.visible = true;
    this.handle.position.set(...g.point);
    const n = new THREE.Vector3(...(g.normal || [0, 0, 1])).normalize();
    this.handle.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), n);
    this.planeVis.visible = g.kind === 'plane';
    const size = g.size || 100;
    this.planeVis.scale.set(size, size, 1);
    this.setShells(g.shape || null, g.radii || [], size);
    if (this.gizmo.object !== this.handle) this.gizmo.attach(this.handle);
    this.applyMode();
    this.requestRender();
  }

  /** Draws the shells of a cylinder / sphere set and a radius handle for each radius. */
  setShells(shape, radii, size) {
    this.shape = shape;
    this.radii = shape ? radii.slice() : [];
    this.shellLength = size;
    while (this.shells.length > this.radii.length) this.handle.remove(this.shells.pop());
    while (this.shells.length < this.radii.length) {
      const m = new THREE.Mesh(this.sphereGeo, this.shellMat);
      this.shells.push(m);
      this.handle.add(m);
    }
    while (this.radiusHandles.children.length > this.radii.length) this.radiusHandles.remove(this.radiusHandles.children.at(-1));
    while (this.radiusHandles.children.length < this.radii.length) {
      const h = new THREE.Mesh(this.handleGeo, this.handleMat);
      h.renderOrder = 10;
      this.radiusHandles.add(h);
    }
    this.radii.forEach((r, i) => {
      const m = this.shells[i];
      m.geometry = shape === 'sphere' ? this.sphereGeo : this.cylGeo;
      if (shape === 'sphere') m.scale.setScalar(r); else m.scale.set(r, r, size);
    });
    this.placeRadiusHandles();
    this.requestRender();
  }

  /** The axis of the selected cylinder (world), or null. */
  axis() {
    return new THREE.Vector3(0, 0, 1).applyQuaternion(this.handle.quaternion).normalize();
  }

  /**
   * Where radius handle `i` goes: the centre plus r along a direction at right angles to the
   * view (and to the axis, for a cylinder), so it sits on the shell's silhouette.
   */
  radiusHandlePoint(i) {
    const c = this.handle.position;
    const view = c.clone().sub(this.camera.position).normalize();
    let u;
    if (this.shape === 'cylinder') {
      u = new THREE.Vector3().crossVectors(this.axis(), view);
      if (u.lengthSq() < 1e-8) u = new THREE.Vector3(1, 0, 0).cross(this.axis());
    } else {
      u = new THREE.Vector3().crossVectors(view, this.camera.up);
      if (u.lengthSq() < 1e-8) u.set(1, 0, 0);
    }
    u.normalize();
    // to the camera's right, so handles of nested radii line up outward
    const right = new THREE.Vector3(1, 0, 0).applyQuaternion(this.camera.quaternion);
    if (u.dot(right) < 0) u.negate();
    return c.clone().addScaledVector(u, this.radii[i]);
  }

  placeRadiusHandles() {
    const hs = this.radiusHandles.children;
    this.radiusHandles.visible = this.handle.visible && hs.length > 0;
    if (!this.radiusHandles.visible) return;
    hs.forEach((h, i) => {
      h.position.copy(this.radiusHandlePoint(i));
      const d = h.position.distanceTo(this.camera.position);
      h.scale.setScalar(d * Math.tan((this.camera.fov * Math.PI) / 360) * 0.022);
      h.material = this.radiusDrag?.index === i ? this.handleHotMat : this.handleMat;
    });
  }

  /** Screen position (client pixels) of a world point. */
  toScreen(v) {
    const r = this.renderer.domElement.getBoundingClientRect();
    const q = v.clone().project(this.camera);
    return [r.left + ((q.x + 1) / 2) * r.width, r.top + ((1 - q.y) / 2) * r.height];
  }

  /** The radius handle under the pointer (within 12 px), or -1. */
  radiusHandleAt(x, y) {
    if (!this.radiusHandles.visible) return -1;
    let best = -1, bestD = 12;
    this.radii.forEach((_, i) => {
      const [sx, sy] = this.toScreen(this.radiusHandlePoint(i));
      const d = Math.hypot(sx - x, sy - y);
      if (d <= bestD) { best = i; bestD = d; }
    });
    return best;
  }

  /**
   * The radius the pointer at (x, y) asks for: the pointer's ray meets the plane through the
   * centre facing the camera; the radius is that point's distance from the centre (sphere)
   * or from the axis (cylinder).
   */
  radiusAt(x, y) {
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((x - r.left) / r.width) * 2 - 1, -((y - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    const c = this.handle.position;
    const n = c.clone().sub(this.camera.position).normalize();
    const hit = this.raycaster.ray.intersectPlane(new THREE.Plane().setFromNormalAndCoplanarPoint(n, c), new THREE.Vector3());
    if (!hit) return null;
    const v = hit.sub(c);
    if (this.shape === 'cylinder') v.addScaledVector(this.axis(), -v.dot(this.axis()));
    return v.length();
  }

  /** Pointer events on the radius handles (before the orbit and the move gizmo see them). */
  installRadiusDrag() {
    const el = this.renderer.domElement;
    el.addEventListener('pointerdown', (e) => {
      if (e.button !== 0) return;
      const i = this.radiusHandleAt(e.clientX, e.clientY);
      if (i < 0) return;
      e.stopImmediatePropagation();
      e.preventDefault();
      el.setPointerCapture?.(e.pointerId);
      this.radiusDrag = { index: i, pointerId: e.pointerId };
      this.lowRes(true);
      this.onGizmoStart?.();
      this.requestRender();
    }, { capture: true });
    el.addEventListener('pointermove', (e) => {
      if (!this.radiusDrag) {
        el.style.cursor = this.radiusHandleAt(e.clientX, e.clientY) >= 0 ? 'ew-resize' : '';
        return;
      }
      e.stopImmediatePropagation();
      const r = this.radiusAt(e.clientX, e.clientY);
      if (!(r > 0)) return;
      const k = this.radiusDrag.index;
      this.radii[k] = Math.max(0.1, Math.round(r * 10) / 10);
      this.setShells(this.shape, this.radii, this.shellLength);
      this.onRadiusChange?.(k, this.radii[k], this.radii.slice());
    }, { capture: true });
    const end = (e) => {
      if (!this.radiusDrag) return;
      e.stopImmediatePropagation();
      el.releasePointerCapture?.(this.radiusDrag.pointerId);
      this.radiusDrag = null;
      this.lowRes(false);
      this.onGizmoEnd?.();
      this.requestRender();
    };
    el.addEventListener('pointerup', end, { capture: true });
    el.addEventListener('pointercancel', end, { capture: true });
  }

  setMode(mode) { this.mode = mode; this.applyMode(); this.requestRender(); }

  applyMode() {
    // planes and cylinders turn (R); other centres only move
    const turns = this.gizmoKind === 'plane' || this.shape === 'cylinder';
    const mode = turns ? (this.mode || 'translate') : 'translate';
    this.gizmo.setMode(mode);
    if (this.gizmoKind === 'plane') {
      this.gizmo.setSpace('local');
      this.gizmo.showX = mode === 'rotate';
      this.gizmo.showY = mode === 'rotate';
      this.gizmo.showZ = mode === 'translate';
    } else {
      this.gizmo.setSpace(mode === 'rotate' ? 'local' : 'world');
      this.gizmo.showX = this.gizmo.showY = true;
      this.gizmo.showZ = mode === 'translate';
    }
  }

  gizmoState() {
    const n = new THREE.Vector3(0, 0, 1).applyQuaternion(this.handle.quaternion).normalize();
    const p = this.handle.position;
    return { point: [p.x, p.y, p.z], normal: [n.x, n.y, n.z] };
  }

  /**
   * Screen points of the gizmo (for tests): its centre, a point on its normal's arrow, and
   * each radius handle with the unit screen direction that makes its radius grow.
   */
  gizmoScreen() {
    const p = this.handle.position.clone();
    const n = new THREE.Vector3(0, 0, 1).applyQuaternion(this.handle.quaternion).normalize();
    const dist = p.distanceTo(this.camera.position);
    const factor = dist * Math.min(1.9 * Math.tan(Math.PI * this.camera.fov / 360) / this.camera.zoom, 7) / 7 * this.gizmo.size;
    const c = this.toScreen(p);
    const radius = this.radiusHandles.visible ? this.radii.map((_, i) => {
      const at = this.toScreen(this.radiusHandlePoint(i));
      const l = Math.hypot(at[0] - c[0], at[1] - c[1]) || 1;
      return { at, out: [(at[0] - c[0]) / l, (at[1] - c[1]) / l] };
    }) : [];
    return {
      center: c,
      arrow: this.toScreen(p.clone().addScaledVector(n, 0.45 * factor)),
      tip: this.toScreen(p.clone().addScaledVector(n, 1.2 * factor)),
      radius,
    };
  }

  /**
   * Plates: puts the plates side by side (rows of up to ceil(sqrt(n))) and draws each bed's
   * outline with its label ("group · plate N"). `plates` is the cut answer's plate list
   * (bed sizes), or null for the assembled and exploded views. Returns each plate's offset.
   */
  setPlates(plates) {
    for (const c of [...this.beds.children]) {
      this.beds.remove(c);
      c.traverse((o) => { o.geometry?.dispose(); o.material?.map?.dispose(); o.material?.dispose(); });
    }
    this.plateOffsets = [];
    this.grid.visible = !plates;
    if (!plates) { this.requestRender(); return this.plateOffsets; }
    const cols = Math.ceil(Math.sqrt(plates.length));
    const gap = 20;
    let y = 0, rowH = 0, x = 0;
    plates.forEach((pl, i) => {
      if (i % cols === 0 && i > 0) { y -= rowH + gap; x = 0; rowH = 0; }
      const [bx, by] = pl.bed;
      this.plateOffsets.push([x, y - by]);
      this.beds.add(this.bedOutline(x, y - by, bx, by, `${pl.group} · plate ${pl.number}`));
      x += bx + gap;
      rowH = Math.max(rowH, by);
    });
    this.requestRender();
    return this.plateOffsets;
  }

  /** One bed: a filled rectangle, its outline and a label above its back edge. */
  bedOutline(x, y, w, h, label) {
    const g = new THREE.Group();
    g.name = 'bed';
    g.userData.label = label;
    const fill = new THREE.Mesh(new THREE.PlaneGeometry(w, h),
      new THREE.MeshBasicMaterial({ color: 0xd6dbe1, side: THREE.DoubleSide, depthWrite: false }));
    fill.position.set(x + w / 2, y + h / 2, -0.05);
    const pts = [[x, y], [x + w, y], [x + w, y + h], [x, y + h]].map(([a, b]) => new THREE.Vector3(a, b, 0));
    const line = new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(pts),
      new THREE.LineBasicMaterial({ color: 0x1b3a6b }));
    const cv = document.createElement('canvas');
    cv.width = 512; cv.height = 64;
    const cx = cv.getContext('2d');
    cx.font = 'bold 40px sans-serif';
    cx.fillStyle = '#ffffffd0';
    cx.fillRect(0, 0, Math.min(512, cx.measureText(label).width + 16), 64);
    cx.fillStyle = '#1b3a6b';
    cx.textBaseline = 'middle';
    cx.fillText(label, 8, 32);
    const tex = new THREE.CanvasTexture(cv);
    tex.colorSpace = THREE.SRGBColorSpace;
    // a sprite: it faces the camera, so the label reads from any side
    const text = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex, depthTest: false, transparent: true }));
    const lw = Math.max(w * 0.9, 40);
    text.scale.set(lw, lw / 8, 1);
    text.center.set(0, 0);
    text.position.set(x, y + h, 2);
    text.renderOrder = 5;
    g.add(fill, line, text);
    return g;
  }
}
