// A frame probe injected into the page before its own scripts (page.addInitScript), so the
// same clock measures any build of the page, old or new: it notes the last pointer event over
// the page and, for every task that drew with WebGL 2 (an animation frame or not), when its
// first draw call was made (`start`), when its commands were all issued, the drawing buffer's
// size, and when the GPU finished them (a fence polled every millisecond: `done`, the pixels
// exist; the compositor still has to show them). window.__frames, window.__lastPointer.
export function frameProbe() {
  const frames = [];
  window.__frames = frames;
  window.__lastPointer = 0;
  window.addEventListener('pointermove', () => { window.__lastPointer = performance.now(); }, true);
  // The first draw call of a task opens a frame record; a microtask at the end of that task
  // puts a fence behind the task's draw calls (frames drawn from any task, not only from
  // animation frames).
  let open = null;
  const C = window.WebGL2RenderingContext;
  if (!C) return;
  for (const f of ['drawElements', 'drawArrays', 'drawElementsInstanced', 'drawArraysInstanced']) {
    const o = C.prototype[f];
    C.prototype[f] = function (...a) {
      if (!open) {
        const gl = this;
        const rec = { start: performance.now(), issued: 0, w: gl.drawingBufferWidth, h: gl.drawingBufferHeight, done: 0 };
        open = rec;
        frames.push(rec);
        if (frames.length > 4000) frames.splice(0, 2000);
        queueMicrotask(() => {
          open = null;
          rec.issued = performance.now();
          const s = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
          gl.flush();
          const poll = () => {
            if (gl.isContextLost() || gl.getSyncParameter(s, gl.SYNC_STATUS) === gl.SIGNALED) { rec.done = performance.now(); gl.deleteSync(s); }
            else setTimeout(poll, 1);
          };
          setTimeout(poll, 0);
        });
      }
      return o.apply(this, a);
    };
  }
}
