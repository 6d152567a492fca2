// Vite builds the studio page into web/dist, which `choreo studio` serves. During development
// (`npm run dev`) API calls are proxied to a studio running on the default port.
import { defineConfig } from 'vite';

export default defineConfig({
  base: './',
  build: { outDir: 'dist', emptyOutDir: true, chunkSizeWarningLimit: 1000 },
  server: {
    proxy: {
      '/api': 'http://127.0.0.1:8765',
      '/health': 'http://127.0.0.1:8765',
    },
  },
});
