// Cut latency while dragging a plane: from the last pointer event of a drag to the new pieces
// on screen, in headless Chromium. STUDIO_URL=... node tests/latency.mjs [demo spec]
import { chromium } from 'playwright-core';
const url = process.env.STUDIO_URL || 'http://127.0.0.1:7878/';
const demo = process.argv[2] || 'vase?triangles=100000';
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'] });
const page = await (await browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
await page.goto(url + (url.includes('?') ? '&' : '?') + 'aa=0');
await page.waitForSelector('#demo option', { state: 'attached' });
await page.evaluate((d) => { const s = document.querySelector('#demo'); s.innerHTML += `<option value="${d}">${d}</option>`; s.value = d; }, demo);
await page.click('#open-demo');
await page.waitForFunction(() => window.__studio.result, null, { timeout: 300000 });
const tris = await page.evaluate(() => window.__studio.result.input.triangles);
await page.selectOption('#add-kind', 'plane');
await page.click('#add-set');
await page.waitForFunction(() => window.__studio.result.pieces.length >= 2, null, { timeout: 300000 });
await page.evaluate(() => window.__studio.idle());
const rounds = Number(process.env.ROUNDS || 5);
const lat = [];
for (let r = 0; r < rounds; r++) {
  const g = await page.evaluate(() => window.__studio.gizmoScreen());
  const [ax, ay] = g.arrow;
  const d = [g.tip[0] - g.center[0], g.tip[1] - g.center[1]];
  const l = Math.hypot(...d) || 1;
  const sign = r % 2 ? -1 : 1;
  const n0 = await page.evaluate(() => window.__studio.timing.history.length);
  await page.mouse.move(ax, ay);
  await page.mouse.down();
  for (let k = 1; k <= 10; k++) {
    await page.mouse.move(ax + sign * d[0] / l * 4 * k, ay + sign * d[1] / l * 4 * k);
    await page.waitForTimeout(16);
  }
  await page.mouse.up();
  await page.evaluate(() => window.__studio.idle());
  await page.waitForFunction(() => window.__studio.timing.shownAt > window.__studio.timing.appliedAt, null, { timeout: 60000 });
  const t = await page.evaluate(() => window.__studio.timing);
  const sent = t.history.length - n0;
  const last = t.history[t.history.length - 1];
  lat.push({ ms: t.shownAt - t.lastPointer, applied: t.appliedAt - t.lastPointer, server: last.server.total, compute: last.server.compute, cuts: sent });
}
console.log(JSON.stringify({ demo, triangles: tris, rounds: lat }, null, 1));
const med = (a) => a.slice().sort((x, y) => x - y)[Math.floor(a.length / 2)];
console.log(`# ${tris} triangles: last pointer event -> pieces on screen, median ${med(lat.map((x) => x.ms)).toFixed(0)} ms (answer parsed and meshes replaced: ${med(lat.map((x) => x.applied)).toFixed(0)} ms; server ${med(lat.map((x) => x.server)).toFixed(0)} ms)`);
await browser.close();
