import { defineConfig } from 'vite';

// `npm run dev` proxies the API to a running `tessera serve` (port 7878).
export default defineConfig({
  build: { outDir: 'dist', emptyOutDir: true, chunkSizeWarningLimit: 1500 },
  server: { proxy: { '/api': 'http://127.0.0.1:7878' } },
});
