// Cutting sets: defaults for a new set, and reading / writing the point and normal the gizmo edits.
// The text is the CLI's own spelling (docs/recipe.md), so the recipe stays what `tessera run` reads.

export const KINDS = [
  ['plane', 'plane'],
  ['slabs', 'slabs (N equal)'],
  ['spacing', 'spacing (every STEP mm)'],
  ['offsets', 'offsets (at positions)'],
  ['radial', 'radial (wedges)'],
  ['grid', 'grid'],
  ['fit_bed', 'fit bed'],
  ['cylinder', 'cylinder'],
  ['sphere', 'sphere'],
  ['shells', 'shells'],
  ['wave', 'wave'],
  ['voronoi', 'voronoi (3D cells)'],
];

const HELP = {
  plane: 'One plane: <code>AXIS=VALUE</code> or <code>POINT:NORMAL</code>, e.g. <code>z=12.5</code>, <code>0,0,10:0,0.3,1</code>.',
  slabs: 'N equal slabs over the model along DIR: <code>z:5</code>, <code>0,1,1:4</code>.',
  spacing: 'A plane every STEP mm (through OFFSET): <code>z:10</code>, <code>z:10@2.5</code>.',
  offsets: 'Planes at positions along DIR: <code>z:10,20,35</code>.',
  radial: 'N wedges around an axis (through the centre, or a point), first cut at an angle: <code>z:6</code>, <code>z:6@15</code>, <code>10,0,0:z:6</code>.',
  grid: 'Equal slabs along two or three axes: <code>x:3,y:2</code>.',
  fit_bed: 'The fewest equal cuts so every piece fits this build volume (mm): <code>180,180,180</code>.',
  cylinder: 'Concentric cylinders: <code>z:r=10,20</code>, <code>10,0,0:z:r=5</code>, <code>z:count=3</code>.',
  sphere: 'Concentric spheres: <code>r=15,30</code>, <code>0,0,20:r=15</code>, <code>count=3</code>.',
  shells: 'N concentric surfaces, equally thick shells: <code>cylinder:z:2</code>, <code>sphere:3</code>.',
  voronoi: 'The solid cut into the 3D Voronoi cells of seeds (a mosaic): <code>count=8,seed=1</code>; keys <code>place=inside|surface</code>, <code>lloyd=N</code> (even out the cells), <code>gap=MM</code> (grout between cells), <code>density=z:15</code> (denser toward a height).',
  wave: 'A sine-wave surface (interlocking joint): <code>z:amplitude=2,wavelength=15</code>; add <code>wavelength2=15</code>, <code>at=40</code>, <code>phase=90</code>.',
};
export function setHelp(kind) { return HELP[kind] || ''; }

export function fmt(v) {
  const r = Math.round(v * 1000) / 1000;
  return String(Object.is(r, -0) ? 0 : r);
}

function bboxOf(input) {
  return input ? input.bbox : { min: [-50, -50, 0], max: [50, 50, 100] };
}

export function defaultSpec(kind, input) {
  const b = bboxOf(input);
  const c = b.min.map((v, i) => (v + b.max[i]) / 2);
  const size = b.max.map((v, i) => v - b.min[i]);
  const r = Math.max(size[0], size[1]) / 2;
  switch (kind) {
    case 'plane': return formatPlane(c, [0, 0, 1]);
    case 'slabs': return 'z:3';
    case 'spacing': return `z:${fmt(Math.max(size[2] / 4, 1))}`;
    case 'offsets': return `z:${fmt(b.min[2] + size[2] / 3)},${fmt(b.min[2] + (2 * size[2]) / 3)}`;
    case 'radial': return 'z:6';
    case 'grid': return 'x:2,y:2';
    case 'fit_bed': return `${fmt(Math.ceil(size[0] / 2 + 1))},${fmt(Math.ceil(size[1] / 2 + 1))},${fmt(Math.ceil(size[2] + 1))}`;
    case 'cylinder': return `z:r=${fmt(r * 0.6)}`;
    // 0.3 of the diagonal: inside the corners of a box, outside the wall of a vase's hollow
    case 'sphere': return `r=${fmt(Math.round(Math.hypot(...size) * 3) / 10)}`;
    case 'shells': return 'cylinder:z:2';
    case 'voronoi': return 'count=8,seed=1';
    case 'wave': return `z:amplitude=${fmt(Math.max(size[2] / 40, 1))},wavelength=${fmt(Math.max(r / 2, 4))}`;
    default: return '';
  }
}

const AXES = { x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1] };
const num = (s) => (s.trim() === '' ? NaN : Number(s));

/** `AXIS=V` or `px,py,pz:nx,ny,nz` → { point, normal }; null when unreadable. */
export function parsePlane(text, centre) {
  const t = text.trim();
  let m = /^([xyz])\s*=\s*(-?[\d.eE+-]+)$/.exec(t);
  if (m) {
    const k = 'xyz'.indexOf(m[1]);
    const p = [...centre];
    p[k] = Number(m[2]);
    return Number.isFinite(p[k]) ? { point: p, normal: [...AXES[m[1]]] } : null;
  }
  const parts = t.split(':');
  if (parts.length !== 2) return null;
  const p = parts[0].split(',').map(num);
  const n = parts[1].split(',').map(num);
  if (p.length !== 3 || n.length !== 3 || [...p, ...n].some((v) => !Number.isFinite(v))) return null;
  return { point: p, normal: n };
}

export function formatPlane(p, n) {
  const l = Math.hypot(...n) || 1;
  return `${p.map(fmt).join(',')}:${n.map((v) => fmt(v / l)).join(',')}`;
}

const LETTER = /^\s*(-?)([xyz])\s*$/;

/** An axis as the CLI spells it (`z`, `-x`, `0,1,1`) → a vector; null when unreadable. */
export function parseDir(s) {
  const m = LETTER.exec(s);
  if (m) return AXES[m[2]].map((v) => (m[1] ? -v : v));
  const v = s.split(',').map(num);
  return v.length === 3 && v.every(Number.isFinite) && Math.hypot(...v) > 0 ? v : null;
}

/** A vector back as the CLI spells it: an axis letter when it is one, else `x,y,z` (unit). */
export function formatDir(v) {
  const l = Math.hypot(...v) || 1;
  const u = v.map((c) => c / l);
  for (const [k, a] of Object.entries(AXES)) {
    if (a.every((c, i) => Math.abs(c - u[i]) < 1e-6)) return k;
    if (a.every((c, i) => Math.abs(c + u[i]) < 1e-6)) return `-${k}`;
  }
  return u.map(fmt).join(',');
}

function parseVec3(s) {
  const v = s.split(',').map(num);
  return v.length === 3 && v.every(Number.isFinite) ? v : null;
}

/**
 * The parts of a radial / cylinder / sphere set: `{ point, axis, rest }` with `point` null
 * when the set names none (the model's centre), `axis` a vector (z for spheres), `rest` the
 * text after them (`6@15`, `r=10,20`, `count=3`). Null when unreadable.
 * Forms (tessera-cut's spec): radial `[POINT:]AXIS:N[@DEG]`, cylinder `[POINT:]AXIS:RADII`,
 * sphere `[CENTRE:]RADII`.
 */
export function parseCurved(kind, text) {
  const parts = text.trim().split(':');
  if (kind === 'sphere') {
    if (parts.length === 1) return { point: null, axis: [0, 0, 1], rest: parts[0] };
    if (parts.length === 2) {
      const p = parseVec3(parts[0]);
      return p ? { point: p, axis: [0, 0, 1], rest: parts[1] } : null;
    }
    return null;
  }
  if (parts.length === 2) {
    const a = parseDir(parts[0]);
    return a ? { point: null, axis: a, rest: parts[1], axisText: parts[0].trim() } : null;
  }
  if (parts.length === 3) {
    const p = parseVec3(parts[0]);
    const a = parseDir(parts[1]);
    return p && a ? { point: p, axis: a, rest: parts[2], axisText: parts[1].trim() } : null;
  }
  return null;
}

/** Writes a parsed radial / cylinder / sphere set back (`point` always written when given). */
export function formatCurved(kind, c) {
  const head = c.point ? `${c.point.map(fmt).join(',')}:` : '';
  if (kind === 'sphere') return `${head}${c.rest}`;
  const axis = c.axisText || formatDir(c.axis);
  return `${head}${axis}:${c.rest}`;
}

/** The centre a radial / cylinder / sphere set names, or the model's centre. */
export function pointOf(kind, text, centre) {
  return parseCurved(kind, text)?.point || [...centre];
}

/** The set's text with its centre replaced (or added). */
export function withPoint(kind, text, p) {
  const c = parseCurved(kind, text);
  return c ? formatCurved(kind, { ...c, point: p }) : text;
}

/** The set's text with its centre and axis replaced. */
export function withPointAxis(kind, text, p, axis) {
  const c = parseCurved(kind, text);
  if (!c) return text;
  return formatCurved(kind, kind === 'sphere' ? { ...c, point: p } : { ...c, point: p, axis, axisText: null });
}

/** The explicit radii of a cylinder / sphere set (`r=10,20`), or null (`count=`, `step=`). */
export function radiiOf(kind, text) {
  const c = parseCurved(kind, text);
  const m = c && /^\s*r\s*=\s*([-\d.eE+,\s]+)$/.exec(c.rest);
  if (!m) return null;
  const r = m[1].split(',').map(num);
  return r.length && r.every((v) => Number.isFinite(v) && v > 0) ? r : null;
}

/** The set's text with its radii replaced (`r=…`). */
export function withRadii(kind, text, radii) {
  const c = parseCurved(kind, text);
  if (!c) return text;
  return formatCurved(kind, { ...c, rest: `r=${radii.map(fmt).join(',')}` });
}

/** The first radius of a cylinder / sphere set (for drawing). */
export function radiusOf(text) {
  const m = /r=\s*([\d.]+)/.exec(text);
  return m ? Number(m[1]) : null;
}

/** Group names as recipes allow them: 1–40 of a-z 0-9 - _. */
export function sanitizeGroup(s) {
  return s.trim().toLowerCase().replace(/[^a-z0-9_-]+/g, '-').replace(/^-+|-+$/g, '').slice(0, 40);
}
