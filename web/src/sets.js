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
    case 'sphere': return `r=${fmt(Math.min(...size) * 0.35)}`;
    case 'shells': return 'cylinder:z:2';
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

const POINT = /^\s*(-?[\d.eE+-]+)\s*,\s*(-?[\d.eE+-]+)\s*,\s*(-?[\d.eE+-]+)\s*:/;

/** The centre a radial / cylinder / sphere set names, or the model's centre. */
export function pointOf(kind, text, centre) {
  const m = POINT.exec(text);
  if (m) {
    const p = [Number(m[1]), Number(m[2]), Number(m[3])];
    if (p.every(Number.isFinite)) return p;
  }
  return [...centre];
}

/** The set's text with its centre replaced (or added). */
export function withPoint(kind, text, p) {
  const rest = text.replace(POINT, '');
  return `${p.map(fmt).join(',')}:${rest}`;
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
