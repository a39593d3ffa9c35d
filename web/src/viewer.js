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
    this.renderer = new THREE.WebGLRenderer({ antialias: aa, preserveDrawingBuffer: true });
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
    this.pieceCaps = [];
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
    this.sphereVis = new THREE.Mesh(new THREE.SphereGeometry(1, 32, 16),
      new THREE.MeshBasicMaterial({ color: 0x2f6fd6, wireframe: true, transparent: true, opacity: 0.25 }));
    this.handle.add(this.sphereVis);
    this.cylVis = new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 48, 1, true),
      new THREE.MeshBasicMaterial({ color: 0x2f6fd6, wireframe: true, transparent: true, opacity: 0.25 }));
    this.cylVis.rotation.x = Math.PI / 2; // cylinder axis along the handle's +Z
    this.handle.add(this.cylVis);
    this.handle.visible = false;

    this.gizmo = new TransformControls(this.camera, this.renderer.domElement);
    this.gizmo.setSpace('local');
    this.gizmo.setSize(1.1);
    this.gizmoHelper = this.gizmo.getHelper();
    this.scene.add(this.gizmoHelper);
    this.basePixelRatio = this.renderer.getPixelRatio();
    const lowRes = (on) => {
      if (!this.software) return;
      this.renderer.setPixelRatio(on ? this.basePixelRatio * 0.5 : this.basePixelRatio);
      this.resize();
      this.requestRender();
    };
    this.orbit.addEventListener('start', () => lowRes(true));
    this.orbit.addEventListener('end', () => lowRes(false));
    this.gizmo.addEventListener('dragging-changed', (e) => {
      lowRes(e.value);
      this.orbit.enabled = !e.value;
      if (e.value) this.onGizmoStart?.();
      else this.onGizmoEnd?.();
    });
    this.gizmo.addEventListener('objectChange', () => this.onGizmoChange?.(this.gizmoState()));
    this.gizmoKind = null;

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
    this.orbit.addEventListener('change', () => this.requestRender());
    this.gizmo.addEventListener('change', () => this.requestRender());
    new ResizeObserver(() => { this.resize(); this.requestRender(); }).observe(container);
    this.resize();
    const loop = () => {
      if (this.dirty || this.continuous) {
        this.dirty = false;
        this.frames++;
        if (this.continuous) this.orbitStep();
        this.renderer.render(this.scene, this.camera);
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  requestRender() { this.dirty = true; }

  /** Turns the camera a little about the target (used while measuring fps). */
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
  setPieces(pieces, colors) {
    for (const m of this.meshes) { m.geometry.dispose(); m.material.dispose(); this.group.remove(m); }
    this.meshes = [];
    this.pieceCaps = pieces.map((p) => p.caps);
    let nv = 0, nt = 0;
    this.vertStart = [];
    this.triStart = [];
    for (const p of pieces) {
      this.vertStart.push(nv); this.triStart.push(nt);
      nv += p.positions.length / 3; nt += p.index.length / 3;
    }
    this.vertStart.push(nv); this.triStart.push(nt);
    if (nt === 0) { this.requestRender(); return; }
    const pos = new Float32Array(nv * 3);
    const idx = new Uint32Array(nt * 3);
    pieces.forEach((p, i) => {
      pos.set(p.positions, this.vertStart[i] * 3);
      const off = this.vertStart[i], at = this.triStart[i] * 3;
      for (let k = 0; k < p.index.length; k++) idx[at + k] = p.index[k] + off;
    });
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(nv * 3), 3));
    g.setIndex(new THREE.BufferAttribute(idx, 1));
    g.computeBoundingBox();
    g.computeBoundingSphere();
    const mesh = new THREE.Mesh(g, this.material());
    this.group.add(mesh);
    this.meshes.push(mesh);
    this.colors = colors.slice();
    this.paint();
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
      for (let v = this.vertStart[i]; v < this.vertStart[i + 1]; v++) {
        a[v * 3] = c.r; a[v * 3 + 1] = c.g; a[v * 3 + 2] = c.b;
      }
    }
    attr.needsUpdate = true;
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
    const cap = this.pieceCaps[piece]?.[hit.faceIndex - this.triStart[piece]] ?? -1;
    return { piece, cap };
  }

  bounds() {
    const b = new THREE.Box3();
    for (const m of this.meshes) b.expandByObject(m);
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

  setBed(bed, show) {
    if (show) {
      this.grid.scale.setScalar(1);
      this.grid.scale.set(bed[0] / 220, 1, bed[1] / 220);
      this.grid.position.set(bed[0] / 2, bed[1] / 2, 0);
    }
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
      this.requestRender();
      return;
    }
    this.gizmoKind = g.kind;
    this.handle.visible = true;
    this.handle.position.set(...g.point);
    const n = new THREE.Vector3(...(g.normal || [0, 0, 1])).normalize();
    this.handle.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), n);
    this.planeVis.visible = g.kind === 'plane';
    this.sphereVis.visible = g.shape === 'sphere';
    this.cylVis.visible = g.shape === 'cylinder';
    const size = g.size || 100;
    this.planeVis.scale.set(size, size, 1);
    const r = g.radius || size / 4;
    this.sphereVis.scale.setScalar(r);
    this.cylVis.scale.set(r, size, r);
    if (this.gizmo.object !== this.handle) this.gizmo.attach(this.handle);
    this.applyMode();
    this.requestRender();
  }

  setMode(mode) { this.mode = mode; this.applyMode(); this.requestRender(); }

  applyMode() {
    const mode = this.gizmoKind === 'plane' ? (this.mode || 'translate') : 'translate';
    this.gizmo.setMode(mode);
    if (this.gizmoKind === 'plane') {
      this.gizmo.setSpace('local');
      this.gizmo.showX = mode === 'rotate';
      this.gizmo.showY = mode === 'rotate';
      this.gizmo.showZ = mode === 'translate';
    } else {
      this.gizmo.setSpace('world');
      this.gizmo.showX = this.gizmo.showY = this.gizmo.showZ = true;
    }
  }

  gizmoState() {
    const n = new THREE.Vector3(0, 0, 1).applyQuaternion(this.handle.quaternion).normalize();
    const p = this.handle.position;
    return { point: [p.x, p.y, p.z], normal: [n.x, n.y, n.z] };
  }

  /** Screen points of the gizmo (for tests): its centre and a point on its normal's arrow. */
  gizmoScreen() {
    const r = this.renderer.domElement.getBoundingClientRect();
    const toScreen = (v) => {
      const q = v.clone().project(this.camera);
      return [r.left + (q.x + 1) / 2 * r.width, r.top + (1 - q.y) / 2 * r.height];
    };
    const p = this.handle.position.clone();
    const n = new THREE.Vector3(0, 0, 1).applyQuaternion(this.handle.quaternion).normalize();
    const dist = p.distanceTo(this.camera.position);
    const factor = dist * Math.min(1.9 * Math.tan(Math.PI * this.camera.fov / 360) / this.camera.zoom, 7) / 7 * this.gizmo.size;
    return { center: toScreen(p), arrow: toScreen(p.clone().addScaledVector(n, 0.45 * factor)), tip: toScreen(p.clone().addScaledVector(n, 1.2 * factor)) };
  }
}
