import { defineConfig } from 'vite';

// Relative asset paths so dist/ works from any folder (a static export next to a run/ folder).
export default defineConfig({
  base: './',
  build: { outDir: 'dist', emptyOutDir: true, chunkSizeWarningLimit: 1024 },
});
