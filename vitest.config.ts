import { defineConfig } from 'vitest/config';
import { sceneValidator } from './frontend/build/sceneValidator';

/** Frontend units: node by default; files that need a DOM say `@vitest-environment jsdom`. */
export default defineConfig({
  root: 'frontend',
  plugins: [sceneValidator()],
  test: {
    include: ['tests/**/*.test.ts'],
    environment: 'node',
    passWithNoTests: false,
  },
});
