// The server's API (crates/tessera-web): JSON in, JSON or binary frames out.

export class ApiError extends Error {
  constructor(message, code, status) {
    super(message);
    this.code = code;
    this.status = status;
  }
}

async function fail(res) {
  let msg = `${res.status} ${res.statusText}`;
  let code = 'http';
  try {
    const j = await res.json();
    if (j.error) msg = j.error;
    if (j.code) code = j.code;
  } catch { /* not JSON */ }
  throw new ApiError(msg, code, res.status);
}

async function call(method, url, body, headers = {}) {
  let res;
  try {
    res = await fetch(url, { method, body, headers });
  } catch (e) {
    throw new ApiError('the Tessera server does not answer: is `tessera serve` still running?', 'offline', 0);
  }
  if (!res.ok) await fail(res);
  return res;
}

export class Api {
  constructor() { this.id = null; }

  async info() { return (await call('GET', '/api/info')).json(); }

  async newSession() {
    const j = await (await call('POST', '/api/sessions')).json();
    this.id = j.id;
    return j.id;
  }

  base() { return `/api/sessions/${this.id}`; }

  async upload(file) {
    const name = encodeURIComponent(file.name);
    return (await call('POST', `${this.base()}/upload?name=${name}`, file,
      { 'content-type': 'application/octet-stream' })).json();
  }

  async demo(name) {
    return (await call('POST', `${this.base()}/demo`, JSON.stringify({ name }),
      { 'content-type': 'application/json' })).json();
  }

  async loadRecipe(text) {
    return (await call('POST', `${this.base()}/recipe`, text, { 'content-type': 'application/toml' })).json();
  }

  /**
   * Sends the recipe; returns { meta, geometry, standin } (see parseFrame; geometry and
   * standin only when the geometry changed). `rec`, when given, gets performance.now() stamps: head (the answer's first
   * byte), body (all of it), parsed, and bytes.
   */
  async cut(recipe, haveRev = null, rec = null, lod = null) {
    const qs = [];
    if (haveRev !== null) qs.push(`have=${haveRev}`);
    if (lod) qs.push(`lod=${lod}`);
    const q = qs.length ? `?${qs.join('&')}` : '';
    const res = await call('POST', `${this.base()}/cut${q}`, JSON.stringify(recipe),
      { 'content-type': 'application/json' });
    if (rec) rec.head = performance.now();
    const buf = await res.arrayBuffer();
    if (rec) { rec.body = performance.now(); rec.bytes = buf.byteLength; }
    const frame = parseFrame(buf);
    if (rec) rec.parsed = performance.now();
    return frame;
  }

  async exportBlob(kind) {
    const res = await call('GET', `${this.base()}/export/${kind}`);
    const cd = res.headers.get('content-disposition') || '';
    const m = /filename="([^"]+)"/.exec(cd);
    return { blob: await res.blob(), filename: m ? m[1] : `tessera-${kind}` };
  }

  async capSvg(n) {
    return (await call('GET', `${this.base()}/caps/${n}`)).text();
  }
}

/**
 * Parses a TSR1 frame (see crates/tessera-web/src/geometry.rs): `geometry` (when the answer
 * carries it) is all pieces in one mesh, viewed in place — { vertStart, triStart, positions,
 * index, caps } with typed arrays over the answer's own buffer, no copies.
 */
export function parseFrame(buf) {
  const dv = new DataView(buf);
  const magic = String.fromCharCode(...new Uint8Array(buf, 0, 4));
  if (magic !== 'TSR1') throw new ApiError('the server sent an unreadable answer', 'frame', 0);
  const n = dv.getUint32(4, true);
  const meta = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 8, n)));
  let o = 8 + n;
  let geometry = null;
  if (o + 16 <= buf.byteLength && String.fromCharCode(...new Uint8Array(buf, o, 4)) === 'TSG2') {
    const count = dv.getUint32(o + 4, true);
    const nv = dv.getUint32(o + 8, true);
    const nt = dv.getUint32(o + 12, true);
    o += 16;
    const vertStart = new Uint32Array(buf, o, count + 1); o += (count + 1) * 4;
    const triStart = new Uint32Array(buf, o, count + 1); o += (count + 1) * 4;
    const positions = new Float32Array(buf, o, nv * 3); o += nv * 12;
    const index = new Uint32Array(buf, o, nt * 3); o += nt * 12;
    const caps = new Int32Array(buf, o, nt); o += nt * 4;
    geometry = { count, vertStart, triStart, positions, index, caps };
  }
  // the stand-in (when asked for with ?lod=N and the pieces are over N triangles)
  let standin = null;
  if (geometry && o + 8 <= buf.byteLength && String.fromCharCode(...new Uint8Array(buf, o, 4)) === 'TSL1') {
    const count = dv.getUint32(o + 4, true); o += 8;
    standin = [];
    for (let i = 0; i < count; i++) {
      const nv = dv.getUint32(o, true);
      const nt = dv.getUint32(o + 4, true);
      o += 8;
      const positions = new Float32Array(buf, o, nv * 3); o += nv * 12;
      const index = new Uint32Array(buf, o, nt * 3); o += nt * 12;
      standin.push({ positions, index });
    }
  }
  return { meta, geometry, standin };
}
