import { defineConfig } from 'vite';
import { sceneValidator } from './frontend/build/sceneValidator';
import { swaggerUiAssets } from './frontend/build/swaggerUiAssets';

/** The frontend lives in frontend/ and builds to frontend/dist, which the backend serves at /. */
export default defineConfig({
  root: 'frontend',
  base: '/',
  plugins: [sceneValidator(), swaggerUiAssets()],
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    target: 'es2022',
    // one chunk on purpose: three.js, Tweakpane and the editor with its dialogs (uPlot loads later)
    chunkSizeWarningLimit: 1200,
  },
  server: {
    host: '127.0.0.1',
    // ws: the live session is a WebSocket under /api.
    proxy: { '/api': { target: `http://127.0.0.1:${process.env.PORT ?? '8000'}`, ws: true } },
  },
});
