// Tessera Studio: the page's state is a recipe (tessera_design::Recipe as JSON). Every edit
// changes the recipe and sends it; the server answers with the pieces.
import './style.css';
import { Api } from './api.js';
import { Viewer } from './viewer.js';
import {
  KINDS, defaultSpec, parsePlane, formatPlane, withPoint, withPointAxis, parseCurved, radiiOf, withRadii,
  sanitizeGroup, fmt, setHelp,
} from './sets.js';

const $ = (s) => document.querySelector(s);
const api = new Api();
const viewer = new Viewer($('#view'));

let recipe = {
  input: { mesh: 'model' },
  cut: [],
  paint: { palette: 'filament-basic', rule: 'cycle' },
  layout: { mode: 'assembled', gap: 8, bed: [220, 220, 250] },
  output: { path: 'studio.3mf', flavor: 'standard' },
};
let info = null; // /api/info
let input = null; // the opened model's description
let result = null; // last cut's JSON
let selSet = -1;
let selPiece = -1;
let lastLayoutMode = null;

// ---------- status ----------
function showError(msg) {
  const s = $('#status');
  s.className = 'error';
  s.textContent = msg;
}
function showInfo(msg) {
  const s = $('#status');
  s.className = msg ? 'info' : '';
  s.textContent = msg || '';
}
window.addEventListener('error', (e) => showError(`Something went wrong in the page: ${e.message}`));
window.addEventListener('unhandledrejection', (e) => showError(e.reason?.message || String(e.reason)));

// ---------- undo / redo ----------
const undoStack = [];
const redoStack = [];
function snapshot() { return JSON.stringify(recipe); }
function pushUndo(snap) {
  if (undoStack.length && undoStack[undoStack.length - 1] === snap) return;
  undoStack.push(snap);
  if (undoStack.length > 300) undoStack.shift();
  redoStack.length = 0;
  updateUndoButtons();
}
function commit() { pushUndo(snapshot()); }
function restore(text) {
  recipe = JSON.parse(text);
  if (selSet >= recipe.cut.length) selSet = recipe.cut.length - 1;
  renderAll();
  scheduleCut(0);
}
function undo() {
  if (!undoStack.length) return;
  redoStack.push(snapshot());
  restore(undoStack.pop());
  updateUndoButtons();
}
function redo() {
  if (!redoStack.length) return;
  undoStack.push(snapshot());
  restore(redoStack.pop());
  updateUndoButtons();
}
function updateUndoButtons() {
  $('#undo').disabled = !undoStack.length;
  $('#redo').disabled = !redoStack.length;
}

// ---------- cutting (newest request wins) ----------
// Every edit sends the whole recipe at once (coalesced to one request per task). The server
// answers an overtaken request `409 superseded` at once, even while it waits behind a running
// job, and cancels a running job at its next check; the page ignores whatever still comes back
// for an older request. While a drag goes on and nothing new has been drawn for FOLLOW_MS, the
// request on its way is let finish (the newest edit waits for it), so the view follows the drag
// instead of showing nothing until the pointer stops; the pointer's release sends the newest
// edit at once.
const FOLLOW_MS = 250;
let cutTimer = null;
let inFlight = null; // the request whose answer the page waits for: its trace record
let pending = false; // an edit waits for `inFlight` (only while dragging, see above)
let dragging = false;
let idleWaiters = [];
let haveRev = null; // the geometry revision on screen (the server sends geometry when it differs)
let cutSeq = 0;
/**
 * Where the time goes (the latency measurement reads it): the last pointer event over the
 * view, the last edit, when the newest answer was applied and drawn, and per request a trace
 * record of performance.now() stamps — edit (the last edit it carries), sent, head (first
 * byte), body, parsed, built (the scene's geometry made), dom (the piece list), shown (the
 * frame that draws it issued), gpu (that frame finished on the GPU), full (the first frame at
 * full resolution finished) — and the server's own timing_ms.
 */
const timing = { lastMs: null, serverMs: null, history: [], lastPointer: 0, lastEdit: 0, appliedAt: 0, shownAt: 0, trace: [] };
// For the latency measurement: when the user last moved the pointer over the view.
document.querySelector('#view').addEventListener('pointermove', () => { timing.lastPointer = performance.now(); }, true);

function scheduleCut(delay = 0) {
  if (!input) return;
  timing.lastEdit = performance.now();
  clearTimeout(cutTimer);
  cutTimer = setTimeout(runCut, delay);
}

function settle() {
  if (!inFlight && !pending && cutTimer === null) {
    const w = idleWaiters; idleWaiters = [];
    w.forEach((f) => f());
  }
}

/** A drag of a gizmo or a radius handle starts or ends; its end sends the newest edit now. */
function setDragging(on) {
  dragging = on;
  if (!on && pending) { pending = false; runCut(); }
  // the view stays as it is drawn while moving until the drag's cut is drawn (no switch to
  // full resolution and back in between: each costs a canvas resize)
  if (!on && inFlight) viewer.setMotion('awaiting', true);
}

function runCut() {
  clearTimeout(cutTimer);
  cutTimer = null;
  if (inFlight && dragging && performance.now() - timing.appliedAt > FOLLOW_MS) { pending = true; return; }
  const sent = snapshot();
  const rec = { seq: ++cutSeq, edit: timing.lastEdit, sent: performance.now() };
  timing.trace.push(rec);
  if (timing.trace.length > 200) timing.trace.splice(0, 100);
  inFlight = rec;
  api.cut(JSON.parse(sent), haveRev, rec, viewer.lodOn ? viewer.lodBudget : null).then(({ meta, geometry, standin }) => {
    if (inFlight !== rec) { rec.stale = true; return; }
    applyResult(meta, geometry, rec, standin);
    const ms = performance.now() - rec.sent;
    timing.lastMs = ms;
    timing.serverMs = meta.timing_ms?.total;
    rec.server = meta.timing_ms;
    timing.history.push({ ms, server: meta.timing_ms, triangles: meta.input?.triangles });
    $('#timing').textContent = `cut + show ${ms.toFixed(0)} ms (server ${meta.timing_ms.total.toFixed(0)} ms${meta.timing_ms.cut_cached ? ', cut reused' : ''})`;
    if (!pending) showInfo(meta.warnings.length ? `Note: ${meta.warnings.join('; ')}` : '');
  }, (e) => {
    rec.error = e.code;
    if (inFlight !== rec) return;
    if (e.code !== 'superseded') {
      showError(e.message);
      markSetErrors(e.message);
    }
  }).finally(() => {
    if (inFlight !== rec) return;
    inFlight = null;
    if (pending) { pending = false; runCut(); } else {
      if (viewer.motion.has('awaiting')) viewer.setMotion('awaiting', false);
      settle();
    }
  });
}

/** Resolves when no cut is scheduled or running (exports wait for the current cut). */
function idle() {
  return new Promise((res) => { idleWaiters.push(res); settle(); });
}

function applyResult(meta, geometry, rec = null, standin = null) {
  result = meta;
  timing.appliedAt = performance.now();
  if (rec) rec.applied = timing.appliedAt;
  markSetErrors(null);
  const colors = meta.pieces.map((p) => p.color_hex);
  if (geometry) {
    haveRev = meta.rev;
    const plates = recipe.layout.mode === 'plates' ? meta.plates : null;
    viewer.setPlates(plates);
    viewer.setPieces(geometry, colors, plates ? meta.pieces.map((p) => p.plate - 1) : null, standin, meta);
    if (lastLayoutMode !== recipe.layout.mode || !viewer.framed) {
      viewer.frame();
      viewer.framed = true;
      lastLayoutMode = recipe.layout.mode;
    }
  } else {
    viewer.setColors(colors);
  }
  if (rec) rec.built = performance.now();
  if (selPiece >= meta.pieces.length) selPiece = -1;
  viewer.setSelected(selPiece);
  renderPieces();
  renderCapSelect();
  renderPieceEditor();
  if (rec) rec.dom = performance.now();
  viewer.whenDrawn((f) => {
    timing.shownAt = f.issued;
    if (rec) { rec.shown = f.issued; rec.gpu = f.done; rec.shownRes = f.res; }
  }, (f) => { if (rec) rec.full = f.done; });
}

function markSetErrors(msg) {
  document.querySelectorAll('#sets li').forEach((li) => li.title = '');
  if (!msg) return;
  const m = /set (\d+)/i.exec(msg);
  if (m) {
    const li = document.querySelectorAll('#sets li')[Number(m[1]) - 1] || document.querySelectorAll('#sets li')[Number(m[1])];
    if (li) li.title = msg;
  }
}

// ---------- open ----------
async function openWith(promise, meshName) {
  showInfo('Opening…');
  try {
    const inp = await promise;
    setInput(inp, meshName ?? inp.name);
    showInfo('');
  } catch (e) {
    showError(`Could not open the model: ${e.message}`);
  }
}

function setInput(inp, meshName) {
  input = inp;
  recipe.input.mesh = meshName;
  viewer.framed = false;
  const lines = inp.repair_lines || [];
  const bb = inp.bbox;
  const size = bb.max.map((v, i) => v - bb.min[i]);
  $('#input-info').innerHTML = `
    <div><strong>${escapeHtml(inp.name)}</strong> (${escapeHtml(inp.format)}): ${inp.triangles.toLocaleString()} triangles,
    ${size.map((v) => v.toFixed(1)).join(' × ')} mm, ${(inp.volume / 1000).toFixed(1)} cm³</div>
    <div>Repair: ${lines.length ? '' : 'nothing to fix — the mesh is a clean closed solid.'}</div>
    ${lines.length ? `<ul>${lines.map((l) => `<li>${escapeHtml(l)}</li>`).join('')}</ul>` : ''}
    ${inp.closed ? '' : '<div class="warn">The mesh is still open after repair: cuts will be refused unless you allow open input.</div>'}`;
  renderAll();
  scheduleCut(0);
}

function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c]));
}

$('#file').addEventListener('change', (e) => {
  const f = e.target.files[0];
  if (f) openWith(api.upload(f), f.name);
  e.target.value = '';
});
$('#open-demo').addEventListener('click', () => {
  const d = $('#demo').value;
  openWith(api.demo(d), `demo:${d}`);
});
let dragDepth = 0;
window.addEventListener('dragenter', (e) => { e.preventDefault(); dragDepth++; $('#drop').hidden = false; });
window.addEventListener('dragleave', () => { if (--dragDepth <= 0) { dragDepth = 0; $('#drop').hidden = true; } });
window.addEventListener('dragover', (e) => e.preventDefault());
window.addEventListener('drop', (e) => {
  e.preventDefault();
  dragDepth = 0;
  $('#drop').hidden = true;
  const f = e.dataTransfer.files[0];
  if (!f) return;
  if (f.name.toLowerCase().endsWith('.toml')) loadRecipeFile(f);
  else openWith(api.upload(f), f.name);
});

// ---------- cutting sets ----------
function centre() {
  if (!input) return [0, 0, 0];
  return input.bbox.min.map((v, i) => (v + input.bbox.max[i]) / 2);
}
function extent() {
  if (!input) return 100;
  const b = input.bbox;
  return Math.hypot(...b.max.map((v, i) => v - b.min[i]));
}

function kindOf(entry) { return Object.keys(entry).find((k) => entry[k] !== null && entry[k] !== undefined); }

function addSet(kind, spec) {
  commit();
  recipe.cut.push({ [kind]: spec ?? defaultSpec(kind, input) });
  selSet = recipe.cut.length - 1;
  renderSets();
  scheduleCut(0);
}

function renderSets() {
  const ol = $('#sets');
  ol.innerHTML = '';
  recipe.cut.forEach((entry, i) => {
    const kind = kindOf(entry);
    const li = document.createElement('li');
    li.className = i === selSet ? 'sel' : '';
    li.dataset.index = i;
    li.innerHTML = `<span class="kind">${i + 1}. ${kind.replace('_', '-')}</span>`;
    const inp = document.createElement('input');
    inp.className = 'spec';
    inp.value = entry[kind];
    inp.spellcheck = false;
    let snap = null;
    inp.addEventListener('focus', () => { snap = snapshot(); selectSet(i, false); });
    inp.addEventListener('input', () => {
      recipe.cut[i] = { [kind]: inp.value };
      syncGizmo();
      renderSetEditor();
      scheduleCut(250);
    });
    inp.addEventListener('change', () => { if (snap) pushUndo(snap); snap = snapshot(); });
    li.appendChild(inp);
    for (const [label, title, fn] of [
      ['↑', 'move up (Alt+↑)', () => moveSet(i, -1)],
      ['↓', 'move down (Alt+↓)', () => moveSet(i, 1)],
      ['✕', 'delete (Delete)', () => deleteSet(i)],
    ]) {
      const b = document.createElement('button');
      b.textContent = label;
      b.title = title;
      b.addEventListener('click', (e) => { e.stopPropagation(); fn(); });
      li.appendChild(b);
    }
    li.addEventListener('click', () => selectSet(i));
    ol.appendChild(li);
  });
  if (!recipe.cut.length) ol.innerHTML = '<li class="hint">No cutting set yet: the model is one piece. Add one above (P adds a plane).</li>';
  renderSetEditor();
  syncGizmo();
}

function selectSet(i, rerender = true) {
  selSet = i;
  if (rerender) renderSets();
  else {
    document.querySelectorAll('#sets li').forEach((li) => li.classList.toggle('sel', Number(li.dataset.index) === i));
    renderSetEditor();
    syncGizmo();
  }
}

function moveSet(i, d) {
  const j = i + d;
  if (j < 0 || j >= recipe.cut.length) return;
  commit();
  [recipe.cut[i], recipe.cut[j]] = [recipe.cut[j], recipe.cut[i]];
  selSet = j;
  renderSets();
  scheduleCut(0);
}

function deleteSet(i) {
  if (i < 0 || i >= recipe.cut.length) return;
  commit();
  recipe.cut.splice(i, 1);
  selSet = Math.min(selSet, recipe.cut.length - 1);
  renderSets();
  scheduleCut(0);
}

function renderSetEditor() {
  const ed = $('#set-editor');
  const entry = recipe.cut[selSet];
  if (!entry) { ed.innerHTML = ''; return; }
  const kind = kindOf(entry);
  const text = entry[kind];
  let html = `<p class="hint">${setHelp(kind)}</p>`;
  if (kind === 'plane') {
    const pl = parsePlane(text, centre());
    if (pl) {
      html += `<div class="grid3"><span>point</span>${pl.point.map((v, k) => `<input type="number" step="0.5" data-pl="p${k}" value="${fmt(v)}">`).join('')}
        <span>normal</span>${pl.normal.map((v, k) => `<input type="number" step="0.05" data-pl="n${k}" value="${fmt(v)}">`).join('')}</div>
        <p class="hint">Drag the arrow in the view to move the plane along its normal; Rotate (R) turns it.</p>`;
    }
  } else if (['radial', 'cylinder', 'sphere'].includes(kind)) {
    const c = parseCurved(kind, text);
    const p = c?.point || centre();
    const num = (v, attr, step) => `<input type="number" step="${step}" ${attr} value="${fmt(v)}">`;
    html += `<div class="grid3"><span>centre</span>${p.map((v, k) => num(v, `data-pt="${k}"`, 0.5)).join('')}`;
    if (kind === 'cylinder' && c) html += `<span>axis</span>${c.axis.map((v, k) => num(v, `data-ax="${k}"`, 0.05)).join('')}`;
    html += '</div>';
    const radii = kind === 'radial' ? null : radiiOf(kind, text);
    if (radii) {
      html += `<div class="row radii"><span>radius</span>${radii.map((r, k) => num(r, `data-r="${k}" class="n" min="0.1"`, 0.5)).join('')}
        <button id="radius-add" title="add a concentric surface">+</button>${radii.length > 1 ? '<button id="radius-del" title="remove the last radius">−</button>' : ''}</div>`;
    }
    html += `<p class="hint">Drag the gizmo in the view to move the centre${kind === 'cylinder' ? '; Rotate (R) turns the axis' : ''}.
      ${radii ? 'Drag an orange handle to change its radius.' : kind === 'radial' ? '' : 'Give the radii as <code>r=…</code> to drag them.'}</p>`;
  }
  ed.innerHTML = html;
  let snap = null;
  ed.querySelectorAll('input').forEach((el) => {
    el.addEventListener('focus', () => { snap = snapshot(); });
    el.addEventListener('input', () => {
      const cur = recipe.cut[selSet];
      if (kind === 'plane') {
        const pl = parsePlane(cur.plane, centre()) || { point: centre(), normal: [0, 0, 1] };
        ed.querySelectorAll('input[data-pl]').forEach((f) => {
          const v = Number(f.value);
          if (!Number.isFinite(v)) return;
          const k = Number(f.dataset.pl[1]);
          if (f.dataset.pl[0] === 'p') pl.point[k] = v; else pl.normal[k] = v;
        });
        if (Math.hypot(...pl.normal) === 0) { showError('The plane normal cannot be 0,0,0.'); return; }
        recipe.cut[selSet] = { plane: formatPlane(pl.point, pl.normal) };
      } else {
        const p = [...ed.querySelectorAll('input[data-pt]')].map((f) => Number(f.value));
        if (p.some((v) => !Number.isFinite(v))) return;
        let t = cur[kind];
        const ax = [...ed.querySelectorAll('input[data-ax]')].map((f) => Number(f.value));
        if (ax.length === 3) {
          if (ax.some((v) => !Number.isFinite(v))) return;
          if (Math.hypot(...ax) === 0) { showError('The cylinder axis cannot be 0,0,0.'); return; }
          const old = parseCurved(kind, t);
          t = old && old.axis.every((v, k) => Math.abs(v - ax[k]) < 1e-9) ? withPoint(kind, t, p) : withPointAxis(kind, t, p, ax);
        } else t = withPoint(kind, t, p);
        const rs = [...ed.querySelectorAll('input[data-r]')].map((f) => Number(f.value));
        if (rs.length) {
          if (rs.some((v) => !(v > 0))) { showError('Every radius must be a positive number of mm.'); return; }
          t = withRadii(kind, t, rs);
        }
        recipe.cut[selSet] = { [kind]: t };
      }
      const li = document.querySelectorAll('#sets li input.spec')[selSet];
      if (li) li.value = Object.values(recipe.cut[selSet])[0];
      syncGizmo();
      scheduleCut(120);
    });
    el.addEventListener('change', () => { if (snap) pushUndo(snap); snap = null; });
  });
  const editRadii = (f) => {
    const cur = recipe.cut[selSet];
    const rs = radiiOf(kind, cur[kind]);
    if (!rs) return;
    commit();
    recipe.cut[selSet] = { [kind]: withRadii(kind, cur[kind], f(rs)) };
    renderSets();
    scheduleCut(0);
  };
  ed.querySelector('#radius-add')?.addEventListener('click', () => editRadii((rs) => [...rs, Math.round(rs.at(-1) * 1.5 * 10) / 10]));
  ed.querySelector('#radius-del')?.addEventListener('click', () => editRadii((rs) => rs.slice(0, -1)));
}

function syncGizmo() {
  const entry = recipe.cut[selSet];
  if (!entry || !input) { viewer.showGizmo(null); return; }
  const kind = kindOf(entry);
  const text = entry[kind];
  const size = extent() * 1.1;
  if (kind === 'plane') {
    const pl = parsePlane(text, centre());
    if (pl) viewer.showGizmo({ kind: 'plane', point: pl.point, normal: pl.normal, size });
    else viewer.showGizmo(null);
  } else if (['radial', 'cylinder', 'sphere'].includes(kind)) {
    const c = parseCurved(kind, text);
    if (!c) { viewer.showGizmo(null); return; }
    const shape = kind === 'radial' ? null : kind;
    viewer.showGizmo({ kind: 'point', point: c.point || centre(), normal: c.axis, size, shape, radii: shape ? radiiOf(kind, text) || [] : [] });
  } else {
    viewer.showGizmo(null);
  }
}

let gizmoSnap = null;
viewer.onGizmoStart = () => { gizmoSnap = snapshot(); setDragging(true); };
viewer.onGizmoEnd = () => { if (gizmoSnap && gizmoSnap !== snapshot()) pushUndo(gizmoSnap); gizmoSnap = null; setDragging(false); };
viewer.onGizmoChange = (g) => {
  const entry = recipe.cut[selSet];
  if (!entry) return;
  const kind = kindOf(entry);
  if (kind === 'plane') recipe.cut[selSet] = { plane: formatPlane(g.point, g.normal) };
  else if (kind === 'cylinder' && viewer.gizmo.mode === 'rotate') recipe.cut[selSet] = { [kind]: withPointAxis(kind, entry[kind], g.point, g.normal) };
  else recipe.cut[selSet] = { [kind]: withPoint(kind, entry[kind], g.point) };
  const li = document.querySelectorAll('#sets li input.spec')[selSet];
  if (li) li.value = Object.values(recipe.cut[selSet])[0];
  const ed = $('#set-editor');
  const vals = kind === 'plane' || kind === 'cylinder' ? [...g.point, ...g.normal] : g.point;
  ed.querySelectorAll('input[data-pl], input[data-pt], input[data-ax]').forEach((f, k) => { if (k < vals.length) f.value = fmt(vals[k]); });
  scheduleCut(0);
};
viewer.onRadiusChange = (k, r, radii) => {
  const entry = recipe.cut[selSet];
  if (!entry) return;
  const kind = kindOf(entry);
  recipe.cut[selSet] = { [kind]: withRadii(kind, entry[kind], radii) };
  const li = document.querySelectorAll('#sets li input.spec')[selSet];
  if (li) li.value = recipe.cut[selSet][kind];
  const f = document.querySelector(`#set-editor input[data-r="${k}"]`);
  if (f) f.value = fmt(r);
  scheduleCut(0);
};

$('#add-set').addEventListener('click', () => addSet($('#add-kind').value));
$('#mode-move').addEventListener('click', () => setGizmoMode('translate'));
$('#mode-rotate').addEventListener('click', () => setGizmoMode('rotate'));
$('#fit').addEventListener('click', () => viewer.frame());
function setGizmoMode(m) {
  viewer.setMode(m);
  $('#mode-move').classList.toggle('on', m === 'translate');
  $('#mode-rotate').classList.toggle('on', m === 'rotate');
}

for (const [id, key] of [['#allow-miss', 'allow_miss'], ['#allow-open', 'allow_open']]) {
  $(id).addEventListener('change', () => {
    commit();
    recipe.cut_options = { ...(recipe.cut_options || {}), [key]: $(id).checked };
    scheduleCut(0);
  });
}
function renderCutOptions() {
  $('#allow-miss').checked = !!recipe.cut_options?.allow_miss;
  $('#allow-open').checked = !!recipe.cut_options?.allow_open;
}

// ---------- connectors ----------
// recipe.connectors is the recipe's [[connectors]] (tessera_connect::ConnectorSpec): empty
// fields are left out, so the recipe keeps the documented defaults (docs/connectors.md).
const CONN_FIELDS = [
  ['d', 'diameter', 'mm: of the pin, peg or magnet', (k) => (k === 'magnet' ? 6 : 5)],
  ['depth', 'depth', 'mm per side (magnets: their height)', (k) => (k === 'magnet' ? 3 : 6)],
  ['clearance', 'clearance', 'mm per side (0.15: sliding fit)', () => 0.15],
  ['count', 'count', 'most connectors on one cap', () => 4],
  ['spacing', 'spacing', 'mm between connectors of one cap', () => 30],
];

let renderingConnectors = false;
function renderConnectors() {
  if (renderingConnectors) return;
  renderingConnectors = true;
  try { renderConnectorsNow(); } finally { renderingConnectors = false; }
}
function renderConnectorsNow() {
  const box = $('#connectors');
  const list = recipe.connectors || [];
  if (!list.length) {
    box.innerHTML = '<p class="hint">None: pieces are glued flat. Connectors go on flat caps (planes), where they fit.</p>';
    return;
  }
  box.innerHTML = list.map((c, i) => `<div class="conn" data-i="${i}">
    <div class="row"><select data-f="kind">${['dowel', 'plug', 'key', 'magnet'].map((k) => `<option${k === c.kind ? ' selected' : ''}>${k}</option>`).join('')}</select>
      <select data-f="set" title="the caps of which cutting set"><option value="">every set</option>${recipe.cut.map((_, k) => `<option value="${k + 1}"${c.set === k + 1 ? ' selected' : ''}>set ${k + 1}</option>`).join('')}</select>
      <button data-del title="remove">✕</button></div>
    <div class="grid5">${CONN_FIELDS.map(([f, label, title, def]) => `<label title="${title}">${label}<input type="number" min="0" step="${f === 'count' ? 1 : f === 'clearance' ? 0.05 : 0.5}" data-f="${f}" placeholder="${def(c.kind)}" value="${c[f] ?? ''}"></label>`).join('')}</div>
  </div>`).join('');
  box.querySelectorAll('.conn').forEach((div) => {
    const i = Number(div.dataset.i);
    div.querySelector('[data-del]').addEventListener('click', () => {
      commit();
      recipe.connectors.splice(i, 1);
      renderConnectors();
      scheduleCut(0);
    });
    div.querySelectorAll('[data-f]').forEach((el) => el.addEventListener('change', () => {
      commit();
      const c = { ...recipe.connectors[i] };
      const f = el.dataset.f;
      if (f === 'kind') c.kind = el.value;
      else if (el.value === '') delete c[f];
      else {
        const v = Number(el.value);
        if (!Number.isFinite(v) || v < 0) { showError(`The connector's ${f} must be a number ≥ 0.`); return; }
        c[f] = f === 'count' || f === 'set' ? Math.round(v) : v;
      }
      recipe.connectors[i] = c;
      // a new kind changes the defaults shown; other fields keep their input (re-rendering
      // would remove the field being left, whose blur fires this handler again)
      if (f === 'kind') renderConnectors();
      scheduleCut(0);
    }));
  });
}

$('#add-conn').addEventListener('click', () => {
  commit();
  recipe.connectors = [...(recipe.connectors || []), { kind: $('#conn-kind').value }];
  renderConnectors();
  scheduleCut(0);
});

// ---------- paint ----------
function currentPaletteColors() {
  const p = recipe.paint.palette;
  if (typeof p === 'string') return info?.palettes.find((x) => x.name === p)?.colors || [];
  if (Array.isArray(p)) return p.map((c) => (typeof c === 'string' ? { name: c, hex: c.startsWith('#') ? c : null } : { name: c.name, hex: c.color }));
  return [];
}

function renderPaint() {
  const p = recipe.paint;
  const pal = $('#palette');
  pal.value = typeof p.palette === 'string' ? p.palette : 'custom';
  $('#custom-palette').hidden = pal.value !== 'custom';
  if (Array.isArray(p.palette)) $('#custom-colors').value = p.palette.map((c) => (typeof c === 'string' ? c : c.color)).join(', ');
  $('#rule').value = p.rule || 'cycle';
  $('#gradient').hidden = p.rule !== 'gradient';
  if (p.gradient) {
    $('#g-axis').value = p.gradient.axis || 'z';
    $('#g-from').value = toHex(p.gradient.from) || '#1b3a6b';
    $('#g-to').value = toHex(p.gradient.to) || '#f2c14e';
    $('#g-steps').value = p.gradient.steps ?? '';
  }
}
function toHex(c) { return typeof c === 'string' && /^#[0-9a-f]{6}$/i.test(c) ? c : null; }

$('#palette').addEventListener('change', () => {
  commit();
  const v = $('#palette').value;
  if (v === 'custom') {
    recipe.paint.palette = ($('#custom-colors').value || 'red, #1b3a6b, gold').split(',').map((s) => s.trim()).filter(Boolean);
  } else recipe.paint.palette = v;
  renderPaint();
  renderPieceEditor();
  scheduleCut(0);
});
$('#custom-colors').addEventListener('change', () => {
  commit();
  recipe.paint.palette = $('#custom-colors').value.split(',').map((s) => s.trim()).filter(Boolean);
  scheduleCut(0);
});
$('#rule').addEventListener('change', () => {
  commit();
  recipe.paint.rule = $('#rule').value;
  if (recipe.paint.rule === 'gradient' && !recipe.paint.gradient) recipe.paint.gradient = { axis: 'z', from: '#1b3a6b', to: '#f2c14e' };
  renderPaint();
  scheduleCut(0);
});
for (const id of ['#g-axis', '#g-from', '#g-to', '#g-steps']) {
  $(id).addEventListener('change', () => {
    commit();
    const g = { axis: $('#g-axis').value, from: $('#g-from').value, to: $('#g-to').value };
    const s = Number($('#g-steps').value);
    if (s >= 2) g.steps = s;
    recipe.paint.gradient = g;
    scheduleCut(0);
  });
}

function setPieceColor(id, color) {
  commit();
  recipe.paint.pieces = { ...(recipe.paint.pieces || {}) };
  if (color === null) delete recipe.paint.pieces[String(id)];
  else recipe.paint.pieces[String(id)] = color;
  scheduleCut(0);
}

function setPieceGroup(id, name) {
  commit();
  const groups = (recipe.paint.group || []).map((g) => ({ ...g, pieces: g.pieces.filter((p) => p !== id) }));
  if (name) {
    let g = groups.find((x) => x.name === name);
    if (!g) { g = { name, pieces: [] }; groups.push(g); }
    g.pieces.push(id);
    g.pieces.sort((a, b) => a - b);
  }
  recipe.paint.group = groups.filter((g) => g.pieces.length);
  scheduleCut(0);
}

function renderPieceEditor() {
  const ed = $('#piece-editor');
  const p = result?.pieces[selPiece];
  if (!p) {
    ed.className = 'hint';
    ed.innerHTML = 'Click a piece (in the view or the list) to colour or group it.';
    return;
  }
  ed.className = '';
  const explicit = recipe.paint.pieces?.[String(p.id)];
  const groups = (recipe.paint.group || []).map((g) => g.name);
  ed.innerHTML = `<div class="row"><strong>Piece ${p.id}</strong> <span class="sw" style="background:${p.color_hex}"></span> ${escapeHtml(p.color)}
      · ${(p.volume / 1000).toFixed(2)} cm³ · ${p.mass_g.toFixed(1)} g ${explicit ? '(your colour)' : '(from the rule)'}</div>
    <div class="swatches">${currentPaletteColors().map((c) => `<button title="${escapeHtml(c.name)}" data-color="${escapeHtml(c.name)}" style="background:${c.hex || c.name}"></button>`).join('')}</div>
    <div class="row"><label>Own colour <input id="piece-color" type="color" value="${p.color_hex}"></label>
      <button id="piece-rule">Back to the rule</button></div>
    <div class="row"><label>Group <input id="piece-group" list="group-names" placeholder="e.g. base" value="${escapeHtml(groupOf(p.id) || '')}"></label>
      <datalist id="group-names">${groups.map((g) => `<option value="${escapeHtml(g)}">`).join('')}</datalist>
      <button id="piece-group-set">Set group</button></div>`;
  ed.querySelectorAll('.swatches button').forEach((b) => b.addEventListener('click', () => setPieceColor(p.id, b.dataset.color)));
  $('#piece-color').addEventListener('change', (e) => setPieceColor(p.id, e.target.value));
  $('#piece-rule').addEventListener('click', () => setPieceColor(p.id, null));
  const setG = () => setPieceGroup(p.id, sanitizeGroup($('#piece-group').value));
  $('#piece-group-set').addEventListener('click', setG);
  $('#piece-group').addEventListener('keydown', (e) => { if (e.key === 'Enter') setG(); });
}
function groupOf(id) { return (recipe.paint.group || []).find((g) => g.pieces.includes(id))?.name; }

function selectPiece(i) {
  selPiece = i;
  viewer.setSelected(i);
  renderPieces();
  renderPieceEditor();
}

viewer.onPick = (hit) => {
  if (!hit) { selectPiece(-1); return; }
  selectPiece(hit.piece);
  if (hit.cap >= 0) showCap(hit.cap);
};

function renderPieces() {
  const tb = $('#pieces tbody');
  const ps = result?.pieces || [];
  const pins = ps.filter((p) => p.pin).length;
  $('#piece-count').textContent = ps.length ? `(${ps.length}${pins ? `, ${pins} pins` : ''}, ${(result.total_volume / 1000).toFixed(1)} cm³)` : '';
  tb.innerHTML = ps.map((p, i) => `<tr data-i="${i}" class="${i === selPiece ? 'sel' : ''}"><td><span class="sw" style="background:${p.color_hex}"></span></td>
    <td>${p.id}${p.pin ? ' <span class="pin" title="a connector pin: print it with its piece">pin</span>' : ''}</td><td>${escapeHtml(p.color)}</td><td>${escapeHtml(p.group)}</td><td class="vol">${(p.volume / 1000).toFixed(2)}</td><td>${p.mass_g.toFixed(1)}</td></tr>`).join('');
  tb.querySelectorAll('tr').forEach((tr) => tr.addEventListener('click', () => selectPiece(Number(tr.dataset.i))));
  $('#colors tbody').innerHTML = (result?.colors || []).map((c) => `<tr><td><span class="sw" style="background:${c.hex}"></span></td>
    <td>${escapeHtml(c.name)}</td><td>${c.slot}</td><td>${c.pieces.length}</td><td>${c.mass_g.toFixed(1)}</td></tr>`).join('');
}

// ---------- layout ----------
function renderLayout() {
  const l = recipe.layout;
  document.querySelectorAll('input[name=layout]').forEach((r) => { r.checked = r.value === (l.mode || 'assembled'); });
  $('#gap').value = l.gap ?? 8;
  $('#gap-val').textContent = `${l.gap ?? 8} mm`;
  const bed = l.bed || [220, 220, 250];
  $('#bed-x').value = bed[0]; $('#bed-y').value = bed[1]; $('#bed-z').value = bed[2];
}
document.querySelectorAll('input[name=layout]').forEach((r) => r.addEventListener('change', () => setLayoutMode(r.value)));
function setLayoutMode(m) {
  commit();
  recipe.layout.mode = m;
  if (m === 'exploded' && !(recipe.layout.gap > 0)) recipe.layout.gap = 8;
  renderLayout();
  scheduleCut(0);
}
let gapSnap = null;
$('#gap').addEventListener('pointerdown', () => { gapSnap = snapshot(); setDragging(true); });
$('#gap').addEventListener('input', () => {
  recipe.layout.gap = Number($('#gap').value);
  if (recipe.layout.mode === 'assembled') recipe.layout.mode = 'exploded';
  renderLayout();
  scheduleCut(30);
});
$('#gap').addEventListener('change', () => { if (gapSnap) pushUndo(gapSnap); gapSnap = null; setDragging(false); });
$('#gap').addEventListener('pointerup', () => setDragging(false));
for (const id of ['#bed-x', '#bed-y', '#bed-z']) {
  $(id).addEventListener('change', () => {
    commit();
    recipe.layout.bed = [Number($('#bed-x').value), Number($('#bed-y').value), Number($('#bed-z').value)];
    scheduleCut(0);
  });
}

// ---------- export / recipes ----------
async function download(kind) {
  if (!input) { showError('Open a model first.'); return; }
  await idle();
  try {
    const { blob, filename } = await api.exportBlob(kind);
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = filename;
    document.body.appendChild(a);
    a.click();
    setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
    showInfo(`Downloaded ${filename}.`);
  } catch (e) {
    showError(`Export failed: ${e.message}`);
  }
}
document.querySelectorAll('[data-export]').forEach((b) => b.addEventListener('click', () => download(b.dataset.export)));

async function loadRecipeFile(file) {
  try {
    const text = await file.text();
    const r = await api.loadRecipe(text);
    commit();
    recipe = r.recipe;
    recipe.output = { ...(recipe.output || {}), path: 'studio.3mf' };
    recipe.layout = { mode: 'assembled', gap: 8, bed: [220, 220, 250], ...(recipe.layout || {}) };
    recipe.paint = { palette: 'filament-basic', rule: 'cycle', ...(recipe.paint || {}) };
    recipe.cut = recipe.cut || [];
    selSet = recipe.cut.length ? 0 : -1;
    if (r.input) setInput(r.input, recipe.input.mesh);
    else {
      renderAll();
      if (r.needs_model) showInfo(`This recipe cuts "${r.needs_model}": open that file (button or drop) to continue.`);
      else scheduleCut(0);
    }
  } catch (e) {
    showError(e.message);
  }
}
$('#recipe-file').addEventListener('change', (e) => {
  const f = e.target.files[0];
  if (f) loadRecipeFile(f);
  e.target.value = '';
});

// ---------- caps ----------
function renderCapSelect() {
  const sel = $('#cap-select');
  const caps = result?.caps || [];
  sel.innerHTML = caps.map((c, i) => `<option value="${i}">cap ${i + 1}: set ${c.set + 1}, surface ${c.plane + 1}, ${c.area.toFixed(0)} mm²</option>`).join('');
}
async function showCap(i) {
  $('#cap-view').hidden = false;
  $('#cap-select').value = String(i);
  const c = result?.caps[i];
  $('#cap-title').textContent = c ? `Cap ${i + 1} (${c.triangles} triangles, ${c.loops} loop${c.loops === 1 ? '' : 's'})` : 'Cap';
  try {
    $('#cap-svg').innerHTML = await api.capSvg(i);
  } catch (e) {
    $('#cap-svg').textContent = e.message;
  }
}
$('#cap-select').addEventListener('change', () => showCap(Number($('#cap-select').value)));
$('#cap-close').addEventListener('click', () => { $('#cap-view').hidden = true; });

// ---------- keyboard ----------
window.addEventListener('keydown', (e) => {
  const a = document.activeElement;
  const typing = ['SELECT', 'TEXTAREA'].includes(a?.tagName)
    || (a?.tagName === 'INPUT' && !['radio', 'checkbox', 'range', 'button', 'color', 'file'].includes(a.type));
  const mod = e.ctrlKey || e.metaKey;
  if (mod && e.key.toLowerCase() === 'z' && !typing) { e.preventDefault(); if (e.shiftKey) redo(); else undo(); return; }
  if (mod && e.key.toLowerCase() === 'y' && !typing) { e.preventDefault(); redo(); return; }
  if (mod && e.key.toLowerCase() === 's') { e.preventDefault(); download('3mf'); return; }
  if (typing || mod) return;
  if (e.altKey && e.key === 'ArrowUp') { moveSet(selSet, -1); return; }
  if (e.altKey && e.key === 'ArrowDown') { moveSet(selSet, 1); return; }
  switch (e.key) {
    case 'p': case 'P': addSet('plane'); break;
    case 't': case 'T': case 'g': case 'G': setGizmoMode('translate'); break;
    case 'r': case 'R': setGizmoMode('rotate'); break;
    case 'Delete': case 'Backspace': deleteSet(selSet); break;
    case 'e': case 'E': setLayoutMode(recipe.layout.mode === 'exploded' ? 'assembled' : 'exploded'); break;
    case 'f': case 'F': viewer.frame(); break;
    case 'c': case 'C': if (result?.caps.length) showCap(0); break;
    case '?': $('#help').hidden = !$('#help').hidden; break;
    case 'Escape': selectPiece(-1); selectSet(-1); $('#cap-view').hidden = true; $('#help').hidden = true; break;
    default:
  }
});
$('#undo').addEventListener('click', undo);
$('#redo').addEventListener('click', redo);
$('#help-btn').addEventListener('click', () => { $('#help').hidden = !$('#help').hidden; });

function renderAll() {
  renderSets();
  renderConnectors();
  renderCutOptions();
  renderPaint();
  renderLayout();
  renderPieceEditor();
  updateUndoButtons();
}

// ---------- start ----------
async function start() {
  try {
    info = await api.info();
    await api.newSession();
  } catch (e) {
    showError(e.message);
    return;
  }
  $('#demo').innerHTML = info.demos.map((d) => `<option value="${d.name}" title="${escapeHtml(d.about)}">${d.name}</option>`).join('');
  $('#palette').innerHTML = info.palettes.map((p) => `<option value="${p.name}">${p.name}</option>`).join('') + '<option value="custom">your own colours…</option>';
  $('#add-kind').innerHTML = KINDS.map(([k, label]) => `<option value="${k}">${label}</option>`).join('');
  renderAll();
  showInfo('Open a model (a file, or a demo) to start.');
}
start();

// Hooks for the browser tests and measurements.
window.__studio = {
  get recipe() { return recipe; },
  get result() { return result; },
  viewer,
  timing,
  idle,
  gizmoScreen: () => viewer.gizmoScreen(),
  /**
   * Frames per second of the still view (the full mesh at full resolution): `n` frames
   * drawn back to back, each waited for (a one-pixel read).
   */
  stillFps: (n = 5) => {
    const r = viewer.renderer; const gl = r.getContext(); const px = new Uint8Array(4);
    viewer.setMotion('fps', false); viewer.applyMotion();
    r.render(viewer.scene, viewer.camera); gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const t0 = performance.now();
    for (let i = 0; i < n; i++) { viewer.orbitStep(); r.render(viewer.scene, viewer.camera); gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px); }
    return n * 1000 / (performance.now() - t0);
  },
  /** Frames per second while the camera turns continuously for `ms` (what dragging the view draws). */
  fps: (ms = 2000) => new Promise((res) => {
    viewer.continuous = true;
    const f0 = viewer.frames; const t0 = performance.now();
    setTimeout(() => {
      viewer.continuous = false;
      res((viewer.frames - f0) * 1000 / (performance.now() - t0));
    }, ms);
  }),
};
