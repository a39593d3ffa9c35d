// Viewer frames per second in headless Chromium: node tests/fps.mjs URL [DEMO] [SLABS]
// opens demo DEMO (default vase), optionally cuts it into SLABS z-slabs (many pieces: the
// draw-call count matters), then turns the camera continuously for 3 s.
import { chromium } from 'playwright-core';
const url = process.argv[2]; const demo = process.argv[3] || 'vase'; const slabs = +(process.argv[4] || 0);
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true,
  args: [...(process.env.GPU ? [] : ['--disable-gpu']), '--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync', ...(process.env.EXTRA ? process.env.EXTRA.split(' ') : [])] });
const page = await (await browser.newContext({ viewport: { width: +(process.env.W||1400), height: +(process.env.H||900) } })).newPage();
await page.goto(url);
await page.waitForSelector('#demo option', { state: 'attached' });
await page.evaluate(async (d) => { document.querySelector('#demo').innerHTML += `<option value="${d}">${d}</option>`; document.querySelector('#demo').value = d; }, demo);
await page.click('#open-demo');
await page.waitForFunction(() => window.__studio.result?.pieces.length >= 1, null, { timeout: 120000 });
if (slabs > 1) {
  await page.selectOption('#add-kind', 'slabs');
  await page.click('#add-set');
  const spec = page.locator('#sets li input.spec').last();
  await spec.fill(`z:${slabs}`);
  await spec.press('Enter');
  await page.waitForFunction((n) => window.__studio.result?.pieces.length === n, slabs, { timeout: 300000 });
}
await page.evaluate(() => window.__studio.idle());
const pieces = await page.evaluate(() => window.__studio.result.pieces.length);
const tris = await page.evaluate(() => window.__studio.viewer.renderer.info.render.triangles);
console.log('renderer', await page.evaluate(() => { const gl = window.__studio.viewer.renderer.getContext(); const e = gl.getExtension('WEBGL_debug_renderer_info'); return e ? gl.getParameter(e.UNMASKED_RENDERER_WEBGL) : '?'; }));
console.log('pieces', pieces, 'triangles', tris);
console.log('fps', (await page.evaluate(() => window.__studio.fps(3000))).toFixed(2));
console.log('draw calls per frame', await page.evaluate(() => window.__studio.viewer.renderer.info.render.calls));
await browser.close();
