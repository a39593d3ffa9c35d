// End-to-end test of Tessera Studio in headless Chromium (playwright-core + Debian's chromium).
//
//   STUDIO_URL=http://127.0.0.1:PORT/ node tests/e2e.mjs
//
// Opens the page, loads the demo vase, adds `slabs z:5` (five pieces), adds a plane and drags
// its gizmo with pointer events (the volumes change), sets a colour, downloads the 3MF and
// checks it; drags a cylinder's and a sphere's radius handles (radius and volumes change);
// cuts the vase into Voronoi cells and the totem with dowels (pins listed), each compared
// with `tessera cut` on the same spelling; shows the plates (one bed outline per plate);
// runs the issue's story on 3DBenchy and slices its 3MF with PrusaSlicer's CLI (one tool
// per colour); saves screenshots to docs/screenshots/ (each checked not blank / one colour).
import { chromium } from 'playwright-core';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../..');
const url = process.env.STUDIO_URL || 'http://127.0.0.1:7878/';
const shots = process.env.SCREENSHOT_DIR || path.join(repo, 'docs/screenshots');
const exe = process.env.CHROMIUM || '/usr/bin/chromium';
fs.mkdirSync(shots, { recursive: true });

let failures = 0;
function check(cond, what) {
  if (cond) console.log(`ok - ${what}`);
  else { console.log(`not ok - ${what}`); failures++; }
}

const browser = await chromium.launch({
  executablePath: exe,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, acceptDownloads: true });
const page = await context.newPage();
const pageErrors = [];
page.on('pageerror', (e) => pageErrors.push(e.message));
// Console errors other than failed requests (the test makes a bad request on purpose).
page.on('console', (m) => { if (m.type() === 'error' && !/Failed to load resource/.test(m.text())) pageErrors.push(m.text()); });

/** Distinct colours (quantised) in a PNG of the canvas, decoded in the page. */
async function canvasColours(png) {
  const b64 = png.toString('base64');
  return page.evaluate(async (data) => {
    const img = new Image();
    img.src = `data:image/png;base64,${data}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const seen = new Set();
    for (let i = 0; i < d.length; i += 4 * 7) seen.add(((d[i] >> 4) << 8) | ((d[i + 1] >> 4) << 4) | (d[i + 2] >> 4));
    return seen.size;
  }, b64);
}

async function shot(name) {
  const file = path.join(shots, `${name}.png`);
  await page.screenshot({ path: file });
  const canvas = await page.locator('#view canvas').screenshot();
  const n = await canvasColours(canvas);
  check(n >= 8, `screenshot ${name}: the 3D view shows ${n} distinct colours (not blank)`);
  return file;
}

/** Whether the zip archive `file` has an entry `name`. */
function zipHas(file, name) {
  const code = 'import sys, zipfile; print(sys.argv[2] in zipfile.ZipFile(sys.argv[1]).namelist())';
  return execFileSync('python3', ['-c', code, file, name]).toString().trim() === 'True';
}

const py = `
import sys, zipfile, re
z = zipfile.ZipFile(sys.argv[1])
m = z.read('3D/3dmodel.model').decode()
objs = len(re.findall(r'<object ', m))
if 'Metadata/Slic3r_PE_model.config' in z.namelist():
    # PrusaSlicer flavour: one object, one volume (with its extruder) per piece.
    objs = len(re.findall(r'<volume ', z.read('Metadata/Slic3r_PE_model.config').decode()))
cols = len(set(re.findall(r'displaycolor="(#[0-9A-Fa-f]{6,8})"', m)))
print(objs, cols)`;

/** Drags the gizmo's arrow by `px` pixels along its screen direction (pointer events). */
async function drag(px) {
  const g = await page.evaluate(() => window.__studio.gizmoScreen());
  const [ax, ay] = g.arrow;
  const d = [g.tip[0] - g.center[0], g.tip[1] - g.center[1]];
  const l = Math.hypot(...d) || 1;
  await page.mouse.move(ax, ay);
  await page.mouse.down();
  const steps = 10;
  for (let k = 1; k <= steps; k++) {
    await page.mouse.move(ax + (d[0] / l) * px * k / steps, ay + (d[1] / l) * px * k / steps);
    await page.waitForTimeout(30);
  }
  await page.mouse.up();
}

/** Drags radius handle `k` of the selected cylinder / sphere outward by `px` pixels. */
async function dragRadius(k, px) {
  const g = await page.evaluate(() => window.__studio.gizmoScreen());
  const h = g.radius[k];
  if (!h) throw new Error(`no radius handle ${k} on screen`);
  await page.mouse.move(h.at[0], h.at[1]);
  await page.mouse.down();
  const steps = 8;
  for (let i = 1; i <= steps; i++) {
    await page.mouse.move(h.at[0] + h.out[0] * px * i / steps, h.at[1] + h.out[1] * px * i / steps);
    await page.waitForTimeout(30);
  }
  await page.mouse.up();
}

/** Removes every cutting set with its ✕ button. */
async function clearSets() {
  while (await page.locator('#sets li input.spec').count()) {
    const n = await page.locator('#sets li input.spec').count();
    await page.locator('#sets li >> nth=0').locator('button[title^="delete"]').click();
    await page.waitForFunction((m) => window.__studio.recipe.cut.length === m - 1, n);
  }
  await settle();
}

/** Runs the CLI on `args` into a fresh folder and returns its summary.json (needs TESSERA_BIN). */
function cliSummary(name, args) {
  const dir = path.join(repo, 'target', `studio-e2e-cli-${name}`);
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  execFileSync(process.env.TESSERA_BIN, ['cut', ...args, '--no-preview', '--quiet', '-o', path.join(dir, 'out.3mf')]);
  return JSON.parse(fs.readFileSync(path.join(dir, 'out.summary.json'), 'utf8'));
}

/**
 * Slices a 3MF with PrusaSlicer's CLI (as crates/tessera-cli/tests/cli/connectors.rs does)
 * and returns the tools the G-code uses; null (and says so) when prusa-slicer is missing.
 */
function prusaTools(file, extruders) {
  const bin = process.env.PRUSA_SLICER || 'prusa-slicer';
  try { execFileSync(bin, ['--help'], { stdio: 'ignore' }); } catch {
    console.log(`# SKIPPED: PrusaSlicer is not installed (${bin}): the 3MF was not sliced (sh tools/interop/install.sh --apt)`);
    // CI installs it (.ci/run) and sets TESSERA_REQUIRE_ALL=1: missing there is a failure
    check(process.env.TESSERA_REQUIRE_ALL !== '1', 'PrusaSlicer is installed (TESSERA_REQUIRE_ALL=1)');
    return null;
  }
  const dir = path.join(repo, 'target', 'studio-e2e-prusa');
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const list = (v) => Array(extruders).fill(v).join(',');
  const ini = path.join(dir, 'extruders.ini');
  fs.writeFileSync(ini, [
    `nozzle_diameter = ${list('0.4')}`, `retract_length = ${list('1')}`, `retract_lift = ${list('0')}`,
    `extruder_offset = ${list('0x0')}`, `filament_diameter = ${list('1.75')}`, `temperature = ${list('210')}`,
    `first_layer_temperature = ${list('210')}`, 'wipe_tower = 0', 'layer_height = 0.3', 'first_layer_height = 0.3',
    'perimeters = 1', 'fill_density = 0%', 'top_solid_layers = 1', 'bottom_solid_layers = 1', 'skirts = 0',
    'bed_shape = 0x0,3000x0,3000x3000,0x3000', 'max_print_height = 400', ''].join('\n'));
  const gcode = path.join(dir, 'out.gcode');
  execFileSync(bin, ['--datadir', path.join(dir, 'dd'), '--load', ini, '--dont-arrange', '--export-gcode', '-o', gcode, file],
    { env: { ...process.env, HOME: dir }, stdio: ['ignore', 'pipe', 'pipe'], timeout: 600000 });
  const tools = new Set();
  for (const line of fs.readFileSync(gcode, 'utf8').split('\n')) {
    const m = /^T(\d+)\s*(;|$)/.exec(line.split(';')[0].trim() + ';');
    if (m) tools.add(Number(m[1]));
  }
  return [...tools].sort((a, b) => a - b);
}

async function volumes() {
  return page.$$eval('#pieces tbody td.vol', (tds) => tds.map((t) => Number(t.textContent)));
}
async function settle() {
  await page.evaluate(() => window.__studio.idle());
  await page.waitForTimeout(150);
}

try {
  await page.goto(url);
  await page.waitForSelector('#demo option', { state: 'attached' });
  check(await page.title() === 'Tessera Studio', 'the page opens');

  // Open the demo vase.
  await page.selectOption('#demo', 'vase');
  await page.click('#open-demo');
  await page.waitForFunction(() => window.__studio.result?.pieces.length === 1);
  const info = await page.textContent('#input-info');
  check(/Repair/.test(info) && /triangles/.test(info), 'the repair report is shown in words');
  await settle();
  await shot('01-open-vase');

  // Add slabs z:5.
  await page.selectOption('#add-kind', 'slabs');
  await page.click('#add-set');
  const spec = page.locator('#sets li input.spec').last();
  await spec.fill('z:5');
  await spec.press('Enter');
  await page.waitForFunction(() => window.__studio.result?.pieces.length === 5);
  await settle();
  const rows = await page.$$eval('#pieces tbody tr', (r) => r.length);
  check(rows === 5, `slabs z:5 lists five pieces (got ${rows})`);
  await shot('02-slabs-z5');

  // Add a plane and drag its gizmo along the normal with pointer events.
  await page.selectOption('#add-kind', 'plane');
  await page.click('#add-set');
  await page.waitForFunction(() => window.__studio.result?.pieces.length === 6);
  await settle();
  const before = await volumes();
  const specBefore = await page.locator('#sets li input.spec').last().inputValue();
  const g = await page.evaluate(() => window.__studio.gizmoScreen());
  const [ax, ay] = g.arrow;
  const dir = [g.tip[0] - g.center[0], g.tip[1] - g.center[1]];
  const len = Math.hypot(...dir) || 1;
  await page.mouse.move(ax, ay);
  await page.mouse.down();
  for (let k = 1; k <= 12; k++) {
    await page.mouse.move(ax + (dir[0] / len) * 6 * k, ay + (dir[1] / len) * 6 * k);
    await page.waitForTimeout(30);
  }
  await page.mouse.up();
  await settle();
  const specAfter = await page.locator('#sets li input.spec').last().inputValue();
  const after = await volumes();
  check(specAfter !== specBefore, `dragging the gizmo moved the plane (${specBefore} → ${specAfter})`);
  const changed = after.length !== before.length || after.some((v, i) => Math.abs(v - before[i]) > 0.005);
  check(changed, `the piece volumes changed after the drag (${before.join(' ')} → ${after.join(' ')})`);
  await shot('03-plane-dragged');

  // Set a colour: click the first piece's row, pick a palette swatch.
  await page.click('#pieces tbody tr >> nth=0');
  const beforeHex = await page.evaluate(() => window.__studio.result.pieces[0].color_hex);
  const swatches = page.locator('#piece-editor .swatches button');
  const count = await swatches.count();
  let target = null;
  for (let k = 0; k < count; k++) {
    const name = await swatches.nth(k).getAttribute('data-color');
    const hex = await swatches.nth(k).evaluate((b) => getComputedStyle(b).backgroundColor);
    if (hex && name) { target = { k, name }; if (name === 'purple') break; }
  }
  await swatches.nth(target.k).click();
  await page.waitForFunction((h) => window.__studio.result.pieces[0].color_hex !== h, beforeHex);
  await settle();
  const newColor = await page.evaluate(() => window.__studio.result.pieces[0].color);
  check(newColor === target.name, `piece 1 is now ${newColor} (asked ${target.name})`);

  // Undo brings back the rule's colour, redo the chosen one.
  await page.click('#undo');
  await settle();
  const undone = await page.evaluate(() => window.__studio.result.pieces[0].color_hex);
  check(undone === beforeHex, `undo restores piece 1's colour (${undone})`);
  await page.keyboard.press('Control+y');
  await settle();
  const redone = await page.evaluate(() => window.__studio.result.pieces[0].color);
  check(redone === target.name, `redo (Ctrl+Y) sets it again (${redone})`);

  // Exploded layout.
  await page.check('input[name=layout][value=exploded]');
  await settle();
  await shot('04-coloured-exploded');

  // Cap view.
  await page.keyboard.press('c');
  await page.waitForSelector('#cap-svg svg polygon', { state: 'attached' });
  const svg = await page.innerHTML('#cap-svg');
  check(/class="delaunay"/.test(svg) && /class="voronoi"/.test(svg), 'the cap view shows a Delaunay triangulation and a Voronoi diagram');
  await page.screenshot({ path: path.join(shots, '05-cap-view.png') });
  await page.click('#cap-close');

  // Back to assembled; download the 3MF and check it.
  await page.check('input[name=layout][value=assembled]');
  await settle();
  const [download] = await Promise.all([
    page.waitForEvent('download'),
    page.click('[data-export="3mf"]'),
  ]);
  const file = path.join(shots, '..', '..', 'target', 'studio-e2e.3mf');
  fs.mkdirSync(path.dirname(file), { recursive: true });
  await download.saveAs(file);
  const [objs, cols] = execFileSync('python3', ['-c', py, file]).toString().trim().split(' ').map(Number);
  const pieces = await page.evaluate(() => window.__studio.result.pieces.length);
  const colours = await page.evaluate(() => window.__studio.result.colors.length);
  check(objs === pieces, `the 3MF holds ${objs} parts for ${pieces} pieces`);
  check(cols === colours, `the 3MF has ${cols} colours (the page lists ${colours})`);
  const label = await page.textContent('[data-export="3mf"]');
  check(/PrusaSlicer/.test(label) && /Bambu Studio/.test(label) && /OrcaSlicer/.test(label),
    `the default 3MF button names the slicers of the universal file: "${label}"`);
  check(zipHas(file, 'Metadata/Slic3r_PE_model.config'), 'the default 3MF is the universal file (PrusaSlicer layout, docs/slicers.md)');
  const [curaDl] = await Promise.all([page.waitForEvent('download'), page.click('[data-export="3mf-cura"]')]);
  const curaFile = path.join(shots, '..', '..', 'target', 'studio-e2e-cura.3mf');
  await curaDl.saveAs(curaFile);
  check(/Cura/.test(await page.textContent('[data-export="3mf-cura"]')), 'the second 3MF button is the one for Cura');
  check(curaDl.suggestedFilename().endsWith('-cura.3mf'), `the Cura 3MF is named ${curaDl.suggestedFilename()}`);
  check(!zipHas(curaFile, 'Metadata/Slic3r_PE_model.config'), 'the Cura 3MF is the standard file (no PrusaSlicer layout)');
  const [curaObjs] = execFileSync('python3', ['-c', py, curaFile]).toString().trim().split(' ').map(Number);
  check(curaObjs >= pieces, `the Cura 3MF holds ${curaObjs} objects for ${pieces} pieces`);
  if (process.env.TESSERA_BIN) {
    const out = execFileSync(process.env.TESSERA_BIN, ['info', file, '--json']).toString();
    check(/"volume"/.test(out), 'tessera info reads the downloaded 3MF');
  }

  // Radius gizmo: a cylinder's and a sphere's radius dragged by their handles, and typed.
  await clearSets();
  await page.selectOption('#add-kind', 'cylinder');
  await page.click('#add-set');
  await page.waitForFunction(() => window.__studio.result?.pieces.length >= 2);
  await settle();
  const radiusOf = () => page.evaluate(() => Number(/r=([\d.]+)/.exec(Object.values(window.__studio.recipe.cut.at(-1))[0])?.[1]));
  for (const kind of ['cylinder', 'sphere']) {
    if (kind === 'sphere') {
      await clearSets();
      await page.selectOption('#add-kind', 'sphere');
      await page.click('#add-set');
      await page.waitForFunction(() => window.__studio.result?.pieces.length >= 2);
      await settle();
    }
    const v0 = await volumes();
    const r0 = await radiusOf();
    const handles = (await page.evaluate(() => window.__studio.gizmoScreen())).radius.length;
    check(handles === 1, `the ${kind} shows ${handles} radius handle(s) for one radius`);
    await dragRadius(0, 40);
    await settle();
    const r1 = await radiusOf();
    const v1 = await volumes();
    check(r1 > r0, `dragging the ${kind}'s radius handle outward grew the radius (${r0} → ${r1} mm)`);
    check(v1.some((v, i) => Math.abs(v - v0[i]) > 0.005), `the piece volumes followed the ${kind}'s radius (${v0.join(' ')} → ${v1.join(' ')})`);
    const field = page.locator('#set-editor input[data-r="0"]');
    check(Math.abs(Number(await field.inputValue()) - r1) < 1e-6, `the ${kind}'s radius field shows the dragged radius (${await field.inputValue()})`);
    if (kind === 'cylinder') {
      await shot('07-radius-gizmo');
      await field.fill('12');
      await field.dispatchEvent('change');
      await settle();
      check(await radiusOf() === 12, `typing 12 in the radius field sets the recipe's radius (${await page.evaluate(() => window.__studio.recipe.cut.at(-1).cylinder)})`);
      const shown = (await page.evaluate(() => window.__studio.viewer.radii))[0];
      check(shown === 12, `the radius handle follows the typed radius (${shown})`);
    }
  }

  // Voronoi: the demo vase in 8 cells, as the CLI cuts it.
  await clearSets();
  await page.selectOption('#add-kind', 'voronoi');
  await page.click('#add-set');
  const vspec = await page.locator('#sets li input.spec').last().inputValue();
  check(vspec === 'count=8,seed=1', `a new Voronoi set is ${vspec}`);
  await page.waitForFunction(() => window.__studio.result?.pieces.length > 1, null, { timeout: 120000 });
  await settle();
  const vor = await page.evaluate(() => window.__studio.result.pieces.length);
  if (process.env.TESSERA_BIN) {
    const cli = cliSummary('voronoi', ['demo:vase', '--voronoi', 'count=8,seed=1']);
    check(vor === cli.pieces.length, `voronoi count=8,seed=1 on the vase: ${vor} pieces in the page, ${cli.pieces.length} from tessera cut`);
  } else {
    check(vor === 8, `voronoi count=8 on the vase gives ${vor} pieces`);
  }
  await shot('10-voronoi');

  // Connectors on the demo totem: slabs z:3 and dowels give pins, as the CLI does.
  await page.selectOption('#demo', 'totem');
  await page.click('#open-demo');
  await page.waitForFunction(() => window.__studio.recipe.input.mesh === 'demo:totem' && window.__studio.result);
  await clearSets();
  await page.selectOption('#add-kind', 'slabs');
  await page.click('#add-set');
  await page.locator('#sets li input.spec').last().fill('z:3');
  await page.waitForFunction(() => window.__studio.result?.pieces.length === 3);
  await settle();
  await page.selectOption('#conn-kind', 'dowel');
  await page.click('#add-conn');
  await page.waitForFunction(() => window.__studio.result?.pieces.some((p) => p.pin), null, { timeout: 60000 });
  await settle();
  const conn = await page.evaluate(() => window.__studio.recipe.connectors);
  check(conn.length === 1 && conn[0].kind === 'dowel', `the connectors panel wrote [[connectors]] kind = "dowel" (${JSON.stringify(conn)})`);
  const pins = await page.evaluate(() => window.__studio.result.pieces.filter((p) => p.pin).length);
  const listed = await page.locator('#pieces tbody .pin').count();
  const all = await page.evaluate(() => window.__studio.result.pieces.length);
  check(pins >= 2 && listed === pins, `the pieces list shows ${listed} pins (${pins} in the cut, ${all} pieces)`);
  if (process.env.TESSERA_BIN) {
    const cli = cliSummary('dowel', ['demo:totem', '--slabs', 'z:3', '--connectors', 'dowel']);
    check(all === cli.pieces.length, `slabs z:3 + dowels: ${all} pieces in the page, ${cli.pieces.length} from tessera cut`);
  }
  await page.locator('#connectors input[data-f="d"]').fill('4');
  await page.locator('#connectors input[data-f="d"]').dispatchEvent('change');
  await settle();
  check(await page.evaluate(() => window.__studio.recipe.connectors[0].d) === 4, 'the diameter field sets the connector\'s d');
  await page.check('input[name=layout][value=exploded]');
  await settle();
  await shot('08-connectors');

  // Plates: one bed outline per plate, labelled.
  await page.click('#pieces tbody tr >> nth=0');
  await page.fill('#piece-group', 'base');
  await page.click('#piece-group-set');
  await settle();
  await page.check('input[name=layout][value=plates]');
  await page.waitForFunction(() => window.__studio.result.plates.length >= 2 && window.__studio.viewer.beds.children.length >= 2);
  await settle();
  const plates = await page.evaluate(() => window.__studio.result.plates.length);
  const beds = await page.evaluate(() => window.__studio.viewer.beds.children.map((b) => b.userData.label));
  check(beds.length === plates, `plates view: ${beds.length} bed outlines for ${plates} plates (${beds.join(', ')})`);
  const apart = await page.evaluate(() => {
    const off = window.__studio.viewer.plateOffsets;
    return off.every((o, i) => off.every((p, j) => i === j || o[0] !== p[0] || o[1] !== p[1]));
  });
  check(apart, 'the plates stand side by side, not on top of each other');
  await shot('09-plates');
  await page.check('input[name=layout][value=assembled]');
  await settle();

  // A bad spec is an error in words, and the page lives on.
  const last = page.locator('#sets li input.spec').last();
  await last.fill('z=nonsense');
  await page.waitForFunction(() => document.querySelector('#status').className === 'error');
  const err = await page.textContent('#status');
  check(err.length > 10, `a bad cutting set is reported in words: "${err.slice(0, 100)}"`);

  // The issue's whole story on a real model: open a Thingiverse file, place three planes by
  // dragging and a radial cut, recolour two pieces, download the universal 3MF.
  const benchy = process.env.STUDIO_MODEL || path.join(repo, '../shared/corpus/3DBenchy.stl');
  if (fs.existsSync(benchy)) {
    await page.reload();
    await page.waitForSelector('#demo option', { state: 'attached' });
    await page.setInputFiles('#file', benchy);
    await page.waitForFunction(() => window.__studio.result?.pieces.length === 1, null, { timeout: 120000 });
    await settle();
    const name = path.basename(benchy);
    check((await page.textContent('#input-info')).includes(name), `${name} opened, repair report shown`);
    for (const [k, px] of [[0, 50], [1, -40], [2, 20]]) {
      await page.keyboard.press('p'); // add a plane through the centre
      await page.waitForFunction((n) => window.__studio.recipe.cut.length === n, k + 1);
      await drag(px);
      await settle();
    }
    const planes = await page.evaluate(() => window.__studio.recipe.cut.map((c) => c.plane));
    check(new Set(planes).size === 3, `three planes placed by dragging: ${planes.join(' | ')}`);
    await page.selectOption('#add-kind', 'radial');
    await page.click('#add-set');
    await page.locator('#sets li input.spec').last().fill('z:4');
    await settle();
    await page.check('#allow-miss');
    await settle();
    const n = await page.evaluate(() => window.__studio.result.pieces.length);
    check(n >= 12, `three planes and a radial cut give ${n} pieces`);
    for (const [row, colour] of [[0, 'red'], [1, 'blue']]) {
      await page.click(`#pieces tbody tr >> nth=${row}`);
      await page.click(`#piece-editor .swatches button[data-color="${colour}"]`);
      await page.waitForFunction(([r, c]) => window.__studio.result.pieces[r].color === c, [row, colour]);
    }
    await settle();
    await shot('06-benchy-cut');
    const [dl] = await Promise.all([page.waitForEvent('download'), page.click('[data-export="3mf"]')]);
    const f2 = path.join(repo, 'target', 'studio-e2e-benchy-prusa.3mf');
    await dl.saveAs(f2);
    const [o2, c2] = execFileSync('python3', ['-c', py, f2]).toString().trim().split(' ').map(Number);
    const want = await page.evaluate(() => window.__studio.result.colors.length);
    check(o2 === n && c2 === want, `the universal 3MF holds ${o2} parts in ${c2} colours (page: ${n} pieces, ${want} colours)`);
    if (process.env.TESSERA_BIN) {
      const out = execFileSync(process.env.TESSERA_BIN, ['info', f2, '--json']).toString();
      check(/"volume"/.test(out), 'tessera info reads the universal 3MF');
    }
    const slots = await page.evaluate(() => window.__studio.result.colors.map((c) => c.slot));
    const tools = prusaTools(f2, Math.max(...slots));
    if (tools) {
      const want = [...new Set(slots)].map((k) => k - 1).sort((a, b) => a - b);
      check(JSON.stringify(tools) === JSON.stringify(want),
        `PrusaSlicer slices the 3MF with one tool per colour: tools ${tools.join(',')} for ${want.length} colours (slots ${slots.join(',')})`);
    }
  } else {
    console.log(`# skipped the real-model story: ${benchy} is missing`);
  }

  const fps = await page.evaluate(() => window.__studio.fps(2000));
  console.log(`# viewer fps (headless, software GL): ${fps.toFixed(1)}`);
  check(pageErrors.length === 0, `no script errors in the page${pageErrors.length ? `: ${pageErrors.join(' | ')}` : ''}`);
} catch (e) {
  console.log(`not ok - the test stopped: ${e.stack || e}`);
  failures++;
  await page.screenshot({ path: path.join(shots, 'failure.png') }).catch(() => {});
} finally {
  await browser.close();
}
console.log(failures ? `# ${failures} failure(s)` : '# all passed');
process.exit(failures ? 1 : 0);
