import { join } from 'node:path';

/**
 * Where one e2e run writes: Playwright's output, the junit report, the server's database,
 * screenshots and generated files. E2E_OUTPUT_DIR moves it all, so that two runs on one machine
 * share no file; the default is test-results (scripts/test.sh reads test-results/junit/e2e.xml).
 */
export const E2E_OUTPUT_DIR = process.env.E2E_OUTPUT_DIR || 'test-results';

/** A path under the run's output directory (relative when the directory is). */
export const outputPath = (...parts: string[]): string => join(E2E_OUTPUT_DIR, ...parts);
