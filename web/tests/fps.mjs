// Viewer frames per second in headless Chromium: node tests/fps.mjs URL [DEMO] [SLABS]
// opens demo DEMO (default vase), optionally cuts it into SLABS z-slabs (many pieces: the
// draw-call count matters), then measures
//   - moving: the camera turning continuously for 3 s, after a 0.6 s warm-up turn (what
//     orbiting draws: on software GL the server's stand-in at the lower moving resolution,
//     see viewer.js setMotion);
//   - still: the full mesh at full resolution, frames drawn back to back.
// W, H set the window (default 1400×900; the canvas is the window less the 380 px side
// panel); URL parameters pass through (?pr=, ?mpr=, ?lod=0 for the full mesh while moving).
import { chromium } from 'playwright-core';
const url = process.argv[2]; const demo = process.argv[3] || 'vase'; const slabs = +(process.argv[4] || 0);
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true,
  // GL=swiftshader: SwiftShader for compositing too (no read-back of each frame on the main
  // thread), see latency.mjs; default --disable-gpu. GPU=1: neither flag.
  args: [...(process.env.GPU ? [] : process.env.GL === 'swiftshader' ? ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'] : ['--disable-gpu']), '--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync', ...(process.env.EXTRA ? process.env.EXTRA.split(' ') : [])] });
const page = await (await browser.newContext({ viewport: { width: +(process.env.W || 1400), height: +(process.env.H || 900) } })).newPage();
await page.goto(url);
await page.waitForSelector('#demo option', { state: 'attached' });
await page.evaluate(async (d) => { document.querySelector('#demo').innerHTML += `<option value="${d}">${d}</option>`; document.querySelector('#demo').value = d; }, demo);
await page.click('#open-demo');
await page.waitForFunction(() => window.__studio.result?.pieces.length >= 1, null, { timeout: 300000 });
if (slabs > 1) {
  await page.selectOption('#add-kind', 'slabs');
  await page.click('#add-set');
  const spec = page.locator('#sets li input.spec').last();
  await spec.fill(`z:${slabs}`);
  await spec.press('Enter');
  await page.waitForFunction((n) => window.__studio.result?.pieces.length === n, slabs, { timeout: 300000 });
}
await page.evaluate(() => window.__studio.idle());
await page.waitForTimeout(500);
const pieces = await page.evaluate(() => window.__studio.result.pieces.length);
const info = await page.evaluate(() => {
  const v = window.__studio.viewer; const gl = v.renderer.getContext(); const e = gl.getExtension('WEBGL_debug_renderer_info');
  return { renderer: e ? gl.getParameter(e.UNMASKED_RENDERER_WEBGL) : '?', canvas: [gl.drawingBufferWidth, gl.drawingBufferHeight],
    triangles: v.meshes[0]?.geometry.index.count / 3 };
});
console.log('renderer', info.renderer);
console.log('pieces', pieces, 'triangles', info.triangles, 'canvas (still)', info.canvas.join('x'));
// a warm-up turn, then the measured one (the stand-in came with the cut; the server's time for it is reported)
await page.evaluate(() => window.__studio.fps(600));
await page.waitForTimeout(300);
const moving = await page.evaluate(() => window.__studio.fps(3000));
const proxy = await page.evaluate(() => {
  const v = window.__studio.viewer;
  return { stats: v.proxyStats || null, drawn: v.renderer.info.render.triangles, canvas: [v.renderer.getContext().drawingBufferWidth, v.renderer.getContext().drawingBufferHeight] };
});
console.log('moving fps', moving.toFixed(2), 'triangles drawn', proxy.drawn, 'canvas', proxy.canvas.join('x'),
  proxy.stats ? `proxy ${proxy.stats.triangles} of ${proxy.stats.of} triangles, built in ${proxy.stats.ms.toFixed(0)} ms` : 'no proxy');
await page.waitForTimeout(400);
console.log('still fps', (await page.evaluate(() => window.__studio.stillFps(4))).toFixed(2));
await browser.close();
