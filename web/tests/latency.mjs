// Cut latency while dragging a plane, in headless Chromium: from the last pointer event of a
// gizmo drag to the new pieces on screen, with where the time goes.
//
//   node tests/latency.mjs URL [URL...]      (demo: DEMO, default 'vase?triangles=100000')
//
// Each URL is one build of the page (e.g. the old build served by `vite preview` beside the
// new one); every round drags the plane once in each page in turn, so the pages are measured
// interleaved under the same load. ROUNDS (default 6) rounds.
//
// The clock is the frame probe (tests/frameprobe.mjs), injected before the page's scripts, so
// it measures any build the same way: the last pointer event, and for each WebGL frame when
// the GPU finished it (a fence). Per round:
//   first  — the first frame drawn after the final answer was applied, finished on the GPU
//            (on software GL it may be drawn at the lower moving resolution);
//   full   — the first such frame at full resolution;
//   applied — the final answer received, parsed and put in the scene (the page's own mark).
// When the page keeps a phase trace (window.__studio.timing.trace), the final request's
// phases are printed too, in ms after the last pointer event: edit (the last edit the request
// carries), sent, head (the answer's first byte), body, parsed, built (BufferGeometry made),
// dom (piece list), and the server's own time.
import { chromium } from 'playwright-core';
import { frameProbe } from './frameprobe.mjs';

const urls = process.argv.slice(2);
if (!urls.length) urls.push(process.env.STUDIO_URL || 'http://127.0.0.1:7878/');
const demo = process.env.DEMO || 'vase?triangles=100000';
const rounds = Number(process.env.ROUNDS || 6);
// GL=disable-gpu (default): `--disable-gpu`, SwiftShader for WebGL and software compositing,
// which reads every WebGL frame back on the page's main thread (the page stalls for as long
// as the frame takes to draw); GL=swiftshader: SwiftShader for WebGL and for compositing
// (`--use-angle=swiftshader --enable-unsafe-swiftshader`), no read-back. Both are software
// rendering on the CPU.
const gl = process.env.GL === 'swiftshader' ? ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'] : ['--disable-gpu'];
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox', ...gl, '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'] });

async function open(url) {
  const page = await (await browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
  await page.addInitScript(frameProbe);
  await page.goto(url);
  await page.waitForSelector('#demo option', { state: 'attached' });
  await page.evaluate((d) => { const s = document.querySelector('#demo'); s.innerHTML += `<option value="${d}">${d}</option>`; s.value = d; }, demo);
  await page.click('#open-demo');
  await page.waitForFunction(() => window.__studio.result, null, { timeout: 300000 });
  await page.selectOption('#add-kind', 'plane');
  await page.click('#add-set');
  await page.waitForFunction(() => window.__studio.result.pieces.length >= 2, null, { timeout: 300000 });
  await page.evaluate(() => window.__studio.idle());
  await page.waitForTimeout(1500);
  const tris = await page.evaluate(() => window.__studio.result.input.triangles);
  const fullW = await page.evaluate(() => window.__studio.viewer.renderer.getContext().drawingBufferWidth);
  return { url, page, tris, fullW, rounds: [] };
}

async function drag(p, r) {
  const { page } = p;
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
  const out = await page.evaluate(async ({ fullW }) => {
    const t = window.__studio.timing;
    const applied = t.appliedAt;
    const find = (full) => window.__frames.find((f) => f.start >= applied && f.done > 0 && (!full || f.w >= fullW));
    const t0 = performance.now();
    while (!(find(false) && find(true)) && performance.now() - t0 < 60000) await new Promise((res) => setTimeout(res, 20));
    const first = find(false), full = find(true);
    const lp = window.__lastPointer;
    const trace = t.trace ? t.trace.filter((x) => x.applied).at(-1) : null;
    const phases = trace ? Object.fromEntries(['edit', 'sent', 'head', 'body', 'parsed', 'built', 'dom']
      .filter((k) => trace[k]).map((k) => [k, trace[k] - lp])) : null;
    const last = t.history[t.history.length - 1];
    return {
      first: first ? first.done - lp : null,
      firstRes: first ? `${first.w}x${first.h}` : null,
      firstGpu: first ? first.done - first.issued : null,
      full: full ? full.done - lp : null,
      fullGpu: full ? full.done - full.issued : null,
      applied: applied - lp,
      server: last.server.total,
      phases,
      bytes: trace?.bytes,
    };
  }, { fullW: p.fullW });
  out.requests = await page.evaluate(() => window.__studio.timing.history.length) - n0;
  return out;
}

const pages = [];
for (const u of urls) pages.push(await open(u));
for (let r = 0; r < rounds; r++) {
  for (const p of pages) p.rounds.push(await drag(p, r));
}
const med = (a) => { const b = a.filter((x) => x != null).sort((x, y) => x - y); return b.length ? b[Math.floor(b.length / 2)] : NaN; };
const load = await import('node:fs').then((fs) => fs.readFileSync('/proc/loadavg', 'utf8').split(' ').slice(0, 3).join(' ')).catch(() => '?');
for (const p of pages) {
  console.log(JSON.stringify({ url: p.url, demo, triangles: p.tris, rounds: p.rounds }));
}
console.log(`# load average at the end: ${load}; GL=${process.env.GL || 'disable-gpu'}`);
for (const p of pages) {
  const R = p.rounds;
  let line = `# ${p.url} ${p.tris} triangles, ${R.length} drags: last pointer event -> pieces drawn, median ${med(R.map((x) => x.first)).toFixed(0)} ms`
    + ` (first frame ${R[0].firstRes}), at full resolution ${med(R.map((x) => x.full)).toFixed(0)} ms;`
    + ` answer applied ${med(R.map((x) => x.applied)).toFixed(0)} ms; server ${med(R.map((x) => x.server)).toFixed(0)} ms;`
    + ` GPU time of the first frame ${med(R.map((x) => x.firstGpu)).toFixed(0)} ms, of the full one ${med(R.map((x) => x.fullGpu)).toFixed(0)} ms`;
  if (R[0].phases) {
    const keys = Object.keys(R[0].phases);
    line += `\n#   phases (ms after the last pointer event, medians): ${keys.map((k) => `${k} ${med(R.map((x) => x.phases?.[k])).toFixed(0)}`).join(', ')}`;
  }
  console.log(line);
}
await browser.close();
