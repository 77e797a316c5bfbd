/// <reference types="vitest/config" />
import react from "@vitejs/plugin-react";
import { defineConfig } from "vite";

// The app lives in frontend/; `npm run build` writes frontend/dist, which the API serves at /.
export default defineConfig({
  root: "frontend",
  base: "./",
  plugins: [react()],
  build: {
    outDir: "dist",
    emptyOutDir: true,
    chunkSizeWarningLimit: 5000, // plotly.js-dist-min is one ~4.8 MB chunk, loaded on demand
  },
  server: {
    host: "127.0.0.1",
    proxy: {
      "/api": { target: "http://127.0.0.1:8000", ws: true },
    },
  },
  test: {
    root: ".",
    include: ["frontend/src/**/*.test.{ts,tsx}", "frontend/tests/**/*.test.{ts,tsx}"],
    environment: "node",
    pool: "threads",
    maxWorkers: 2,
  },
});
