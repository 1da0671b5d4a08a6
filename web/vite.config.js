// Vite configuration of the field dashboard. `base: './'` makes every asset URL relative, so
// the bundle in dist/ works from any path hitch serves it under (http.static_dir). `npm run dev`
// proxies the API and the metrics (WebSocket included) to a local `hitch serve` (HITCH_URL,
// default http://127.0.0.1:8080). hitch refuses a foreign Host and a cross-site Origin, so the
// proxy presents the target's own Host and Origin.
import { defineConfig } from 'vite';

const target = process.env.HITCH_URL || 'http://127.0.0.1:8080';
const origin = new URL(target).origin;

const sameOrigin = {
  target,
  changeOrigin: true, // Host: the target's
  configure(proxy) {
    proxy.on('proxyReq', (req) => {
      if (req.getHeader('origin')) req.setHeader('origin', origin);
    });
    proxy.on('proxyReqWs', (req) => {
      if (req.getHeader('origin')) req.setHeader('origin', origin);
    });
  },
};

export default defineConfig({
  base: './',
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    target: 'es2020',
    sourcemap: false,
    assetsInlineLimit: 0,
    chunkSizeWarningLimit: 300,
  },
  server: {
    host: '127.0.0.1',
    proxy: {
      '/api': { ...sameOrigin, ws: true },
      '/metrics': sameOrigin,
    },
  },
});
