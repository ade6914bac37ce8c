import { defineConfig } from 'vitest/config';

/** Frontend units: node by default; files that need a DOM say `@vitest-environment jsdom`. */
export default defineConfig({
  root: 'frontend',
  test: {
    include: ['tests/**/*.test.ts'],
    environment: 'node',
    passWithNoTests: false,
  },
});
