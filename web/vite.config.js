import { defineConfig } from 'vite';

// `npm run dev` (and `vite preview`) proxy the API to a running `tessera serve`
// (TESSERA_API, default http://127.0.0.1:7878).
const api = process.env.TESSERA_API || 'http://127.0.0.1:7878';
export default defineConfig({
  build: { outDir: 'dist', emptyOutDir: true, chunkSizeWarningLimit: 1500 },
  server: { proxy: { '/api': api } },
  preview: { proxy: { '/api': api } },
});
