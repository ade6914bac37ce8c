/**
 * Swagger UI's script and stylesheet (npm `swagger-ui-dist`), copied into the build at
 * `vendor/swagger-ui/`, where the backend's `/docs` page loads them: the API docs need no CDN
 * and run under the app's Content-Security-Policy (script-src 'self').
 */
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';
import type { Plugin } from 'vite';

/** Where the files land inside frontend/dist (the backend's app/core/api_docs.py says so too). */
export const SWAGGER_UI_DIR = 'vendor/swagger-ui';
// the licence texts travel with the code they cover
const FILES = [
  'swagger-ui-bundle.js',
  'swagger-ui-bundle.js.LICENSE.txt',
  'swagger-ui.css',
  'LICENSE',
  'NOTICE',
];

export function swaggerUiAssets(): Plugin {
  return {
    name: 'jetfield-swagger-ui-assets',
    apply: 'build',
    generateBundle() {
      const require = createRequire(import.meta.url);
      const root = dirname(require.resolve('swagger-ui-dist/package.json'));
      for (const file of FILES) {
        const source = readFileSync(join(root, file));
        this.emitFile({ type: 'asset', fileName: `${SWAGGER_UI_DIR}/${file}`, source });
      }
    },
  };
}
