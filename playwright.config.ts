import { mkdirSync } from 'node:fs';
import { resolve } from 'node:path';
import { defineConfig } from '@playwright/test';
import { outputPath } from './e2e/outputDir';

/**
 * Browser tests against the real server (built frontend + API), in Debian's Chromium.
 * Browsers are never downloaded: CHROMIUM_PATH (default /usr/bin/chromium) is launched.
 */
const port = Number(process.env.E2E_PORT ?? 8765);
const baseURL = `http://127.0.0.1:${port}`;
// The e2e server's preset store lives with the test output, never in the checkout's ./data
// (created here: the config is read before the web server starts).
const e2eDatabase = `sqlite:///${resolve(outputPath('e2e-data', 'jetfield.sqlite3'))}`;
mkdirSync(outputPath('e2e-data'), { recursive: true });

export default defineConfig({
  testDir: 'e2e',
  outputDir: outputPath('playwright'),
  timeout: 30_000,
  expect: { timeout: 10_000 },
  fullyParallel: false,
  workers: 1,
  retries: 0,
  forbidOnly: !!process.env.CI,
  reporter: [['list'], ['junit', { outputFile: outputPath('junit', 'e2e.xml') }]],
  use: {
    baseURL,
    headless: true,
    viewport: { width: 1000, height: 700 },
    trace: 'retain-on-failure',
    screenshot: 'only-on-failure',
    launchOptions: {
      executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium',
      args: [
        '--no-sandbox',
        '--disable-gpu',
        '--use-angle=swiftshader',
        '--enable-unsafe-swiftshader',
        '--disable-background-networking',
        '--disable-component-update',
        '--disable-sync',
        '--no-first-run',
        '--disable-quic',
      ],
    },
  },
  webServer: {
    command: '.venv/bin/python -m app',
    url: `${baseURL}/api/health`,
    env: {
      PORT: String(port),
      JETFIELD_LOG_LEVEL: 'warning',
      JETFIELD_DATABASE_URL: e2eDatabase,
    },
    reuseExistingServer: false,
    timeout: 60_000,
    stdout: 'pipe',
    stderr: 'pipe',
  },
});
